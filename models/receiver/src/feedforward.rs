//! Tanker-motion feedforward (issue 13, beyond the paper: its Sec. VII names it future work).
//!
//! In Eqs. (5)-(8) the tanker enters only through its velocity in B_T (Eq. 5: `- R_BTI
//! r_dot_BT`), its body rates (Eqs. 5, 6, 8: `omega_BT x xi`, `omega_BR`, `omega_BRBT x
//! R omega_BT`), its angular acceleration (Eq. 8: `- R_BRBT omega_dot_BT`) and its attitude
//! (gravity in B_T, Eq. 6: `R_BTI M_R g`). Linearised about a trim these twelve numbers are
//! a measured disturbance w with its own input matrix E = df/dw:
//!
//! ```text
//! dx_dot = A dx + B du + E dw,   w = (v_T in B_T, omega_T, omega_dot_T, g in B_T)
//! ```
//!
//! The design is static disturbance decoupling: for a constant dw the steady state that
//! keeps the tracked position where it is, `0 = A Pi dw + B_a Gamma dw + E dw`, `C Pi = 0`,
//! solved (for every dw, so for the matrices Pi, Gamma) with the smallest LQR cost
//! `Pi' Q Pi + Gamma' R Gamma` among the solutions (a weighted minimum-norm least squares:
//! the cases with more than three active inputs have more than one). The law then
//! regulates toward the trim shifted by it:
//!
//! ```text
//! u = u_trim(s) + Gamma(s) dw - Kx(s) (x - x_trim(s) - Pi(s) dw) - Ki(s) z,
//! dw = w_measured - w_trim(s)
//! ```
//!
//! `w_trim(s)` is the tanker's motion in the steady turn the schedule assumes (the trim
//! table's condition), so `dw` is what the schedule gets wrong: during a turn's entry and
//! exit the scheduling signal (the step through 1/(10s+1)) runs ahead of the tanker's
//! bank and yaw rate, and the trim the gains regulate toward is the wrong one. Pi and Gamma
//! are designed at the paper's four design points and scheduled like the gains (bilinear
//! over (V, |psi_dot|), held at the grid's edge, left turns by the lateral mirror).
//!
//! The tanker's motion reaches the receiver a second way, through its wake (Sec. IV: the
//! circulation follows the tanker's lift, which grows with the load factor in a turn). The
//! wind change dW the receiver predicts from w (`crate::wake_channel`) is decoupled the same
//! way, `0 = A Pi_W + B_a Gamma_W + E_W`, `C Pi_W = 0`, E_W = df/d(W, P_w, Q_w, R_w), solved
//! with w's in one least squares, and added: `u = ... + Gamma_W dW - Kx (... - Pi_W dW)`.
//!
//! What the receiver uses, and why it could have it: the tanker's body rates, angular
//! acceleration, velocity in B_T and attitude, one step (10 ms) old, as the receiver
//! plant publishes them with its state (the tanker motion it integrated over). The paper
//! has the tanker's commanded speed and yaw rate communicated to the receiver (Sec. V);
//! the rest is the tanker's own inertial navigation output (rates, attitude, velocity),
//! which a refuelling data link could carry at the same rate; the angular acceleration is
//! that output differentiated.

use crate::actuators::N_CONTROLS;
use crate::design::{input_weight, ReceiverDesign, N_OUTPUTS, RECEIVER_MIRROR};
use crate::plant::{ReceiverPlant, WindInput, N_RIGID};
use crate::trim::{Trim, TrimCondition};
use nalgebra::{DMatrix, DVector, SMatrix, SVector, Vector3};
use refuel_models::control::grid::Grid2;
use refuel_models::control::mirror::{mirror_gain, symmetric_gain, Mirror};
use refuel_models::frames::r_b_ref_from_euler_zyx;
use refuel_models::motion::TankerMotion;
use refuel_models::numerics::jacobian_central;

