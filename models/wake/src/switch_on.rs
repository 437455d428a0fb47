//! Switch-on of the wake at a scenario time, with a smooth ramp to full strength.
//!
//! The paper (Sec. V, Fig. 8): "the vortex is not on and at 10 s, the wind is turned on and
//! gradually increased to the normal level". The ramp shape is not given; a C1 smoothstep
//! is used. Time is passed in by the caller (t = k dt); there is no clock here.

use crate::params::SwitchParams;

impl SwitchParams {
    /// Strength factor in [0, 1] at scenario time `t_s`: 0 before `on_time_s`, then
    /// `3 x^2 - 2 x^3` with `x = (t - on)/ramp`, then 1 (a step if `ramp_duration_s` is 0).
    #[must_use]
    pub fn factor(&self, t_s: f64) -> f64 {
        let dt = t_s - self.on_time_s;
        if dt < 0.0 {
            0.0
        } else if dt >= self.ramp_duration_s {
            1.0
        } else {
            let x = dt / self.ramp_duration_s;
            x * x * (3.0 - 2.0 * x)
        }
    }

    /// First time at which the wake is at full strength, s.
    #[must_use]
    pub fn full_on_time_s(&self) -> f64 {
        self.on_time_s + self.ramp_duration_s
    }
}
