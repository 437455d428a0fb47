//! Trim of the receiver at a fixed position behind a tanker in straight flight or in a
//! steady coordinated level turn, wind ignored (paper Sec. V), and linearisation there.
//!
//! In a steady turn the tanker's motion seen in B_T is constant (its velocity and body
//! rates in B_T, its bank and pitch; only its heading changes, which Eqs. 5-8 never see),
//! so the receiver trims with zero relative rates and constant relative position and
//! attitude. Unknowns (9): V, alpha, phi, theta, psi, elevon, pitch flap, clamshell,
//! throttle; fixed: beta = 0 (coordinated), delta_y = delta_z = 0, p = q = r = 0,
//! thrust = throttle T_max. Residuals (9), scaled to comparable sizes:
//! xi_dot / V_T, V_dot / g, beta_dot, alpha_dot (rad/s), omega_dot (rad/s^2).

use crate::actuators::{Controls, CLAMSHELL, ELEVON, N_CONTROLS, PITCH_FLAP, THROTTLE};
use crate::plant::{ReceiverPlant, I_ALPHA, I_EULER, I_OMEGA, I_THRUST, I_V, N_RIGID};
use nalgebra::{DMatrix, DVector, SVector, Vector3};
use refuel_models::atmosphere::Atmosphere;
use refuel_models::motion::TankerMotion;
use refuel_models::motion_builders::SteadyLevelTurn;
use refuel_models::numerics::{jacobian_central, newton_solve, NewtonError, NewtonOptions};

/// Where to trim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimCondition {
    /// The tanker's steady motion.
    pub tanker: SteadyLevelTurn,
    /// Receiver position in B_T, m.
    pub xi_bt_m: Vector3<f64>,
}

impl TrimCondition {
    /// The design condition at tanker airspeed `v_mps` and yaw rate `psi_dot_radps`,
    /// at the contact position and altitude of the parameters' `[design]` table.
    #[must_use]
    pub fn design_point(plant: &ReceiverPlant, v_mps: f64, psi_dot_radps: f64) -> Self {
        Self::at_altitude(plant, v_mps, psi_dot_radps, plant.params.design.altitude_m)
    }

    /// As [`Self::design_point`] at altitude `altitude_m` instead of the design altitude.
    #[must_use]
    pub fn at_altitude(
        plant: &ReceiverPlant,
        v_mps: f64,
        psi_dot_radps: f64,
        altitude_m: f64,
    ) -> Self {
        let d = &plant.params.design;
        let atm = Atmosphere::isa(altitude_m);
        let weight_n = d.tanker_mass_kg * refuel_models::G0;
        let bank = (v_mps * psi_dot_radps / refuel_models::G0).atan();
        let cl = weight_n / bank.cos() / (atm.dynamic_pressure(v_mps) * d.tanker_wing_area_m2);
        Self {
            tanker: SteadyLevelTurn {
                airspeed_mps: v_mps,
                psi_dot_radps,
                alpha_rad: (cl - d.tanker_cl0) / d.tanker_cl_alpha,
                altitude_m,
                density_kgpm3: atm.density_kgpm3,
                weight_n,
            },
            xi_bt_m: Vector3::from(d.contact_bt_m),
        }
    }
}

/// A trimmed receiver.
#[derive(Debug, Clone, PartialEq)]
pub struct Trim {
    /// The condition.
    pub condition: TrimCondition,
    /// Rigid-body + engine trim state (13, see [`crate::plant::StateVector`]).
    pub x: SVector<f64, N_RIGID>,
    /// Trim controls.
    pub u: Controls,
    /// Infinity norm of the scaled residual at the solution.
    pub scaled_residual: f64,
    /// Newton iterations.
    pub iterations: usize,
}

/// Why a trim failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum TrimError {
    /// Newton did not converge.
    #[error(
        "receiver trim at V_T = {v_mps} m/s, psi_dot = {psi_dot_dps:.3} deg/s failed: {source}"
    )]
    Newton {
        /// Tanker airspeed.
        v_mps: f64,
        /// Tanker yaw rate, deg/s.
        psi_dot_dps: f64,
        /// The solver error.
        source: NewtonError,
    },
}

fn unpack(
    plant: &ReceiverPlant,
    c: &TrimCondition,
    z: &DVector<f64>,
) -> (SVector<f64, N_RIGID>, Controls) {
    let mut x = SVector::<f64, N_RIGID>::zeros();
    x.fixed_rows_mut::<3>(0).copy_from(&c.xi_bt_m);
    x[I_V] = z[0];
    x[I_ALPHA] = z[1];
    x[I_EULER] = z[2];
    x[I_EULER + 1] = z[3];
    x[I_EULER + 2] = z[4];
    let mut u = Controls::zeros();
    u[ELEVON] = z[5];
    u[PITCH_FLAP] = z[6];
    u[CLAMSHELL] = z[7];
    u[THROTTLE] = z[8];
    x[I_THRUST] = u[THROTTLE] * plant.actuators.max_thrust_n;
    (x, u)
}

