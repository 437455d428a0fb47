//! Chains of first-order lags, 1 / prod(tau_i s + 1), integrated by RK4 with the input
//! held over the step. Used for the paper's turn-command and scheduling filters.

use nalgebra::SVector;

/// N first-order lags in series; the state is the output of each lag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LagChain<const N: usize> {
    /// Time constants, s (each > 0), input side first.
    pub tau_s: [f64; N],
    /// Lag outputs, input side first; the chain's output is the last.
    pub state: SVector<f64, N>,
}

impl<const N: usize> LagChain<N> {
    /// A chain at rest (all states zero).
    #[must_use]
    pub fn new(tau_s: [f64; N]) -> Self {
        Self {
            tau_s,
            state: SVector::zeros(),
        }
    }

    /// The chain's output.
    #[must_use]
    pub fn output(&self) -> f64 {
        self.state[N - 1]
    }

    /// Advance by `dt` with input `u` held constant.
    pub fn step(&mut self, u: f64, dt: f64) {
        let tau = self.tau_s;
        self.state = crate::integrate::rk4_step(&self.state, dt, |x| {
            let mut d = SVector::<f64, N>::zeros();
            for i in 0..N {
                let inp = if i == 0 { u } else { x[i - 1] };
                d[i] = (inp - x[i]) / tau[i];
            }
            d
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_lag_matches_the_exponential() {
        let mut f = LagChain::new([10.0]);
        for _ in 0..1000 {
            f.step(1.7, 0.01);
        }
        assert!((f.output() - 1.7 * (1.0 - (-1.0f64).exp())).abs() < 1e-9);
    }

    #[test]
    fn chain_reaches_the_step_value_with_unit_dc_gain() {
        let mut f = LagChain::new([10.0, 10.0, 10.0, 1.0]);
        for _ in 0..30_000 {
            f.step(2.2, 0.01);
        }
        assert!((f.output() - 2.2).abs() < 1e-6);
        // Monotone step response of real poles: never overshoots.
        assert!(f.state.iter().all(|&x| x <= 2.2 + 1e-12));
    }
}
