//! The tanker's motion as the receiver's equations (Eqs. 5-8) and the wake need it.
//!
//! Produced by the tanker plant, consumed by the receiver plant and the wake model as an
//! exogenous input; plain data, so that it can cross the bus unchanged.

use nalgebra::Vector3;

/// The tanker's kinematic state at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TankerMotion {
    /// Tanker c.g. position in I (NED), m.
    pub pos_i_m: Vector3<f64>,
    /// Tanker inertial velocity expressed in B_T, m/s (the paper's R_BT_I r_dot_BT in Eq. 5).
    pub vel_bt_mps: Vector3<f64>,
    /// z-y-x Euler angles (phi, theta, psi) of B_T relative to I, rad.
    pub euler_bt_i_rad: Vector3<f64>,
    /// Body rates omega_BT = (p_T, q_T, r_T) in B_T, rad/s.
    pub omega_bt_radps: Vector3<f64>,
    /// Body angular acceleration d(omega_BT)/dt in B_T, rad/s^2 (Eq. 8).
    pub omega_dot_bt_radps2: Vector3<f64>,
    /// Airspeed V_T, m/s.
    pub airspeed_mps: f64,
    /// Angle of attack alpha_T, rad.
    pub alpha_rad: f64,
    /// Sideslip beta_T, rad.
    pub beta_rad: f64,
    /// Total lift L_T of Eq. (2), wing and tail, N (the wing vortex carries `lift_n - tail_lift_n`).
    pub lift_n: f64,
    /// Horizontal-tail lift, N (negative for a download; sets the tail vortex circulation).
    pub tail_lift_n: f64,
    /// Air density at the tanker, kg/m^3.
    pub density_kgpm3: f64,
}

impl TankerMotion {
    /// Linear interpolation between `self` (s = 0) and `other` (s = 1), field by field.
    /// Used to evaluate the tanker's motion inside one receiver integration step.
    #[must_use]
    pub fn lerp(&self, other: &Self, s: f64) -> Self {
        let l = |a: f64, b: f64| a + (b - a) * s;
        Self {
            pos_i_m: self.pos_i_m.lerp(&other.pos_i_m, s),
            vel_bt_mps: self.vel_bt_mps.lerp(&other.vel_bt_mps, s),
            euler_bt_i_rad: self.euler_bt_i_rad.lerp(&other.euler_bt_i_rad, s),
            omega_bt_radps: self.omega_bt_radps.lerp(&other.omega_bt_radps, s),
            omega_dot_bt_radps2: self.omega_dot_bt_radps2.lerp(&other.omega_dot_bt_radps2, s),
            airspeed_mps: l(self.airspeed_mps, other.airspeed_mps),
            alpha_rad: l(self.alpha_rad, other.alpha_rad),
            beta_rad: l(self.beta_rad, other.beta_rad),
            lift_n: l(self.lift_n, other.lift_n),
            tail_lift_n: l(self.tail_lift_n, other.tail_lift_n),
            density_kgpm3: l(self.density_kgpm3, other.density_kgpm3),
        }
    }
}
