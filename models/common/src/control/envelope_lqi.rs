//! The LQI law over the whole envelope: trims at the commanded condition, gains from the
//! paper's four design points, left turns by the lateral mirror symmetry.
//!
//! ```text
//! u = u_trim(V, psi_dot) - Kx(V, |psi_dot|)^M (x - x_trim(V, psi_dot)) - Ki(V, |psi_dot|)^M xi
//! ```
//!
//! - Trims: [`TrimTable`], dense over the envelope, so the proportional terms regulate
//!   toward the condition actually commanded (at 2.2 deg/s: the 2.2 deg/s trim, bank
//!   38.1 deg, not the 1.7 deg/s one).
//! - Gains: bilinear over (V, |psi_dot|) on the four design points (V in {180, 200} m/s,
//!   psi_dot in {0, 1.7} deg/s), held at the grid's edge beyond it: a gain is only
//!   extrapolated where no design exists, and holding the nearest designed gain keeps
//!   every gain one that was designed (the stability of the loop over the envelope with
//!   them is checked in the tests of each aircraft).
//! - Left turns (psi_dot < 0): `^M` is the mirror image `M_u K M_x` (`M_u K M_y` for the
//!   integral gain) of the right-turn gain; the straight-flight gains are made exactly
//!   symmetric, so the law is continuous through psi_dot = 0.

use super::grid::{Grid2, LqiPoint, ScheduledLqi};
use super::mirror::{mirror_gain, symmetric_gain, Mirror};
use super::trim_table::{TrimTable, TrimTableData};
use nalgebra::SMatrix;
use std::sync::Arc;

/// The mirror signs of a law's state, input and tracked output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LawMirror<const NX: usize, const NU: usize, const NY: usize> {
    /// Design states.
    pub x: Mirror<NX>,
    /// Inputs.
    pub u: Mirror<NU>,
    /// Tracked outputs (and their error integrals).
    pub y: Mirror<NY>,
}

/// An [`EnvelopeLqi`] as data (JSON): everything [`EnvelopeLqi::blend`] reads, so that a
/// controller written in another language computes the same law bit for bit (the numbers
/// print shortest-round-trip, so they parse back to the same doubles).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EnvelopeLqiData {
    /// The gain grid (the four design points).
    pub grid: Grid2,
    /// Kx at `[iv][ir]`, rows per input (NU x NX), straight-flight points symmetrised.
    pub kx: [[Vec<Vec<f64>>; 2]; 2],
    /// Ki at `[iv][ir]`, rows per input (NU x NY), straight-flight points symmetrised.
    pub ki: [[Vec<Vec<f64>>; 2]; 2],
    /// The trims.
    pub trim_table: TrimTableData,
    /// Lateral entries of the state, input and output (true: the sign changes in a left turn).
    pub mirror_x: Vec<bool>,
    /// See `mirror_x`.
    pub mirror_u: Vec<bool>,
    /// See `mirror_x`.
    pub mirror_y: Vec<bool>,
}

/// See the module docs. Cloning shares the trim table (no allocation).
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeLqi<const NX: usize, const NU: usize, const NY: usize> {
    grid: Grid2,
    kx: [[SMatrix<f64, NU, NX>; 2]; 2],
    ki: [[SMatrix<f64, NU, NY>; 2]; 2],
    table: Arc<TrimTable<NX, NU>>,
    mirror: LawMirror<NX, NU, NY>,
}

impl<const NX: usize, const NU: usize, const NY: usize> EnvelopeLqi<NX, NU, NY> {
    /// The law with the gains of the four design points `design` (their grid's yaw rates
    /// must be 0 and a positive rate) and the trims of `table`.
    ///
    /// # Panics
    /// If the design grid's first yaw rate is not 0 or its second is not positive.
    #[must_use]
    pub fn new(
        design: &ScheduledLqi<NX, NU, NY>,
        table: Arc<TrimTable<NX, NU>>,
        mirror: LawMirror<NX, NU, NY>,
    ) -> Self {
        let g = design.grid;
        assert!(g.psi_dot_radps[0] == 0.0 && g.psi_dot_radps[1] > 0.0);
        let pt = |iv: usize, ir: usize| &design.points[iv][ir];
        let kx = |iv: usize, ir: usize| {
            let k = pt(iv, ir).kx;
            if ir == 0 {
                symmetric_gain(&mirror.u, &mirror.x, &k)
            } else {
                k
            }
        };
        let ki = |iv: usize, ir: usize| {
            let k = pt(iv, ir).ki;
            if ir == 0 {
                symmetric_gain(&mirror.u, &mirror.y, &k)
            } else {
                k
            }
        };
        Self {
            grid: g,
            kx: [[kx(0, 0), kx(0, 1)], [kx(1, 0), kx(1, 1)]],
            ki: [[ki(0, 0), ki(0, 1)], [ki(1, 0), ki(1, 1)]],
            table,
            mirror,
        }
    }

