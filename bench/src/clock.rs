//! A monotonic clock shared by all processes of the machine.

/// Nanoseconds of `CLOCK_MONOTONIC`.
///
/// The same clock in every process (unlike [`std::time::Instant`], whose value cannot be sent),
/// so a stamp written by one process and read by another gives a one-way latency.
#[must_use]
pub fn mono_now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    debug_assert_eq!(rc, 0, "clock_gettime(CLOCK_MONOTONIC) failed");
    // tv_sec and tv_nsec are non-negative for CLOCK_MONOTONIC.
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotonic_and_in_step_with_std_sleep() {
        let t0 = mono_now_ns();
        std::thread::sleep(std::time::Duration::from_millis(5));
        let t1 = mono_now_ns();
        assert!(t1 >= t0 + 5_000_000, "t1 - t0 = {} ns", t1 - t0);
    }
}
