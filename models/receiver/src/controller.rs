//! The receiver's gain-scheduled LQR + integral stationkeeping controller (paper Sec. V).
//!
//! u = u_trim(s) - Kx(s) (x - x_trim(s)) - Ki(s) int(xi - xi_ref) dt, where the position
//! part of x - x_trim is xi - xi_ref (the reference replaces the trim position), and the
//! schedule s = (commanded tanker speed, scheduling yaw rate). The scheduling yaw rate is,
//! as in the paper (Sec. VI), the turn step through 1/(tau s + 1) ([`ScheduleSignal::StepLag`]);
//! or the tanker's own commanded yaw rate, the step through the turn case's filter, used
//! directly ([`ScheduleSignal::TankerCommand`], not the paper's: the study of issue 17
//! compares the two). Held inputs of an allocation case have zero gain rows, so they stay
//! at u_trim(s). With the tanker-motion feedforward ([`crate::feedforward`]) the trim is
//! shifted by the measured tanker motion's departure from the scheduled steady turn.
//! Allocation-free; the state is plain data for handover.

use crate::actuators::Controls;
use crate::design::{Allocation, ReceiverLaw, N_OUTPUTS};
use crate::feedforward::{Disturbance, TankerFeedforward, WindChange};
use crate::plant::{StateVector, N_RIGID};
use nalgebra::{SVector, Vector3};
use refuel_models::control::filter::LagChain;
use std::sync::Arc;

/// What the tanker tells the receiver for scheduling (paper Sec. V).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ScheduleCommand {
    /// Commanded tanker airspeed, m/s.
    pub tanker_speed_mps: f64,
    /// Yaw-rate signal, rad/s: the step, before the 1/(10s+1) filter
    /// ([`ScheduleSignal::StepLag`]), or the tanker's commanded yaw rate
    /// ([`ScheduleSignal::TankerCommand`]).
    pub yaw_rate_radps: f64,
}

/// Which yaw rate the receiver schedules on (scenario key `schedule_signal`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ScheduleSignal {
    /// The paper's: the turn step through 1/(tau s + 1), tau = 10 s. It leads the tanker's
    /// own command (the step through the case's third- or fourth-order filter) by tens
    /// of seconds in a turn's entry and exit.
    #[default]
    StepLag,
    /// The tanker's commanded yaw rate (the rate the tanker's autopilot tracks), unfiltered.
    TankerCommand,
}

/// The controller's complete state (for the bus and for handover).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControllerState {
    /// Integrals of the x, y, z tracking errors, m s.
    pub error_integral_m_s: [f64; N_OUTPUTS],
    /// Output of the yaw-rate scheduling filter, rad/s.
    pub schedule_yaw_rate_radps: f64,
}

/// The scheduled controller of one allocation case.
#[derive(Debug, Clone, PartialEq)]
pub struct ReceiverController {
    law: ReceiverLaw,
    allocation: Allocation,
    integral: SVector<f64, N_OUTPUTS>,
    filter: LagChain<1>,
    signal: ScheduleSignal,
    feedforward: Option<Arc<TankerFeedforward>>,
    tanker: Option<(Disturbance, WindChange)>,
}

impl ReceiverController {
    /// A controller at rest (zero integrals, filter at `initial_yaw_rate_radps`).
    #[must_use]
    pub fn new(
        law: ReceiverLaw,
        allocation: Allocation,
        filter_tau_s: f64,
        initial_yaw_rate_radps: f64,
    ) -> Self {
        let mut filter = LagChain::new([filter_tau_s]);
        filter.state[0] = initial_yaw_rate_radps;
        Self {
            law,
            allocation,
            integral: SVector::zeros(),
            filter,
            signal: ScheduleSignal::StepLag,
            feedforward: None,
            tanker: None,
        }
    }

    /// The same controller adding the tanker-motion feedforward `ff` (`crate::feedforward`).
    #[must_use]
    pub fn with_feedforward(mut self, ff: Option<Arc<TankerFeedforward>>) -> Self {
        self.feedforward = ff;
        self
    }

    /// True if the tanker-motion feedforward is on.
    #[must_use]
    pub fn has_feedforward(&self) -> bool {
        self.feedforward.is_some()
    }

