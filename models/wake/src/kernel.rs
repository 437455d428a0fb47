//! The general kernel: Biot-Savart velocity of any straight vortex filaments at many
//! points, as a pure function on struct-of-arrays data. No allocation, no branch on the
//! profile inside the loops (the profile is a type parameter), points in the inner loop
//! so the compiler vectorises across points. The step path uses its horseshoe-specialised
//! form, [`crate::kernel_horseshoe`], which the tests check against this one.
//!
//! Semi-infinite filament from A along the unit vector e, at P (MODEL-DATA.md, Sec. IV
//! of the paper): with r = P - A, s = r.e, c = e x r, h^2 = |c|^2,
//!   V = Gamma/(4 pi) c K(h^2) (1 + s/q),   q = sqrt(s^2 + h^2 + rc^2);
//! a finite segment of length L replaces (1 + s/q) by (s/q1 - (s - L)/q2).
//! The rc^2 inside q keeps the end factor finite at the filament ends; it leaves the
//! start-plane value (s = 0) and the far limit (s -> inf) of the semi-infinite filament
//! exactly as without it.

use crate::core_profile::CoreKernel;

/// Number of filaments of each kind: two lifting surfaces, two per surface.
pub const N_FIL: usize = 4;

/// Straight vortex filaments, struct of arrays, expressed in the frame of the points.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FilamentSoa {
    /// Start point x, m.
    pub ax: [f64; N_FIL],
    /// Start point y, m.
    pub ay: [f64; N_FIL],
    /// Start point z, m.
    pub az: [f64; N_FIL],
    /// Unit direction x.
    pub ex: [f64; N_FIL],
    /// Unit direction y.
    pub ey: [f64; N_FIL],
    /// Unit direction z.
    pub ez: [f64; N_FIL],
    /// Length, m (finite segments; unused for semi-infinite filaments).
    pub len_m: [f64; N_FIL],
    /// Gamma / (4 pi), m^2/s (sign gives the sense of rotation about e).
    pub g4pi_m2ps: [f64; N_FIL],
    /// Core radius squared, m^2 (> 0).
    pub rc2_m2: [f64; N_FIL],
}

/// The wake as filaments: semi-infinite trailing filaments and finite bound segments.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Horseshoes {
    /// Semi-infinite trailing filaments (wing starboard, wing port, tail starboard, tail port).
    pub trailing: FilamentSoa,
    /// Bound segments on the swept quarter-chord lines (wing port half, wing starboard
    /// half, tail port half, tail starboard half).
    pub bound: FilamentSoa,
}

impl FilamentSoa {
    /// The same filaments in another frame: `a' = r (a - origin)`, `e' = r e`, where `r`
    /// is the rotation (row-major) from the current frame to the new one and `origin` is
    /// the new frame's origin in the current frame.
    #[must_use]
    pub fn transformed(&self, r: &[[f64; 3]; 3], origin: &[f64; 3]) -> Self {
        let mut out = *self;
        for f in 0..N_FIL {
            let a = [
                self.ax[f] - origin[0],
                self.ay[f] - origin[1],
                self.az[f] - origin[2],
            ];
            let e = [self.ex[f], self.ey[f], self.ez[f]];
            let rot = |v: &[f64; 3], i: usize| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2];
            out.ax[f] = rot(&a, 0);
            out.ay[f] = rot(&a, 1);
            out.az[f] = rot(&a, 2);
            out.ex[f] = rot(&e, 0);
            out.ey[f] = rot(&e, 1);
            out.ez[f] = rot(&e, 2);
        }
        out
    }
}

impl Horseshoes {
    /// Both filament sets in another frame (see [`FilamentSoa::transformed`]).
    #[must_use]
    pub fn transformed(&self, r: &[[f64; 3]; 3], origin: &[f64; 3]) -> Self {
        Self {
            trailing: self.trailing.transformed(r, origin),
            bound: self.bound.transformed(r, origin),
        }
    }
}

/// Point coordinates, struct of arrays (equal lengths), m.
#[derive(Debug, Clone, Copy)]
pub struct Points<'a> {
    /// x coordinates.
    pub x: &'a [f64],
    /// y coordinates.
    pub y: &'a [f64],
    /// z coordinates.
    pub z: &'a [f64],
}

/// Velocity output, struct of arrays (same length as the points), m/s.
#[derive(Debug)]
pub struct VelocitiesMut<'a> {
    /// x components.
    pub u: &'a mut [f64],
    /// y components.
    pub v: &'a mut [f64],
    /// z components.
    pub w: &'a mut [f64],
}