/// Number of disturbance components: v_T (3), omega_T (3), omega_dot_T (3), g in B_T (3).
pub const N_DIST: usize = 12;
/// The tanker-motion disturbance w.
pub type Disturbance = SVector<f64, N_DIST>;
/// Number of wind components the wake channel decouples: W in B_R (3), (P_w, Q_w, R_w) (3).
pub const N_WIND: usize = 6;
/// A change of the effective wind at the receiver (`crate::wake_channel`).
pub type WindChange = SVector<f64, N_WIND>;

/// The mirror of the wind: W_y, P_w, R_w change sign.
pub const WIND_MIRROR: Mirror<N_WIND> = Mirror::new([false, true, false, true, false, true]);

/// The mirror of w: v_y; p, r; p_dot, r_dot; g_y change sign.
pub const DIST_MIRROR: Mirror<N_DIST> = Mirror::new([
    false, true, false, true, false, true, true, false, true, false, true, false,
]);

/// Which feedforward the receiver controller adds (scenario key `feedforward`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Feedforward {
    /// None: the paper's LQR + integral.
    #[default]
    None,
    /// Static decoupling of the measured tanker motion (this module).
    TankerMotion,
}

/// w of a tanker motion (gravity in B_T from its attitude).
#[must_use]
pub fn disturbance(m: &TankerMotion) -> Disturbance {
    let e = m.euler_bt_i_rad;
    let g = r_b_ref_from_euler_zyx(e.x, e.y, e.z) * Vector3::new(0.0, 0.0, refuel_models::G0);
    let mut w = Disturbance::zeros();
    w.fixed_rows_mut::<3>(0).copy_from(&m.vel_bt_mps);
    w.fixed_rows_mut::<3>(3).copy_from(&m.omega_bt_radps);
    w.fixed_rows_mut::<3>(6).copy_from(&m.omega_dot_bt_radps2);
    w.fixed_rows_mut::<3>(9).copy_from(&g);
    w
}

/// E = df/dw (13 x 12) of the design model at a trim, by central differences.
#[must_use]
pub fn disturbance_matrix(plant: &ReceiverPlant, t: &Trim) -> DMatrix<f64> {
    let base = t.condition.tanker.at(0.0);
    let w0 = disturbance(&base);
    let f = |w: &DVector<f64>| {
        let m = TankerMotion {
            vel_bt_mps: Vector3::new(w[0], w[1], w[2]),
            omega_bt_radps: Vector3::new(w[3], w[4], w[5]),
            omega_dot_bt_radps2: Vector3::new(w[6], w[7], w[8]),
            ..base
        };
        let g = Vector3::new(w[9], w[10], w[11]);
        DVector::from_column_slice(
            plant
                .design_derivative_in_gravity(&t.x, &t.u, &m, &g)
                .as_slice(),
        )
    };
    jacobian_central(f, &DVector::from_column_slice(w0.as_slice()), 1e-6)
}

/// E_W = df/d(W, P_w, Q_w, R_w) (13 x 6) of the design model at a trim (the wind enters
/// Eq. 5 through W and Eqs. 6 and 8 through the air-relative velocity and rates), by
/// central differences; W_dot (Eq. 6) is zero in a steady change.
#[must_use]
pub fn wind_matrix(plant: &ReceiverPlant, t: &Trim) -> DMatrix<f64> {
    let base = t.condition.tanker.at(0.0);
    let f = |v: &DVector<f64>| {
        let wind = WindInput {
            wind_br_mps: Vector3::new(v[0], v[1], v[2]),
            wind_dot_br_mps2: Vector3::zeros(),
            omega_wind_br_radps: Vector3::new(v[3], v[4], v[5]),
        };
        DVector::from_column_slice(
            plant
                .design_derivative_in_wind(&t.x, &t.u, &base, &wind)
                .as_slice(),
        )
    };
    jacobian_central(f, &DVector::zeros(N_WIND), 1e-6)
}

