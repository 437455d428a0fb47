//! The receiver controller design: trim and linearise at the four scheduling points,
//! LQR with integral action on x, y, z in B_T for one allocation case, and the design
//! report (`refuel design receiver --allocation N [--json]`).
//!
//! Allocation cases (paper Sec. VI) by fixed effectors and weights:
//! - case 1: every effector and thrust vectoring (6 inputs);
//! - case 2: effectors only; delta_y and delta_z are held at 0 (their trim) and the
//!   design uses the 4 remaining inputs;
//! - case 3: elevon, thrust vectoring and throttle; pitch flap and clamshell are held
//!   exactly at their (scheduled) trim values.
//!
//! Held inputs get zero rows in the full gain, so the control law leaves them at trim.
//!
//! Scheduling ([`refuel_models::control::envelope_lqi`], the default): the trim follows
//! the scheduled condition (a table of trims at the contact position every 5 m/s and
//! 0.1 deg/s over 180..220 m/s, 0..3 deg/s), the gains are bilinear over (V, |psi_dot|)
//! on the paper's four design points and held at the grid's edge, and a tanker turning
//! left is the mirror image ([`RECEIVER_MIRROR`]). [`ScheduleMode::PaperGrid`] keeps the
//! old clamped 2 x 2 law for the attribution of its case-2 error.

use crate::actuators::{
    CLAMSHELL, CONTROL_NAMES, ELEVON, N_CONTROLS, PITCH_FLAP, THROTTLE, TV_DY, TV_DZ,
};
use crate::params::ReceiverParams;
use crate::plant::{ReceiverPlant, I_ALPHA, I_BETA, I_EULER, I_OMEGA, I_THRUST, I_V, N_RIGID};
use crate::trim::{linearise, trim, Trim, TrimCondition, TrimError};
use nalgebra::{DMatrix, SMatrix};
use refuel_models::control::care::CareError;
use refuel_models::control::envelope::ENVELOPE;
use refuel_models::control::envelope_lqi::{EnvelopeLqi, EnvelopeLqiData, LawMirror};
use refuel_models::control::grid::{Grid2, LqiPoint, ScheduledLqi};
use refuel_models::control::lqi::LqiDesign;
use refuel_models::control::mirror::Mirror;
use refuel_models::control::schedule::{LqiSchedule, ScheduleMode};
use refuel_models::control::trim_table::{TableAxes, TrimTable};
use serde::Serialize;
use std::fmt::Write as _;
use std::sync::Arc;

/// Number of tracked outputs (x, y, z in B_T).
pub const N_OUTPUTS: usize = 3;
/// Augmented design state: 13 plant states + 3 error integrals.
pub const N_AUG: usize = N_RIGID + N_OUTPUTS;
/// The scheduled control law of the receiver.
pub type ReceiverLaw = LqiSchedule<N_RIGID, N_CONTROLS, N_OUTPUTS>;

/// The lateral mirror of the receiver's law: states x, y, z, V, beta, alpha, phi, theta,
/// psi, p, q, r, T (y, beta, phi, psi, p, r change sign); inputs elevon, pitch flap,
/// clamshell, delta_y, delta_z, throttle (the antisymmetric elevon, the clamshell and
/// delta_z, the thrust vector's angle to the x-z plane, i.e. its y component); outputs
/// x, y, z (y).
pub const RECEIVER_MIRROR: LawMirror<N_RIGID, N_CONTROLS, N_OUTPUTS> = LawMirror {
    x: Mirror::new([
        false, true, false, false, true, false, true, false, true, true, false, true, false,
    ]),
    u: Mirror::new([true, false, true, false, true, false]),
    y: Mirror::new([false, true, false]),
};

/// The nodes of the receiver's trim table: every 5 m/s and 0.1 deg/s over the envelope.
#[must_use]
pub fn trim_table_axes() -> TableAxes {
    TableAxes {
        airspeed_mps: ENVELOPE.airspeed_mps,
        airspeed_nodes: 9,
        max_yaw_rate_radps: ENVELOPE.max_yaw_rate_radps,
        yaw_rate_nodes: 31,
    }
}

