//! Fixed-step classical Runge-Kutta (RK4), the integrator of every plant.
//!
//! Deterministic by construction: the same state, input and step give the same bits.

use nalgebra::SVector;

/// One RK4 step of `x_dot = f(x)` over `dt` seconds (inputs held constant over the step).
#[must_use]
pub fn rk4_step<const N: usize>(
    x: &SVector<f64, N>,
    dt: f64,
    mut f: impl FnMut(&SVector<f64, N>) -> SVector<f64, N>,
) -> SVector<f64, N> {
    let k1 = f(x);
    let k2 = f(&(x + k1 * (0.5 * dt)));
    let k3 = f(&(x + k2 * (0.5 * dt)));
    let k4 = f(&(x + k3 * dt));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Harmonic oscillator: RK4 error per unit time scales as dt^4.
    #[test]
    fn rk4_is_fourth_order_on_a_harmonic_oscillator() {
        let err = |dt: f64| {
            let mut x = Vector2::new(1.0, 0.0);
            let n = (1.0 / dt).round() as usize;
            for _ in 0..n {
                x = rk4_step(&x, dt, |s| Vector2::new(s.y, -s.x));
            }
            (x - Vector2::new(1f64.cos(), -1f64.sin())).norm()
        };
        let ratio = err(0.02) / err(0.01);
        assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}");
    }
}