/// Writes the velocity induced by all filaments of `h` at every point (overwrites `out`).
///
/// Pure and allocation-free; the result depends only on the inputs and is bit-identical
/// between calls. Per point: 4 semi-infinite filaments (37 flops each) and 4 segments
/// (43 flops each), 320 flops in all, counting sqrt and division as one each.
///
/// On x86_64 with AVX2 (detected at run time) the same code is compiled for 4-lane
/// vectors; it uses no fused multiply-add and no reassociation, so both paths give
/// bit-identical results (a test checks it).
///
/// # Panics
/// If the slices differ in length.
#[inline]
pub fn induced_velocities<C: CoreKernel>(h: &Horseshoes, p: Points<'_>, out: VelocitiesMut<'_>) {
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
    h: &Horseshoes,
    p: Points<'_>,
    out: VelocitiesMut<'_>,
) {
    induced_velocities_portable::<C>(h, p, out);
}

/// [`induced_velocities`] for the build's baseline target (SSE2 on x86_64).
///
/// # Panics
/// If the slices differ in length.
#[inline(always)]
pub fn induced_velocities_portable<C: CoreKernel>(
    h: &Horseshoes,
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
    u.fill(0.0);
    v.fill(0.0);
    w.fill(0.0);
    let t = &h.trailing;
    for f in 0..N_FIL {
        let (ax, ay, az) = (t.ax[f], t.ay[f], t.az[f]);
        let (ex, ey, ez) = (t.ex[f], t.ey[f], t.ez[f]);
        let (g, rc2) = (t.g4pi_m2ps[f], t.rc2_m2[f]);
        for i in 0..n {
            let (rx, ry, rz) = (px[i] - ax, py[i] - ay, pz[i] - az);
            let s = rx * ex + ry * ey + rz * ez;
            let cx = ey * rz - ez * ry;
            let cy = ez * rx - ex * rz;
            let cz = ex * ry - ey * rx;
            let h2 = cx * cx + cy * cy + cz * cz;
            let q = (s * s + h2 + rc2).sqrt();
            // (Gamma/4pi) (1 + s/q) K(h2) = g (q + s) / q * K(h2)
            let k = C::scaled(g * (q + s), q, h2, rc2);
            u[i] += k * cx;
            v[i] += k * cy;
            w[i] += k * cz;
        }
    }
    let b = &h.bound;
    for f in 0..N_FIL {
        let (ax, ay, az) = (b.ax[f], b.ay[f], b.az[f]);
        let (ex, ey, ez) = (b.ex[f], b.ey[f], b.ez[f]);
        let (g, rc2, len) = (b.g4pi_m2ps[f], b.rc2_m2[f], b.len_m[f]);
        for i in 0..n {
            let (rx, ry, rz) = (px[i] - ax, py[i] - ay, pz[i] - az);
            let s1 = rx * ex + ry * ey + rz * ez;
            let cx = ey * rz - ez * ry;
            let cy = ez * rx - ex * rz;
            let cz = ex * ry - ey * rx;
            let h2 = cx * cx + cy * cy + cz * cz;
            let hb = h2 + rc2;
            let s2 = s1 - len;
            let q1 = (s1 * s1 + hb).sqrt();
            let q2 = (s2 * s2 + hb).sqrt();
            // s1/q1 - s2/q2 = (s1 q2 - s2 q1) / (q1 q2)
            let k = C::scaled(g * (s1 * q2 - s2 * q1), q1 * q2, h2, rc2);
            u[i] += k * cx;
            v[i] += k * cy;
            w[i] += k * cz;
        }
    }
}

/// Flops per point of [`induced_velocities`] (sqrt and division counted as one each).
pub const FLOPS_PER_POINT: u64 = (N_FIL as u64) * 37 + (N_FIL as u64) * 43;

/// Velocity induced at one point by all filaments, m/s (the scalar convenience form).
#[must_use]
pub fn induced_velocity_at<C: CoreKernel>(h: &Horseshoes, point: &[f64; 3]) -> [f64; 3] {
    let (mut u, mut v, mut w) = ([0.0], [0.0], [0.0]);
    induced_velocities::<C>(
        h,
        Points {
            x: &point[0..1],
            y: &point[1..2],
            z: &point[2..3],
        },
        VelocitiesMut {
            u: &mut u,
            v: &mut v,
            w: &mut w,
        },
    );
    [u[0], v[0], w[0]]
}