    /// The tanker's measured motion w and the wind change it causes at the receiver
    /// (`crate::wake_channel`) for the next command (`None`: not known, no feedforward
    /// term).
    pub fn observe_tanker(&mut self, w: Option<(Disturbance, WindChange)>) {
        self.tanker = w;
    }

    /// This controller (law, case, signal, feedforward, observed tanker) from the handed
    /// over state `s`.
    #[must_use]
    pub fn restored(&self, tau_s: f64, s: &ControllerState) -> Self {
        let mut c = Self::from_state(self.law.clone(), self.allocation, tau_s, s);
        c.signal = self.signal;
        c.feedforward = self.feedforward.clone();
        c.tanker = self.tanker;
        c
    }

    /// The same controller scheduling on `signal`.
    #[must_use]
    pub fn with_signal(mut self, signal: ScheduleSignal) -> Self {
        self.signal = signal;
        self
    }

    /// The scheduling signal.
    #[must_use]
    pub fn signal(&self) -> ScheduleSignal {
        self.signal
    }

    /// The yaw rate the law is scheduled at for `sched`: the lag's output, or the signal.
    #[must_use]
    pub fn schedule_yaw_rate(&self, sched: &ScheduleCommand) -> f64 {
        match self.signal {
            ScheduleSignal::StepLag => self.filter.output(),
            ScheduleSignal::TankerCommand => sched.yaw_rate_radps,
        }
    }

    /// Resume from a handed-over state.
    #[must_use]
    pub fn from_state(
        law: ReceiverLaw,
        allocation: Allocation,
        filter_tau_s: f64,
        s: &ControllerState,
    ) -> Self {
        let mut c = Self::new(law, allocation, filter_tau_s, s.schedule_yaw_rate_radps);
        c.integral = SVector::from(s.error_integral_m_s);
        c
    }

    /// The complete state.
    #[must_use]
    pub fn state(&self) -> ControllerState {
        ControllerState {
            error_integral_m_s: self.integral.into(),
            schedule_yaw_rate_radps: self.filter.output(),
        }
    }

    /// The allocation case.
    #[must_use]
    pub fn allocation(&self) -> Allocation {
        self.allocation
    }

    /// The scheduled law.
    #[must_use]
    pub fn law(&self) -> &ReceiverLaw {
        &self.law
    }

    /// The command for plant state `x` and reference position `xi_ref_bt_m`, at the
    /// current schedule (pure: the state does not change).
    #[must_use]
    pub fn command(
        &self,
        x: &StateVector,
        xi_ref_bt_m: &Vector3<f64>,
        sched: &ScheduleCommand,
    ) -> Controls {
        let s_yaw = self.schedule_yaw_rate(sched);
        let p = self.law.blend(sched.tanker_speed_mps, s_yaw);
        let mut dx: SVector<f64, N_RIGID> = x.fixed_rows::<N_RIGID>(0) - p.x_trim;
        let pos_err = x.fixed_rows::<3>(0) - xi_ref_bt_m;
        dx.fixed_rows_mut::<3>(0).copy_from(&pos_err);
        let mut u_trim = p.u_trim;
        if let (Some(ff), Some((w, d_wind))) = (&self.feedforward, &self.tanker) {
            let (du, dxs) = ff.shift(sched.tanker_speed_mps, s_yaw, w, d_wind);
            u_trim += du;
            // C Pi = 0: the position is regulated to the reference as before.
            let shifted =
                dx.fixed_rows::<{ N_RIGID - 3 }>(3) - dxs.fixed_rows::<{ N_RIGID - 3 }>(3);
            dx.fixed_rows_mut::<{ N_RIGID - 3 }>(3).copy_from(&shifted);
        }
        u_trim - p.kx * dx - p.ki * self.integral
    }

    /// Command, then advance the integrators and the scheduling filter by `dt`.
    pub fn step(
        &mut self,
        x: &StateVector,
        xi_ref_bt_m: &Vector3<f64>,
        sched: &ScheduleCommand,
        dt: f64,
    ) -> Controls {
        let u = self.command(x, xi_ref_bt_m, sched);
        self.integral += (x.fixed_rows::<3>(0) - xi_ref_bt_m) * dt;
        match self.signal {
            ScheduleSignal::StepLag => self.filter.step(sched.yaw_rate_radps, dt),
            // The published state is the rate last scheduled at.
            ScheduleSignal::TankerCommand => self.filter.state[0] = sched.yaw_rate_radps,
        }
        u
    }
}
