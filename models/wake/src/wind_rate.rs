//! W_dot for Eq. (6) from successive steps.
//!
//! The receiver's translational dynamics need the time derivative of the effective wind
//! in B_R. The wake is evaluated once per step k; this helper forms the backward
//! difference `W_dot_k = (W_k - W_{k-1}) / dt` and holds `W_dot = 0` on the first step
//! (no history). The value is constant over the receiver's RK4 step. The held state
//! (previous W and whether it is valid) is public so a service can publish it and a fresh
//! process can resume bit-exactly.

/// Backward-difference estimator of W_dot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindRate {
    /// Step length dt, s.
    pub dt_s: f64,
    /// W at the previous step, m/s (meaningful when `primed`).
    pub prev_w_br_mps: [f64; 3],
    /// True once one W has been seen.
    pub primed: bool,
}

impl WindRate {
    /// A fresh estimator for step length `dt_s` (> 0).
    #[must_use]
    pub fn new(dt_s: f64) -> Self {
        debug_assert!(dt_s > 0.0);
        Self {
            dt_s,
            prev_w_br_mps: [0.0; 3],
            primed: false,
        }
    }

    /// Takes W at this step and returns W_dot, m/s^2 (zero on the first call).
    pub fn update(&mut self, w_br_mps: [f64; 3]) -> [f64; 3] {
        let out = if self.primed {
            let p = self.prev_w_br_mps;
            [
                (w_br_mps[0] - p[0]) / self.dt_s,
                (w_br_mps[1] - p[1]) / self.dt_s,
                (w_br_mps[2] - p[2]) / self.dt_s,
            ]
        } else {
            [0.0; 3]
        };
        self.prev_w_br_mps = w_br_mps;
        self.primed = true;
        out
    }
}