/// The receiver's trims at the contact position over the envelope.
pub fn trim_table(plant: &ReceiverPlant) -> Result<TrimTable<N_RIGID, N_CONTROLS>, TrimError> {
    TrimTable::build(
        trim_table_axes(),
        RECEIVER_MIRROR.x,
        RECEIVER_MIRROR.u,
        |v, r| {
            let t = trim(plant, &TrimCondition::design_point(plant, v, r))?;
            Ok((t.x, t.u))
        },
    )
}

/// The paper's three control-allocation cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
pub enum Allocation {
    /// Case 1: control effectors and thrust vectoring.
    Case1,
    /// Case 2: control effectors only, thrust vectoring held at 0.
    Case2,
    /// Case 3: elevon and thrust vectoring (and throttle); pitch flap and clamshell at trim.
    Case3,
}

/// Why a design failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum DesignError {
    /// No such allocation case.
    #[error("allocation case {0} does not exist: choose 1, 2 or 3")]
    UnknownAllocation(u8),
    /// A trim failed.
    #[error(transparent)]
    Trim(#[from] TrimError),
    /// A Riccati solve failed.
    #[error("LQR design for allocation case {case} at V = {v_mps} m/s, psi_dot = {psi_dot_dps} deg/s failed: {source}")]
    Care {
        /// Allocation case number.
        case: u8,
        /// Airspeed.
        v_mps: f64,
        /// Yaw rate, deg/s.
        psi_dot_dps: f64,
        /// The solver error.
        source: CareError,
    },
}

impl Allocation {
    /// Case from its number 1, 2 or 3.
    pub fn from_number(n: u8) -> Result<Self, DesignError> {
        match n {
            1 => Ok(Self::Case1),
            2 => Ok(Self::Case2),
            3 => Ok(Self::Case3),
            _ => Err(DesignError::UnknownAllocation(n)),
        }
    }

    /// The case number.
    #[must_use]
    pub fn number(self) -> u8 {
        match self {
            Self::Case1 => 1,
            Self::Case2 => 2,
            Self::Case3 => 3,
        }
    }

    /// Indices of the inputs the design may move.
    #[must_use]
    pub fn active_inputs(self) -> &'static [usize] {
        match self {
            Self::Case1 => &[ELEVON, PITCH_FLAP, CLAMSHELL, TV_DY, TV_DZ, THROTTLE],
            Self::Case2 => &[ELEVON, PITCH_FLAP, CLAMSHELL, THROTTLE],
            Self::Case3 => &[ELEVON, TV_DY, TV_DZ, THROTTLE],
        }
    }

    /// Indices held at trim.
    #[must_use]
    pub fn held_inputs(self) -> &'static [usize] {
        match self {
            Self::Case1 => &[],
            Self::Case2 => &[TV_DY, TV_DZ],
            Self::Case3 => &[PITCH_FLAP, CLAMSHELL],
        }
    }

    fn input_scale(self, p: &ReceiverParams) -> [f64; N_CONTROLS] {
        let c = &p.controller;
        match self {
            Self::Case1 => c.case1_input_scale,
            Self::Case2 => c.case2_input_scale,
            Self::Case3 => c.case3_input_scale,
        }
    }
}

/// Bryson weights: Q over the augmented state (angles and rates converted from degrees).
#[must_use]
pub fn state_weight(p: &ReceiverParams) -> DMatrix<f64> {
    let s = &p.controller.state_scale;
    let mut q = DMatrix::zeros(N_AUG, N_AUG);
    for i in 0..N_RIGID {
        let in_degrees = (I_BETA..I_OMEGA + 3).contains(&i);
        let scale = if in_degrees { s[i].to_radians() } else { s[i] };
        q[(i, i)] = 1.0 / (scale * scale);
    }
    for (j, &s) in p.controller.integral_scale.iter().enumerate() {
        q[(N_RIGID + j, N_RIGID + j)] = 1.0 / (s * s);
    }
    q
}

