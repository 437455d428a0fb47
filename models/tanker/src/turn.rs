//! Yaw-rate commands of the paper's three tanker cases (Sec. VI).
//!
//! A step of height A switched on at t_on passes through a unit-DC-gain filter:
//! - case 1: A = 1.7 deg/s through 1 / ((10 s + 1)^3 (s + 1));
//! - case 2: A = 2.2 deg/s through the same filter;
//! - case 3: A = 1.7 deg/s through 1 / (10 s + 1)^2.
//!
//! The U-turn: the step switches off at t_off = t_on + pi / A. A filter with unit DC gain
//! conserves the integral of its input (its output, once settled, has integrated to
//! exactly A (t_off - t_on)), so the commanded heading change is pi: 180 deg, whatever the
//! filter. The switch instants need not lie on the step grid: a step that contains one is
//! split there into two RK4 sub-steps, so the integral is exact to RK4 accuracy.

use refuel_models::control::filter::LagChain;

/// Time constants of 1/((10s+1)^3 (s+1)), s (cases 1 and 2).
pub const FOURTH_ORDER_TAU_S: [f64; 4] = [10.0, 10.0, 10.0, 1.0];
/// Time constants of 1/(10s+1)^2, s (case 3).
pub const SECOND_ORDER_TAU_S: [f64; 2] = [10.0, 10.0];

/// One of the paper's three tanker turn cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum TankerCase {
    /// 1.7 deg/s through 1/((10s+1)^3 (s+1)).
    One,
    /// 2.2 deg/s through 1/((10s+1)^3 (s+1)).
    Two,
    /// 1.7 deg/s through 1/(10s+1)^2.
    Three,
}

impl TankerCase {
    /// All three cases.
    pub const ALL: [Self; 3] = [Self::One, Self::Two, Self::Three];

    /// Case number 1, 2 or 3.
    #[must_use]
    pub fn number(self) -> u8 {
        match self {
            Self::One => 1,
            Self::Two => 2,
            Self::Three => 3,
        }
    }

    /// Step height A, rad/s.
    #[must_use]
    pub fn yaw_rate_radps(self) -> f64 {
        match self {
            Self::One | Self::Three => 1.7f64.to_radians(),
            Self::Two => 2.2f64.to_radians(),
        }
    }

    /// The filter's time constants, s (input side first).
    #[must_use]
    pub fn time_constants_s(self) -> &'static [f64] {
        match self {
            Self::One | Self::Two => &FOURTH_ORDER_TAU_S,
            Self::Three => &SECOND_ORDER_TAU_S,
        }
    }
}

/// The command generator's complete state, plain data for the bus.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TurnState {
    /// Lag outputs, input side first; case 3 uses the first two, the rest stay zero.
    pub lags: [f64; 4],
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Filter {
    Four(LagChain<4>),
    Two(LagChain<2>),
}

impl Filter {
    fn step(&mut self, u: f64, dt: f64) {
        match self {
            Self::Four(f) => f.step(u, dt),
            Self::Two(f) => f.step(u, dt),
        }
    }
    fn output(&self) -> f64 {
        match self {
            Self::Four(f) => f.output(),
            Self::Two(f) => f.output(),
        }
    }
}

/// The yaw-rate command of one tanker case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnCommand {
    case: TankerCase,
    t_on_s: f64,
    filter: Filter,
}

impl TurnCommand {
    /// A generator at rest for `case`, stepping on at `t_on_s`.
    #[must_use]
    pub fn new(case: TankerCase, t_on_s: f64) -> Self {
        Self::from_state(case, t_on_s, TurnState::default())
    }

    /// A generator resuming from `state`.
    #[must_use]
    pub fn from_state(case: TankerCase, t_on_s: f64, state: TurnState) -> Self {
        let filter = match case {
            TankerCase::One | TankerCase::Two => {
                let mut f = LagChain::new(FOURTH_ORDER_TAU_S);
                f.state = state.lags.into();
                Filter::Four(f)
            }
            TankerCase::Three => {
                let mut f = LagChain::new(SECOND_ORDER_TAU_S);
                f.state = [state.lags[0], state.lags[1]].into();
                Filter::Two(f)
            }
        };
        Self {
            case,
            t_on_s,
            filter,
        }
    }

    /// The state, to publish.
    #[must_use]
    pub fn state(&self) -> TurnState {
        let mut lags = [0.0; 4];
        match &self.filter {
            Filter::Four(f) => lags.copy_from_slice(f.state.as_slice()),
            Filter::Two(f) => lags[..2].copy_from_slice(f.state.as_slice()),
        }
        TurnState { lags }
    }

    /// The case.
    #[must_use]
    pub fn case(&self) -> TankerCase {
        self.case
    }

    /// Step-on time, s.
    #[must_use]
    pub fn t_on_s(&self) -> f64 {
        self.t_on_s
    }

    /// Step-off time t_on + pi / A, s (a 180 deg commanded heading change).
    #[must_use]
    pub fn t_off_s(&self) -> f64 {
        self.t_on_s + std::f64::consts::PI / self.case.yaw_rate_radps()
    }

    /// The unfiltered step at time t: A on [t_on, t_off), else 0.
    #[must_use]
    pub fn step_input_radps(&self, t_s: f64) -> f64 {
        if t_s >= self.t_on_s && t_s < self.t_off_s() {
            self.case.yaw_rate_radps()
        } else {
            0.0
        }
    }

    /// The commanded yaw rate (filter output), rad/s.
    #[must_use]
    pub fn yaw_rate_radps(&self) -> f64 {
        self.filter.output()
    }

    /// Advance over step k, [k dt, (k+1) dt], splitting at t_on and t_off if they fall inside.
    pub fn advance(&mut self, k: u64, dt: f64) {
        let t0 = k as f64 * dt;
        let t1 = (k + 1) as f64 * dt;
        let mut t = t0;
        for edge in [self.t_on_s, self.t_off_s()] {
            if edge > t && edge < t1 {
                self.filter.step(self.step_input_radps(t), edge - t);
                t = edge;
            }
        }
        self.filter.step(self.step_input_radps(t), t1 - t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The settled filter output has integrated to pi (a 180 deg heading change), for
    /// every case, with switch instants off the step grid.
    #[test]
    fn each_case_commands_a_180_degree_heading_change() {
        for case in TankerCase::ALL {
            let dt = 0.01;
            let mut c = TurnCommand::new(case, 20.005);
            let mut heading = 0.0;
            let mut peak: f64 = 0.0;
            for k in 0..40_000u64 {
                // Trapezoid on the output at the step ends.
                let y0 = c.yaw_rate_radps();
                c.advance(k, dt);
                heading += 0.5 * dt * (y0 + c.yaw_rate_radps());
                peak = peak.max(c.yaw_rate_radps());
            }
            assert!(
                (heading - std::f64::consts::PI).abs() < 1e-6,
                "{case:?}: {heading}"
            );
            assert!(peak <= case.yaw_rate_radps() + 1e-12);
            assert!(c.yaw_rate_radps().abs() < 1e-9);
        }
    }

    #[test]
    fn state_round_trips_bit_exactly() {
        for case in TankerCase::ALL {
            let mut a = TurnCommand::new(case, 5.0);
            for k in 0..1234 {
                a.advance(k, 0.01);
            }
            let mut b = TurnCommand::from_state(case, 5.0, a.state());
            assert_eq!(a, b);
            a.advance(1234, 0.01);
            b.advance(1234, 0.01);
            assert_eq!(a.yaw_rate_radps().to_bits(), b.yaw_rate_radps().to_bits());
        }
    }
}