/// Pi (13 x 12) and Gamma (6 x 12, zero rows for held inputs) at one design point, and
/// the same for a change of the wind (the wake channel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecouplingPoint {
    /// State shift per unit dw.
    pub pi: SMatrix<f64, N_RIGID, N_DIST>,
    /// Input shift per unit dw.
    pub gamma: SMatrix<f64, N_CONTROLS, N_DIST>,
    /// State shift per unit wind change.
    pub pi_wind: SMatrix<f64, N_RIGID, N_WIND>,
    /// Input shift per unit wind change.
    pub gamma_wind: SMatrix<f64, N_CONTROLS, N_WIND>,
    /// Largest residual |A Pi + B Gamma + E| (and with E_W) over its entries (0 when
    /// exactly decoupled).
    pub residual: f64,
}

/// The static decoupling at one design point of `design` (see the module docs).
#[must_use]
pub fn decouple(
    plant: &ReceiverPlant,
    design: &ReceiverDesign,
    iv: usize,
    ir: usize,
) -> DecouplingPoint {
    let p = &design.points[iv][ir];
    let act = design.allocation.active_inputs();
    let na = act.len();
    let e_w = disturbance_matrix(plant, &p.trim);
    let e_wind = wind_matrix(plant, &p.trim);
    // Both inputs at once: E = [E_w E_W] (13 x 18).
    let nd = N_DIST + N_WIND;
    let e = DMatrix::from_fn(N_RIGID, nd, |i, j| {
        if j < N_DIST {
            e_w[(i, j)]
        } else {
            e_wind[(i, j - N_DIST)]
        }
    });
    let q = crate::design::state_weight(&plant.params);
    let r = input_weight(&plant.params, design.allocation);
    // Scaled unknowns y = S z, S = diag(sqrt Q_x, sqrt R): min |y| is min z' diag(Q, R) z.
    let scale: Vec<f64> = (0..N_RIGID)
        .map(|i| q[(i, i)].sqrt())
        .chain((0..na).map(|j| r[(j, j)].sqrt()))
        .collect();
    let n = N_RIGID + na;
    let m = DMatrix::from_fn(N_RIGID + N_OUTPUTS, n, |i, j| {
        let v = if i < N_RIGID {
            if j < N_RIGID {
                p.a[(i, j)]
            } else {
                p.b[(i, act[j - N_RIGID])]
            }
        } else if j == i - N_RIGID {
            1.0
        } else {
            0.0
        };
        v / scale[j]
    });
    let rhs = DMatrix::from_fn(N_RIGID + N_OUTPUTS, nd, |i, j| {
        if i < N_RIGID {
            -e[(i, j)]
        } else {
            0.0
        }
    });
    let svd = m.clone().svd(true, true);
    let tol = 1e-10 * svd.singular_values.max();
    let y = svd
        .solve(&rhs, tol)
        .expect("the SVD was computed with U and V");
    let z = DMatrix::from_fn(n, nd, |i, j| y[(i, j)] / scale[i]);
    let b_act = DMatrix::from_fn(N_RIGID, na, |i, k| p.b[(i, act[k])]);
    let res = &p.a * z.rows(0, N_RIGID) + &b_act * z.rows(N_RIGID, na) + &e;
    let pi = SMatrix::<f64, N_RIGID, N_DIST>::from_fn(|i, j| z[(i, j)]);
    let pi_wind = SMatrix::<f64, N_RIGID, N_WIND>::from_fn(|i, j| z[(i, N_DIST + j)]);
    let mut gamma = SMatrix::<f64, N_CONTROLS, N_DIST>::zeros();
    let mut gamma_wind = SMatrix::<f64, N_CONTROLS, N_WIND>::zeros();
    for (k, &u) in act.iter().enumerate() {
        for j in 0..N_DIST {
            gamma[(u, j)] = z[(N_RIGID + k, j)];
        }
        for j in 0..N_WIND {
            gamma_wind[(u, j)] = z[(N_RIGID + k, N_DIST + j)];
        }
    }
    DecouplingPoint {
        pi,
        gamma,
        pi_wind,
        gamma_wind,
        residual: res.amax(),
    }
}