/// Bryson input weight R over the active inputs of `case`.
#[must_use]
pub fn input_weight(p: &ReceiverParams, case: Allocation) -> DMatrix<f64> {
    let scale = case.input_scale(p);
    let act = case.active_inputs();
    DMatrix::from_fn(act.len(), act.len(), |i, j| {
        if i != j {
            return 0.0;
        }
        let k = act[i];
        let s = if k == THROTTLE {
            scale[k]
        } else {
            scale[k].to_radians()
        };
        1.0 / (s * s)
    })
}

/// The design at one scheduling point.
#[derive(Debug, Clone)]
pub struct PointDesign {
    /// The trim.
    pub trim: Trim,
    /// Plant A (13 x 13) of the design model.
    pub a: DMatrix<f64>,
    /// Plant B (13 x 6), all six inputs.
    pub b: DMatrix<f64>,
    /// The LQI design on the active inputs.
    pub lqi: LqiDesign,
    /// The full gain (6 x 16), zero rows for the held inputs.
    pub k_full: DMatrix<f64>,
}

/// A complete design for one allocation case.
#[derive(Debug, Clone)]
pub struct ReceiverDesign {
    /// The case.
    pub allocation: Allocation,
    /// The grid (airspeeds, yaw rates in rad/s).
    pub grid: Grid2,
    /// Points `[iv][ir]`.
    pub points: [[PointDesign; 2]; 2],
    /// Trims at contact over the envelope.
    pub trims: Arc<TrimTable<N_RIGID, N_CONTROLS>>,
}

fn design_point(
    plant: &ReceiverPlant,
    case: Allocation,
    v_mps: f64,
    psi_dot_radps: f64,
) -> Result<PointDesign, DesignError> {
    let t = trim(
        plant,
        &TrimCondition::design_point(plant, v_mps, psi_dot_radps),
    )?;
    let (a, b) = linearise(plant, &t);
    let act = case.active_inputs();
    let b_act = DMatrix::from_fn(N_RIGID, act.len(), |i, j| b[(i, act[j])]);
    let mut c = DMatrix::zeros(N_OUTPUTS, N_RIGID);
    for i in 0..N_OUTPUTS {
        c[(i, i)] = 1.0;
    }
    let lqi = LqiDesign::new(
        &a,
        &b_act,
        &c,
        state_weight(&plant.params),
        input_weight(&plant.params, case),
    )
    .map_err(|source| DesignError::Care {
        case: case.number(),
        v_mps,
        psi_dot_dps: psi_dot_radps.to_degrees(),
        source,
    })?;
    let mut k_full = DMatrix::zeros(N_CONTROLS, N_AUG);
    for (j, &k) in act.iter().enumerate() {
        k_full.set_row(k, &lqi.k.row(j));
    }
    Ok(PointDesign {
        trim: t,
        a,
        b,
        lqi,
        k_full,
    })
}

impl ReceiverDesign {
    /// Design every scheduling point of the parameters' `[design]` grid for `allocation`.
    pub fn new(plant: &ReceiverPlant, allocation: Allocation) -> Result<Self, DesignError> {
        let d = &plant.params.design;
        let grid = Grid2 {
            v_mps: d.speeds_mps,
            psi_dot_radps: [
                d.yaw_rates_dps[0].to_radians(),
                d.yaw_rates_dps[1].to_radians(),
            ],
        };
        let pt = |iv: usize, ir: usize| {
            design_point(plant, allocation, grid.v_mps[iv], grid.psi_dot_radps[ir])
        };
        Ok(Self {
            allocation,
            grid,
            points: [[pt(0, 0)?, pt(0, 1)?], [pt(1, 0)?, pt(1, 1)?]],
            trims: Arc::new(trim_table(plant)?),
        })
    }

    /// The scheduled control law over the envelope.
    #[must_use]
    pub fn law(&self) -> ReceiverLaw {
        self.law_with(ScheduleMode::Envelope)
    }

