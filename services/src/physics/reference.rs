//! `paper-reference`: the tanker's commands (airspeed, altitude, the turn case's yaw-rate
//! command, paper Sec. VI; one U-turn, or the two of a racetrack) and the receiver's
//! reference trajectory in B_T (Sec. V).

use super::{build_error, check_envelope, check_range, key_error};
use lockstep::{BuildContext, BuildError, Participant, StepError};
use refuel_models::control::envelope::ENVELOPE;
use refuel_receiver::reference::{Reference as ReceiverReference, ReferenceParams};
use refuel_schema::physics::Reference;
use refuel_tanker::turn::{TankerCase, TurnCommand, TurnDirection, TurnPlan, TurnState};
use serde::Deserialize;

/// One step-on time or several (a racetrack's U-turns), s.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum TurnTimes {
    /// One U-turn.
    One(f64),
    /// U-turns in order, each 180 deg, all in `turn_direction`.
    Many(Vec<f64>),
}

impl TurnTimes {
    /// The times as a slice.
    #[must_use]
    pub fn as_slice(&self) -> &[f64] {
        match self {
            Self::One(t) => std::slice::from_ref(t),
            Self::Many(v) => v,
        }
    }
}

/// `[roles.reference.params]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceServiceParams {
    /// Tanker turn case 1, 2 or 3 (paper Sec. VI): the command filter, and the rate
    /// unless `turn_rate_dps` is given.
    pub tanker_case: u8,
    /// Time the turn step switches on, s; or a list of them, one per U-turn (a
    /// racetrack: `[200.0, 460.0]`).
    pub turn_on_s: TurnTimes,
    /// `"right"` (default, the paper's turns) or `"left"`.
    #[serde(default)]
    pub turn_direction: TurnDirection,
    /// Step height, deg/s (default: the case's, 1.7 or 2.2), inside the controllers'
    /// envelope (|rate| <= 3).
    pub turn_rate_dps: Option<f64>,
    /// Commanded tanker airspeed, m/s (paper: 200; envelope 180..220).
    pub airspeed_mps: f64,
    /// Commanded tanker altitude, m (paper: 7010; envelope 6010..8010).
    pub altitude_m: f64,
    /// The receiver's reference trajectory (defaults: the paper's points and times).
    #[serde(default)]
    pub receiver: Option<ReferenceParams>,
}

/// The reference generator.
pub struct PaperReference {
    turn: TurnCommand,
    receiver: ReceiverReference,
    airspeed_mps: f64,
    altitude_m: f64,
    dt_s: f64,
}

/// The tanker case numbered `n`, or a clear error.
pub fn tanker_case(n: u8) -> Option<TankerCase> {
    TankerCase::ALL.into_iter().find(|c| c.number() == n)
}

impl Participant for PaperReference {
    type Input = ();
    type Output = Reference;

    fn build(ctx: &BuildContext) -> Result<Self, BuildError> {
        let p: ReferenceServiceParams = ctx.params()?;
        let case = tanker_case(p.tanker_case).ok_or_else(|| {
            build_error(
                ctx,
                format!(
                    "`tanker_case` = {} is out of range: allowed 1, 2 or 3",
                    p.tanker_case
                ),
            )
        })?;
        check_envelope(
            ctx,
            "airspeed_mps",
            ENVELOPE.check_airspeed_mps(p.airspeed_mps),
        )?;
        check_envelope(ctx, "altitude_m", ENVELOPE.check_altitude_m(p.altitude_m))?;
        for &t in p.turn_on_s.as_slice() {
            check_range(ctx, "turn_on_s", t, 0.0, 1.0e6)?;
        }
        let rate_dps = p
            .turn_rate_dps
            .unwrap_or_else(|| case.yaw_rate_radps().to_degrees());
        if p.turn_rate_dps.is_some()
            && rate_dps.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        {
            return Err(key_error(
                ctx,
                "turn_rate_dps",
                format!("= {rate_dps} must be > 0 (the direction is `turn_direction`)"),
            ));
        }
        // The envelope is symmetric: the rate is checked as written (a magnitude).
        check_envelope(ctx, "turn_rate_dps", ENVELOPE.check_yaw_rate_dps(rate_dps))?;
        let plan = TurnPlan::new(
            case,
            rate_dps.to_radians(),
            p.turn_direction,
            p.turn_on_s.as_slice(),
        )
        .map_err(|e| key_error(ctx, "turn_on_s", format!(": {e}")))?;
        let receiver = ReceiverReference::new(p.receiver.unwrap_or_default())
            .map_err(|e| build_error(ctx, format!("`receiver`: {e}")))?;
        Ok(Self {
            turn: TurnCommand::planned(plan),
            receiver,
            airspeed_mps: p.airspeed_mps,
            altitude_m: p.altitude_m,
            dt_s: ctx.dt_s,
        })
    }

    fn init(&mut self, _: &mut Reference) -> Result<(), StepError> {
        Ok(())
    }

    fn step(&mut self, k: u64, (): &(), out: &mut Reference) -> Result<(), StepError> {
        let t = k as f64 * self.dt_s;
        out.tanker_airspeed_cmd_mps = self.airspeed_mps;
        out.tanker_altitude_cmd_m = self.altitude_m;
        out.tanker_yaw_rate_cmd_radps = self.turn.yaw_rate_radps();
        out.yaw_rate_step_radps = self.turn.step_input_radps(t);
        let r = self.receiver.at(t);
        out.xi_ref_bt_m = r.pos_bt_m.into();
        out.xi_ref_vel_bt_mps = r.vel_bt_mps.into();
        self.turn.advance(k, self.dt_s);
        out.turn_lags_radps = self.turn.state().lags;
        Ok(())
    }

    fn restore(&mut self, last: &Reference) -> Result<(), StepError> {
        self.turn = TurnCommand::resume(
            *self.turn.plan(),
            TurnState {
                lags: last.turn_lags_radps,
            },
        );
        Ok(())
    }
}