fn scaled_residual(
    plant: &ReceiverPlant,
    c: &TrimCondition,
    motion: &TankerMotion,
    z: &DVector<f64>,
) -> DVector<f64> {
    let (x, u) = unpack(plant, c, z);
    let d = plant.design_derivative(&x, &u, motion);
    let vt = c.tanker.airspeed_mps;
    DVector::from_vec(vec![
        d[0] / vt,
        d[1] / vt,
        d[2] / vt,
        d[I_V] / refuel_models::G0,
        d[I_V + 1],
        d[I_V + 2],
        d[I_OMEGA],
        d[I_OMEGA + 1],
        d[I_OMEGA + 2],
    ])
}

/// Trim the receiver at `c`.
pub fn trim(plant: &ReceiverPlant, c: &TrimCondition) -> Result<Trim, TrimError> {
    let motion = c.tanker.at(0.0);
    let z0 = DVector::from_vec(vec![
        c.tanker.airspeed_mps,
        0.06,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.3,
    ]);
    let sol = newton_solve(
        |z| scaled_residual(plant, c, &motion, z),
        z0,
        NewtonOptions::default(),
    )
    .map_err(|source| TrimError::Newton {
        v_mps: c.tanker.airspeed_mps,
        psi_dot_dps: c.tanker.psi_dot_radps.to_degrees(),
        source,
    })?;
    let (x, u) = unpack(plant, c, &sol.x);
    Ok(Trim {
        condition: *c,
        x,
        u,
        scaled_residual: sol.residual,
        iterations: sol.iterations,
    })
}

/// Linearisation (A 13x13, B 13x6) of the design model at a trim, by central differences.
#[must_use]
pub fn linearise(plant: &ReceiverPlant, t: &Trim) -> (DMatrix<f64>, DMatrix<f64>) {
    let motion = t.condition.tanker.at(0.0);
    let n = N_RIGID;
    let xu = DVector::from_iterator(n + N_CONTROLS, t.x.iter().chain(t.u.iter()).copied());
    let f = |v: &DVector<f64>| {
        let x = SVector::<f64, N_RIGID>::from_iterator(v.rows(0, n).iter().copied());
        let u = Controls::from_iterator(v.rows(n, N_CONTROLS).iter().copied());
        DVector::from_column_slice(plant.design_derivative(&x, &u, &motion).as_slice())
    };
    let j = jacobian_central(f, &xu, 1e-6);
    (
        j.columns(0, n).into_owned(),
        j.columns(n, N_CONTROLS).into_owned(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ReceiverParams;
    use crate::plant::{StateVector, WindInput, I_DEFL};

    fn plant() -> ReceiverPlant {
        ReceiverPlant::new(ReceiverParams::load_default().unwrap())
    }

    /// Issue test 2 (trim part): four scheduling points, scaled residual below 1e-8.
    #[test]
    fn trims_at_the_four_scheduling_points() {
        let p = plant();
        for v in [180.0, 200.0] {
            for r_dps in [0.0f64, 1.7] {
                let c = TrimCondition::design_point(&p, v, r_dps.to_radians());
                let t = trim(&p, &c).unwrap();
                assert!(
                    t.scaled_residual < 1e-8,
                    "{v} {r_dps}: {}",
                    t.scaled_residual
                );
                // Plausible: throttle inside (0, 1), alpha a few degrees, small deflections.
                assert!(
                    t.u[THROTTLE] > 0.1 && t.u[THROTTLE] < 0.9,
                    "{}",
                    t.u[THROTTLE]
                );
                assert!(t.x[I_ALPHA].to_degrees() > 1.0 && t.x[I_ALPHA].to_degrees() < 10.0);
                assert!(t.u.fixed_rows::<3>(0).amax().to_degrees() < 10.0, "{}", t.u);
                if r_dps == 0.0 {
                    // Straight flight is symmetric: no bank, yaw, roll or yaw effector.
                    assert!(t.x[I_EULER].abs() < 1e-9 && t.x[I_EULER + 2].abs() < 1e-9);
                    assert!(t.u[ELEVON].abs() < 1e-9 && t.u[CLAMSHELL].abs() < 1e-9);
                }
            }
        }
    }

    /// The trim is an equilibrium of the full plant: 10 s of integration from it at
    /// constant trim commands in the steady turn leave the state where it was.
    #[test]
    fn full_plant_stays_at_the_turn_trim() {
        let p = plant();
        let c = TrimCondition::design_point(&p, 200.0, 1.7f64.to_radians());
        let t = trim(&p, &c).unwrap();
        let mut x = StateVector::zeros();
        x.fixed_rows_mut::<N_RIGID>(0).copy_from(&t.x);
        x.fixed_rows_mut::<5>(I_DEFL)
            .copy_from(&t.u.fixed_rows::<5>(0));
        let x0 = x;
        let dt = 0.01;
        for k in 0..1000 {
            let t0 = k as f64 * dt;
            x = p.step(&x, &t.u, &WindInput::default(), dt, |tau| {
                c.tanker.at(t0 + tau)
            });
        }
        assert!(
            (x - x0).fixed_rows::<3>(0).norm() < 1e-4,
            "{}",
            (x - x0).transpose()
        );
    }
}
