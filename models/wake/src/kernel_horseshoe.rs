//! The step-path kernel: the same Biot-Savart sum as [`crate::kernel`], specialised to
//! the wake's shape: per lifting surface one horseshoe, a polyline port-trailing leg,
//! port tip -> apex, apex -> starboard tip, starboard-trailing leg.
//!
//! Two facts cut the expensive operations per point from 12 sqrt + 8 div to 6 sqrt + 2 div:
//! - the end factor only needs q = sqrt(|P - V|^2 + rc^2) at each vertex V (|r|^2 = s^2 +
//!   h^2 for a unit direction), and adjacent legs share vertices: 3 roots per horseshoe;
//! - the four legs' quotients `N_i / D_i` share one division, `1/(D_1 D_2 D_3 D_4)`
//!   (the D_i are at least rc^3, so the product neither under- nor overflows for any
//!   point within 1e20 m).
//!
//! Tested equal (to rounding) to the general kernel, which is tested against closed forms.

use crate::core_profile::CoreKernel;
use crate::kernel::{Horseshoes, Points, VelocitiesMut};

/// Number of lifting surfaces (wing, horizontal tail).
pub const N_SURF: usize = 2;

/// One horseshoe per surface, struct of arrays over surfaces, in the frame of the points.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HorseshoeSoa {
    /// Vertex x: port tip, apex, starboard tip, m.
    pub vx: [[f64; N_SURF]; 3],
    /// Vertex y, m.
    pub vy: [[f64; N_SURF]; 3],
    /// Vertex z, m.
    pub vz: [[f64; N_SURF]; 3],
    /// Unit direction of both trailing legs (aft, from the tips to infinity).
    pub e: [[f64; N_SURF]; 3],
    /// Unit direction port tip -> apex.
    pub da: [[f64; N_SURF]; 3],
    /// Unit direction apex -> starboard tip.
    pub db: [[f64; N_SURF]; 3],
    /// Length port tip -> apex, m.
    pub la_m: [f64; N_SURF],
    /// Length apex -> starboard tip, m.
    pub lb_m: [f64; N_SURF],
    /// Gamma/(4 pi) of the horseshoe (starboard leg and bound vortex +, port leg -), m^2/s.
    pub g4pi_m2ps: [f64; N_SURF],
    /// Core radius squared, m^2.
    pub rc2_m2: [f64; N_SURF],
}

impl HorseshoeSoa {
    /// The horseshoes of a [`Horseshoes`] laid out by `Wake::horseshoes_bt` (trailing
    /// `2k` starboard and `2k + 1` port; bound `2k` port -> apex and `2k + 1` apex -> starboard).
    #[must_use]
    pub fn from_horseshoes(h: &Horseshoes) -> Self {
        let mut o = Self::default();
        let (t, b) = (&h.trailing, &h.bound);
        for k in 0..N_SURF {
            let (stb, port, seg_a, seg_b) = (2 * k, 2 * k + 1, 2 * k, 2 * k + 1);
            for (v, f, s) in [
                (0, port, &h.trailing),
                (1, seg_b, &h.bound),
                (2, stb, &h.trailing),
            ] {
                o.vx[v][k] = s.ax[f];
                o.vy[v][k] = s.ay[f];
                o.vz[v][k] = s.az[f];
            }
            o.e[0][k] = t.ex[stb];
            o.e[1][k] = t.ey[stb];
            o.e[2][k] = t.ez[stb];
            o.da[0][k] = b.ex[seg_a];
            o.da[1][k] = b.ey[seg_a];
            o.da[2][k] = b.ez[seg_a];
            o.db[0][k] = b.ex[seg_b];
            o.db[1][k] = b.ey[seg_b];
            o.db[2][k] = b.ez[seg_b];
            o.la_m[k] = b.len_m[seg_a];
            o.lb_m[k] = b.len_m[seg_b];
            o.g4pi_m2ps[k] = t.g4pi_m2ps[stb];
            o.rc2_m2[k] = t.rc2_m2[stb];
        }
        o
    }
}

/// Flops per point of [`induced_velocities`] (sqrt and division counted as one each),
/// per surface: three r (9), three q (21), two trailing legs (2 x 22), two bound legs
/// (2 x 26), the merged division and four scale factors (16), the sum of the four legs
/// (21): 163; plus 3 to add the two surfaces. For Burnham-Hallock (its `kn = 1`
/// multiplies fold away).
pub const FLOPS_PER_POINT: u64 = N_SURF as u64 * 163 + 3;

/// Writes the velocity induced by the horseshoes at every point (overwrites `out`).
///
/// Pure and allocation-free; bit-identical between calls. On x86_64 with AVX2 (detected
/// at run time) the same code runs compiled for 4-lane vectors; no fused multiply-add and
/// no reassociation, so both builds give bit-identical results.
///
/// # Panics
/// If the slices differ in length.
#[inline]
pub fn induced_velocities<C: CoreKernel>(h: &HorseshoeSoa, p: Points<'_>, out: VelocitiesMut<'_>) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            unsafe { induced_velocities_avx2::<C>(h, p, out) };
            return;
        }
    }
    induced_velocities_portable::<C>(h, p, out);
}

/// [`induced_velocities`] compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub unsafe fn induced_velocities_avx2<C: CoreKernel>(
    h: &HorseshoeSoa,
    p: Points<'_>,
    out: VelocitiesMut<'_>,
) {
    induced_velocities_portable::<C>(h, p, out);
}