    /// The scheduled control law of `mode`.
    #[must_use]
    pub fn law_with(&self, mode: ScheduleMode) -> ReceiverLaw {
        match mode {
            ScheduleMode::Envelope => LqiSchedule::Envelope(EnvelopeLqi::new(
                &self.grid_law(),
                Arc::clone(&self.trims),
                RECEIVER_MIRROR,
            )),
            ScheduleMode::PaperGrid => LqiSchedule::PaperGrid(self.grid_law()),
        }
    }

    /// The four design points as a clamped 2 x 2 law.
    #[must_use]
    pub fn grid_law(&self) -> ScheduledLqi<N_RIGID, N_CONTROLS, N_OUTPUTS> {
        let point = |p: &PointDesign| LqiPoint {
            x_trim: p.trim.x,
            u_trim: p.trim.u,
            kx: SMatrix::<f64, N_CONTROLS, N_RIGID>::from_fn(|i, j| p.k_full[(i, j)]),
            ki: SMatrix::<f64, N_CONTROLS, N_OUTPUTS>::from_fn(|i, j| p.k_full[(i, N_RIGID + j)]),
        };
        let [[a, b], [c, d]] = &self.points;
        ScheduledLqi {
            grid: self.grid,
            points: [[point(a), point(b)], [point(c), point(d)]],
        }
    }

    /// The design report; `schedule_filter_tau_s` is the controller's scheduling filter's
    /// (the parameters' `controller.schedule_filter_tau_s`), reported with the law.
    #[must_use]
    pub fn report(&self, schedule_filter_tau_s: f64) -> DesignReport {
        let points = self
            .points
            .iter()
            .flatten()
            .map(|p| {
                ReportPoint::new(
                    p.trim.condition.tanker.airspeed_mps,
                    p.trim.condition.tanker.psi_dot_radps,
                    TrimReport::new(&p.trim, self.allocation),
                    &p.lqi,
                )
            })
            .collect();
        let LqiSchedule::Envelope(law) = self.law() else {
            unreachable!("law() is the envelope law")
        };
        DesignReport {
            allocation: self.allocation.number(),
            points,
            law: LawReport {
                allocation: self.allocation.number(),
                schedule_filter_tau_s,
                states: DESIGN_STATE_NAMES.map(str::to_owned).to_vec(),
                inputs: CONTROL_NAMES.map(str::to_owned).to_vec(),
                active_inputs: self.allocation.active_inputs().to_vec(),
                envelope: law.data(),
            },
        }
    }
}

/// The report behind `refuel design receiver --allocation N [--json]`: design case
/// `allocation` (1, 2 or 3) with `params`; print `to_json()` or `table()`.
pub fn design_report(params: &ReceiverParams, allocation: u8) -> Result<DesignReport, DesignError> {
    let case = Allocation::from_number(allocation)?;
    Ok(ReceiverDesign::new(&ReceiverPlant::new(*params), case)?
        .report(params.controller.schedule_filter_tau_s))
}

/// Names of the 13 design-model states (rows/columns of A before the 3 integrals).
pub const DESIGN_STATE_NAMES: [&str; N_RIGID] = [
    "x_m",
    "y_m",
    "z_m",
    "V_mps",
    "beta_rad",
    "alpha_rad",
    "phi_rad",
    "theta_rad",
    "psi_rad",
    "p_radps",
    "q_radps",
    "r_radps",
    "thrust_n",
];

