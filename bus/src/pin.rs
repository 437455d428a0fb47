//! CPU pinning of a process (`[run] pinning`).

/// A process could not be pinned.
#[derive(Debug, thiserror::Error)]
#[error("cannot pin to CPU {cpu}: {source}")]
pub struct PinError {
    /// The CPU asked for.
    pub cpu: usize,
    /// The OS error.
    pub source: std::io::Error,
}

/// Pins the calling process to one CPU.
pub fn pin_to_cpu(cpu: usize) -> Result<(), PinError> {
    // SAFETY: a zeroed cpu_set_t is valid; CPU_SET writes inside it; sched_setaffinity reads it.
    unsafe {
        let mut set: libc::cpu_set_t = core::mem::zeroed();
        libc::CPU_SET(cpu, &mut set);
        if libc::sched_setaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(PinError {
                cpu,
                source: std::io::Error::last_os_error(),
            });
        }
    }
    Ok(())
}
