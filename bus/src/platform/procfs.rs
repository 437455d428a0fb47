//! Processes by pid: whether one exists, and the fields of `/proc/<pid>/stat` the bus reads
//! (state, parent, CPU time), parsed in one place.

/// Whether process `pid` exists (a zombie counts; the launcher reaps its children at once).
#[must_use]
pub fn pid_alive(pid: u64) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    // SAFETY: signal 0 only checks that the pid exists.
    pid > 0 && unsafe { libc::kill(pid, 0) } == 0
}

/// The fields of `/proc/<pid>/stat` the bus uses (proc(5)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ProcStat {
    /// Field 3, the state: `R` running, `S` sleeping, `T` stopped, `t` traced, `Z` zombie...
    pub state: char,
    /// Field 4, the parent's pid.
    pub ppid: u32,
    /// Fields 14 and 15, user and system CPU time, in clock ticks.
    pub cpu_ticks: u64,
}

impl ProcStat {
    /// The stat of process `pid`, or `None` if it is gone (or the line is not proc(5)'s).
    #[must_use]
    pub fn of(pid: u64) -> Option<Self> {
        Self::parse(&std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?)
    }

    /// Parses a stat line. The command name (field 2, in parentheses) may hold spaces and
    /// parentheses, so the fields are counted from the last `)`.
    #[must_use]
    pub fn parse(line: &str) -> Option<Self> {
        let (_, rest) = line.rsplit_once(") ")?;
        let f: Vec<&str> = rest.split_whitespace().collect();
        let ticks = |i: usize| f.get(i)?.parse::<u64>().ok();
        Some(Self {
            state: f.first()?.chars().next()?,
            ppid: f.get(1)?.parse().ok()?,
            cpu_ticks: ticks(11)? + ticks(12)?,
        })
    }

    /// Whether the process is stopped (SIGSTOP) or traced (a debugger).
    #[must_use]
    pub fn stopped(&self) -> bool {
        matches!(self.state, 'T' | 't')
    }

    /// CPU time so far, s.
    #[must_use]
    pub fn cpu_s(&self) -> f64 {
        // SAFETY: sysconf has no preconditions.
        let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) } as f64;
        self.cpu_ticks as f64 / hz
    }
}

/// True if process `pid` is stopped (SIGSTOP, a debugger).
#[must_use]
pub fn pid_stopped(pid: u32) -> bool {
    ProcStat::of(u64::from(pid)).is_some_and(|s| s.stopped())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_command_name_with_spaces_and_parentheses_is_skipped() {
        let line = "4242 (a (b) c) T 17 4242 17 0 -1 4194560 100 0 0 0 30 12 0 0 20 0 1 0";
        let s = ProcStat::parse(line).unwrap();
        assert_eq!((s.state, s.ppid, s.cpu_ticks), ('T', 17, 42));
        assert!(s.stopped());
    }

    #[test]
    fn this_process_is_running_and_its_parent_is_read() {
        let s = ProcStat::of(u64::from(std::process::id())).expect("our own stat");
        assert!(!s.stopped(), "{s:?}");
        // SAFETY: getppid has no preconditions.
        assert_eq!(i64::from(s.ppid), i64::from(unsafe { libc::getppid() }));
    }

    #[test]
    fn a_truncated_line_is_refused() {
        assert_eq!(ProcStat::parse("1 (init) S 0"), None);
        assert_eq!(ProcStat::parse("no parentheses"), None);
    }
}
