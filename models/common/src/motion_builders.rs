//! Closed-form tanker motions for design and tests: straight level flight and the
//! steady coordinated level turn, with exact kinematics (no integration).

use crate::frames::r_b_ref_from_euler_zyx;
use crate::motion::TankerMotion;
use nalgebra::Vector3;

/// A tanker in a steady, coordinated (zero sideslip), level turn at constant airspeed
/// in still air; `psi_dot_radps = 0` is straight level flight.
///
/// Bank: tan(phi) = V psi_dot / g. Level flight path with alpha in a banked attitude
/// needs the inertial velocity to stay horizontal: tan(theta) = cos(phi) tan(alpha).
/// Body rates of a constant yaw rate: omega = psi_dot (-sin theta, sin phi cos theta,
/// cos phi cos theta); their derivative is zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyLevelTurn {
    /// Airspeed (= ground speed, still air), m/s.
    pub airspeed_mps: f64,
    /// Heading rate, rad/s (positive: turn to the right).
    pub psi_dot_radps: f64,
    /// Angle of attack of the tanker, rad.
    pub alpha_rad: f64,
    /// Altitude, m (the motion keeps it).
    pub altitude_m: f64,
    /// Air density at that altitude, kg/m^3.
    pub density_kgpm3: f64,
    /// Tanker weight m g, N (sets the lift: L = n W with n = 1 / cos(phi), to first order).
    pub weight_n: f64,
}

impl SteadyLevelTurn {
    /// Bank angle of the coordinated turn, rad.
    #[must_use]
    pub fn bank_rad(&self) -> f64 {
        (self.airspeed_mps * self.psi_dot_radps / crate::G0).atan()
    }

    /// Pitch angle that keeps the flight path level, rad.
    #[must_use]
    pub fn pitch_rad(&self) -> f64 {
        (self.bank_rad().cos() * self.alpha_rad.tan()).atan()
    }

    /// The tanker's motion at time `t_s` (heading 0 and position (0, 0, -h) at t = 0).
    #[must_use]
    pub fn at(&self, t_s: f64) -> TankerMotion {
        let (phi, theta) = (self.bank_rad(), self.pitch_rad());
        let psi = self.psi_dot_radps * t_s;
        let v = self.airspeed_mps;
        let vel_bt_mps = Vector3::new(v * self.alpha_rad.cos(), 0.0, v * self.alpha_rad.sin());
        // The inertial velocity is horizontal (by the choice of theta); with alpha in a
        // banked attitude its track leads the heading by a constant angle chi0, so the
        // path is a circle flown at track chi0 + psi_dot t (checked in the tests).
        let vel_i0 = r_b_ref_from_euler_zyx(phi, theta, 0.0).transpose() * vel_bt_mps;
        let chi0 = vel_i0.y.atan2(vel_i0.x);
        let chi = chi0 + psi;
        let pos_i_m = if self.psi_dot_radps == 0.0 {
            Vector3::new(v * t_s * chi0.cos(), v * t_s * chi0.sin(), -self.altitude_m)
        } else {
            let radius = v / self.psi_dot_radps;
            Vector3::new(
                radius * (chi.sin() - chi0.sin()),
                radius * (chi0.cos() - chi.cos()),
                -self.altitude_m,
            )
        };
        let (sf, cf) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        TankerMotion {
            pos_i_m,
            vel_bt_mps,
            euler_bt_i_rad: Vector3::new(phi, theta, psi),
            omega_bt_radps: self.psi_dot_radps * Vector3::new(-st, sf * ct, cf * ct),
            omega_dot_bt_radps2: Vector3::zeros(),
            airspeed_mps: v,
            alpha_rad: self.alpha_rad,
            beta_rad: 0.0,
            lift_n: self.weight_n / cf,
            tail_lift_n: 0.0,
            density_kgpm3: self.density_kgpm3,
        }
    }
}

impl TankerMotion {
    /// The steady-turn motion of [`SteadyLevelTurn`] at time `t_s`.
    #[must_use]
    pub fn steady_level_turn(turn: &SteadyLevelTurn, t_s: f64) -> Self {
        turn.at(t_s)
    }
}

