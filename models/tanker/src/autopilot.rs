//! Gain-scheduled LQR with integral action (LQI) tracking airspeed, altitude and yaw rate.
//!
//! At each of the paper's four points, V in {180, 200} m/s x psi_dot in {0, 1.7} deg/s,
//! the plant is trimmed ([`crate::trim`]), linearised on the 10 design states
//! ([`crate::linearise`]: north, east and psi are not fed back) and augmented with the
//! integrals of the three tracking errors xi = int (y - y_cmd) dt, y = (V, h, psi_dot);
//! [`LqiDesign`] solves the Riccati equation. The law is
//!
//! ```text
//! u = u_trim(s) - Kx(s) (x - x_trim(s)) - Ki(s) xi,    s = (V_cmd, psi_dot_cmd)
//! ```
//!
//! Scheduling (paper Sec. V: on the commanded speed and yaw rate, so the gains do not feed
//! back on the motion), by default over the whole envelope
//! ([`refuel_models::control::envelope_lqi`]): the trim follows the commanded condition
//! (a table of trims every 5 m/s and 0.1 deg/s over 180..220 m/s, 0..3 deg/s, computed
//! here at design time; the paper's 1.7 and 2.2 deg/s are nodes), the gains are bilinear over (V, |psi_dot|) on the four design
//! points and held at the grid's edge beyond them, and a left turn uses the mirror image
//! of the right-turn trim and gains ([`TANKER_MIRROR`]). The trim altitude is replaced by
//! the commanded altitude (every point is trimmed at one altitude). The old law (trims and
//! gains clamped to the 2 x 2 grid, [`ScheduleMode::PaperGrid`]) stays selectable for the
//! attribution of the case-2 error it caused.
//!
//! Weights: Bryson's rule, Q_ii = 1 / (acceptable excursion)^2, R_jj = 1 / (acceptable
//! input)^2; the values are in [`AutopilotWeights::default`].

use crate::linearise::{design_state, linearise, outputs, LinearModel, NXR, NY};
use crate::params::TankerParams;
use crate::plant::{idx, TankerInput, TankerState, NU};
use crate::trim::{trim, Trim, TrimCondition, TrimError};
use nalgebra::{DMatrix, SMatrix, SVector};
use refuel_models::control::care::CareError;
use refuel_models::control::envelope::ENVELOPE;
use refuel_models::control::envelope_lqi::{EnvelopeLqi, LawMirror};
use refuel_models::control::grid::{Grid2, LqiPoint, ScheduledLqi};
use refuel_models::control::lqi::LqiDesign;
use refuel_models::control::mirror::Mirror;
use refuel_models::control::schedule::{LqiSchedule, ScheduleMode};
use refuel_models::control::trim_table::{TableAxes, TrimTable};
use std::sync::Arc;

/// Augmented design order (states plus error integrals).
pub const NZ: usize = NXR + NY;

/// Index of the altitude-like state (down) among the design states.
const DOWN_R: usize = 8;

/// The paper's scheduling grid: V in {180, 200} m/s x psi_dot in {0, 1.7} deg/s.
#[must_use]
pub fn paper_grid() -> Grid2 {
    Grid2 {
        v_mps: [180.0, 200.0],
        psi_dot_radps: [0.0, 1.7f64.to_radians()],
    }
}

/// The refuelling altitude of the paper, m (every design point is trimmed there).
pub const DESIGN_ALTITUDE_M: f64 = 7010.0;

/// The lateral mirror of the tanker's law: design states V, beta, alpha, p, q, r, phi,
/// theta, down, T (beta, p, r, phi change sign); inputs aileron, elevator, rudder,
/// throttle (aileron, rudder); outputs V, h, psi_dot (psi_dot).
pub const TANKER_MIRROR: LawMirror<NXR, NU, NY> = LawMirror {
    x: Mirror::new([
        false, true, false, true, false, true, true, false, false, false,
    ]),
    u: Mirror::new([true, false, true, false]),
    y: Mirror::new([false, false, true]),
};

/// The nodes of the tanker's trim table: every 5 m/s and 0.1 deg/s over the envelope.
#[must_use]
pub fn trim_table_axes() -> TableAxes {
    TableAxes {
        airspeed_mps: ENVELOPE.airspeed_mps,
        airspeed_nodes: 9,
        max_yaw_rate_radps: ENVELOPE.max_yaw_rate_radps,
        yaw_rate_nodes: 31,
    }
}

/// LQR weights as acceptable excursions (Bryson's rule).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutopilotWeights {
    /// Acceptable excursion of each augmented state: V (m/s), beta, alpha (rad), p, q, r
    /// (rad/s), phi, theta (rad), down (m), T (N), int V err (m), int h err (m s),
    /// int psi_dot err (rad).
    pub state_scale: [f64; NZ],
    /// Acceptable input: aileron, elevator, rudder (rad), throttle (1).
    pub input_scale: [f64; NU],
}

