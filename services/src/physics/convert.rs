//! Conversions between bus samples and model types (no physics here).

use nalgebra::{SVector, Vector3};
use refuel_models::motion::TankerMotion;
use refuel_receiver::plant::{
    StateVector, I_ALPHA, I_BETA, I_DEFL, I_EULER, I_OMEGA, I_THRUST, I_V,
};
use refuel_schema::physics::{ReceiverState, TankerState};
use refuel_tanker::plant::{idx, TankerState as TankerModelState, NX};

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::from(a)
}

fn a3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The tanker model state in a [`TankerState`] sample.
#[must_use]
pub fn tanker_model_state(s: &TankerState) -> TankerModelState {
    let mut x = SVector::<f64, NX>::zeros();
    x[idx::V] = s.airspeed_mps;
    x[idx::BETA] = s.beta_rad;
    x[idx::ALPHA] = s.alpha_rad;
    x.fixed_rows_mut::<3>(idx::P)
        .copy_from(&v3(s.omega_bt_radps));
    x.fixed_rows_mut::<3>(idx::PHI)
        .copy_from(&v3(s.euler_bt_i_rad));
    x.fixed_rows_mut::<3>(idx::NORTH).copy_from(&v3(s.pos_i_m));
    x[idx::THRUST] = s.thrust_n;
    TankerModelState { x }
}

/// Writes the tanker model state and its motion into a sample (stamp untouched).
pub fn write_tanker_state(out: &mut TankerState, x: &TankerModelState, m: &TankerMotion) {
    out.airspeed_mps = x.x[idx::V];
    out.beta_rad = x.x[idx::BETA];
    out.alpha_rad = x.x[idx::ALPHA];
    out.omega_bt_radps = [x.x[idx::P], x.x[idx::Q], x.x[idx::R]];
    out.euler_bt_i_rad = [x.x[idx::PHI], x.x[idx::THETA], x.x[idx::PSI]];
    out.pos_i_m = [x.x[idx::NORTH], x.x[idx::EAST], x.x[idx::DOWN]];
    out.thrust_n = x.x[idx::THRUST];
    out.vel_bt_mps = a3(&m.vel_bt_mps);
    out.omega_dot_bt_radps2 = a3(&m.omega_dot_bt_radps2);
    out.lift_n = m.lift_n;
    out.tail_lift_n = m.tail_lift_n;
    out.density_kgpm3 = m.density_kgpm3;
}

/// The tanker's motion carried by a [`TankerState`] sample.
#[must_use]
pub fn tanker_motion(s: &TankerState) -> TankerMotion {
    TankerMotion {
        pos_i_m: v3(s.pos_i_m),
        vel_bt_mps: v3(s.vel_bt_mps),
        euler_bt_i_rad: v3(s.euler_bt_i_rad),
        omega_bt_radps: v3(s.omega_bt_radps),
        omega_dot_bt_radps2: v3(s.omega_dot_bt_radps2),
        airspeed_mps: s.airspeed_mps,
        alpha_rad: s.alpha_rad,
        beta_rad: s.beta_rad,
        lift_n: s.lift_n,
        tail_lift_n: s.tail_lift_n,
        density_kgpm3: s.density_kgpm3,
    }
}

/// The receiver plant state vector in a [`ReceiverState`] sample.
#[must_use]
pub fn receiver_vector(s: &ReceiverState) -> StateVector {
    let mut x = StateVector::zeros();
    x.fixed_rows_mut::<3>(0).copy_from(&v3(s.xi_bt_m));
    x[I_V] = s.airspeed_mps;
    x[I_BETA] = s.beta_rad;
    x[I_ALPHA] = s.alpha_rad;
    x.fixed_rows_mut::<3>(I_EULER)
        .copy_from(&v3(s.euler_br_bt_rad));
    x.fixed_rows_mut::<3>(I_OMEGA)
        .copy_from(&v3(s.omega_br_bt_radps));
    x[I_THRUST] = s.thrust_n;
    x.fixed_rows_mut::<5>(I_DEFL)
        .copy_from(&SVector::<f64, 5>::from(s.deflection_rad));
    x
}

/// Writes the receiver state vector into a sample (stamp and tanker fields untouched).
pub fn write_receiver_state(out: &mut ReceiverState, x: &StateVector) {
    out.xi_bt_m = [x[0], x[1], x[2]];
    out.airspeed_mps = x[I_V];
    out.beta_rad = x[I_BETA];
    out.alpha_rad = x[I_ALPHA];
    out.euler_br_bt_rad = [x[I_EULER], x[I_EULER + 1], x[I_EULER + 2]];
    out.omega_br_bt_radps = [x[I_OMEGA], x[I_OMEGA + 1], x[I_OMEGA + 2]];
    out.thrust_n = x[I_THRUST];
    for (i, d) in out.deflection_rad.iter_mut().enumerate() {
        *d = x[I_DEFL + i];
    }
}

/// Records `m` as the tanker motion at the start of the step just integrated.
pub fn write_prev_tanker(out: &mut ReceiverState, m: &TankerMotion) {
    out.prev_tanker_pos_i_m = a3(&m.pos_i_m);
    out.prev_tanker_vel_bt_mps = a3(&m.vel_bt_mps);
    out.prev_tanker_euler_rad = a3(&m.euler_bt_i_rad);
    out.prev_tanker_omega_radps = a3(&m.omega_bt_radps);
    out.prev_tanker_omega_dot_radps2 = a3(&m.omega_dot_bt_radps2);
}

/// The previous tanker motion stored in `s`, with the scalar fields taken from `now`.
#[must_use]
pub fn prev_tanker(s: &ReceiverState, now: &TankerMotion) -> TankerMotion {
    TankerMotion {
        pos_i_m: v3(s.prev_tanker_pos_i_m),
        vel_bt_mps: v3(s.prev_tanker_vel_bt_mps),
        euler_bt_i_rad: v3(s.prev_tanker_euler_rad),
        omega_bt_radps: v3(s.prev_tanker_omega_radps),
        omega_dot_bt_radps2: v3(s.prev_tanker_omega_dot_radps2),
        ..*now
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tanker_state_round_trips_through_the_sample() {
        let mut x = SVector::<f64, NX>::zeros();
        for i in 0..NX {
            x[i] = 0.1 * (i as f64 + 1.0);
        }
        let x = TankerModelState { x };
        let mut s = TankerState::default();
        write_tanker_state(&mut s, &x, &TankerMotion::default());
        assert_eq!(tanker_model_state(&s), x);
    }

    #[test]
    fn receiver_state_round_trips_through_the_sample() {
        let x = StateVector::from_fn(|i, _| 0.5 + i as f64);
        let mut s = ReceiverState::default();
        write_receiver_state(&mut s, &x);
        assert_eq!(receiver_vector(&s), x);
    }
}
