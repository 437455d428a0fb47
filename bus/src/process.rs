//! Processes by pid.

/// Whether process `pid` exists (a zombie counts; the launcher reaps its children at once).
#[must_use]
pub fn pid_alive(pid: u64) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    // SAFETY: signal 0 only checks that the pid exists.
    pid > 0 && unsafe { libc::kill(pid, 0) } == 0
}