/// The decoupling scheduled over the envelope, with the steady-turn disturbance it is
/// taken from.
#[derive(Debug, Clone, PartialEq)]
pub struct TankerFeedforward {
    grid: Grid2,
    points: [[DecouplingPoint; 2]; 2],
    plant: ReceiverPlant,
}

impl TankerFeedforward {
    /// Designed at the four design points of `design`.
    #[must_use]
    pub fn new(plant: &ReceiverPlant, design: &ReceiverDesign) -> Self {
        let pt = |iv: usize, ir: usize| {
            let d = decouple(plant, design, iv, ir);
            if ir == 0 {
                // Straight flight is symmetric: remove the finite-difference noise.
                DecouplingPoint {
                    pi: symmetric_gain(&RECEIVER_MIRROR.x, &DIST_MIRROR, &d.pi),
                    gamma: symmetric_gain(&RECEIVER_MIRROR.u, &DIST_MIRROR, &d.gamma),
                    pi_wind: symmetric_gain(&RECEIVER_MIRROR.x, &WIND_MIRROR, &d.pi_wind),
                    gamma_wind: symmetric_gain(&RECEIVER_MIRROR.u, &WIND_MIRROR, &d.gamma_wind),
                    ..d
                }
            } else {
                d
            }
        };
        Self {
            grid: design.grid,
            points: [[pt(0, 0), pt(0, 1)], [pt(1, 0), pt(1, 1)]],
            plant: plant.clone(),
        }
    }

    /// The design points `[iv][ir]`.
    #[must_use]
    pub fn points(&self) -> &[[DecouplingPoint; 2]; 2] {
        &self.points
    }

    /// w in the steady turn the schedule (v, psi_dot) assumes.
    #[must_use]
    pub fn trim_disturbance(&self, v_mps: f64, psi_dot_radps: f64) -> Disturbance {
        disturbance(
            &TrimCondition::design_point(&self.plant, v_mps, psi_dot_radps)
                .tanker
                .at(0.0),
        )
    }

