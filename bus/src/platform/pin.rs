//! CPU pinning (`[run] pinning`, the benchmarks' `--core`): of the calling thread, or of
//! another process by pid.

/// A thread or process could not be pinned.
#[derive(Debug, thiserror::Error)]
#[error("cannot pin to CPU {cpu}: {source}")]
pub struct PinError {
    /// The CPU asked for.
    pub cpu: usize,
    /// The OS error.
    pub source: std::io::Error,
}

impl From<PinError> for std::io::Error {
    fn from(e: PinError) -> Self {
        Self::new(e.source.kind(), e.to_string())
    }
}

/// Pins the calling thread (in a single-threaded process, the process) to one CPU.
pub fn pin_to_cpu(cpu: usize) -> Result<(), PinError> {
    pin_pid_to_cpu(0, cpu)
}

/// Pins process `pid` (0: the calling thread) to one CPU.
pub fn pin_pid_to_cpu(pid: u32, cpu: usize) -> Result<(), PinError> {
    let max = 8 * core::mem::size_of::<libc::cpu_set_t>();
    if cpu >= max {
        return Err(PinError {
            cpu,
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("out of range (a cpu_set_t holds CPUs 0..{max})"),
            ),
        });
    }
    // SAFETY: a zeroed cpu_set_t is the empty set; CPU_SET writes inside it (checked above);
    // sched_setaffinity reads it.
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

/// The CPU the calling thread runs on now (`sched_getcpu`).
#[must_use]
pub fn current_cpu() -> Option<usize> {
    // SAFETY: sched_getcpu has no preconditions.
    let cpu = unsafe { libc::sched_getcpu() };
    usize::try_from(cpu).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pinned_thread_runs_on_its_cpu() {
        std::thread::spawn(|| {
            pin_to_cpu(0).expect("CPU 0 exists");
            assert_eq!(current_cpu(), Some(0));
        })
        .join()
        .unwrap();
    }

    #[test]
    fn an_out_of_range_cpu_is_refused_with_its_number() {
        let err = pin_to_cpu(1 << 20).unwrap_err();
        assert!(err.to_string().contains("CPU 1048576"), "{err}");
        assert!(err.to_string().contains("out of range"), "{err}");
    }
}
