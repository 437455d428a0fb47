//! Closed-loop simulation of one tanker case: plant + autopilot + turn command.
//!
//! Step k, t = k dt: the command generator gives psi_dot_cmd(t); the autopilot computes
//! u_k from x_k; the plant advances by RK4 with u_k held; then the integrators (forward
//! Euler on the error at x_k) and the command filter advance. The run starts in trimmed
//! straight level flight at the commanded airspeed and altitude.

use crate::autopilot::{Autopilot, TankerCommand};
use crate::params::TankerParams;
use crate::plant::{step, TankerInput, TankerState};
use crate::trim::{trim, TrimCondition, TrimError};
use crate::turn::{TankerCase, TurnCommand, TurnPlan};

/// A closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// The turns: case, rate, direction, step-on times.
    pub plan: TurnPlan,
    /// Integration step, s.
    pub dt_s: f64,
    /// Number of steps.
    pub steps: u64,
    /// Record every this many steps (1: every step).
    pub record_every: u64,
    /// Commanded airspeed, m/s.
    pub airspeed_mps: f64,
    /// Commanded altitude, m.
    pub altitude_m: f64,
}

impl SimConfig {
    /// The paper's condition (200 m/s, 7010 m, dt 0.01 s), turn on at `t_on_s`, run until
    /// 120 s after the step switches off, recording every 0.1 s.
    #[must_use]
    pub fn paper(case: TankerCase, t_on_s: f64) -> Self {
        Self::planned(TurnPlan::single(case, t_on_s))
    }

    /// As [`Self::paper`] for any plan: run until 120 s after its last step switches off.
    #[must_use]
    pub fn planned(plan: TurnPlan) -> Self {
        let dt_s = 0.01;
        let t_end = plan.off_s(plan.count - 1) + 120.0;
        Self {
            plan,
            dt_s,
            steps: (t_end / dt_s).ceil() as u64,
            record_every: 10,
            airspeed_mps: 200.0,
            altitude_m: 7010.0,
        }
    }
}

/// The recorded history of a run (SI units, radians).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TurnTrace {
    /// Time, s.
    pub t_s: Vec<f64>,
    /// North, m.
    pub north_m: Vec<f64>,
    /// East, m.
    pub east_m: Vec<f64>,
    /// Altitude, m.
    pub altitude_m: Vec<f64>,
    /// Airspeed, m/s.
    pub airspeed_mps: Vec<f64>,
    /// Bank, rad.
    pub phi_rad: Vec<f64>,
    /// Pitch, rad.
    pub theta_rad: Vec<f64>,
    /// Heading (unwrapped), rad.
    pub psi_rad: Vec<f64>,
    /// Commanded yaw rate, rad/s.
    pub yaw_rate_cmd_radps: Vec<f64>,
    /// Actual heading rate, rad/s.
    pub yaw_rate_radps: Vec<f64>,
    /// Commanded aileron (before saturation), rad.
    pub aileron_rad: Vec<f64>,
    /// Commanded elevator (before saturation), rad.
    pub elevator_rad: Vec<f64>,
    /// Commanded rudder (before saturation), rad.
    pub rudder_rad: Vec<f64>,
    /// Commanded throttle (before saturation), 1.
    pub throttle: Vec<f64>,
    /// Largest |commanded surface| over every step (aileron, elevator, rudder), rad.
    pub peak_surface_rad: [f64; 3],
    /// Throttle range over every step (min, max).
    pub throttle_range: [f64; 2],
    /// Final plant state.
    pub final_state: Option<TankerState>,
}

impl TurnTrace {
    fn push(&mut self, t: f64, x: &TankerState, cmd: &TankerCommand, u: &TankerInput) {
        self.t_s.push(t);
        self.north_m.push(x.pos_i_m().x);
        self.east_m.push(x.pos_i_m().y);
        self.altitude_m.push(x.altitude_m());
        self.airspeed_mps.push(x.airspeed_mps());
        self.phi_rad.push(x.phi_rad());
        self.theta_rad.push(x.theta_rad());
        self.psi_rad.push(x.psi_rad());
        self.yaw_rate_cmd_radps.push(cmd.yaw_rate_radps);
        self.yaw_rate_radps.push(x.yaw_rate_radps());
        self.aileron_rad.push(u.aileron_rad);
        self.elevator_rad.push(u.elevator_rad);
        self.rudder_rad.push(u.rudder_rad);
        self.throttle.push(u.throttle);
    }
}