impl Default for AutopilotWeights {
    fn default() -> Self {
        let deg = 1f64.to_radians();
        Self {
            state_scale: [
                1.0,        // V, m/s
                0.5 * deg,  // beta
                2.0 * deg,  // alpha
                2.0 * deg,  // p
                1.0 * deg,  // q
                1.0 * deg,  // r
                10.0 * deg, // phi
                3.0 * deg,  // theta
                2.0,        // down, m
                40_000.0,   // T, N
                2.0,        // int V err, m
                4.0,        // int h err, m s
                0.5 * deg,  // int psi_dot err, rad of heading
            ],
            input_scale: [10.0 * deg, 5.0 * deg, 10.0 * deg, 0.3],
        }
    }
}

impl AutopilotWeights {
    /// Q = diag(1 / scale^2) on the augmented state.
    #[must_use]
    pub fn q(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            NZ,
            self.state_scale.iter().map(|s| 1.0 / (s * s)),
        ))
    }
    /// R = diag(1 / scale^2) on the input.
    #[must_use]
    pub fn r(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            NU,
            self.input_scale.iter().map(|s| 1.0 / (s * s)),
        ))
    }
}

/// Why the autopilot design failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum DesignError {
    /// A design point did not trim.
    #[error(transparent)]
    Trim(#[from] TrimError),
    /// The Riccati equation at a design point failed.
    #[error("tanker LQI at V = {v:.1} m/s, psi_dot = {r:.2} deg/s: {source}")]
    Care {
        /// Airspeed, m/s.
        v: f64,
        /// Yaw rate, deg/s.
        r: f64,
        /// The solver error.
        source: CareError,
    },
}

/// One design point: its trim, linear model and LQI design.
#[derive(Debug, Clone)]
pub struct DesignPoint {
    /// The trim.
    pub trim: Trim,
    /// The linear model on the design states.
    pub linear: LinearModel,
    /// The LQI design (augmented A, B, Q, R, K, residual, eigenvalue bound).
    pub lqi: LqiDesign,
}

impl DesignPoint {
    fn to_fixed(&self) -> LqiPoint<NXR, NU, NY> {
        LqiPoint {
            x_trim: design_state(&self.trim.state),
            u_trim: self.trim.input.to_vector(),
            kx: SMatrix::from_fn(|i, j| self.lqi.k[(i, j)]),
            ki: SMatrix::from_fn(|i, j| self.lqi.k[(i, NXR + j)]),
        }
    }
}

/// The four design points of the paper's grid and the trims over the envelope.
#[derive(Debug, Clone)]
pub struct AutopilotDesign {
    /// The grid.
    pub grid: Grid2,
    /// The weights used.
    pub weights: AutopilotWeights,
    /// Points `[iv][ir]` matching the grid.
    pub points: [[DesignPoint; 2]; 2],
    /// Trims (design states, inputs) over the envelope, at [`DESIGN_ALTITUDE_M`].
    pub trims: Arc<TrimTable<NXR, NU>>,
}

impl AutopilotDesign {
    /// Trim, linearise and design at the four points of `grid`.
    pub fn new(
        params: &TankerParams,
        grid: Grid2,
        weights: AutopilotWeights,
    ) -> Result<Self, DesignError> {
        let point = |iv: usize, ir: usize| -> Result<DesignPoint, DesignError> {
            let c = TrimCondition {
                airspeed_mps: grid.v_mps[iv],
                altitude_m: DESIGN_ALTITUDE_M,
                yaw_rate_radps: grid.psi_dot_radps[ir],
            };
            let t = trim(params, &c)?;
            let linear = linearise(params, &t);
            let lqi = LqiDesign::new(&linear.a, &linear.b, &linear.c, weights.q(), weights.r())
                .map_err(|source| DesignError::Care {
                    v: c.airspeed_mps,
                    r: c.yaw_rate_radps.to_degrees(),
                    source,
                })?;
            Ok(DesignPoint {
                trim: t,
                linear,
                lqi,
            })
        };
        let trims = TrimTable::build(
            trim_table_axes(),
            TANKER_MIRROR.x,
            TANKER_MIRROR.u,
            |v, r| {
                let t = trim(
                    params,
                    &TrimCondition {
                        airspeed_mps: v,
                        altitude_m: DESIGN_ALTITUDE_M,
                        yaw_rate_radps: r,
                    },
                )?;
                Ok::<_, DesignError>((design_state(&t.state), t.input.to_vector()))
            },
        )?;
        Ok(Self {
            grid,
            weights,
            points: [[point(0, 0)?, point(0, 1)?], [point(1, 0)?, point(1, 1)?]],
            trims: Arc::new(trims),
        })
    }

    /// The paper's design: [`paper_grid`] with [`AutopilotWeights::default`].
    pub fn paper(params: &TankerParams) -> Result<Self, DesignError> {
        Self::new(params, paper_grid(), AutopilotWeights::default())
    }

    /// The fixed-size schedule the run-time controller uses.
    #[must_use]
    pub fn schedule(&self) -> ScheduledLqi<NXR, NU, NY> {
        ScheduledLqi {
            grid: self.grid,
            points: [
                [self.points[0][0].to_fixed(), self.points[0][1].to_fixed()],
                [self.points[1][0].to_fixed(), self.points[1][1].to_fixed()],
            ],
        }
    }

