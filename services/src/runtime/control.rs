//! Control ports shared by the scheduler and the participant loop: sending ticks and acks.

use iceoryx2::port::publisher::Publisher;
use iceoryx2::prelude::*;
use refuel_schema::control::{write_text, Ack, Tick};

/// Publishes a tick.
pub fn send_tick<S: Service>(
    publisher: &Publisher<S, Tick, ()>,
    step: u64,
    phase: u32,
    epoch: u32,
) -> Result<(), String> {
    publisher
        .send_copy(Tick { step, phase, epoch })
        .map(|_| ())
        .map_err(|e| format!("sending a tick failed: {e:?}"))
}

/// Publishes an ack, written in place in the loaned sample.
pub fn send_ack<S: Service>(
    publisher: &Publisher<S, Ack, ()>,
    step: u64,
    phase: u32,
    status: u32,
    epoch: u32,
    message: &str,
) -> Result<(), String> {
    let sample = publisher
        .loan_uninit()
        .map_err(|e| format!("loaning an ack failed: {e:?}"))?;
    let mut sample = sample.write_payload(Ack::default());
    let ack = sample.payload_mut();
    ack.step = step;
    ack.phase = phase;
    ack.status = status;
    ack.epoch = epoch;
    ack.pid = u64::from(std::process::id());
    write_text(&mut ack.message, message);
    sample
        .send()
        .map(|_| ())
        .map_err(|e| format!("sending an ack failed: {e:?}"))
}

/// Pins the calling process to one CPU.
pub fn pin_to_cpu(cpu: usize) -> Result<(), String> {
    // SAFETY: a zeroed cpu_set_t is valid; CPU_SET writes inside it; sched_setaffinity reads it.
    unsafe {
        let mut set: libc::cpu_set_t = core::mem::zeroed();
        libc::CPU_SET(cpu, &mut set);
        if libc::sched_setaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(format!(
                "cannot pin to CPU {cpu}: {}",
                std::io::Error::last_os_error()
            ));
        }
    }
    Ok(())
}
