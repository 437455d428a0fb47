//! Trims over the scheduling envelope: a dense table computed at design time, read
//! allocation-free in the step loop.
//!
//! The table holds the trim state and input at every node of a regular grid in airspeed
//! and |yaw rate| (right turns and straight flight); a left turn reads the mirror image
//! of the right turn ([`super::mirror`]). Between the nodes the trim is interpolated
//! bilinearly: it is exact at the nodes and its error is second order in the node
//! spacing (on the 0.1 deg/s grid the autopilots use, the tanker's bank is off by under
//! 0.01 deg between the nodes: tested in refuel-tanker). The straight-flight row is made exactly symmetric (lateral
//! entries zeroed), so the table is continuous through psi_dot = 0.
//!
//! Why a table rather than a Newton solve in the step: a lookup is bounded, deterministic
//! and allocation-free, needs no state (a controller's complete state stays its
//! integrators), and the trims cost under a second to compute at design time.

use super::mirror::Mirror;
use nalgebra::SVector;

/// The nodes of a table: `airspeed_nodes` airspeeds evenly spread over `airspeed_mps`,
/// `yaw_rate_nodes` yaw rates evenly spread over [0, `max_yaw_rate_radps`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableAxes {
    /// First and last airspeed, m/s.
    pub airspeed_mps: [f64; 2],
    /// Number of airspeeds (>= 2).
    pub airspeed_nodes: usize,
    /// Largest yaw rate, rad/s.
    pub max_yaw_rate_radps: f64,
    /// Number of yaw rates from 0 to the largest (>= 2).
    pub yaw_rate_nodes: usize,
}

impl TableAxes {
    /// Airspeed of node `i`, m/s.
    #[must_use]
    pub fn airspeed(&self, i: usize) -> f64 {
        node(
            self.airspeed_mps[0],
            self.airspeed_mps[1],
            i,
            self.airspeed_nodes,
        )
    }

    /// Yaw rate of node `j`, rad/s.
    #[must_use]
    pub fn yaw_rate(&self, j: usize) -> f64 {
        node(0.0, self.max_yaw_rate_radps, j, self.yaw_rate_nodes)
    }
}

fn node(lo: f64, hi: f64, i: usize, n: usize) -> f64 {
    if i + 1 == n {
        hi
    } else {
        lo + (hi - lo) * (i as f64 / (n - 1) as f64)
    }
}

/// Cell index and fraction of `x` on `n` even nodes over [lo, hi] (clamped to the ends).
fn locate(x: f64, lo: f64, hi: f64, n: usize) -> (usize, f64) {
    let s = ((x - lo) / (hi - lo) * (n - 1) as f64).clamp(0.0, (n - 1) as f64);
    let i = (s.floor() as usize).min(n - 2);
    (i, s - i as f64)
}

/// A [`TrimTable`] as data (JSON): its axes and every node's trim, in node order (node
/// (i, j) at `i * yaw_rate_nodes + j`), the numbers [`TrimTable::at`] interpolates.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TrimTableData {
    /// First and last airspeed, m/s.
    pub airspeed_mps: [f64; 2],
    /// Number of airspeeds.
    pub airspeed_nodes: usize,
    /// Largest yaw rate, rad/s.
    pub max_yaw_rate_radps: f64,
    /// Number of yaw rates from 0 to the largest.
    pub yaw_rate_nodes: usize,
    /// Trim states, one row per node.
    pub x: Vec<Vec<f64>>,
    /// Trim inputs, one row per node.
    pub u: Vec<Vec<f64>>,
}

/// Trim states and inputs over an envelope.
#[derive(Debug, Clone, PartialEq)]
pub struct TrimTable<const NX: usize, const NU: usize> {
    axes: TableAxes,
    /// Node (i, j) at `i * yaw_rate_nodes + j`.
    x: Vec<SVector<f64, NX>>,
    u: Vec<SVector<f64, NU>>,
    mirror_x: Mirror<NX>,
    mirror_u: Mirror<NU>,
}

impl<const NX: usize, const NU: usize> TrimTable<NX, NU> {
    /// Trims every node with `trim(airspeed_mps, yaw_rate_radps)` (yaw rates >= 0), in
    /// node order; the first error is returned.
    ///
    /// # Panics
    /// If an axis has fewer than two nodes.
    pub fn build<E>(
        axes: TableAxes,
        mirror_x: Mirror<NX>,
        mirror_u: Mirror<NU>,
        mut trim: impl FnMut(f64, f64) -> Result<(SVector<f64, NX>, SVector<f64, NU>), E>,
    ) -> Result<Self, E> {
        assert!(axes.airspeed_nodes >= 2 && axes.yaw_rate_nodes >= 2);
        let n = axes.airspeed_nodes * axes.yaw_rate_nodes;
        let (mut x, mut u) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..axes.airspeed_nodes {
            for j in 0..axes.yaw_rate_nodes {
                let (xt, ut) = trim(axes.airspeed(i), axes.yaw_rate(j))?;
                if j == 0 {
                    x.push(mirror_x.symmetric_part(&xt));
                    u.push(mirror_u.symmetric_part(&ut));
                } else {
                    x.push(xt);
                    u.push(ut);
                }
            }
        }
        Ok(Self {
            axes,
            x,
            u,
            mirror_x,
            mirror_u,
        })
    }