/// Body angular acceleration from z-y-x Euler angles `e = (phi, theta, psi)` and their
/// first and second time derivatives: the time derivative of
/// p = phi_dot - psi_dot sin(theta), q = theta_dot cos(phi) + psi_dot sin(phi) cos(theta),
/// r = -theta_dot sin(phi) + psi_dot cos(phi) cos(theta).
#[must_use]
pub fn body_rate_derivative(
    e: &Vector3<f64>,
    e_dot: &Vector3<f64>,
    e_ddot: &Vector3<f64>,
) -> Vector3<f64> {
    let (sf, cf) = e.x.sin_cos();
    let (st, ct) = e.y.sin_cos();
    let (fd, td, pd) = (e_dot.x, e_dot.y, e_dot.z);
    let (fdd, tdd, pdd) = (e_ddot.x, e_ddot.y, e_ddot.z);
    Vector3::new(
        fdd - pdd * st - pd * td * ct,
        tdd * cf - td * fd * sf + pdd * sf * ct + pd * fd * cf * ct - pd * td * sf * st,
        -tdd * sf - td * fd * cf + pdd * cf * ct - pd * fd * sf * ct - pd * td * cf * st,
    )
}

/// Inertial velocity (I frame) of a motion: R_BT_I^T vel_bt.
#[must_use]
pub fn inertial_velocity(m: &TankerMotion) -> Vector3<f64> {
    let e = m.euler_bt_i_rad;
    r_b_ref_from_euler_zyx(e.x, e.y, e.z).transpose() * m.vel_bt_mps
}

#[cfg(test)]
mod tests {
    use super::*;

    fn turn(psi_dot: f64) -> SteadyLevelTurn {
        SteadyLevelTurn {
            airspeed_mps: 200.0,
            psi_dot_radps: psi_dot,
            alpha_rad: 0.04,
            altitude_m: 7010.0,
            density_kgpm3: 0.5888,
            weight_n: 1.2e5 * crate::G0,
        }
    }

    /// MODEL-DATA.md: 200 m/s at 1.7 deg/s banks 31.2 deg.
    #[test]
    fn bank_matches_the_coordinated_turn() {
        let t = turn(1.7f64.to_radians());
        assert!((t.bank_rad().to_degrees() - 31.2).abs() < 0.05);
    }

    /// The body-rate derivative matches a central difference of the body rates.
    #[test]
    fn body_rate_derivative_matches_finite_difference() {
        let e = |t: f64| Vector3::new(0.3 * (0.7 * t).sin(), 0.1 + 0.05 * t.cos(), 0.2 * t);
        let ed = |t: f64| Vector3::new(0.21 * (0.7 * t).cos(), -0.05 * t.sin(), 0.2);
        let edd = |t: f64| Vector3::new(-0.147 * (0.7 * t).sin(), -0.05 * t.cos(), 0.0);
        let w = |t: f64| crate::frames::body_rates_from_euler_rates(e(t).x, e(t).y, &ed(t));
        let (t, h) = (1.3, 1e-5);
        let fd = (w(t + h) - w(t - h)) / (2.0 * h);
        assert!((fd - body_rate_derivative(&e(t), &ed(t), &edd(t))).norm() < 1e-9);
    }

    /// Velocity is horizontal along the heading and equals the position derivative.
    #[test]
    fn kinematics_are_consistent() {
        let t = turn(1.7f64.to_radians());
        let m = t.at(12.0);
        let v_i = inertial_velocity(&m);
        assert!(v_i.z.abs() < 1e-9, "{v_i}");
        let h = 1e-4;
        let fd = (t.at(12.0 + h).pos_i_m - t.at(12.0 - h).pos_i_m) / (2.0 * h);
        assert!((fd - v_i).norm() < 1e-6, "{fd} vs {v_i}");
        // Euler rates from the body rates equal (0, 0, psi_dot).
        let e = m.euler_bt_i_rad;
        let ed = crate::frames::euler_rates_zyx(e.x, e.y, &m.omega_bt_radps);
        assert!((ed - Vector3::new(0.0, 0.0, t.psi_dot_radps)).norm() < 1e-15);
    }
}
