//! The same Biot-Savart kernel written with glam `DVec3`, array-of-structs, one point at
//! a time over all filaments. Kept as the benchmark's comparison (it lost: see the
//! crate README) and as an independent oracle in the tests; not used in the step path.

use glam::DVec3;
use refuel_wake::core_profile::CoreKernel;
use refuel_wake::kernel::{Horseshoes, N_FIL};

/// One straight filament, array-of-structs form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlamFilament {
    /// Start point, m.
    pub a: DVec3,
    /// Unit direction.
    pub e: DVec3,
    /// Length, m (`f64::INFINITY` for a semi-infinite filament).
    pub len_m: f64,
    /// Gamma/(4 pi), m^2/s.
    pub g4pi_m2ps: f64,
    /// Core radius squared, m^2.
    pub rc2_m2: f64,
}

/// The eight filaments of `h` (trailing first, then bound) in AoS form.
#[must_use]
pub fn from_horseshoes(h: &Horseshoes) -> [GlamFilament; 2 * N_FIL] {
    let one = |s: &refuel_wake::kernel::FilamentSoa, f: usize, len: f64| GlamFilament {
        a: DVec3::new(s.ax[f], s.ay[f], s.az[f]),
        e: DVec3::new(s.ex[f], s.ey[f], s.ez[f]),
        len_m: len,
        g4pi_m2ps: s.g4pi_m2ps[f],
        rc2_m2: s.rc2_m2[f],
    };
    std::array::from_fn(|k| {
        if k < N_FIL {
            one(&h.trailing, k, f64::INFINITY)
        } else {
            one(&h.bound, k - N_FIL, h.bound.len_m[k - N_FIL])
        }
    })
}

/// Induced velocity at each point (overwrites `out`), AoS with glam.
///
/// # Panics
/// If `points` and `out` differ in length.
pub fn induced_velocities<C: CoreKernel>(
    fil: &[GlamFilament],
    points: &[DVec3],
    out: &mut [DVec3],
) {
    assert_eq!(points.len(), out.len());
    for (p, o) in points.iter().zip(out.iter_mut()) {
        let mut acc = DVec3::ZERO;
        for f in fil {
            let r = *p - f.a;
            let s = r.dot(f.e);
            let c = f.e.cross(r);
            let h2 = c.length_squared();
            let hb = h2 + f.rc2_m2;
            let q1 = (s * s + hb).sqrt();
            let k = if f.len_m.is_finite() {
                let s2 = s - f.len_m;
                let q2 = (s2 * s2 + hb).sqrt();
                C::scaled(f.g4pi_m2ps * (s * q2 - s2 * q1), q1 * q2, h2, f.rc2_m2)
            } else {
                C::scaled(f.g4pi_m2ps * (q1 + s), q1, h2, f.rc2_m2)
            };
            acc += k * c;
        }
        *o = acc;
    }
}