/// The trim of one design point (SI units, radians, as the tanker's report).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrimReport {
    /// Contact position x in B_T, m.
    pub x_m: f64,
    /// Contact position y in B_T, m.
    pub y_m: f64,
    /// Contact position z in B_T, m.
    pub z_m: f64,
    /// Airspeed, m/s.
    pub airspeed_mps: f64,
    /// Sideslip, rad (0 by choice: coordinated).
    pub beta_rad: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Relative roll of B_R w.r.t. B_T, rad.
    pub phi_rad: f64,
    /// Relative pitch, rad.
    pub theta_rad: f64,
    /// Relative yaw, rad.
    pub psi_rad: f64,
    /// Tanker bank at this point, rad.
    pub tanker_phi_rad: f64,
    /// Tanker pitch at this point, rad.
    pub tanker_theta_rad: f64,
    /// Thrust, N.
    pub thrust_n: f64,
    /// Elevon (antisymmetric), rad.
    pub elevon_rad: f64,
    /// Pitch flap, rad.
    pub pitch_flap_rad: f64,
    /// Clamshell, rad.
    pub clamshell_rad: f64,
    /// Thrust-vector angle delta_y, rad.
    pub delta_y_rad: f64,
    /// Thrust-vector angle delta_z, rad.
    pub delta_z_rad: f64,
    /// Throttle, 1.
    pub throttle: f64,
    /// Scaled trim residual (infinity norm).
    pub residual: f64,
    /// The design inputs of this case: the order of the columns of B and R and the rows of K.
    pub design_inputs: Vec<String>,
}

impl TrimReport {
    fn new(t: &Trim, case: Allocation) -> Self {
        let (x, u) = (&t.x, &t.u);
        let turn = &t.condition.tanker;
        Self {
            x_m: x[0],
            y_m: x[1],
            z_m: x[2],
            airspeed_mps: x[I_V],
            beta_rad: x[I_BETA],
            alpha_rad: x[I_ALPHA],
            phi_rad: x[I_EULER],
            theta_rad: x[I_EULER + 1],
            psi_rad: x[I_EULER + 2],
            tanker_phi_rad: turn.bank_rad(),
            tanker_theta_rad: turn.pitch_rad(),
            thrust_n: x[I_THRUST],
            elevon_rad: u[ELEVON],
            pitch_flap_rad: u[PITCH_FLAP],
            clamshell_rad: u[CLAMSHELL],
            delta_y_rad: u[TV_DY],
            delta_z_rad: u[TV_DZ],
            throttle: u[THROTTLE],
            residual: t.scaled_residual,
            design_inputs: case
                .active_inputs()
                .iter()
                .map(|&i| CONTROL_NAMES[i].to_owned())
                .collect(),
        }
    }
}

/// One point of the design report. JSON keys: V (m/s), psi_dot (rad/s), trim, A, B, Q,
/// R, K: augmented A = [A 0; C 0] (16 x 16, states in [`DESIGN_STATE_NAMES`] order then
/// the x, y, z error integrals), B = [B; 0] on the design inputs (`trim.design_inputs`),
/// K the full gain with du = -K z. SI units, radians.
pub type ReportPoint = refuel_models::control::report::ReportPoint<TrimReport>;

/// The scheduled law the controller runs ([`ReceiverDesign::law`]), as data: JSON key `law`
/// of `refuel design receiver --json`. With it a controller written in another language
/// (`python/examples/receiver_lqi.py`) computes the Rust controller's commands bit for bit.
#[derive(Debug, Clone, Serialize)]
pub struct LawReport {
    /// Allocation case number.
    pub allocation: u8,
    /// Time constant tau of the scheduling filter 1/(tau s + 1), s.
    pub schedule_filter_tau_s: f64,
    /// The design states: the order of x_trim's entries and of Kx's columns.
    pub states: Vec<String>,
    /// The inputs: the order of u_trim's entries and of the gains' rows.
    pub inputs: Vec<String>,
    /// Indices of the inputs this case moves (the others are held at trim: zero gain rows).
    pub active_inputs: Vec<usize>,
    /// Gains, trims and mirror of the envelope law.
    #[serde(flatten)]
    pub envelope: EnvelopeLqiData,
}

/// The design dump of one allocation case: JSON `{"points":[...],"law":{...}}`.
#[derive(Debug, Clone, Serialize)]
pub struct DesignReport {
    /// Allocation case number (table only).
    #[serde(skip)]
    pub allocation: u8,
    /// The four points, `[iv][ir]` order.
    pub points: Vec<ReportPoint>,
    /// The scheduled law over the envelope.
    pub law: LawReport,
}

