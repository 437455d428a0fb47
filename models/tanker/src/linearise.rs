//! Linearisation about a trim by central differences
//! ([`refuel_models::numerics::jacobian_central`]).
//!
//! The design model keeps the 10 states that are fed back: V, beta, alpha, p, q, r, phi,
//! theta, down, T. North, east and psi are dropped: no equation depends on them (the
//! dynamics are invariant to a horizontal shift and to heading), and in a steady turn
//! they are not constant, so about a turning trim they have no equilibrium to regulate
//! to. The controlled outputs are y = (V, h, psi_dot), psi_dot = (q sin phi + r cos phi) / cos theta.

use crate::params::TankerParams;
use crate::plant::{derivative, idx, TankerInput, TankerState, NU};
use crate::trim::Trim;
use nalgebra::{DMatrix, DVector, SVector};
use refuel_models::numerics::jacobian_central;

/// Number of fed-back (design) states.
pub const NXR: usize = 10;
/// Number of tracked outputs.
pub const NY: usize = 3;
/// Plant indices of the design states, in order.
pub const DESIGN_STATES: [usize; NXR] = [
    idx::V,
    idx::BETA,
    idx::ALPHA,
    idx::P,
    idx::Q,
    idx::R,
    idx::PHI,
    idx::THETA,
    idx::DOWN,
    idx::THRUST,
];
/// Names of the design states (units as in [`crate::plant::idx`]).
pub const DESIGN_STATE_NAMES: [&str; NXR] = [
    "V", "beta", "alpha", "p", "q", "r", "phi", "theta", "down", "T",
];
/// Names of the inputs.
pub const INPUT_NAMES: [&str; NU] = ["aileron", "elevator", "rudder", "throttle"];
/// Names of the tracked outputs.
pub const OUTPUT_NAMES: [&str; NY] = ["V", "h", "psi_dot"];

/// Relative finite-difference step of the linearisation.
pub const FD_STEP: f64 = 1e-6;

/// The design states of a plant state.
#[must_use]
pub fn design_state(state: &TankerState) -> SVector<f64, NXR> {
    SVector::from_fn(|i, _| state.x[DESIGN_STATES[i]])
}

/// Tracked outputs y = (V, h, psi_dot) of a plant state.
#[must_use]
pub fn outputs(state: &TankerState) -> SVector<f64, NY> {
    SVector::from([
        state.airspeed_mps(),
        state.altitude_m(),
        state.yaw_rate_radps(),
    ])
}

/// A linear model dx/dt = A dx + B du, dy = C dx + D du about a trim.
#[derive(Debug, Clone)]
pub struct LinearModel {
    /// State matrix (NXR x NXR).
    pub a: DMatrix<f64>,
    /// Input matrix (NXR x NU).
    pub b: DMatrix<f64>,
    /// Output matrix (NY x NXR).
    pub c: DMatrix<f64>,
    /// Feed-through (NY x NU); zero for these outputs, kept as a check.
    pub d: DMatrix<f64>,
}

/// Linearise the plant about `trim` on the design states.
#[must_use]
pub fn linearise(params: &TankerParams, trim: &Trim) -> LinearModel {
    let base = trim.state;
    let f = |z: &DVector<f64>| {
        let mut s = base;
        for (k, &i) in DESIGN_STATES.iter().enumerate() {
            s.x[i] = z[k];
        }
        let u = TankerInput::from_vector(&SVector::from_fn(|i, _| z[NXR + i]));
        let xd = derivative(params, &s, &u);
        let y = outputs(&s);
        DVector::from_fn(NXR + NY, |i, _| {
            if i < NXR {
                xd[DESIGN_STATES[i]]
            } else {
                y[i - NXR]
            }
        })
    };
    let x0 = design_state(&base);
    let u0 = trim.input.to_vector();
    let z0 = DVector::from_fn(NXR + NU, |i, _| if i < NXR { x0[i] } else { u0[i - NXR] });
    let jac = jacobian_central(f, &z0, FD_STEP);
    LinearModel {
        a: jac.view((0, 0), (NXR, NXR)).into_owned(),
        b: jac.view((0, NXR), (NXR, NU)).into_owned(),
        c: jac.view((NXR, 0), (NY, NXR)).into_owned(),
        d: jac.view((NXR, NXR), (NY, NU)).into_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trim::{trim, TrimCondition};

    fn straight() -> (TankerParams, Trim) {
        let p = TankerParams::kc135r();
        let t = trim(
            &p,
            &TrimCondition {
                airspeed_mps: 200.0,
                altitude_m: 7010.0,
                yaw_rate_radps: 0.0,
            },
        )
        .unwrap();
        (p, t)
    }

    /// Straight level flight decouples: the longitudinal states do not drive the lateral
    /// ones and vice versa; the output rows are exact.
    #[test]
    fn straight_flight_linearisation_decouples_and_has_exact_outputs() {
        let (p, t) = straight();
        let m = linearise(&p, &t);
        let lon = [0, 2, 4, 7, 8, 9];
        let lat = [1, 3, 5, 6];
        for &i in &lat {
            for &j in &lon {
                assert!(m.a[(i, j)].abs() < 1e-7, "A[{i},{j}] = {}", m.a[(i, j)]);
                assert!(m.a[(j, i)].abs() < 1e-7, "A[{j},{i}] = {}", m.a[(j, i)]);
            }
        }
        assert!((m.c[(0, 0)] - 1.0).abs() < 1e-9 && (m.c[(1, 8)] + 1.0).abs() < 1e-9);
        // psi_dot = r / cos(theta) at phi = 0.
        assert!((m.c[(2, 5)] - 1.0 / t.state.theta_rad().cos()).abs() < 1e-8);
        assert!(m.d.amax() < 1e-9);
        // Engine lag: dT_dot/dT = -1 / tau.
        assert!((m.a[(9, 9)] + 1.0 / p.engine.time_constant_s).abs() < 1e-8);
    }

    /// The linear model predicts a small perturbation's derivative to second order.
    #[test]
    fn linear_model_predicts_a_small_perturbation() {
        let (p, t) = straight();
        let m = linearise(&p, &t);
        let dx = SVector::<f64, NXR>::from([
            0.5, 0.002, 0.003, 0.001, -0.001, 0.002, 0.01, 0.004, 3.0, 500.0,
        ]);
        let du = SVector::<f64, NU>::from([0.01, -0.005, 0.004, 0.02]);
        let mut s = t.state;
        for (k, &i) in DESIGN_STATES.iter().enumerate() {
            s.x[i] += dx[k];
        }
        let u = TankerInput::from_vector(&(t.input.to_vector() + du));
        let xd = derivative(&p, &s, &u);
        let actual = SVector::<f64, NXR>::from_fn(|i, _| xd[DESIGN_STATES[i]]);
        let a = nalgebra::SMatrix::<f64, NXR, NXR>::from_fn(|i, j| m.a[(i, j)]);
        let b = nalgebra::SMatrix::<f64, NXR, NU>::from_fn(|i, j| m.b[(i, j)]);
        let predicted = a * dx + b * du;
        let err = (actual - predicted).amax();
        assert!(
            err < 0.02 * predicted.amax(),
            "err {err} vs {}",
            predicted.amax()
        );
    }
}
