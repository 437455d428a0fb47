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

/// True if process `pid` is stopped (SIGSTOP, a debugger), from `/proc/<pid>/stat`.
#[must_use]
pub fn pid_stopped(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .ok()
        .and_then(|s| s.rsplit_once(") ").map(|(_, rest)| rest.chars().next()))
        .flatten()
        .is_some_and(|c| matches!(c, 'T' | 't'))
}