    /// (Gamma dw + Gamma_W dW, Pi dw + Pi_W dW) at schedule (v, psi_dot) for the measured
    /// `w` and the wind change `d_wind` (`crate::wake_channel`; zero: no wake channel).
    /// Allocation-free.
    #[must_use]
    pub fn shift(
        &self,
        v_mps: f64,
        psi_dot_radps: f64,
        w: &Disturbance,
        d_wind: &WindChange,
    ) -> (SVector<f64, N_CONTROLS>, SVector<f64, N_RIGID>) {
        let dw = w - self.trim_disturbance(v_mps, psi_dot_radps);
        let wt = self.grid.weights(v_mps, psi_dot_radps.abs());
        let mut pi = SMatrix::<f64, N_RIGID, N_DIST>::zeros();
        let mut gamma = SMatrix::<f64, N_CONTROLS, N_DIST>::zeros();
        let mut pi_wind = SMatrix::<f64, N_RIGID, N_WIND>::zeros();
        let mut gamma_wind = SMatrix::<f64, N_CONTROLS, N_WIND>::zeros();
        for (wv, pv) in wt.iter().zip(&self.points) {
            for (&wij, p) in wv.iter().zip(pv) {
                pi += p.pi * wij;
                gamma += p.gamma * wij;
                pi_wind += p.pi_wind * wij;
                gamma_wind += p.gamma_wind * wij;
            }
        }
        if psi_dot_radps < 0.0 {
            pi = mirror_gain(&RECEIVER_MIRROR.x, &DIST_MIRROR, &pi);
            gamma = mirror_gain(&RECEIVER_MIRROR.u, &DIST_MIRROR, &gamma);
            pi_wind = mirror_gain(&RECEIVER_MIRROR.x, &WIND_MIRROR, &pi_wind);
            gamma_wind = mirror_gain(&RECEIVER_MIRROR.u, &WIND_MIRROR, &gamma_wind);
        }
        (gamma * dw + gamma_wind * d_wind, pi * dw + pi_wind * d_wind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::Allocation;
    use crate::params::ReceiverParams;

    /// A state derivative's size, scaled as the trim's residual: xi_dot / V, V_dot / g,
    /// rates, accelerations (the engine's lag left out).
    fn residual(mut d: SVector<f64, N_RIGID>) -> f64 {
        d.fixed_rows_mut::<3>(0).scale_mut(1.0 / 200.0);
        d[3] /= refuel_models::G0;
        d[crate::plant::I_THRUST] = 0.0;
        d.norm()
    }

    /// The decoupling is exact at every design point and case, keeps the tracked position
    /// where it is and leaves held inputs alone; and it cancels the steady effect of a
    /// change in the tanker's motion on the nonlinear model: at the 1.7 deg/s trim with the
    /// tanker in its 1.8 deg/s turn, the state derivative with the shift (Pi dw, Gamma dw)
    /// is under 5 % of the one without it; and so is the one with the wind shift (Pi_W dW,
    /// Gamma_W dW) for a steady wind change of the size the turn's wake brings.
    #[test]
    fn decoupling_is_exact_and_cancels_a_steady_change_of_the_tanker_motion() {
        let plant = ReceiverPlant::new(ReceiverParams::load_default().unwrap());
        let (r0, r1) = (1.7f64.to_radians(), 1.8f64.to_radians());
        for case in [Allocation::Case1, Allocation::Case2, Allocation::Case3] {
            let d = ReceiverDesign::new(&plant, case).unwrap();
            let ff = TankerFeedforward::new(&plant, &d);
            for p in ff.points().iter().flatten() {
                assert!(p.residual < 1e-6, "{case:?}: residual {}", p.residual);
                assert!(p.pi.fixed_rows::<3>(0).amax() < 1e-9, "{case:?}: {}", p.pi);
                for &h in case.held_inputs() {
                    assert_eq!(p.gamma.row(h).amax(), 0.0);
                }
            }
            let t0 = &d.points[1][1].trim;
            let m1 = TrimCondition::design_point(&plant, 200.0, r1)
                .tanker
                .at(0.0);
            let w1 = disturbance(&m1);
            let g1 = Vector3::new(w1[9], w1[10], w1[11]);
            let (du, dx) = ff.shift(200.0, r0, &w1, &WindChange::zeros());
            let f = |x: &SVector<f64, N_RIGID>, u: &SVector<f64, N_CONTROLS>| {
                residual(plant.design_derivative_in_gravity(x, u, &m1, &g1))
            };
            let without = f(&t0.x, &t0.u);
            let with = f(&(t0.x + dx), &(t0.u + du));
            assert!(
                with < 0.05 * without,
                "{case:?}: |f| {with:.3e} with the shift, {without:.3e} without"
            );
            // The wake channel: a steady wind change of the turn's size (1 m/s more
            // downwash, 0.2 m/s more headwind, Q_w 0.02 rad/s more) at the same trim.
            let dwind = WindChange::new(-0.2, 0.0, 1.0, 0.0, -0.02, 0.0);
            let m0 = t0.condition.tanker.at(0.0);
            let wind = WindInput {
                wind_br_mps: Vector3::new(dwind[0], dwind[1], dwind[2]),
                wind_dot_br_mps2: Vector3::zeros(),
                omega_wind_br_radps: Vector3::new(dwind[3], dwind[4], dwind[5]),
            };
            let w0 = disturbance(&m0);
            let (du, dx) = ff.shift(200.0, r0, &w0, &dwind);
            let f = |x: &SVector<f64, N_RIGID>, u: &SVector<f64, N_CONTROLS>| {
                residual(plant.design_derivative_in_wind(x, u, &m0, &wind))
            };
            let without = f(&t0.x, &t0.u);
            let with = f(&(t0.x + dx), &(t0.u + du));
            assert!(
                with < 0.05 * without,
                "{case:?}: wind: |f| {with:.3e} with the shift, {without:.3e} without"
            );
        }
    }
}
