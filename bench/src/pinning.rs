//! CPU pinning of the calling thread.

use std::io;

/// Pins the calling thread to one CPU core with `sched_setaffinity`.
///
/// Errors when the core number is out of range for a `cpu_set_t` or the kernel refuses it
/// (e.g. the core is not in the process's cpuset).
pub fn pin_current_thread(core: usize) -> io::Result<()> {
    let max = 8 * std::mem::size_of::<libc::cpu_set_t>();
    if core >= max {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("core {core} is out of range (a cpu_set_t holds cores 0..{max})"),
        ));
    }
    // SAFETY: an all-zero cpu_set_t is the empty set; CPU_SET writes within its bounds
    // (checked above); pid 0 means the calling thread.
    let rc = unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_SET(core, &mut set);
        libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set)
    };
    if rc == 0 {
        Ok(())
    } else {
        let err = io::Error::last_os_error();
        Err(io::Error::new(
            err.kind(),
            format!("sched_setaffinity to core {core} failed: {err}"),
        ))
    }
}

/// The core the calling thread runs on now (`sched_getcpu`).
#[must_use]
pub fn current_core() -> Option<usize> {
    // SAFETY: sched_getcpu has no preconditions.
    let cpu = unsafe { libc::sched_getcpu() };
    usize::try_from(cpu).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pinned_thread_runs_on_its_core() {
        std::thread::spawn(|| {
            pin_current_thread(0).expect("core 0 exists");
            assert_eq!(current_core(), Some(0));
        })
        .join()
        .unwrap();
    }

    #[test]
    fn out_of_range_core_is_refused_with_its_number() {
        let err = pin_current_thread(1 << 20).unwrap_err();
        assert!(err.to_string().contains("core 1048576"), "{err}");
    }
}
