//! Trim: straight level flight and the level steady coordinated turn.
//!
//! Newton's method ([`refuel_models::numerics::newton_solve`], numerical Jacobian) on the
//! full nonlinear derivative of [`crate::plant`]. At a given airspeed V, altitude h and yaw
//! rate psi_dot (psi = north = east = 0) the 12 unknowns are beta, alpha, p, q, r, phi,
//! theta, T, aileron, elevator, rudder, throttle, and the 12 scaled residuals are
//!
//! ```text
//! V_dot / g, beta_dot, alpha_dot, p_dot, q_dot, r_dot, phi_dot, theta_dot,
//! psi_dot - psi_dot_cmd, h_dot / V, T_dot / T_max, beta
//! ```
//!
//! The last one picks the coordinated turn: the tanker has four controls for three
//! tracked outputs, so one more condition fixes the trim; zero sideslip is the usual one.

use crate::params::TankerParams;
use crate::plant::{derivative, idx, TankerInput, TankerState, NX};
use nalgebra::{DVector, SVector};
use refuel_models::numerics::{newton_solve, NewtonError, NewtonOptions};
use refuel_models::G0;

/// A trim condition.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TrimCondition {
    /// Airspeed V, m/s.
    pub airspeed_mps: f64,
    /// Altitude h, m.
    pub altitude_m: f64,
    /// Heading rate psi_dot, rad/s (0: straight level flight).
    pub yaw_rate_radps: f64,
}

/// A trimmed flight condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    /// The condition trimmed for.
    pub condition: TrimCondition,
    /// Trim state (psi, north, east = 0).
    pub state: TankerState,
    /// Trim input.
    pub input: TankerInput,
    /// Infinity norm of the scaled residual (module docs).
    pub residual: f64,
}

/// Why a trim failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum TrimError {
    /// Newton did not converge.
    #[error(
        "tanker trim at V = {v:.1} m/s, h = {h:.0} m, psi_dot = {r:.3} deg/s failed: {source}"
    )]
    Newton {
        /// Airspeed, m/s.
        v: f64,
        /// Altitude, m.
        h: f64,
        /// Yaw rate, deg/s.
        r: f64,
        /// The solver error.
        source: NewtonError,
    },
    /// The trim needs a surface or throttle beyond its limit.
    #[error("tanker trim at V = {v:.1} m/s, psi_dot = {r:.3} deg/s needs {what} = {value:.4} beyond its limit")]
    Saturated {
        /// Airspeed, m/s.
        v: f64,
        /// Yaw rate, deg/s.
        r: f64,
        /// Which input.
        what: &'static str,
        /// Its value (rad, or 1 for throttle).
        value: f64,
    },
}

fn unpack(c: &TrimCondition, z: &DVector<f64>) -> (TankerState, TankerInput) {
    let mut x = SVector::<f64, NX>::zeros();
    x[idx::V] = c.airspeed_mps;
    x[idx::DOWN] = -c.altitude_m;
    let free = [
        idx::BETA,
        idx::ALPHA,
        idx::P,
        idx::Q,
        idx::R,
        idx::PHI,
        idx::THETA,
        idx::THRUST,
    ];
    for (k, &i) in free.iter().enumerate() {
        x[i] = z[k];
    }
    let u = TankerInput {
        aileron_rad: z[8],
        elevator_rad: z[9],
        rudder_rad: z[10],
        throttle: z[11],
    };
    (TankerState { x }, u)
}

/// The 12 scaled trim residuals (module docs) of `state`, `input` for condition `c`.
#[must_use]
pub fn scaled_residual(
    params: &TankerParams,
    c: &TrimCondition,
    state: &TankerState,
    input: &TankerInput,
) -> [f64; 12] {
    let xd = derivative(params, state, input);
    [
        xd[idx::V] / G0,
        xd[idx::BETA],
        xd[idx::ALPHA],
        xd[idx::P],
        xd[idx::Q],
        xd[idx::R],
        xd[idx::PHI],
        xd[idx::THETA],
        xd[idx::PSI] - c.yaw_rate_radps,
        -xd[idx::DOWN] / c.airspeed_mps,
        xd[idx::THRUST] / params.max_thrust_n(),
        state.beta_rad(),
    ]
}

