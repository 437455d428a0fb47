//! Control samples between the scheduler and the participants (not recorded).
//!
//! Service names: the scheduler publishes [`Tick`] on `refuel/tick/<role>`; the participant
//! bound to the role answers with [`Ack`] on `refuel/ack/<role>`.

crate::topic! {
    /// Scheduler to participant: run `phase` of step `step`.
    pub struct Tick = "refuel::Tick/v1/3afa0f9403351b09" {
        /// Phase: 0 hello, 1 init, 2 step, 3 stop (end of run), 4 abort (fault elsewhere).
        phase: u32 = "1",
        /// Epoch of the role binding this tick is for (a swap increments it).
        epoch: u32 = "1",
    }
}

crate::topic! {
    /// Participant to scheduler: `phase` of step `step` is done (or failed, with a message).
    pub struct Ack = "refuel::Ack/v1/9415987673cefd27" {
        /// Phase acknowledged (as in [`Tick::phase`]).
        phase: u32 = "1",
        /// 0 ok, 1 fault (the message says why).
        status: u32 = "1",
        /// Epoch of the role binding the answering process serves (see [`Tick::epoch`]).
        epoch: u32 = "1",
        /// Process id of the participant.
        pid: u64 = "1",
        /// UTF-8 text, NUL-padded: the fault message, or in the hello the port list
        /// `w <topic> <type name>` / `r <topic> <type name>`, one per line.
        message: [u8; 1024] = "1",
    }
}

/// Tick and ack phases.
pub mod phase {
    /// Participant announces itself and its ports.
    pub const HELLO: u32 = 0;
    /// Publish initial states stamped 0.
    pub const INIT: u32 = 1;
    /// Run one step.
    pub const STEP: u32 = 2;
    /// End of run: flush and exit.
    pub const STOP: u32 = 3;
    /// The run failed elsewhere: flush and exit.
    pub const ABORT: u32 = 4;
}

/// [`Tick::epoch`] of a stop or abort meant for every process on the role's tick topic.
pub const ALL_EPOCHS: u32 = u32::MAX;

/// Ack status values.
pub mod status {
    /// Phase done.
    pub const OK: u32 = 0;
    /// Phase failed; the message names why.
    pub const FAULT: u32 = 1;
}

/// Tick service name of a role.
#[must_use]
pub fn tick_service(role: &str) -> String {
    format!("refuel/tick/{role}")
}

/// Ack service name of a role.
#[must_use]
pub fn ack_service(role: &str) -> String {
    format!("refuel/ack/{role}")
}

/// Event service on which the participant of a role is woken (block and hybrid waits).
#[must_use]
pub fn wake_service(role: &str) -> String {
    format!("refuel/wake/{role}")
}

/// Event service on which the scheduler is woken.
pub const SCHEDULER_WAKE_SERVICE: &str = "refuel/wake/scheduler";

/// Writes `text` into a NUL-padded byte field (truncated at a char boundary if too long).
pub fn write_text(field: &mut [u8], text: &str) {
    let mut n = text.len().min(field.len());
    while !text.is_char_boundary(n) {
        n -= 1;
    }
    field[..n].copy_from_slice(&text.as_bytes()[..n]);
    field[n..].fill(0);
}

/// Reads the text of a NUL-padded byte field.
#[must_use]
pub fn read_text(field: &[u8]) -> &str {
    let end = field.iter().position(|b| *b == 0).unwrap_or(field.len());
    core::str::from_utf8(&field[..end]).unwrap_or("<invalid UTF-8>")
}