    /// The trim table.
    #[must_use]
    pub fn table(&self) -> &TrimTable<NX, NU> {
        &self.table
    }

    /// The law as data (see [`EnvelopeLqiData`]).
    #[must_use]
    pub fn data(&self) -> EnvelopeLqiData {
        fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
            (0..R)
                .map(|i| (0..C).map(|j| m[(i, j)]).collect())
                .collect()
        }
        let kx = |iv: usize| [rows(&self.kx[iv][0]), rows(&self.kx[iv][1])];
        let ki = |iv: usize| [rows(&self.ki[iv][0]), rows(&self.ki[iv][1])];
        EnvelopeLqiData {
            grid: self.grid,
            kx: [kx(0), kx(1)],
            ki: [ki(0), ki(1)],
            trim_table: self.table.data(),
            mirror_x: self.mirror.x.lateral.to_vec(),
            mirror_u: self.mirror.u.lateral.to_vec(),
            mirror_y: self.mirror.y.lateral.to_vec(),
        }
    }

    /// The gain grid (the paper's four design points).
    #[must_use]
    pub fn grid(&self) -> Grid2 {
        self.grid
    }

    /// The law at airspeed `v_mps` and yaw rate `psi_dot_radps` (signed). Allocation-free.
    #[must_use]
    pub fn blend(&self, v_mps: f64, psi_dot_radps: f64) -> LqiPoint<NX, NU, NY> {
        let (x_trim, u_trim) = self.table.at(v_mps, psi_dot_radps);
        let w = self.grid.weights(v_mps, psi_dot_radps.abs());
        let mut kx = SMatrix::<f64, NU, NX>::zeros();
        let mut ki = SMatrix::<f64, NU, NY>::zeros();
        for ((wv, kxv), kiv) in w.iter().zip(&self.kx).zip(&self.ki) {
            for ((&wij, kxij), kiij) in wv.iter().zip(kxv).zip(kiv) {
                kx += kxij * wij;
                ki += kiij * wij;
            }
        }
        if psi_dot_radps < 0.0 {
            let m = &self.mirror;
            kx = mirror_gain(&m.u, &m.x, &kx);
            ki = mirror_gain(&m.u, &m.y, &ki);
        }
        LqiPoint {
            x_trim,
            u_trim,
            kx,
            ki,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::trim_table::TableAxes;
    use nalgebra::SVector;

    fn law() -> EnvelopeLqi<2, 1, 1> {
        let mk = |c: f64| LqiPoint::<2, 1, 1> {
            x_trim: SVector::from([c, 2.0 * c]),
            u_trim: SVector::from([c]),
            kx: SMatrix::from([[c], [c + 0.5]]),
            ki: SMatrix::from([[c]]),
        };
        let design = ScheduledLqi {
            grid: Grid2 {
                v_mps: [180.0, 200.0],
                psi_dot_radps: [0.0, 0.03],
            },
            points: [[mk(1.0), mk(2.0)], [mk(3.0), mk(4.0)]],
        };
        let mirror = LawMirror {
            x: Mirror::new([false, true]),
            u: Mirror::new([true]),
            y: Mirror::new([true]),
        };
        let axes = TableAxes {
            airspeed_mps: [180.0, 220.0],
            airspeed_nodes: 3,
            max_yaw_rate_radps: 0.05,
            yaw_rate_nodes: 6,
        };
        let table = TrimTable::build(axes, mirror.x, mirror.u, |v, r| {
            Ok::<_, ()>((SVector::from([v, r]), SVector::from([r])))
        })
        .unwrap();
        EnvelopeLqi::new(&design, Arc::new(table), mirror)
    }

    #[test]
    fn gains_hold_the_grid_edge_trims_follow_and_left_turns_mirror() {
        let l = law();
        // Beyond 0.03 rad/s the gain is the design point's, the trim the commanded one.
        let p = l.blend(200.0, 0.04);
        assert_eq!(p.kx, SMatrix::from([[4.0], [4.5]]));
        assert!((p.x_trim - SVector::from([200.0, 0.04])).amax() < 1e-15);
        let q = l.blend(200.0, -0.04);
        assert_eq!(q.kx, mirror_gain(&l.mirror.u, &l.mirror.x, &p.kx));
        // Input and output both lateral: the integral gain keeps its sign.
        assert_eq!(q.ki, p.ki);
        assert_eq!(q.x_trim, SVector::from([p.x_trim[0], -p.x_trim[1]]));
        assert_eq!(q.u_trim, -p.u_trim);
        // Straight flight: the lateral-to-longitudinal couplings are removed, so the law
        // is its own mirror image there.
        let s = l.blend(190.0, 0.0);
        assert_eq!(s.kx, mirror_gain(&l.mirror.u, &l.mirror.x, &s.kx));
        assert_eq!(s.kx[(0, 0)], 0.0);
        assert_eq!(s.kx[(0, 1)], 2.5);
    }
}