/// `a x b` and `|a x b|^2`.
#[inline(always)]
fn cross(a: [f64; 3], b: [f64; 3]) -> ([f64; 3], f64) {
    let c = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    (c, c[0] * c[0] + c[1] * c[1] + c[2] * c[2])
}

#[inline(always)]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// One horseshoe's constants, hoisted out of the point loop.
#[derive(Clone, Copy)]
struct Surface {
    v0: [f64; 3],
    v1: [f64; 3],
    v2: [f64; 3],
    e: [f64; 3],
    da: [f64; 3],
    db: [f64; 3],
    la: f64,
    lb: f64,
    g: f64,
    rc2: f64,
}

impl Surface {
    #[inline(always)]
    fn of(h: &HorseshoeSoa, k: usize) -> Self {
        let col = |m: &[[f64; N_SURF]; 3]| [m[0][k], m[1][k], m[2][k]];
        Self {
            v0: [h.vx[0][k], h.vy[0][k], h.vz[0][k]],
            v1: [h.vx[1][k], h.vy[1][k], h.vz[1][k]],
            v2: [h.vx[2][k], h.vy[2][k], h.vz[2][k]],
            e: col(&h.e),
            da: col(&h.da),
            db: col(&h.db),
            la: h.la_m[k],
            lb: h.lb_m[k],
            g: h.g4pi_m2ps[k],
            rc2: h.rc2_m2[k],
        }
    }

    /// Velocity induced at `pt` by this horseshoe.
    #[inline(always)]
    fn velocity<C: CoreKernel>(&self, pt: [f64; 3]) -> [f64; 3] {
        let (v0, v1, v2, e, da, db) = (self.v0, self.v1, self.v2, self.e, self.da, self.db);
        let (la, lb, g, rc2) = (self.la, self.lb, self.g, self.rc2);
        let r0 = [pt[0] - v0[0], pt[1] - v0[1], pt[2] - v0[2]];
        let r1 = [pt[0] - v1[0], pt[1] - v1[1], pt[2] - v1[2]];
        let r2 = [pt[0] - v2[0], pt[1] - v2[1], pt[2] - v2[2]];
        let q0 = (dot(r0, r0) + rc2).sqrt();
        let q1 = (dot(r1, r1) + rc2).sqrt();
        let q2 = (dot(r2, r2) + rc2).sqrt();
        // Starboard trailing leg from v2 along e (+Gamma): N = q2 + s, D = q2 kd.
        let (ct, ht) = cross(e, r2);
        let (knt, kdt) = C::ratio(ht, rc2);
        let nt = (q2 + dot(e, r2)) * knt;
        let dt = q2 * kdt;
        // Port trailing leg from v0 along e (-Gamma).
        let (cp, hp) = cross(e, r0);
        let (knp, kdp) = C::ratio(hp, rc2);
        let np = -(q0 + dot(e, r0)) * knp;
        let dp = q0 * kdp;
        // Bound leg v0 -> v1: N = s1 q1 - (s1 - la) q0, D = q0 q1 kd.
        let (ca, ha) = cross(da, r0);
        let (kna, kda) = C::ratio(ha, rc2);
        let sa = dot(da, r0);
        let na = (sa * q1 - (sa - la) * q0) * kna;
        let d_a = q0 * q1 * kda;
        // Bound leg v1 -> v2.
        let (cb, hb) = cross(db, r1);
        let (knb, kdb) = C::ratio(hb, rc2);
        let sb = dot(db, r1);
        let nb = (sb * q2 - (sb - lb) * q1) * knb;
        let d_b = q1 * q2 * kdb;
        // One division for the four quotients.
        let (dtp, dab) = (dt * dp, d_a * d_b);
        let inv = g / (dtp * dab);
        let kt = nt * dp * dab * inv;
        let kp = np * dt * dab * inv;
        let ka = na * d_b * dtp * inv;
        let kb = nb * d_a * dtp * inv;
        [
            kt * ct[0] + kp * cp[0] + ka * ca[0] + kb * cb[0],
            kt * ct[1] + kp * cp[1] + ka * ca[1] + kb * cb[1],
            kt * ct[2] + kp * cp[2] + ka * ca[2] + kb * cb[2],
        ]
    }
}

/// [`induced_velocities`] for the build's baseline target (SSE2 on x86_64).
///
/// # Panics
/// If the slices differ in length.
#[inline(always)]
pub fn induced_velocities_portable<C: CoreKernel>(
    h: &HorseshoeSoa,
    p: Points<'_>,
    out: VelocitiesMut<'_>,
) {
    let n = p.x.len();
    assert!(
        p.y.len() == n
            && p.z.len() == n
            && out.u.len() == n
            && out.v.len() == n
            && out.w.len() == n,
        "induced_velocities: all point and velocity slices must have the same length"
    );
    let (px, py, pz) = (&p.x[..n], &p.y[..n], &p.z[..n]);
    let (u, v, w) = (&mut out.u[..n], &mut out.v[..n], &mut out.w[..n]);
    // Both horseshoes in one pass over the points (constants hoisted, points vectorised):
    // each output written once, sum order wing + tail.
    let (wing, tail) = (Surface::of(h, 0), Surface::of(h, 1));
    for i in 0..n {
        let pt = [px[i], py[i], pz[i]];
        let a = wing.velocity::<C>(pt);
        let b = tail.velocity::<C>(pt);
        u[i] = a[0] + b[0];
        v[i] = a[1] + b[1];
        w[i] = a[2] + b[2];
    }
}
