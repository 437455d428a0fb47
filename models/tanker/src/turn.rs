//! Yaw-rate commands of the paper's three tanker cases (Sec. VI), and of a racetrack.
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
//!
//! A [`TurnPlan`] flies up to [`MAX_TURNS`] such U-turns, all in one direction (a
//! racetrack: straight leg, U-turn, straight leg, U-turn back to the start heading), to
//! the right (psi_dot > 0) or the left, at the case's rate or another one. The filter is
//! linear, so the command is the sum of the turns' filtered steps and each turn still
//! commands exactly 180 deg.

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

/// Most U-turns one plan flies.
pub const MAX_TURNS: usize = 4;

/// Which way the tanker turns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TurnDirection {
    /// Clockwise seen from above: psi_dot > 0 (the paper's turns).
    #[default]
    Right,
    /// psi_dot < 0: the mirror image.
    Left,
}

impl TurnDirection {
    /// +1 for right, -1 for left.
    #[must_use]
    pub fn sign(self) -> f64 {
        match self {
            Self::Right => 1.0,
            Self::Left => -1.0,
        }
    }
}

/// The U-turns one run flies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnPlan {
    /// The case: its filter, and its rate unless `rate_radps` says otherwise.
    pub case: TankerCase,
    /// Step height |A|, rad/s (> 0).
    pub rate_radps: f64,
    /// Direction of every turn.
    pub direction: TurnDirection,
    /// Step-on times, s, ascending (first `count` entries used).
    pub on_s: [f64; MAX_TURNS],
    /// Number of U-turns (1..=[`MAX_TURNS`]).
    pub count: usize,
}

/// Why a turn plan is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TurnPlanError {
    /// No turn, or more than [`MAX_TURNS`].
    #[error("a plan flies 1 to {MAX_TURNS} U-turns, not {0}")]
    Count(usize),
    /// A turn starts before the previous one's step has switched off.
    #[error(
        "U-turn {index} steps on at {on_s} s, before U-turn {prev} switches off at {prev_off_s} s"
    )]
    Overlap {
        /// 1-based index of the turn.
        index: usize,
        /// Its step-on time, s.
        on_s: f64,
        /// The previous turn.
        prev: usize,
        /// Its step-off time, s.
        prev_off_s: f64,
    },
    /// A non-positive or non-finite rate or time.
    #[error("turn rate {rate_dps} deg/s and step-on times must be finite, the rate > 0 and the times >= 0")]
    Value {
        /// The rate, deg/s.
        rate_dps: f64,
    },
}

impl TurnPlan {
    /// One right U-turn of `case` at its rate, stepping on at `t_on_s` (the paper's runs).
    #[must_use]
    pub fn single(case: TankerCase, t_on_s: f64) -> Self {
        let mut on_s = [f64::INFINITY; MAX_TURNS];
        on_s[0] = t_on_s;
        Self {
            case,
            rate_radps: case.yaw_rate_radps(),
            direction: TurnDirection::Right,
            on_s,
            count: 1,
        }
    }

    /// U-turns of `case` at `rate_radps` (> 0) in `direction`, stepping on at `on_s`.
    pub fn new(
        case: TankerCase,
        rate_radps: f64,
        direction: TurnDirection,
        on_s: &[f64],
    ) -> Result<Self, TurnPlanError> {
        if on_s.is_empty() || on_s.len() > MAX_TURNS {
            return Err(TurnPlanError::Count(on_s.len()));
        }
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        if !(rate_radps.is_finite() && rate_radps > 0.0 && on_s.iter().all(|&t| ok(t))) {
            return Err(TurnPlanError::Value {
                rate_dps: rate_radps.to_degrees(),
            });
        }
        let mut p = Self::single(case, on_s[0]);
        p.rate_radps = rate_radps;
        p.direction = direction;
        p.count = on_s.len();
        p.on_s[..on_s.len()].copy_from_slice(on_s);
        for i in 1..p.count {
            if p.on_s[i] < p.off_s(i - 1) {
                return Err(TurnPlanError::Overlap {
                    index: i + 1,
                    on_s: p.on_s[i],
                    prev: i,
                    prev_off_s: p.off_s(i - 1),
                });
            }
        }
        Ok(p)
    }

    /// Step-off time of turn `i`: on + pi / |A| (a 180 deg heading change).
    #[must_use]
    pub fn off_s(&self, i: usize) -> f64 {
        self.on_s[i] + std::f64::consts::PI / self.rate_radps
    }

