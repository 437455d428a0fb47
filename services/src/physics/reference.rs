//! `paper-reference`: the tanker's commands (airspeed, altitude, the turn case's yaw-rate
//! command, paper Sec. VI) and the receiver's reference trajectory in B_T (Sec. V).

use super::{build_error, check_range};
use lockstep::{BuildContext, BuildError, Participant, StepError};
use refuel_receiver::reference::{Reference as ReceiverReference, ReferenceParams};
use refuel_schema::physics::Reference;
use refuel_tanker::turn::{TankerCase, TurnCommand, TurnState};
use serde::Deserialize;

/// `[roles.reference.params]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceServiceParams {
    /// Tanker turn case 1, 2 or 3 (paper Sec. VI).
    pub tanker_case: u8,
    /// Time the turn step switches on, s.
    pub turn_on_s: f64,
    /// Commanded tanker airspeed, m/s (paper: 200).
    pub airspeed_mps: f64,
    /// Commanded tanker altitude, m (paper: 7010).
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
        check_range(ctx, "airspeed_mps", p.airspeed_mps, 150.0, 250.0)?;
        check_range(ctx, "altitude_m", p.altitude_m, 0.0, 11_000.0)?;
        check_range(ctx, "turn_on_s", p.turn_on_s, 0.0, 1.0e6)?;
        let receiver = ReceiverReference::new(p.receiver.unwrap_or_default())
            .map_err(|e| build_error(ctx, format!("`receiver`: {e}")))?;
        Ok(Self {
            turn: TurnCommand::new(case, p.turn_on_s),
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
        self.turn = TurnCommand::from_state(
            self.turn.case(),
            self.turn.t_on_s(),
            TurnState {
                lags: last.turn_lags_radps,
            },
        );
        Ok(())
    }
}
