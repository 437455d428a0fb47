//! Vortex core profiles as the factor they put into the Biot-Savart kernel.
//!
//! For a straight filament the induced speed is `Gamma/(4 pi) |e x r| F K(h^2)`, where F
//! is the geometric end factor and `K(h^2) h` is the profile's tangential speed divided by
//! `Gamma/(2 pi)`, so that `K = 1/h^2` is the potential vortex. Each profile is a zero-size
//! type so the kernel is monomorphised per profile (no branch in the point loop).

use crate::params::CoreProfile;

/// Lamb-Oseen constant: rc is the radius of peak tangential speed (1.25643).
pub const LAMB_OSEEN_ALPHA: f64 = 1.256_43;

/// A core profile: `scaled(num, den, h2, rc2) = (num/den) K(h2)`, written so that the
/// common profiles need one division.
pub trait CoreKernel {
    /// The matching [`CoreProfile`] tag.
    const PROFILE: CoreProfile;
    /// `(num/den) K(h2)` with `h2` the squared distance from the filament axis and `rc2`
    /// the squared core radius (m^2, `rc2 > 0`).
    fn scaled(num: f64, den: f64, h2: f64, rc2: f64) -> f64;
    /// `K(h2)` as a ratio `(kn, kd)` with `kd > 0`, for kernels that merge divisions.
    fn ratio(h2: f64, rc2: f64) -> (f64, f64);
}

/// Burnham-Hallock: `K = 1/(h^2 + rc^2)`, i.e. V = Gamma/(2 pi r) r^2/(r^2 + rc^2).
#[derive(Debug, Clone, Copy)]
pub struct BurnhamHallock;

impl CoreKernel for BurnhamHallock {
    const PROFILE: CoreProfile = CoreProfile::BurnhamHallock;
    #[inline(always)]
    fn scaled(num: f64, den: f64, h2: f64, rc2: f64) -> f64 {
        num / (den * (h2 + rc2))
    }
    #[inline(always)]
    fn ratio(h2: f64, rc2: f64) -> (f64, f64) {
        (1.0, h2 + rc2)
    }
}

/// Lamb-Oseen: `K = (1 - exp(-alpha h^2/rc^2))/h^2`, with its limit `alpha/rc^2` on the axis.
#[derive(Debug, Clone, Copy)]
pub struct LambOseen;

impl CoreKernel for LambOseen {
    const PROFILE: CoreProfile = CoreProfile::LambOseen;
    #[inline(always)]
    fn scaled(num: f64, den: f64, h2: f64, rc2: f64) -> f64 {
        if h2 > 0.0 {
            num * (-(-LAMB_OSEEN_ALPHA * h2 / rc2).exp_m1()) / (den * h2)
        } else {
            num * LAMB_OSEEN_ALPHA / (den * rc2)
        }
    }
    #[inline(always)]
    fn ratio(h2: f64, rc2: f64) -> (f64, f64) {
        // Below 1e-12 rc^2 the series limit alpha/rc^2 is exact to rounding (and keeps kd
        // away from underflow when several denominators are multiplied).
        if h2 > 1e-12 * rc2 {
            (-(-LAMB_OSEEN_ALPHA * h2 / rc2).exp_m1(), h2)
        } else {
            (LAMB_OSEEN_ALPHA, rc2)
        }
    }
}

/// Rankine: `K = 1/max(h^2, rc^2)` (solid-body rotation inside the core).
#[derive(Debug, Clone, Copy)]
pub struct Rankine;

impl CoreKernel for Rankine {
    const PROFILE: CoreProfile = CoreProfile::Rankine;
    #[inline(always)]
    fn scaled(num: f64, den: f64, h2: f64, rc2: f64) -> f64 {
        num / (den * if h2 > rc2 { h2 } else { rc2 })
    }
    #[inline(always)]
    fn ratio(h2: f64, rc2: f64) -> (f64, f64) {
        (1.0, if h2 > rc2 { h2 } else { rc2 })
    }
}