    /// The signed step height, rad/s.
    #[must_use]
    pub fn signed_rate_radps(&self) -> f64 {
        self.direction.sign() * self.rate_radps
    }

    /// The unfiltered step at time t: the signed rate on any [on_i, off_i), else 0.
    #[must_use]
    pub fn step_input_radps(&self, t_s: f64) -> f64 {
        let on = (0..self.count).any(|i| t_s >= self.on_s[i] && t_s < self.off_s(i));
        if on {
            self.signed_rate_radps()
        } else {
            0.0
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

/// The yaw-rate command of one plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnCommand {
    plan: TurnPlan,
    filter: Filter,
}

impl TurnCommand {
    /// A generator at rest for one right U-turn of `case`, stepping on at `t_on_s`.
    #[must_use]
    pub fn new(case: TankerCase, t_on_s: f64) -> Self {
        Self::planned(TurnPlan::single(case, t_on_s))
    }

    /// A generator at rest for `plan`.
    #[must_use]
    pub fn planned(plan: TurnPlan) -> Self {
        Self::resume(plan, TurnState::default())
    }

    /// A generator for one right U-turn of `case` resuming from `state`.
    #[must_use]
    pub fn from_state(case: TankerCase, t_on_s: f64, state: TurnState) -> Self {
        Self::resume(TurnPlan::single(case, t_on_s), state)
    }

    /// A generator for `plan` resuming from `state`.
    #[must_use]
    pub fn resume(plan: TurnPlan, state: TurnState) -> Self {
        let filter = match plan.case {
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
        Self { plan, filter }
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

    /// The plan.
    #[must_use]
    pub fn plan(&self) -> &TurnPlan {
        &self.plan
    }

    /// The case.
    #[must_use]
    pub fn case(&self) -> TankerCase {
        self.plan.case
    }

    /// First step-on time, s.
    #[must_use]
    pub fn t_on_s(&self) -> f64 {
        self.plan.on_s[0]
    }

    /// First step-off time t_on + pi / A, s (a 180 deg commanded heading change).
    #[must_use]
    pub fn t_off_s(&self) -> f64 {
        self.plan.off_s(0)
    }

    /// The unfiltered step at time t (signed).
    #[must_use]
    pub fn step_input_radps(&self, t_s: f64) -> f64 {
        self.plan.step_input_radps(t_s)
    }

    /// The commanded yaw rate (filter output), rad/s.
    #[must_use]
    pub fn yaw_rate_radps(&self) -> f64 {
        self.filter.output()
    }

    /// Advance over step k, [k dt, (k+1) dt], splitting at every switch instant inside it.
    pub fn advance(&mut self, k: u64, dt: f64) {
        let t0 = k as f64 * dt;
        let t1 = (k + 1) as f64 * dt;
        let mut t = t0;
        for i in 0..self.plan.count {
            for edge in [self.plan.on_s[i], self.plan.off_s(i)] {
                if edge > t && edge < t1 {
                    self.filter.step(self.step_input_radps(t), edge - t);
                    t = edge;
                }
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

    /// A left racetrack: two U-turns, each 180 deg, both to the left, so the heading comes
    /// back to the start; the command is the exact mirror of the right racetrack's.
    #[test]
    fn racetrack_turns_back_to_the_start_heading_and_left_mirrors_right() {
        let on = [20.003, 150.0];
        let plan = |d| TurnPlan::new(TankerCase::Three, 2.0f64.to_radians(), d, &on).unwrap();
        let (mut r, mut l) = (
            TurnCommand::planned(plan(TurnDirection::Right)),
            TurnCommand::planned(plan(TurnDirection::Left)),
        );
        let (dt, mut heading) = (0.01, 0.0);
        for k in 0..40_000u64 {
            let y0 = l.yaw_rate_radps();
            r.advance(k, dt);
            l.advance(k, dt);
            heading += 0.5 * dt * (y0 + l.yaw_rate_radps());
            assert_eq!(l.yaw_rate_radps(), -r.yaw_rate_radps());
        }
        assert!(
            (heading + 2.0 * std::f64::consts::PI).abs() < 1e-6,
            "{heading}"
        );
        let e = TurnPlan::new(TankerCase::One, 0.03, TurnDirection::Right, &[10.0, 50.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("U-turn 2 steps on at 50 s"), "{e}");
    }
}
