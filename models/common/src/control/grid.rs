//! The clamped 2 x 2 grid of design points: bilinear weights ([`Grid2`]), a design point in
//! fixed-size form ([`LqiPoint`]), and the law scheduled on the grid ([`ScheduledLqi`], also
//! the container of the paper's four design points that [`super::envelope_lqi`] schedules
//! over the envelope). Allocation-free.

use nalgebra::{SMatrix, SVector};

/// Bilinear weights on a 2 x 2 grid.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Grid2 {
    /// The two airspeeds, m/s, ascending.
    pub v_mps: [f64; 2],
    /// The two yaw rates, rad/s, ascending.
    pub psi_dot_radps: [f64; 2],
}

impl Grid2 {
    /// Weights `w[iv][ir]` (summing to 1) at the clamped point (v, psi_dot).
    #[must_use]
    pub fn weights(&self, v_mps: f64, psi_dot_radps: f64) -> [[f64; 2]; 2] {
        let frac = |x: f64, g: [f64; 2]| ((x - g[0]) / (g[1] - g[0])).clamp(0.0, 1.0);
        let s = frac(v_mps, self.v_mps);
        let t = frac(psi_dot_radps, self.psi_dot_radps);
        [
            [(1.0 - s) * (1.0 - t), (1.0 - s) * t],
            [s * (1.0 - t), s * t],
        ]
    }
}

/// One design point of a scheduled LQI controller, in fixed-size form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqiPoint<const NX: usize, const NU: usize, const NY: usize> {
    /// Trim state.
    pub x_trim: SVector<f64, NX>,
    /// Trim input.
    pub u_trim: SVector<f64, NU>,
    /// State-feedback gain.
    pub kx: SMatrix<f64, NU, NX>,
    /// Integral gain.
    pub ki: SMatrix<f64, NU, NY>,
}

/// A scheduled LQI control law u = u_trim(s) - Kx(s) (x - x_trim(s)) - Ki(s) xi on a
/// 2 x 2 grid, clamped to it (also the container of the four design points).
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduledLqi<const NX: usize, const NU: usize, const NY: usize> {
    /// The scheduling grid.
    pub grid: Grid2,
    /// Points `[iv][ir]` matching the grid.
    pub points: [[LqiPoint<NX, NU, NY>; 2]; 2],
}

impl<const NX: usize, const NU: usize, const NY: usize> ScheduledLqi<NX, NU, NY> {
    /// The blended design point at (v, psi_dot).
    #[must_use]
    pub fn blend(&self, v_mps: f64, psi_dot_radps: f64) -> LqiPoint<NX, NU, NY> {
        let w = self.grid.weights(v_mps, psi_dot_radps);
        let mut out = LqiPoint {
            x_trim: SVector::zeros(),
            u_trim: SVector::zeros(),
            kx: SMatrix::zeros(),
            ki: SMatrix::zeros(),
        };
        for (wi, pi) in w.iter().zip(self.points.iter()) {
            for (&wij, p) in wi.iter().zip(pi.iter()) {
                out.x_trim += p.x_trim * wij;
                out.u_trim += p.u_trim * wij;
                out.kx += p.kx * wij;
                out.ki += p.ki * wij;
            }
        }
        out
    }

    /// The command at state `x` with error integrals `xi`, scheduled at (v, psi_dot).
    #[must_use]
    pub fn command(
        &self,
        v_mps: f64,
        psi_dot_radps: f64,
        x: &SVector<f64, NX>,
        xi: &SVector<f64, NY>,
    ) -> SVector<f64, NU> {
        let p = self.blend(v_mps, psi_dot_radps);
        p.u_trim - p.kx * (x - p.x_trim) - p.ki * xi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_bilinear_and_clamped() {
        let g = Grid2 {
            v_mps: [180.0, 200.0],
            psi_dot_radps: [0.0, 0.03],
        };
        let w = g.weights(190.0, 0.015);
        assert!(w.iter().flatten().all(|&x| (x - 0.25).abs() < 1e-15));
        assert_eq!(g.weights(250.0, 1.0), [[0.0, 0.0], [0.0, 1.0]]);
        assert_eq!(g.weights(100.0, -1.0), [[1.0, 0.0], [0.0, 0.0]]);
        let w = g.weights(185.0, 0.01);
        assert!((w.iter().flatten().sum::<f64>() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn blend_at_a_grid_point_returns_that_point() {
        let mk = |c: f64| LqiPoint::<2, 1, 1> {
            x_trim: SVector::from([c, 2.0 * c]),
            u_trim: SVector::from([c]),
            kx: SMatrix::from([[c], [c]]),
            ki: SMatrix::from([[c]]),
        };
        let s = ScheduledLqi {
            grid: Grid2 {
                v_mps: [180.0, 200.0],
                psi_dot_radps: [0.0, 0.03],
            },
            points: [[mk(1.0), mk(2.0)], [mk(3.0), mk(4.0)]],
        };
        assert_eq!(s.blend(200.0, 0.0), mk(3.0));
        let u = s.command(
            180.0,
            0.03,
            &SVector::from([2.0, 4.0]),
            &SVector::from([1.0]),
        );
        assert_eq!(u[0], 2.0 - 2.0);
    }
}
