//! Control samples between the scheduler and the participants (not recorded), and sending
//! them.
//!
//! Service names ([`crate::base::names::Namespace`]): the scheduler publishes [`Tick`] on
//! `<ns>/tick/<role>`; the process bound to the role answers with [`Ack`] on `<ns>/ack/<role>`.

use iceoryx2::port::publisher::Publisher;
use iceoryx2::prelude::*;

crate::topic! {
    /// Scheduler to participant: run `phase` of step `step`.
    pub struct Tick = "lockstep::Tick/v1/ab2b05d1d9e9a61d" {
        /// Phase: 0 hello, 1 init, 2 step, 3 stop (end of run), 4 abort (fault elsewhere).
        phase: u32 = "1",
        /// Epoch of the role binding this tick is for (a swap increments it).
        epoch: u32 = "1",
    }
}

crate::topic! {
    /// Participant to scheduler: `phase` of step `step` is done (or failed, with a message).
    pub struct Ack = "lockstep::Ack/v1/b957d3fe447efc7b" {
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

/// A control message could not be sent.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("sending {what} failed: {detail}")]
pub struct SendError {
    /// `a tick` or `an ack`.
    pub what: &'static str,
    /// iceoryx2's error.
    pub detail: String,
}

/// Publishes a tick.
pub fn send_tick<S: Service>(
    publisher: &Publisher<S, Tick, ()>,
    step: u64,
    phase: u32,
    epoch: u32,
) -> Result<(), SendError> {
    publisher
        .send_copy(Tick { step, phase, epoch })
        .map(|_| ())
        .map_err(|e| SendError {
            what: "a tick",
            detail: format!("{e:?}"),
        })
}

/// Publishes an ack, written in place in the loaned sample.
pub fn send_ack<S: Service>(
    publisher: &Publisher<S, Ack, ()>,
    step: u64,
    phase: u32,
    status: u32,
    epoch: u32,
    message: &str,
) -> Result<(), SendError> {
    let err = |e: &dyn core::fmt::Debug| SendError {
        what: "an ack",
        detail: format!("{e:?}"),
    };
    let sample = publisher.loan_uninit().map_err(|e| err(&e))?;
    let mut sample = sample.write_payload(Ack::default());
    let ack = sample.payload_mut();
    ack.step = step;
    ack.phase = phase;
    ack.status = status;
    ack.epoch = epoch;
    ack.pid = u64::from(std::process::id());
    write_text(&mut ack.message, message);
    sample.send().map(|_| ()).map_err(|e| err(&e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::topic::{check_type_name, Topic};

    #[test]
    fn control_type_names_carry_their_layout_hashes_and_text_round_trips() {
        check_type_name::<Tick>().unwrap();
        check_type_name::<Ack>().unwrap();
        let mut ack = Ack::default();
        write_text(&mut ack.message, "w topic type\né");
        assert_eq!(read_text(&ack.message), "w topic type\né");
        let long = "x".repeat(2000);
        write_text(&mut ack.message, &long);
        assert_eq!(read_text(&ack.message).len(), ack.message.len());
        assert_eq!(Tick::struct_name(), "Tick");
    }
}
