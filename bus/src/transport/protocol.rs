//! The numbers of the step protocol that more than one part of the bus relies on.

use std::time::Duration;

/// The scheduler wakes the recorder every this many completed steps.
pub const RECORDER_BATCH: u64 = 16;
/// Steps the recorder may lag behind the released one before the scheduler waits for it
/// (its subscribers buffer [`RECORDER_BUFFER`] samples per topic).
pub const RECORDER_LAG: u64 = 2 * RECORDER_BATCH;
/// Buffer of every participant's subscriber: lockstep holds at most two samples per topic
/// (the next-step state beside the current one); four leave margin, and a full buffer is a
/// stamp fault, never a silent overwrite.
pub const SUBSCRIBER_BUFFER: usize = 4;
/// Buffer of the recorder's subscribers: it lags at most [`RECORDER_LAG`] steps, plus the
/// next state and margin.
pub const RECORDER_BUFFER: usize = RECORDER_LAG as usize + 8;
/// Steps the participants release themselves between two scheduler boundaries, unless set
/// otherwise: a swap, a refusal or a shadow waits at most this many steps, or a check
/// period, for its boundary.
pub const FREE_RUN_WINDOW: u64 = 128;
/// Wall time a step window may span in a paced run: the clock is met at window boundaries,
/// so a window runs ahead of it by at most this much.
pub const PACED_WINDOW_WALL: Duration = Duration::from_millis(20);
/// Period at which a waiting process runs its housekeeping check (deadline, dead peers).
pub const CHECK_PERIOD: Duration = Duration::from_millis(20);

/// The step window of a run paced at `pace` virtual seconds per wall second with step
/// `dt_s`: as many steps as [`PACED_WINDOW_WALL`] of wall time holds, at least 1.
#[must_use]
pub fn paced_window(pace: f64, dt_s: f64) -> u64 {
    ((PACED_WINDOW_WALL.as_secs_f64() * pace / dt_s).floor() as u64).clamp(1, FREE_RUN_WINDOW)
}

/// Environment variable holding a foreign process's service arguments (a JSON array of
/// strings; see [`crate::ffi`]).
pub const ARGS_ENV: &str = "LOCKSTEP_ARGS";
/// Environment variable holding the path of the application's C ABI library.
pub const CDYLIB_ENV: &str = "LOCKSTEP_CDYLIB";
