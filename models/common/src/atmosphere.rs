//! International Standard Atmosphere, troposphere (0..11 km geopotential altitude).

/// Sea-level temperature, K.
pub const T0_K: f64 = 288.15;
/// Sea-level pressure, Pa.
pub const P0_PA: f64 = 101_325.0;
/// Temperature lapse rate in the troposphere, K/m.
pub const LAPSE_K_PER_M: f64 = 0.0065;
/// Specific gas constant of dry air, J/(kg K).
pub const R_AIR: f64 = 287.052_87;
/// Ratio of specific heats of air.
pub const GAMMA_AIR: f64 = 1.4;

/// Air state at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Atmosphere {
    /// Static temperature, K.
    pub temperature_k: f64,
    /// Static pressure, Pa.
    pub pressure_pa: f64,
    /// Density, kg/m^3.
    pub density_kgpm3: f64,
    /// Speed of sound, m/s.
    pub sound_speed_mps: f64,
}

impl Atmosphere {
    /// ISA at altitude `h_m` (m above sea level), valid for 0 <= h <= 11 000 m.
    ///
    /// T = T0 - L h, p = p0 (T/T0)^(g0/(R L)), rho = p/(R T), a = sqrt(gamma R T).
    #[must_use]
    pub fn isa(h_m: f64) -> Self {
        let t = T0_K - LAPSE_K_PER_M * h_m;
        let p = P0_PA * (t / T0_K).powf(crate::G0 / (R_AIR * LAPSE_K_PER_M));
        let rho = p / (R_AIR * t);
        Self {
            temperature_k: t,
            pressure_pa: p,
            density_kgpm3: rho,
            sound_speed_mps: (GAMMA_AIR * R_AIR * t).sqrt(),
        }
    }

    /// Dynamic pressure 0.5 rho V^2 at airspeed `v_mps`, Pa.
    #[must_use]
    pub fn dynamic_pressure(&self, v_mps: f64) -> f64 {
        0.5 * self.density_kgpm3 * v_mps * v_mps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MODEL-DATA.md sanity values (tag C): ISA at 7010 m.
    #[test]
    fn isa_at_refuelling_altitude_matches_model_data() {
        let a = Atmosphere::isa(7010.0);
        assert!((a.temperature_k - 242.585).abs() < 1e-3);
        assert!((a.pressure_pa - 41_003.0).abs() < 15.0, "{}", a.pressure_pa);
        assert!((a.density_kgpm3 - 0.5888).abs() < 5e-4);
        assert!((a.sound_speed_mps - 312.2).abs() < 0.1);
        assert!((a.dynamic_pressure(200.0) - 11_777.0).abs() < 10.0);
        assert!((a.dynamic_pressure(180.0) - 9_539.0).abs() < 10.0);
    }

    #[test]
    fn isa_at_sea_level_is_standard() {
        let a = Atmosphere::isa(0.0);
        assert!((a.density_kgpm3 - 1.225).abs() < 1e-3);
    }
}