impl DesignReport {
    /// The report as JSON.
    #[must_use]
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("plain numbers and strings serialise")
    }

    /// A human-readable table: trim and design quality per point.
    #[must_use]
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "receiver design, allocation case {} (inputs: {})",
            self.allocation,
            self.points
                .first()
                .map(|p| p.trim.design_inputs.join(", "))
                .unwrap_or_default()
        );
        let _ = writeln!(
            s,
            "{:>6} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>9} {:>9} {:>9}",
            "V",
            "psidot",
            "alpha",
            "phi",
            "theta",
            "psi",
            "elevon",
            "flap",
            "clam",
            "thr",
            "trim_res",
            "ric_res",
            "max_re"
        );
        for p in &self.points {
            let t = &p.trim;
            let deg = f64::to_degrees;
            let _ = writeln!(
                s,
                "{:>6.1} {:>7.2} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.4} {:>9.2e} {:>9.2e} {:>9.4}",
                p.v,
                deg(p.psi_dot),
                deg(t.alpha_rad),
                deg(t.phi_rad),
                deg(t.theta_rad),
                deg(t.psi_rad),
                deg(t.elevon_rad),
                deg(t.pitch_flap_rad),
                deg(t.clamshell_rad),
                t.throttle,
                t.residual,
                p.riccati_relative_residual,
                p.closed_loop_max_real
            );
        }
        let _ = writeln!(
            s,
            "(angles deg, psidot deg/s, V m/s; max_re: largest closed-loop real part, 1/s)"
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::params::ReceiverParams;

    /// Issue test 2: trim residuals < 1e-8, small Riccati residual, stable closed loop
    /// at every point and case; the JSON has exactly the agreed keys.
    #[test]
    fn every_point_and_case_is_trimmed_and_stable() {
        let plant = ReceiverPlant::new(ReceiverParams::load_default().unwrap());
        for case in [Allocation::Case1, Allocation::Case2, Allocation::Case3] {
            let d = ReceiverDesign::new(&plant, case).unwrap();
            let rep = design_report(&plant.params, case.number()).unwrap();
            eprintln!("{}", rep.table());
            assert_eq!(rep.points.len(), 4);
            for p in &rep.points {
                assert!(p.trim.residual < 1e-8, "{}", p.trim.residual);
                assert!(
                    p.riccati_relative_residual < 1e-8,
                    "{}",
                    p.riccati_relative_residual
                );
                assert!(p.closed_loop_max_real < -1e-3, "{}", p.closed_loop_max_real);
                assert_eq!(p.k.len(), case.active_inputs().len());
                assert_eq!(p.k[0].len(), N_AUG);
            }
            for pd in d.points.iter().flatten() {
                for &h in case.held_inputs() {
                    assert!(pd.k_full.row(h).iter().all(|&k| k == 0.0));
                }
            }
            let json: serde_json::Value = serde_json::from_str(&rep.to_json()).unwrap();
            let obj = json.as_object().unwrap();
            assert_eq!(obj.keys().collect::<Vec<_>>(), ["law", "points"]);
            let mut keys: Vec<_> = json["points"][0]
                .as_object()
                .unwrap()
                .keys()
                .cloned()
                .collect();
            keys.sort();
            assert_eq!(keys, ["A", "B", "K", "Q", "R", "V", "psi_dot", "trim"]);
        }
    }

    #[test]
    fn unknown_allocation_is_a_clear_error() {
        let e = Allocation::from_number(4).unwrap_err().to_string();
        assert!(e.contains("4") && e.contains("1, 2 or 3"), "{e}");
    }

    #[test]
    fn every_input_is_active_or_held_exactly_once() {
        for case in [Allocation::Case1, Allocation::Case2, Allocation::Case3] {
            let mut seen = [0; N_CONTROLS];
            for &i in case.active_inputs().iter().chain(case.held_inputs()) {
                seen[i] += 1;
            }
            assert_eq!(seen, [1; N_CONTROLS], "{case:?}");
        }
    }
}
