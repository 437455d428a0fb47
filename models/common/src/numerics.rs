//! Design-time numerics: central-difference Jacobians and a damped Newton solver.
//!
//! These allocate (dynamic matrices) and are meant for trim and linearisation,
//! never for the step loop.

use nalgebra::{DMatrix, DVector};

/// Central-difference Jacobian of `f` at `x`: column j is (f(x + h_j e_j) - f(x - h_j e_j)) / (2 h_j)
/// with `h_j = step * max(1, |x_j|)`.
#[must_use]
pub fn jacobian_central(
    mut f: impl FnMut(&DVector<f64>) -> DVector<f64>,
    x: &DVector<f64>,
    step: f64,
) -> DMatrix<f64> {
    let m = f(x).len();
    let mut jac = DMatrix::zeros(m, x.len());
    let mut xp = x.clone();
    for j in 0..x.len() {
        let h = step * x[j].abs().max(1.0);
        xp[j] = x[j] + h;
        let fp = f(&xp);
        xp[j] = x[j] - h;
        let fm = f(&xp);
        xp[j] = x[j];
        jac.set_column(j, &((fp - fm) / (2.0 * h)));
    }
    jac
}

/// Settings of [`newton_solve`].
#[derive(Debug, Clone, Copy)]
pub struct NewtonOptions {
    /// Stop when the residual infinity norm is below this.
    pub tolerance: f64,
    /// Maximum Newton iterations.
    pub max_iterations: usize,
    /// Relative finite-difference step of the Jacobian.
    pub fd_step: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-11,
            max_iterations: 60,
            fd_step: 1e-6,
        }
    }
}

/// A converged Newton solve.
#[derive(Debug, Clone)]
pub struct NewtonSolution {
    /// The solution.
    pub x: DVector<f64>,
    /// Infinity norm of the residual at `x`.
    pub residual: f64,
    /// Iterations taken.
    pub iterations: usize,
}

/// Why a Newton solve failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum NewtonError {
    /// No convergence within the iteration limit.
    #[error("Newton solve did not converge in {iterations} iterations: residual {residual:.3e} > tolerance {tolerance:.1e}")]
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// Last residual infinity norm.
        residual: f64,
        /// The requested tolerance.
        tolerance: f64,
    },
    /// The residual became NaN or infinite.
    #[error("Newton solve diverged: residual is not finite at iteration {0}")]
    NotFinite(usize),
    /// The Jacobian is not finite, or its SVD did not converge, so no step can be taken.
    #[error("Newton solve failed: no step at iteration {0} (the Jacobian is not finite or its SVD does not converge)")]
    NoStep(usize),
}

/// Sweeps of the SVD of the Jacobian before the step is given up (nalgebra's `svd` has no
/// limit and unwraps: on a Jacobian of infinities it panicked; `try_svd` returns `None`).
/// Its tolerance is `svd`'s own (5 eps), so every trim is the same to the bit.
const SVD_MAX_ITERATIONS: usize = 10_000;

/// Solve `f(x) = 0` (square or over-determined) by Newton's method with a least-squares
/// step (SVD) and backtracking on the residual norm.
pub fn newton_solve(
    mut f: impl FnMut(&DVector<f64>) -> DVector<f64>,
    x0: DVector<f64>,
    opts: NewtonOptions,
) -> Result<NewtonSolution, NewtonError> {
    let mut x = x0;
    let mut r = f(&x);
    let mut norm = r.amax();
    for it in 0..opts.max_iterations {
        if !norm.is_finite() {
            return Err(NewtonError::NotFinite(it));
        }
        if norm < opts.tolerance {
            return Ok(NewtonSolution {
                x,
                residual: norm,
                iterations: it,
            });
        }
        let jac = jacobian_central(&mut f, &x, opts.fd_step);
        if !jac.iter().all(|v| v.is_finite()) {
            return Err(NewtonError::NoStep(it));
        }
        let svd = jac
            .try_svd(true, true, 5.0 * f64::EPSILON, SVD_MAX_ITERATIONS)
            .ok_or(NewtonError::NoStep(it))?;
        let dx = svd
            .solve(&(-&r), 1e-14)
            .expect("SVD with both factors computed");
        if !dx.iter().all(|v| v.is_finite()) {
            return Err(NewtonError::NoStep(it));
        }
        let mut lambda = 1.0;
        loop {
            let xn = &x + &dx * lambda;
            let rn = f(&xn);
            let nn = rn.amax();
            if nn.is_finite() && (nn < norm || lambda < 1e-4) {
                x = xn;
                r = rn;
                norm = nn;
                break;
            }
            if lambda < 1e-4 {
                // Every step along dx, down to 1e-4 of it, leaves the residual non-finite.
                return Err(NewtonError::NotFinite(it));
            }
            lambda *= 0.5;
        }
    }
    if norm < opts.tolerance {
        return Ok(NewtonSolution {
            x,
            residual: norm,
            iterations: opts.max_iterations,
        });
    }
    Err(NewtonError::NoConvergence {
        iterations: opts.max_iterations,
        residual: norm,
        tolerance: opts.tolerance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_of_a_known_function() {
        let f = |x: &DVector<f64>| DVector::from_vec(vec![x[0] * x[0] * x[1], x[1].sin()]);
        let x = DVector::from_vec(vec![1.5, 0.3]);
        let j = jacobian_central(f, &x, 1e-6);
        let expect =
            DMatrix::from_row_slice(2, 2, &[2.0 * 1.5 * 0.3, 1.5 * 1.5, 0.0, 0.3f64.cos()]);
        assert!((j - expect).amax() < 1e-8);
    }

    #[test]
    fn newton_finds_the_root_of_a_nonlinear_system() {
        let f = |x: &DVector<f64>| {
            DVector::from_vec(vec![x[0] * x[0] + x[1] * x[1] - 4.0, x[0] - x[1].exp()])
        };
        let sol = newton_solve(
            f,
            DVector::from_vec(vec![1.0, 0.0]),
            NewtonOptions::default(),
        )
        .unwrap();
        assert!(sol.residual < 1e-11);
        assert!((sol.x[0] * sol.x[0] + sol.x[1] * sol.x[1] - 4.0).abs() < 1e-10);
    }

    #[test]
    fn newton_reports_an_unsolvable_system() {
        let f = |x: &DVector<f64>| DVector::from_vec(vec![x[0] * x[0] + 1.0]);
        let err =
            newton_solve(f, DVector::from_vec(vec![0.5]), NewtonOptions::default()).unwrap_err();
        assert!(err.to_string().contains("did not converge"), "{err}");
    }

    #[test]
    fn a_jacobian_that_overflows_is_an_error_not_a_panic() {
        // Finite residual (1.5e308), but its finite difference overflows to infinity: no
        // step can be taken (nalgebra's `svd` of it panicked).
        let f = |x: &DVector<f64>| DVector::from_vec(vec![1.5e308 * x[0].powi(3), x[0] - x[1]]);
        let err = newton_solve(
            f,
            DVector::from_vec(vec![1.0, 1.0]),
            NewtonOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(err, NewtonError::NoStep(0)), "{err}");
    }
}
