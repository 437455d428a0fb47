//! Actuators: rate- and position-limited first-order servos for the five deflections,
//! and the first-order engine with constant maximum thrust (paper Sec. III).
//!
//! Servo: d(delta)/dt = clamp((clamp(cmd, -lim, lim) - delta) / tau, -rate, rate).
//! The rate bound holds for the RK4 step as a whole (its increment is a convex
//! combination of bounded slopes); positions are clamped after each step, which can only
//! shrink the increment. Both limits are therefore enforced exactly by the model.

use crate::params::ReceiverParams;
use nalgebra::SVector;

/// Number of controls.
pub const N_CONTROLS: usize = 6;
/// Number of servo-driven deflections (all controls but the throttle).
pub const N_DEFLECTIONS: usize = 5;
/// Index of the (antisymmetric) elevon, rad.
pub const ELEVON: usize = 0;
/// Index of the pitch flap, rad.
pub const PITCH_FLAP: usize = 1;
/// Index of the clamshell, rad.
pub const CLAMSHELL: usize = 2;
/// Index of thrust-vector angle delta_y (to the x-y plane of B_R), rad.
pub const TV_DY: usize = 3;
/// Index of thrust-vector angle delta_z (to the x-z plane of B_R), rad.
pub const TV_DZ: usize = 4;
/// Index of the throttle, 0..1.
pub const THROTTLE: usize = 5;
/// Names of the controls, in index order.
pub const CONTROL_NAMES: [&str; N_CONTROLS] = [
    "elevon",
    "pitch_flap",
    "clamshell",
    "delta_y",
    "delta_z",
    "throttle",
];

/// The six controls: deflections in rad (index constants above) and throttle 0..1.
pub type Controls = SVector<f64, N_CONTROLS>;
/// The five deflections, rad.
pub type Deflections = SVector<f64, N_DEFLECTIONS>;

/// Servo and engine model with the paper's limits, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuators {
    /// Position limit of each deflection (symmetric), rad.
    pub limit_rad: [f64; N_DEFLECTIONS],
    /// Rate limit of each deflection, rad/s.
    pub rate_limit_radps: [f64; N_DEFLECTIONS],
    /// Servo time constant, s.
    pub servo_tau_s: f64,
    /// Maximum thrust, N.
    pub max_thrust_n: f64,
    /// Engine time constant, s.
    pub engine_tau_s: f64,
}

impl Actuators {
    /// From the parameters (degrees converted to radians).
    #[must_use]
    pub fn new(p: &ReceiverParams) -> Self {
        let a = &p.actuators;
        let surf = a.surface_rate_limit_dps.to_radians();
        let tv = a.vectoring_rate_limit_dps.to_radians();
        Self {
            limit_rad: [
                a.elevon_limit_deg.to_radians(),
                a.pitch_flap_limit_deg.to_radians(),
                a.clamshell_limit_deg.to_radians(),
                a.vectoring_limit_deg.to_radians(),
                a.vectoring_limit_deg.to_radians(),
            ],
            rate_limit_radps: [surf, surf, surf, tv, tv],
            servo_tau_s: a.servo_time_constant_s,
            max_thrust_n: p.engine.max_thrust_n,
            engine_tau_s: p.engine.time_constant_s,
        }
    }

    /// Servo rates d(delta)/dt for commands `cmd` at positions `pos`, rad/s.
    #[must_use]
    pub fn servo_rates(&self, cmd: &Controls, pos: &Deflections) -> Deflections {
        Deflections::from_fn(|i, _| {
            let target = cmd[i].clamp(-self.limit_rad[i], self.limit_rad[i]);
            let rate = self.rate_limit_radps[i];
            ((target - pos[i]) / self.servo_tau_s).clamp(-rate, rate)
        })
    }

    /// Positions clamped into their limits.
    #[must_use]
    pub fn clamp_positions(&self, pos: &Deflections) -> Deflections {
        Deflections::from_fn(|i, _| pos[i].clamp(-self.limit_rad[i], self.limit_rad[i]))
    }

    /// Engine: dT/dt = (clamp(throttle, 0, 1) T_max - T) / tau_e, N/s.
    #[must_use]
    pub fn thrust_rate(&self, throttle: f64, thrust_n: f64) -> f64 {
        (throttle.clamp(0.0, 1.0) * self.max_thrust_n - thrust_n) / self.engine_tau_s
    }

    /// True if deflection `i` at `pos` is on its position limit (within `tol` rad).
    #[must_use]
    pub fn on_limit(&self, i: usize, pos: f64, tol: f64) -> bool {
        pos.abs() >= self.limit_rad[i] - tol
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn act() -> Actuators {
        Actuators::new(&ReceiverParams::load_default().unwrap())
    }

    #[test]
    fn paper_limits_are_loaded_in_radians() {
        let a = act();
        assert!((a.limit_rad[CLAMSHELL] - 60f64.to_radians()).abs() < 1e-15);
        assert!((a.rate_limit_radps[TV_DY] - 30f64.to_radians()).abs() < 1e-15);
        assert!((a.rate_limit_radps[ELEVON] - 90f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn large_command_moves_at_the_rate_limit_toward_the_position_limit() {
        let a = act();
        let mut cmd = Controls::zeros();
        cmd[PITCH_FLAP] = 10.0; // far beyond +30 deg
        let r = a.servo_rates(&cmd, &Deflections::zeros());
        assert_eq!(r[PITCH_FLAP], 90f64.to_radians());
        // At the limit the servo stops.
        let mut at = Deflections::zeros();
        at[PITCH_FLAP] = a.limit_rad[PITCH_FLAP];
        assert_eq!(a.servo_rates(&cmd, &at)[PITCH_FLAP], 0.0);
    }

    #[test]
    fn engine_is_first_order_with_clamped_throttle() {
        let a = act();
        assert_eq!(a.thrust_rate(2.0, a.max_thrust_n), 0.0);
        assert!((a.thrust_rate(0.5, 0.0) - 0.5 * a.max_thrust_n / a.engine_tau_s).abs() < 1e-9);
        assert_eq!(a.thrust_rate(-1.0, 0.0), 0.0);
    }
}
