//! The averaging of the induced wind over the receiver (paper Sec. IV; the original
//! weighting is unpublished, this is the reconstruction of MODEL-DATA.md).
//!
//! Sample points lie on three lines in B_R: the wing span (along y, on the swept and
//! dihedralled quarter-chord line through the wing's aerodynamic centre, [`WingLine`]), the
//! fuselage (along x through the c.g.) and the fin (along -z, `fin_arm` aft). The effective
//! wind W is a set of line means (Wx, Wz over the span; Wy over fuselage and fin); the
//! rotational wind terms are least-squares slopes, the discrete form of
//! Pw = (12/b^3) int w y dy, Qw = -(12/l^3) int w x dx, Rw = (12/l^3) int v x dx,
//! which makes a rigid rotation of the air at (Pw, Qw, Rw) look like one of the body at
//! (-Pw, -Qw, -Rw): the aerodynamics use p - Pw, q - Qw, r - Rw. Every output is a fixed
//! linear combination of the point velocities, so each point carries five weights.

use crate::params::ReceiverLines;
#[cfg(doc)]
use crate::params::WingLine;

/// Sample points in B_R (relative to the receiver c.g.) and their averaging weights.
#[derive(Debug, Clone, PartialEq)]
pub struct SamplePoints {
    /// x of each point in B_R, m.
    pub x_m: Vec<f64>,
    /// y of each point in B_R, m.
    pub y_m: Vec<f64>,
    /// z of each point in B_R, m.
    pub z_m: Vec<f64>,
    /// Weight of u and w in Wx and Wz (span mean).
    pub w_span: Vec<f64>,
    /// Weight of v in Wy (fuselage and fin mean).
    pub w_side: Vec<f64>,
    /// Weight of w in Pw (slope dw/dy over the span), 1/m.
    pub w_p: Vec<f64>,
    /// Weight of w in Qw (minus the slope dw/dx over the fuselage), 1/m.
    pub w_q: Vec<f64>,
    /// Weight of v in Rw (slope dv/dx over the fuselage), 1/m.
    pub w_r: Vec<f64>,
}

/// Effective wind on the receiver, in B_R: the paper's W (Eqs. 5-6) and the rotational
/// wind terms subtracted from the body rates in the aerodynamics.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EffectiveWind {
    /// W = (Wx, Wy, Wz) in B_R, m/s.
    pub w_br_mps: [f64; 3],
    /// (Pw, Qw, Rw) in B_R, rad/s.
    pub pqr_w_radps: [f64; 3],
}

/// Cell midpoints of `n` equal cells on [-len/2, len/2].
fn midpoints(len: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| len * ((i as f64 + 0.5) / n as f64 - 0.5))
}

/// Least-squares slope weights `(c_i - mean)/sum((c - mean)^2)` of coordinates `c`.
fn slope_weights(c: &[f64]) -> Vec<f64> {
    let mean = c.iter().sum::<f64>() / c.len() as f64;
    let sxx: f64 = c.iter().map(|v| (v - mean) * (v - mean)).sum();
    c.iter().map(|v| (v - mean) / sxx).collect()
}

impl SamplePoints {
    /// Points and weights for the receiver lines (cell midpoints on each line).
    ///
    /// # Panics
    /// If the span or fuselage has fewer than two points (checked when the parameters load).
    #[must_use]
    pub fn new(lines: &ReceiverLines) -> Self {
        assert!(lines.span_points >= 2 && lines.fuselage_points >= 2);
        let (ns, nf, nfin) = (lines.span_points, lines.fuselage_points, lines.fin_points);
        let n = ns + nf + nfin;
        let mut p = Self {
            x_m: Vec::with_capacity(n),
            y_m: Vec::with_capacity(n),
            z_m: Vec::with_capacity(n),
            w_span: vec![0.0; n],
            w_side: vec![0.0; n],
            w_p: vec![0.0; n],
            w_q: vec![0.0; n],
            w_r: vec![0.0; n],
        };
        for y in midpoints(lines.span_m, ns) {
            let [x, y, z] = lines.wing.point_m(y, lines.span_m);
            p.x_m.push(x);
            p.y_m.push(y);
            p.z_m.push(z);
        }
        for x in midpoints(lines.fuselage_length_m, nf) {
            p.x_m.push(x);
            p.y_m.push(0.0);
            p.z_m.push(0.0);
        }
        for z in midpoints(lines.fin_height_m, nfin) {
            p.x_m.push(-lines.fin_arm_m);
            p.y_m.push(0.0);
            p.z_m.push(z - 0.5 * lines.fin_height_m);
        }
        let (span, fus) = (0..ns, ns..ns + nf);
        p.w_span[span.clone()].fill(1.0 / ns as f64);
        p.w_side[ns..n].fill(1.0 / (nf + nfin) as f64);
        p.w_p[span.clone()].copy_from_slice(&slope_weights(&p.y_m[span]));
        let sx = slope_weights(&p.x_m[fus.clone()]);
        for (i, s) in fus.zip(sx) {
            p.w_q[i] = -s;
            p.w_r[i] = s;
        }
        p
    }

    /// Number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.x_m.len()
    }

    /// True if there are no points (never for points built by [`Self::new`]).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.x_m.is_empty()
    }

    /// Reduces point velocities (in B_R) to the effective wind: one pass, fixed order,
    /// allocation-free (12 flops per point).
    ///
    /// # Panics
    /// If the velocity slices do not match the number of points.
    #[must_use]
    pub fn average(&self, u: &[f64], v: &[f64], w: &[f64]) -> EffectiveWind {
        let n = self.len();
        assert!(
            u.len() == n && v.len() == n && w.len() == n,
            "average: slice lengths differ"
        );
        let (ws, wy, wp, wq, wr) = (
            &self.w_span[..n],
            &self.w_side[..n],
            &self.w_p[..n],
            &self.w_q[..n],
            &self.w_r[..n],
        );
        let mut acc = [0.0_f64; 6];
        for i in 0..n {
            acc[0] += ws[i] * u[i];
            acc[1] += wy[i] * v[i];
            acc[2] += ws[i] * w[i];
            acc[3] += wp[i] * w[i];
            acc[4] += wq[i] * w[i];
            acc[5] += wr[i] * v[i];
        }
        EffectiveWind {
            w_br_mps: [acc[0], acc[1], acc[2]],
            pqr_w_radps: [acc[3], acc[4], acc[5]],
        }
    }
}
