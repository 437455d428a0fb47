//! Aerodynamic and propulsive forces and moments of the receiver (constant derivatives,
//! paper Sec. III), shared by the relative plant and by any other integration of it.

use crate::actuators::{Deflections, CLAMSHELL, ELEVON, PITCH_FLAP, TV_DY, TV_DZ};
use crate::params::ReceiverParams;
use nalgebra::Vector3;
use refuel_models::frames::r_b_w;

/// The air-relative flight condition that sets the aerodynamic loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirData {
    /// Airspeed V, m/s.
    pub airspeed_mps: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Sideslip, rad.
    pub beta_rad: f64,
    /// Aerodynamic body rates in B_R: total inertial rates minus the rotational wind
    /// (P_w, Q_w, R_w), rad/s.
    pub rates_br_radps: Vector3<f64>,
    /// Air density, kg/m^3.
    pub density_kgpm3: f64,
}

/// Forces and moments in B_R about the c.g.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Loads {
    /// R_BRWR A_R + P_R (aerodynamic plus propulsive force), N.
    pub force_br_n: Vector3<f64>,
    /// Moment M_BR (aerodynamic plus r_nozzle x P_R), N m.
    pub moment_br_nm: Vector3<f64>,
}

/// Thrust vector P_R in B_R for thrust `t_n` and the paper's angles: delta_y to the x-y
/// plane, delta_z to the x-z plane: P = T (sqrt(1 - sin^2 dy - sin^2 dz), sin dz, -sin dy).
#[must_use]
pub fn thrust_vector(t_n: f64, dy_rad: f64, dz_rad: f64) -> Vector3<f64> {
    let (sy, sz) = (dy_rad.sin(), dz_rad.sin());
    t_n * Vector3::new((1.0 - sy * sy - sz * sz).max(0.0).sqrt(), sz, -sy)
}

/// Aerodynamic coefficients (CL, CD, CY) in W_R and (Cl, Cm, Cn) in B_R.
#[must_use]
pub fn coefficients(p: &ReceiverParams, air: &AirData, d: &Deflections) -> ([f64; 3], [f64; 3]) {
    let a = &p.aero;
    let g = &p.geometry;
    let v2 = 2.0 * air.airspeed_mps;
    let (ph, qh, rh) = (
        air.rates_br_radps.x * g.span_m / v2,
        air.rates_br_radps.y * g.chord_m / v2,
        air.rates_br_radps.z * g.span_m / v2,
    );
    let cl = a.cl0 + a.cl_alpha * air.alpha_rad + a.cl_q * qh + a.cl_pitch_flap * d[PITCH_FLAP];
    let cd = a.cd0 + a.k_induced * cl * cl + a.cd_clamshell2 * d[CLAMSHELL] * d[CLAMSHELL];
    let cy = a.cy_beta * air.beta_rad;
    let c_roll = a.cl_beta * air.beta_rad
        + a.cl_p * ph
        + a.cl_r * rh
        + a.cl_elevon * d[ELEVON]
        + a.cl_clamshell * d[CLAMSHELL];
    let c_pitch =
        a.cm0 + a.cm_alpha * air.alpha_rad + a.cm_q * qh + a.cm_pitch_flap * d[PITCH_FLAP];
    let c_yaw = a.cn_beta * air.beta_rad
        + a.cn_p * ph
        + a.cn_r * rh
        + a.cn_elevon * d[ELEVON]
        + a.cn_clamshell * d[CLAMSHELL];
    ([cl, cd, cy], [c_roll, c_pitch, c_yaw])
}

/// Loads at the flight condition `air` with deflections `d` and thrust `thrust_n`.
///
/// A_R = qS (-CD, CY, -CL) in W_R (the paper's (-D, -S, -L) with S = -CY qS), rotated
/// into B_R; P_R from [`thrust_vector`]; M = qS (b Cl, c Cm, b Cn) + r_nozzle x P_R.
#[must_use]
pub fn loads(p: &ReceiverParams, air: &AirData, d: &Deflections, thrust_n: f64) -> Loads {
    let qs =
        0.5 * air.density_kgpm3 * air.airspeed_mps * air.airspeed_mps * p.geometry.wing_area_m2;
    let ([cl, cd, cy], [c_roll, c_pitch, c_yaw]) = coefficients(p, air, d);
    let a_wr = Vector3::new(-cd, cy, -cl) * qs;
    let thrust = thrust_vector(thrust_n, d[TV_DY], d[TV_DZ]);
    let nozzle = Vector3::new(p.geometry.nozzle_x_m, 0.0, 0.0);
    let g = &p.geometry;
    Loads {
        force_br_n: r_b_w(air.alpha_rad, air.beta_rad) * a_wr + thrust,
        moment_br_nm: Vector3::new(g.span_m * c_roll, g.chord_m * c_pitch, g.span_m * c_yaw) * qs
            + nozzle.cross(&thrust),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thrust_vector_keeps_its_magnitude_and_the_paper_angles() {
        let (dy, dz) = (0.2f64, -0.1f64);
        let t = thrust_vector(5.0e4, dy, dz);
        assert!((t.norm() - 5.0e4).abs() < 1e-9);
        // Angle to the x-y plane is asin(-Tz/T); to the x-z plane asin(Ty/T).
        assert!(((-t.z / t.norm()).asin() - dy).abs() < 1e-14);
        assert!(((t.y / t.norm()).asin() - dz).abs() < 1e-14);
    }

    #[test]
    fn level_trim_numbers_match_model_data() {
        // MODEL-DATA.md: at 200 m/s the ICE trims near CL 0.165 and drag about 18 kN.
        let p = ReceiverParams::load_default().unwrap();
        let rho = refuel_models::atmosphere::Atmosphere::isa(7010.0).density_kgpm3;
        let qs = 0.5 * rho * 200.0 * 200.0 * p.geometry.wing_area_m2;
        let cl = p.mass.mass_kg * refuel_models::G0 / qs;
        assert!((cl - 0.165).abs() < 0.002, "{cl}");
        let drag = (p.aero.cd0 + p.aero.k_induced * cl * cl) * qs;
        assert!((drag - 18.0e3).abs() < 0.5e3, "{drag}");
    }
}