    /// The run-time law of `mode`.
    #[must_use]
    pub fn law(&self, mode: ScheduleMode) -> LqiSchedule<NXR, NU, NY> {
        match mode {
            ScheduleMode::Envelope => LqiSchedule::Envelope(EnvelopeLqi::new(
                &self.schedule(),
                Arc::clone(&self.trims),
                TANKER_MIRROR,
            )),
            ScheduleMode::PaperGrid => LqiSchedule::PaperGrid(self.schedule()),
        }
    }

    /// A controller scheduled over the envelope, with zero integrators.
    #[must_use]
    pub fn autopilot(&self) -> Autopilot {
        self.autopilot_with(ScheduleMode::Envelope)
    }

    /// A controller running the law of `mode`, with zero integrators.
    #[must_use]
    pub fn autopilot_with(&self, mode: ScheduleMode) -> Autopilot {
        Autopilot::from_state(self.law(mode), AutopilotState::default())
    }
}

/// What the autopilot tracks.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TankerCommand {
    /// Airspeed, m/s.
    pub airspeed_mps: f64,
    /// Altitude, m.
    pub altitude_m: f64,
    /// Yaw (heading) rate, rad/s.
    pub yaw_rate_radps: f64,
}

impl TankerCommand {
    fn as_vector(&self) -> SVector<f64, NY> {
        SVector::from([self.airspeed_mps, self.altitude_m, self.yaw_rate_radps])
    }
}

/// The controller's complete state: the error integrals, plain data for the bus.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AutopilotState {
    /// int (V - V_cmd) dt (m), int (h - h_cmd) dt (m s), int (psi_dot - psi_dot_cmd) dt (rad).
    pub error_integrals: [f64; NY],
}

/// The run-time autopilot: a schedule plus its integrators. No allocation per step (and
/// cloning shares the trim table).
#[derive(Debug, Clone, PartialEq)]
pub struct Autopilot {
    schedule: LqiSchedule<NXR, NU, NY>,
    state: AutopilotState,
}

impl Autopilot {
    /// A controller on `schedule` resuming from `state` (e.g. taken from the bus).
    #[must_use]
    pub fn from_state(schedule: LqiSchedule<NXR, NU, NY>, state: AutopilotState) -> Self {
        Self { schedule, state }
    }

    /// The controller state, to publish.
    #[must_use]
    pub fn state(&self) -> AutopilotState {
        self.state
    }

    /// The schedule.
    #[must_use]
    pub fn schedule(&self) -> &LqiSchedule<NXR, NU, NY> {
        &self.schedule
    }

    /// The (unsaturated) command u = u_trim - Kx (x - x_trim) - Ki xi; the plant saturates.
    #[must_use]
    pub fn command(&self, x: &TankerState, cmd: &TankerCommand) -> TankerInput {
        let mut p = self.schedule.blend(cmd.airspeed_mps, cmd.yaw_rate_radps);
        p.x_trim[DOWN_R] = -cmd.altitude_m;
        let xi = SVector::from(self.state.error_integrals);
        let u = p.u_trim - p.kx * (design_state(x) - p.x_trim) - p.ki * xi;
        TankerInput::from_vector(&u)
    }

    /// Advance the integrators over `dt` (forward Euler on the error at the step start).
    pub fn advance(&mut self, x: &TankerState, cmd: &TankerCommand, dt: f64) {
        let e = outputs(x) - cmd.as_vector();
        for (xi, ei) in self.state.error_integrals.iter_mut().zip(e.iter()) {
            *xi += dt * ei;
        }
    }
}

/// Down index kept in sync with [`crate::linearise::DESIGN_STATES`].
const _: () = assert!(crate::linearise::DESIGN_STATES[DOWN_R] == idx::DOWN);

#[cfg(test)]
mod tests {
    use super::*;

    /// At a design point with zero integrators and x = x_trim the command is the trim input.
    #[test]
    fn command_at_trim_is_the_trim_input_and_state_round_trips() {
        let p = TankerParams::kc135r();
        let d = AutopilotDesign::paper(&p).unwrap();
        let pt = &d.points[1][1].trim;
        let ap = d.autopilot();
        let cmd = TankerCommand {
            airspeed_mps: 200.0,
            altitude_m: DESIGN_ALTITUDE_M,
            yaw_rate_radps: 1.7f64.to_radians(),
        };
        let u = ap.command(&pt.state, &cmd);
        assert!((u.to_vector() - pt.input.to_vector()).amax() < 1e-12);
        let mut a = ap.clone();
        let mut s = pt.state;
        s.x[idx::V] += 1.0;
        a.advance(&s, &cmd, 0.5);
        assert!((a.state().error_integrals[0] - 0.5).abs() < 1e-12);
        let b = Autopilot::from_state(ap.schedule().clone(), a.state());
        assert_eq!(a, b);
    }
}
