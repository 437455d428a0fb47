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
    pin_pid_to_cpu(0, cpu)
}

/// Pins process `pid` (0: the calling one) to one CPU.
pub fn pin_pid_to_cpu(pid: u32, cpu: usize) -> Result<(), PinError> {
    // SAFETY: a zeroed cpu_set_t is valid; CPU_SET writes inside it; sched_setaffinity reads it.
    unsafe {
        let mut set: libc::cpu_set_t = core::mem::zeroed();
        libc::CPU_SET(cpu, &mut set);
        let pid = pid as libc::pid_t;
        if libc::sched_setaffinity(pid, core::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(PinError {
                cpu,
                source: std::io::Error::last_os_error(),
            });
        }
    }
    Ok(())
}