/// The closed loop one step at a time: what the bus services do between them, in one
/// process. Its complete state is the plant state, the autopilot's integrators, the turn
/// filter's states and the step counter; [`ClosedLoop::from_parts`] resumes from them.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoop {
    /// Plant state.
    pub state: TankerState,
    /// The autopilot.
    pub autopilot: Autopilot,
    /// The yaw-rate command generator.
    pub turn: TurnCommand,
    /// Next step index k (t = k dt).
    pub k: u64,
    /// Commanded airspeed, m/s.
    pub airspeed_mps: f64,
    /// Commanded altitude, m.
    pub altitude_m: f64,
    /// Step, s.
    pub dt_s: f64,
}

impl ClosedLoop {
    /// Resume from published parts.
    #[must_use]
    pub fn from_parts(
        state: TankerState,
        autopilot: Autopilot,
        turn: TurnCommand,
        k: u64,
        cfg: &SimConfig,
    ) -> Self {
        Self {
            state,
            autopilot,
            turn,
            k,
            airspeed_mps: cfg.airspeed_mps,
            altitude_m: cfg.altitude_m,
            dt_s: cfg.dt_s,
        }
    }

    /// Start of `cfg` in trimmed straight level flight with zero integrators.
    pub fn new(
        params: &TankerParams,
        autopilot: &Autopilot,
        cfg: &SimConfig,
    ) -> Result<Self, TrimError> {
        let start = trim(
            params,
            &TrimCondition {
                airspeed_mps: cfg.airspeed_mps,
                altitude_m: cfg.altitude_m,
                yaw_rate_radps: 0.0,
            },
        )?;
        Ok(Self::from_parts(
            start.state,
            autopilot.clone(),
            TurnCommand::planned(cfg.plan),
            0,
            cfg,
        ))
    }

    /// The autopilot's command at the current step.
    #[must_use]
    pub fn command(&self) -> TankerCommand {
        TankerCommand {
            airspeed_mps: self.airspeed_mps,
            altitude_m: self.altitude_m,
            yaw_rate_radps: self.turn.yaw_rate_radps(),
        }
    }

    /// Advance one step; returns the command and the (unsaturated) input applied over it.
    pub fn step(&mut self, params: &TankerParams) -> (TankerCommand, TankerInput) {
        let cmd = self.command();
        let u = self.autopilot.command(&self.state, &cmd);
        let x_next = step(params, &self.state, &u, self.dt_s);
        self.autopilot.advance(&self.state, &cmd, self.dt_s);
        self.turn.advance(self.k, self.dt_s);
        self.state = x_next;
        self.k += 1;
        (cmd, u)
    }
}

/// Run one case closed loop from trimmed straight level flight.
pub fn simulate(
    params: &TankerParams,
    autopilot: &Autopilot,
    cfg: &SimConfig,
) -> Result<TurnTrace, TrimError> {
    let mut cl = ClosedLoop::new(params, autopilot, cfg)?;
    let mut trace = TurnTrace {
        throttle_range: [f64::INFINITY, f64::NEG_INFINITY],
        ..TurnTrace::default()
    };
    for k in 0..cfg.steps {
        let x = cl.state;
        let (cmd, u) = cl.step(params);
        let surfaces = [u.aileron_rad, u.elevator_rad, u.rudder_rad];
        for (peak, s) in trace.peak_surface_rad.iter_mut().zip(surfaces) {
            *peak = peak.max(s.abs());
        }
        trace.throttle_range[0] = trace.throttle_range[0].min(u.throttle);
        trace.throttle_range[1] = trace.throttle_range[1].max(u.throttle);
        if k % cfg.record_every == 0 {
            trace.push(k as f64 * cfg.dt_s, &x, &cmd, &u);
        }
    }
    trace.final_state = Some(cl.state);
    Ok(trace)
}
