//! Shared helpers of the refuel-wake tests (included with `mod common;`).
#![allow(dead_code)]

pub mod kernel_glam;

use refuel_wake::kernel::{FilamentSoa, Horseshoes};

/// Horseshoes with only trailing filament 0 active: from `a` along `e`, Gamma, rc.
pub fn one_trailing(a: [f64; 3], e: [f64; 3], gamma: f64, rc: f64) -> Horseshoes {
    let mut h = Horseshoes::default();
    h.trailing.rc2_m2 = [1.0; 4];
    h.bound.rc2_m2 = [1.0; 4];
    h.trailing.ex = [1.0; 4];
    h.bound.ex = [1.0; 4];
    h.bound.len_m = [1.0; 4];
    put(&mut h.trailing, a, e, f64::INFINITY, gamma, rc);
    h
}

/// Horseshoes with only bound segment 0 active.
pub fn one_segment(a: [f64; 3], e: [f64; 3], len: f64, gamma: f64, rc: f64) -> Horseshoes {
    let mut h = one_trailing([0.0; 3], [1.0, 0.0, 0.0], 0.0, 1.0);
    put(&mut h.bound, a, e, len, gamma, rc);
    h
}

fn put(s: &mut FilamentSoa, a: [f64; 3], e: [f64; 3], len: f64, gamma: f64, rc: f64) {
    s.ax[0] = a[0];
    s.ay[0] = a[1];
    s.az[0] = a[2];
    s.ex[0] = e[0];
    s.ey[0] = e[1];
    s.ez[0] = e[2];
    s.len_m[0] = len;
    s.g4pi_m2ps[0] = gamma / (4.0 * std::f64::consts::PI);
    s.rc2_m2[0] = rc * rc;
}

/// Relative closeness check with a message.
pub fn assert_close(got: f64, want: f64, rel: f64, what: &str) {
    let tol = rel * want.abs().max(1e-300);
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got:e}, want {want:e} (tolerance {tol:e})"
    );
}
