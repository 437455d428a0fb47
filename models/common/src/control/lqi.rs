//! LQR with integral action (LQI).
//!
//! The plant dx/dt = A dx + B du, y = C dx is augmented with the integrals of the
//! tracking errors, z = [dx; int(y - y_ref) dt]:
//!
//! ```text
//! dz/dt = [A 0; C 0] z + [B; 0] du,    du = -K z = -Kx dx - Ki int(y - y_ref)
//! ```
//!
//! so that any constant disturbance leaves zero steady-state error in y.

use super::care::{solve_care, CareError};
use nalgebra::DMatrix;

/// An LQI design at one operating point.
#[derive(Debug, Clone)]
pub struct LqiDesign {
    /// Augmented state matrix [A 0; C 0].
    pub a_aug: DMatrix<f64>,
    /// Augmented input matrix [B; 0].
    pub b_aug: DMatrix<f64>,
    /// State weight on the augmented state.
    pub q: DMatrix<f64>,
    /// Input weight.
    pub r: DMatrix<f64>,
    /// Full gain, du = -K z; columns `0..nx` are Kx, the rest Ki.
    pub k: DMatrix<f64>,
    /// Riccati residual relative to ||Q||.
    pub riccati_relative_residual: f64,
    /// Largest real part of the closed-loop eigenvalues of A_aug - B_aug K, 1/s.
    pub closed_loop_max_real: f64,
}

impl LqiDesign {
    /// Design on plant (A, B, C) with augmented weights `q` ((nx+ny) square) and `r`.
    pub fn new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        c: &DMatrix<f64>,
        q: DMatrix<f64>,
        r: DMatrix<f64>,
    ) -> Result<Self, CareError> {
        let (nx, nu, ny) = (a.nrows(), b.ncols(), c.nrows());
        let mut a_aug = DMatrix::zeros(nx + ny, nx + ny);
        a_aug.view_mut((0, 0), (nx, nx)).copy_from(a);
        a_aug.view_mut((nx, 0), (ny, nx)).copy_from(c);
        let mut b_aug = DMatrix::zeros(nx + ny, nu);
        b_aug.view_mut((0, 0), (nx, nu)).copy_from(b);
        let sol = solve_care(&a_aug, &b_aug, &q, &r)?;
        let closed_loop_max_real = (&a_aug - &b_aug * &sol.k)
            .complex_eigenvalues()
            .iter()
            .map(|e| e.re)
            .fold(f64::NEG_INFINITY, f64::max);
        Ok(Self {
            a_aug,
            b_aug,
            q,
            r,
            k: sol.k,
            riccati_relative_residual: sol.relative_residual,
            closed_loop_max_real,
        })
    }

    /// State-feedback part Kx (nu x nx).
    #[must_use]
    pub fn kx(&self, nx: usize) -> DMatrix<f64> {
        self.k.columns(0, nx).into_owned()
    }

    /// Integral part Ki (nu x ny).
    #[must_use]
    pub fn ki(&self, nx: usize) -> DMatrix<f64> {
        self.k.columns(nx, self.k.ncols() - nx).into_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A first-order plant with a constant disturbance settles with zero error.
    #[test]
    fn integral_action_removes_a_constant_disturbance() {
        let a = DMatrix::from_element(1, 1, -0.5);
        let b = DMatrix::from_element(1, 1, 1.0);
        let c = DMatrix::from_element(1, 1, 1.0);
        let d =
            LqiDesign::new(&a, &b, &c, DMatrix::identity(2, 2), DMatrix::identity(1, 1)).unwrap();
        assert!(d.closed_loop_max_real < 0.0);
        let (kx, ki) = (d.k[(0, 0)], d.k[(0, 1)]);
        let (mut x, mut xi, dt) = (0.0, 0.0, 1e-3);
        for _ in 0..40_000 {
            let u = -kx * x - ki * xi;
            x += dt * (-0.5 * x + u + 0.3);
            xi += dt * (x - 0.0);
        }
        assert!(x.abs() < 1e-6, "steady error {x}");
    }
}