    /// The nodes.
    #[must_use]
    pub fn axes(&self) -> &TableAxes {
        &self.axes
    }

    /// The table as data (for a controller written elsewhere: `refuel design receiver --json`).
    #[must_use]
    pub fn data(&self) -> TrimTableData {
        let rows = |v: &[SVector<f64, NX>]| v.iter().map(|x| x.iter().copied().collect()).collect();
        let urows =
            |v: &[SVector<f64, NU>]| v.iter().map(|u| u.iter().copied().collect()).collect();
        TrimTableData {
            airspeed_mps: self.axes.airspeed_mps,
            airspeed_nodes: self.axes.airspeed_nodes,
            max_yaw_rate_radps: self.axes.max_yaw_rate_radps,
            yaw_rate_nodes: self.axes.yaw_rate_nodes,
            x: rows(&self.x),
            u: urows(&self.u),
        }
    }

    /// The stored trim of node (i, j) (yaw rate >= 0).
    #[must_use]
    pub fn node(&self, i: usize, j: usize) -> (SVector<f64, NX>, SVector<f64, NU>) {
        let k = i * self.axes.yaw_rate_nodes + j;
        (self.x[k], self.u[k])
    }

    /// The trim at airspeed `v_mps` and yaw rate `psi_dot_radps` (negative: a left turn,
    /// the mirror image). Outside the table the edge is held (the envelope check refuses
    /// such commands when a scenario loads). Allocation-free.
    #[must_use]
    pub fn at(&self, v_mps: f64, psi_dot_radps: f64) -> (SVector<f64, NX>, SVector<f64, NU>) {
        let a = &self.axes;
        let (i, s) = locate(
            v_mps,
            a.airspeed_mps[0],
            a.airspeed_mps[1],
            a.airspeed_nodes,
        );
        let (j, t) = locate(
            psi_dot_radps.abs(),
            0.0,
            a.max_yaw_rate_radps,
            a.yaw_rate_nodes,
        );
        let n = a.yaw_rate_nodes;
        let k = i * n + j;
        let w = [(1.0 - s) * (1.0 - t), (1.0 - s) * t, s * (1.0 - t), s * t];
        let idx = [k, k + 1, k + n, k + n + 1];
        let mut x = SVector::<f64, NX>::zeros();
        let mut u = SVector::<f64, NU>::zeros();
        for (wi, ki) in w.iter().zip(idx) {
            x += self.x[ki] * *wi;
            u += self.u[ki] * *wi;
        }
        if psi_dot_radps < 0.0 {
            (self.mirror_x.vector(&x), self.mirror_u.vector(&u))
        } else {
            (x, u)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes() -> TableAxes {
        TableAxes {
            airspeed_mps: [180.0, 220.0],
            airspeed_nodes: 5,
            max_yaw_rate_radps: 0.05,
            yaw_rate_nodes: 11,
        }
    }

    /// A trim linear in (V, psi_dot) is reproduced exactly between the nodes (bilinear
    /// interpolation is exact for it); a left turn reads the mirror image; the edge holds.
    #[test]
    fn bilinear_lookup_is_exact_for_linear_trims_and_mirrors_left_turns() {
        let m = Mirror::new([false, true]);
        let f = |v: f64, r: f64| {
            (
                SVector::from([2.0 * v + 3.0 * r, 5.0 * r]),
                SVector::from([v]),
            )
        };
        let t =
            TrimTable::build(axes(), m, Mirror::new([false]), |v, r| Ok::<_, ()>(f(v, r))).unwrap();
        let (x, u) = t.at(193.7, 0.0213);
        let (xe, ue) = f(193.7, 0.0213);
        assert!((x - xe).amax() < 1e-10 && (u - ue).amax() < 1e-12);
        let (xl, ul) = t.at(193.7, -0.0213);
        assert_eq!((xl, ul), (m.vector(&x), u));
        assert_eq!(t.at(250.0, 0.0), t.at(220.0, 0.0));
        assert_eq!(t.at(220.0, 0.05), t.node(4, 10));
    }

    /// The straight-flight row is symmetric, so psi_dot -> 0 from either side meets.
    #[test]
    fn straight_row_is_symmetric() {
        let m = Mirror::new([true]);
        let t = TrimTable::build(axes(), m, Mirror::new([true]), |v, r| {
            Ok::<_, ()>((SVector::from([1e-12 * v + r]), SVector::from([r - 1e-13])))
        })
        .unwrap();
        assert_eq!(t.at(200.0, 0.0), t.at(200.0, -0.0));
        assert_eq!(t.node(2, 0).0[0], 0.0);
        let e = t.at(200.0, 1e-9).0[0] - t.at(200.0, -1e-9).0[0];
        assert!(e.abs() < 3e-9, "{e}");
    }
}