/// Trim the level steady coordinated turn (straight level flight when psi_dot = 0).
pub fn trim(params: &TankerParams, c: &TrimCondition) -> Result<Trim, TrimError> {
    let bank = (c.airspeed_mps * c.yaw_rate_radps / G0).atan();
    let weight = params.mass.mass_kg * G0;
    let z0 = DVector::from_vec(vec![
        0.0,
        0.05,
        0.0,
        c.yaw_rate_radps * bank.sin(),
        c.yaw_rate_radps * bank.cos(),
        bank,
        0.05,
        0.07 * weight,
        0.0,
        -0.04,
        0.0,
        0.07 * weight / params.max_thrust_n(),
    ]);
    // Thrust (N) is six orders above the angles: solve for T / T_max instead, so that the
    // least-squares Newton step and the finite-difference step see comparable unknowns.
    let t_max = params.max_thrust_n();
    let to_solver = |z: &DVector<f64>| {
        let mut s = z.clone();
        s[7] /= t_max;
        s
    };
    let from_solver = |s: &DVector<f64>| {
        let mut z = s.clone();
        z[7] *= t_max;
        z
    };
    let residual = |s: &DVector<f64>| {
        let (x, u) = unpack(c, &from_solver(s));
        DVector::from_row_slice(&scaled_residual(params, c, &x, &u))
    };
    let err = |source| TrimError::Newton {
        v: c.airspeed_mps,
        h: c.altitude_m,
        r: c.yaw_rate_radps.to_degrees(),
        source,
    };
    let sol = newton_solve(residual, to_solver(&z0), NewtonOptions::default()).map_err(err)?;
    let (state, input) = unpack(c, &from_solver(&sol.x));
    let sat = input.saturated(params);
    let checks = [
        ("aileron", input.aileron_rad, sat.aileron_rad),
        ("elevator", input.elevator_rad, sat.elevator_rad),
        ("rudder", input.rudder_rad, sat.rudder_rad),
        ("throttle", input.throttle, sat.throttle),
    ];
    for (what, value, clamped) in checks {
        if value != clamped {
            return Err(TrimError::Saturated {
                v: c.airspeed_mps,
                r: c.yaw_rate_radps.to_degrees(),
                what,
                value,
            });
        }
    }
    Ok(Trim {
        condition: *c,
        state,
        input,
        residual: sol.residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MODEL-DATA.md (tag C): at 120 t and 200 m/s, CL about 0.44, drag about 79 kN,
    /// throttle about 0.45.
    #[test]
    fn straight_level_trim_matches_the_model_data_sheet() {
        let p = TankerParams::kc135r();
        let c = TrimCondition {
            airspeed_mps: 200.0,
            altitude_m: 7010.0,
            yaw_rate_radps: 0.0,
        };
        let t = trim(&p, &c).unwrap();
        assert!(t.residual < 1e-8, "{}", t.residual);
        assert!(
            (t.state.thrust_n() - 79_000.0).abs() < 4_000.0,
            "{}",
            t.state.thrust_n()
        );
        assert!(
            (t.input.throttle - 0.46).abs() < 0.03,
            "{}",
            t.input.throttle
        );
        assert!(t.state.phi_rad().abs() < 1e-10 && t.input.aileron_rad.abs() < 1e-10);
        // Level: theta = alpha when beta = 0 and phi = 0.
        assert!((t.state.theta_rad() - t.state.alpha_rad()).abs() < 1e-10);
    }

    #[test]
    fn impossible_trim_is_reported_with_the_condition() {
        let p = TankerParams::kc135r();
        let c = TrimCondition {
            airspeed_mps: 60.0,
            altitude_m: 7010.0,
            yaw_rate_radps: 0.0,
        };
        let msg = trim(&p, &c).unwrap_err().to_string();
        assert!(msg.contains("V = 60.0 m/s"), "{msg}");
    }
}
