//! Vortex decay with age tau = (distance behind the shedding tips) / V_T.
//!
//! Circulation decays exponentially on a time scale proportional to t0 = b0/w0 =
//! 2 pi b0^2 / Gamma0 (w0 = Gamma0/(2 pi b0), the pair's descent speed), and the core
//! grows diffusively, rc^2 = rc0^2 + 4 nu tau. At the contact position tau is about
//! 0.13 s, so either changes Gamma by well under 1 % (MODEL-DATA.md); they matter far aft.

use crate::params::DecayParams;

impl DecayParams {
    /// Circulation factor Gamma/Gamma0 at age `tau_s` for a pair of initial circulation
    /// `gamma0_m2ps` and vortex span `b0_m`: `exp(-tau Gamma0 / (k 2 pi b0^2))`.
    #[must_use]
    pub fn circulation_factor(&self, tau_s: f64, gamma0_m2ps: f64, b0_m: f64) -> f64 {
        let inv_t0 = gamma0_m2ps.abs() / (2.0 * std::f64::consts::PI * b0_m * b0_m);
        (-tau_s * inv_t0 / self.circulation_time_over_t0).exp()
    }

    /// Core radius squared at age `tau_s`, m^2: `rc0^2 + 4 nu tau`.
    #[must_use]
    pub fn core_radius2_m2(&self, tau_s: f64, rc0_m: f64) -> f64 {
        rc0_m * rc0_m + 4.0 * self.eddy_viscosity_m2ps * tau_s
    }
}
