//! Faults: what stops a run, named by role, step and reason.

use core::fmt;

/// Why a participant or the scheduler stopped the run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FaultKind {
    /// A sample read at step k carried another stamp.
    #[error("refused a sample on topic `{topic}` stamped {got}, expected stamp {expected}")]
    WrongStamp {
        /// Topic name.
        topic: String,
        /// Stamp the reader expected (its step).
        expected: u64,
        /// Stamp the sample carried.
        got: u64,
    },
    /// A participant overwrote the stamp of the sample it publishes (the bus sets it).
    #[error("overwrote the stamp of its sample on topic `{topic}`: stamped {got}, expected stamp {expected}")]
    StampOverwritten {
        /// Topic name.
        topic: String,
        /// Stamp the bus set (the step, or the step + 1 for a plant).
        expected: u64,
        /// Stamp the sample carried after the participant wrote it.
        got: u64,
    },
    /// No sample was waiting on a topic that the schedule says is written before this read.
    #[error("no sample on topic `{topic}` for step {expected}")]
    MissingSample {
        /// Topic name.
        topic: String,
        /// Stamp the reader expected.
        expected: u64,
    },
    /// A published float is NaN or infinite.
    #[error("published a non-finite value {value} in field `{topic}.{field}`")]
    NonFinite {
        /// Topic name.
        topic: String,
        /// Field name, with `[i]` for an array element.
        field: String,
        /// The value printed (`NaN`, `inf`, `-inf`).
        value: String,
    },
    /// The participant's own step function failed.
    #[error("step failed: {0}")]
    Step(String),
    /// A transport operation failed.
    #[error("bus error: {0}")]
    Transport(String),
    /// The participant is gone.
    #[error("participant is dead ({0})")]
    Dead(String),
    /// The participant did not answer within the stage deadline.
    #[error("missed the stage deadline of {deadline_s} s")]
    Deadline {
        /// The deadline in seconds.
        deadline_s: f64,
    },
    /// The run was interrupted (SIGINT / SIGTERM).
    #[error("run interrupted by a signal")]
    Interrupted,
    /// A fault reported by a participant process, as text.
    #[error("{0}")]
    Reported(String),
    /// A replacement scheduler found that its predecessor died before step 0 was released:
    /// nothing is recorded yet, so the launcher begins the whole start again.
    #[error("the scheduler (pid {old_pid}) died before step 0 was released (hello or init in flight): nothing is recorded yet, so the start begins again")]
    DiedBeforeStart {
        /// Pid of the dead scheduler.
        old_pid: u64,
    },
}

/// A fault at a role and step.
#[derive(Debug, Clone, PartialEq)]
pub struct Fault {
    /// Role (e.g. `receiver-control`) or `scheduler`.
    pub role: String,
    /// Step k at which virtual time is held.
    pub step: u64,
    /// What went wrong.
    pub kind: FaultKind,
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "service `{}` at step {}: {}",
            self.role, self.step, self.kind
        )
    }
}

impl std::error::Error for Fault {}

impl Fault {
    /// A fault of `role` at `step`.
    #[must_use]
    pub fn new(role: &str, step: u64, kind: FaultKind) -> Self {
        Self {
            role: role.to_string(),
            step,
            kind,
        }
    }

    /// True if the run's start is to begin again (see [`FaultKind::DiedBeforeStart`]).
    #[must_use]
    pub fn starts_over(&self) -> bool {
        matches!(self.kind, FaultKind::DiedBeforeStart { .. })
    }
}
