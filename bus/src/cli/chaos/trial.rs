//! One chaos trial: the run started as a user starts it (`<exe> run ... --on-crash restart`,
//! its own run directory and, through the launcher, its own iceoryx2 prefix), the fault
//! delivered by pid to processes of that run only when its phase comes, the run's end
//! awaited, its record compared with the undisturbed reference.

use super::compare::compare_records;
use super::plan::{Fault, Phase, Target, TrialPlan};
use crate::base::progress::Progress;
use crate::scheduler::events::unix_ns;
use crate::scheduler::{pid_alive, read_events, EventKind, RoleEvent};
use std::ffi::OsString;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// How the trials' runs are started.
#[derive(Debug, Clone)]
pub struct RunCommand {
    /// The application's binary (this one).
    pub exe: PathBuf,
    /// Scenario file, absolute.
    pub scenario: PathBuf,
    /// More arguments of `run` (`--t-end`, the user's `--run-arg`s).
    pub extra: Vec<OsString>,
}

impl RunCommand {
    /// `<exe> run --scenario F --out OUT --on-crash restart [--pace P] <extra>`, its output
    /// into `<log>.out` and `<log>.err`.
    pub fn spawn(&self, out: &Path, pace: Option<f64>, log: &Path) -> std::io::Result<Child> {
        let mut cmd = Command::new(&self.exe);
        cmd.arg("run")
            .arg("--scenario")
            .arg(&self.scenario)
            .arg("--out")
            .arg(out)
            .args(["--on-crash", "restart"]);
        if let Some(p) = pace {
            cmd.arg("--pace").arg(p.to_string());
        }
        cmd.args(&self.extra)
            .stdin(Stdio::null())
            .stdout(File::create(log.with_extension("out"))?)
            .stderr(File::create(log.with_extension("err"))?)
            .spawn()
    }
}

/// What a run's launcher said when it failed: its last `error:` line (with the scheduler's
/// own error when that line points at "the scheduler's report above"), else how it ended.
#[must_use]
pub fn failure_reason(status: Option<ExitStatus>, stderr: &Path) -> String {
    let text = std::fs::read_to_string(stderr).unwrap_or_default();
    let errors: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_once(": error: ").map(|(_, e)| e.trim()))
        .collect();
    let Some(last) = errors.last() else {
        return match status {
            Some(s) => format!("the launcher {s}"),
            None => "the launcher did not end".to_string(),
        };
    };
    let scheduler = errors.iter().find(|e| e.starts_with("scheduler: "));
    match scheduler {
        Some(first) if last.contains("report above") => format!("{last}: {first}"),
        _ => (*last).to_string(),
    }
}

/// One fault as delivered.
#[derive(Debug, Clone)]
pub struct Delivery {
    /// The role and the fault.
    pub target: Target,
    /// The process signalled (None: no live process of the run served the role).
    pub pid: Option<u32>,
    /// The run's step when the fault was delivered (its progress file; None: before the
    /// first step).
    pub step: Option<u64>,
    /// Fault to the run noticing it (the role event's `seen_unix_ns`), ms.
    pub detection_ms: Option<f64>,
    /// Fault to the replacement bound, steps going on (`bound_unix_ns`), ms.
    pub recovery_ms: Option<f64>,
    /// Why the fault was not delivered, if it was not.
    pub missed: Option<String>,
    /// Wall clock at the signal, ns since the Unix epoch.
    pub fault_unix_ns: Option<u128>,
}

/// How a trial ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// The run completed and its record is byte-identical to the reference.
    Identical,
    /// The run completed with a record that differs (the first difference).
    Differs(String),
    /// The run failed (the launcher's reason) or left files behind.
    Failed(String),
    /// A drawn fault was not delivered, or no role event answered it: the trial proves
    /// nothing about that fault, whatever its record (the first such fault).
    Undelivered(String),
}

impl Outcome {
    /// True unless identical.
    #[must_use]
    pub fn is_failure(&self) -> bool {
        *self != Self::Identical
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Identical => f.write_str("identical"),
            Self::Differs(d) => write!(f, "differs: {d}"),
            Self::Failed(r) => write!(f, "run failed: {r}"),
            Self::Undelivered(w) => write!(f, "fault not delivered: {w}"),
        }
    }
}

/// A finished trial.
#[derive(Debug, Clone)]
pub struct TrialResult {
    /// What was planned.
    pub plan: TrialPlan,
    /// The faults delivered.
    pub deliveries: Vec<Delivery>,
    /// The swap or shadow request's answer (swap and shadow phases).
    pub swap: Option<String>,
    /// How it ended.
    pub outcome: Outcome,
    /// Why earlier draws of this trial were re-drawn (their fault not delivered), in order.
    pub redrawn: Vec<String>,
}

/// Where a trial runs and against what it is compared.
#[derive(Debug, Clone)]
pub struct TrialSetup<'a> {
    /// How runs start.
    pub run: &'a RunCommand,
    /// The trial's pace (virtual s per wall s): faults land at the steps planned.
    pub pace: f64,
    /// The longest a trial's run may take.
    pub timeout: Duration,
    /// The reference's `record/`.
    pub reference: &'a Path,
}

/// Runs trial `plan` in `dir` (created; left for the caller to keep or remove).
pub fn run_trial(setup: &TrialSetup<'_>, plan: &TrialPlan, dir: &Path) -> TrialResult {
    let mut result = TrialResult {
        plan: plan.clone(),
        deliveries: Vec::new(),
        swap: None,
        outcome: Outcome::Identical,
        redrawn: Vec::new(),
    };
    if let Err(e) = std::fs::create_dir_all(dir) {
        result.outcome = Outcome::Failed(format!("creating {}: {e}", dir.display()));
        return result;
    }
    let out = dir.join("run");
    let log = dir.join("launcher");
    let mut launcher = match setup.run.spawn(&out, Some(setup.pace), &log) {
        Ok(c) => c,
        Err(e) => {
            result.outcome = Outcome::Failed(format!("spawning the run: {e}"));
            return result;
        }
    };
    let deadline = Instant::now() + setup.timeout;
    let mut live = LiveRun {
        launcher: &mut launcher,
        out: &out,
        deadline,
    };
    let mut swap_child = None;
    match live.until_phase(plan, setup.run, dir, &mut swap_child) {
        Ok(()) => {
            for target in &plan.targets {
                result.deliveries.push(live.deliver(target));
            }
        }
        Err(why) => {
            for target in &plan.targets {
                result.deliveries.push(Delivery {
                    target: target.clone(),
                    pid: None,
                    step: None,
                    detection_ms: None,
                    recovery_ms: None,
                    missed: Some(why.clone()),
                    fault_unix_ns: None,
                });
            }
        }
    }
    let status = live.wait_end();
    if let Some(mut c) = swap_child {
        result.swap = Some(finish_swap(&mut c, &dir.join("swap.err")));
    }
    kill_stopped_leftovers(&result.deliveries, &out);
    times_from_events(&out, &mut result.deliveries);
    result.outcome = match status {
        Err(timed_out) => Outcome::Failed(timed_out),
        Ok(Some(s)) if s.success() => match compare_records(&out.join("record"), setup.reference) {
            Ok(d) if d.is_empty() => Outcome::Identical,
            Ok(d) => Outcome::Differs(
                d.iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join("; "),
            ),
            Err(e) => Outcome::Failed(format!("cannot compare the record: {e}")),
        },
        Ok(other) => Outcome::Failed(failure_reason(other, &log.with_extension("err"))),
    };
    if let Some(left) = shm_leftovers(&out) {
        result.outcome = Outcome::Failed(match &result.outcome {
            Outcome::Identical => left,
            Outcome::Differs(d) => format!("the record differs ({d}); {left}"),
            Outcome::Failed(r) | Outcome::Undelivered(r) => format!("{r}; {left}"),
        });
    }
    if result.outcome == Outcome::Identical {
        if let Some(why) = result.deliveries.iter().find_map(unanswered) {
            result.outcome = Outcome::Undelivered(why);
        }
    }
    result
}

/// Why `d` does not count as a fault the run survived: not delivered (no pid), or delivered
/// with no role event answering it (no detection time). None: delivered and answered.
fn unanswered(d: &Delivery) -> Option<String> {
    let what = format!("{}: {}", d.target.role, d.target.fault);
    match (d.pid, d.detection_ms, &d.missed) {
        (Some(_), Some(_), _) => None,
        (Some(pid), None, _) => Some(format!("{what} to pid {pid}: no role event answered it")),
        (None, _, Some(why)) => Some(format!("{what}: {why}")),
        (None, _, None) => Some(format!("{what}: no pid")),
    }
}

/// A trial's run while it goes.
struct LiveRun<'a> {
    launcher: &'a mut Child,
    out: &'a Path,
    deadline: Instant,
}

impl LiveRun<'_> {
    /// Polls `ready` every millisecond until it gives a value; None if the run ended or
    /// the trial's time is up first.
    fn until<T>(&mut self, mut ready: impl FnMut(&Path) -> Option<T>) -> Option<T> {
        loop {
            if let Some(v) = ready(self.out) {
                return Some(v);
            }
            if !matches!(self.launcher.try_wait(), Ok(None)) || Instant::now() > self.deadline {
                return None;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// Waits for the plan's moment (issuing the swap or shadow request on the way); why not,
    /// if it never came (the run ended first, the request was refused).
    fn until_phase(
        &mut self,
        plan: &TrialPlan,
        run: &RunCommand,
        dir: &Path,
        swap_child: &mut Option<Child>,
    ) -> Result<(), String> {
        const ENDED: &str = "the run ended (or the trial's time ran out) before the phase";
        let roles: Vec<&str> = plan.targets.iter().map(|t| t.role.as_str()).collect();
        self.until(|out| {
            roles
                .iter()
                .all(|r| current_pid(out, r).is_some())
                .then_some(())
        })
        .ok_or(ENDED)?;
        let at_step = |out: &Path| Progress::read(out).filter(|p| p.step >= plan.at_step);
        let (Phase::Swap | Phase::Shadow, Some(role)) = (plan.phase, &plan.swap_role) else {
            if plan.phase == Phase::Start {
                std::thread::sleep(Duration::from_millis(plan.delay_ms));
                return Ok(());
            }
            return self.until(at_step).map(|_| ()).ok_or_else(|| ENDED.into());
        };
        self.until(at_step).ok_or(ENDED)?;
        let shadow = plan.phase == Phase::Shadow;
        let mut cmd = Command::new(&run.exe);
        cmd.arg("swap").arg(role).arg("--run").arg(self.out);
        if shadow {
            cmd.arg("--shadow");
        }
        let child = File::create(dir.join("swap.err"))
            .and_then(|err| {
                cmd.stdin(Stdio::null())
                    .stdout(Stdio::piped())
                    .stderr(err)
                    .spawn()
            })
            .map_err(|e| format!("spawning `swap {role}`: {e}"))?;
        let child = swap_child.insert(child);
        // Some(true): the swap's candidate is spawned, or the shadow runs; Some(false): the
        // request ended without either.
        let under_way = self
            .until(|out| {
                let ready = if shadow {
                    read_events(out)
                        .iter()
                        .any(|e| e.kind == EventKind::Shadow && &e.role == role)
                } else {
                    candidate_spawned(out)
                };
                match (ready, child.try_wait()) {
                    (true, _) => Some(true),
                    (false, Ok(Some(_))) => Some(false),
                    _ => None,
                }
            })
            .ok_or(ENDED)?;
        if under_way {
            Ok(())
        } else {
            Err(format!(
                "the {} request ended without one",
                if shadow { "shadow" } else { "swap" }
            ))
        }
    }

    /// Signals the process serving `target.role` now, if it is a child of this run's
    /// launcher.
    fn deliver(&mut self, target: &Target) -> Delivery {
        let mut d = Delivery {
            target: target.clone(),
            pid: None,
            step: Progress::read(self.out).map(|p| p.step),
            detection_ms: None,
            recovery_ms: None,
            missed: None,
            fault_unix_ns: None,
        };
        let launcher = self.launcher.id();
        match current_pid(self.out, &target.role) {
            Some(pid) if parent_of(pid) == Some(launcher) => {
                let at = unix_ns();
                // SAFETY: signalling a child of the launcher this trial started (checked
                // just above by its parent pid), i.e. a process of this run.
                if unsafe { libc::kill(pid as libc::pid_t, target.fault.signal()) } == 0 {
                    d.pid = Some(pid);
                    d.fault_unix_ns = Some(at);
                } else {
                    d.missed = Some(format!("pid {pid}: {}", std::io::Error::last_os_error()));
                }
            }
            Some(pid) => d.missed = Some(format!("pid {pid} is no process of this run (any more)")),
            None => d.missed = Some(format!("no pid of `{}` in the run", target.role)),
        }
        d
    }

    /// Waits for the launcher to end; at the trial's deadline it is asked to stop (SIGTERM),
    /// then killed: `Err` says so.
    fn wait_end(&mut self) -> Result<Option<ExitStatus>, String> {
        loop {
            match self.launcher.try_wait() {
                Ok(Some(s)) => return Ok(Some(s)),
                Err(_) => return Ok(None),
                Ok(None) if Instant::now() > self.deadline => break,
                Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            }
        }
        // SAFETY: our own unreaped child.
        unsafe { libc::kill(self.launcher.id() as libc::pid_t, libc::SIGTERM) };
        let end = Instant::now() + Duration::from_secs(10);
        while matches!(self.launcher.try_wait(), Ok(None)) && Instant::now() < end {
            std::thread::sleep(Duration::from_millis(10));
        }
        let stopped = match self.launcher.try_wait() {
            Ok(Some(_)) => "stopped by SIGTERM",
            _ => "killed",
        };
        let _ = self.launcher.kill();
        let _ = self.launcher.wait();
        Err(format!(
            "the run did not end within the trial's time ({stopped})"
        ))
    }
}

/// The pid of the process serving `role` now: the last process an event bound to it, else
/// the one the launcher started (manifest).
#[must_use]
pub fn current_pid(out: &Path, role: &str) -> Option<u32> {
    if let Some(e) = read_events(out)
        .iter()
        .rev()
        .find(|e| e.role == role && e.kind.binds())
    {
        return u32::try_from(e.new_pid).ok();
    }
    let text = std::fs::read_to_string(out.join("manifest.json")).ok()?;
    let m: serde_json::Value = serde_json::from_str(&text).ok()?;
    m["pids"][role].as_u64().and_then(|p| u32::try_from(p).ok())
}

/// The parent pid of `pid` (`/proc/<pid>/stat`).
fn parent_of(pid: u32) -> Option<u32> {
    crate::platform::procfs::ProcStat::of(u64::from(pid)).map(|s| s.ppid)
}

/// Whether the launcher has answered the swap request (spawned its candidate).
fn candidate_spawned(out: &Path) -> bool {
    std::fs::read_dir(crate::launcher::supervisor::requests_dir(out)).is_ok_and(|d| {
        d.flatten()
            .any(|e| e.file_name().to_string_lossy().ends_with(".spawned.json"))
    })
}

/// The swap command's verdict (its last stdout line, else its last stderr line, without the
/// `<namespace> swap: ` or `<namespace>: error: ` prefix), after it ends (it is killed if it has not 10 s after the
/// run).
fn finish_swap(child: &mut Child, stderr: &Path) -> String {
    let end = Instant::now() + Duration::from_secs(10);
    while matches!(child.try_wait(), Ok(None)) && Instant::now() < end {
        std::thread::sleep(Duration::from_millis(10));
    }
    let _ = child.kill();
    let mut said = String::new();
    if let Some(mut o) = child.stdout.take() {
        let _ = std::io::Read::read_to_string(&mut o, &mut said);
    }
    let _ = child.wait();
    let err = std::fs::read_to_string(stderr).unwrap_or_default();
    let last = |t: &str| {
        t.lines().rfind(|l| !l.trim().is_empty()).map(|l| {
            [" swap: ", ": error: "]
                .iter()
                .find_map(|sep| l.split_once(sep).map(|(_, v)| v))
                .unwrap_or(l)
                .trim()
                .to_string()
        })
    };
    last(&said)
        .or_else(|| last(&err))
        .unwrap_or_else(|| "no answer".into())
}

/// A stopped target the run did not end is killed once the run is over (its command line
/// names the run directory, so it is still the process stopped here).
fn kill_stopped_leftovers(deliveries: &[Delivery], out: &Path) {
    let dir = out.to_string_lossy().into_owned();
    for d in deliveries.iter().filter(|d| d.target.fault == Fault::Stop) {
        let Some(pid) = d.pid else { continue };
        let ours = std::fs::read(format!("/proc/{pid}/cmdline"))
            .is_ok_and(|c| String::from_utf8_lossy(&c).contains(dir.as_str()));
        if ours && pid_alive(u64::from(pid)) {
            // SAFETY: the process stopped by this trial, identified by its command line.
            unsafe { libc::kill(pid as libc::pid_t, libc::SIGKILL) };
        }
    }
}

/// Detection and recovery times of each delivered fault from the run's role events: the
/// event that replaced the faulted pid (its `seen_unix_ns` and `bound_unix_ns`), or, for a
/// process that never answered its hello (the scheduler knows no pid of it), the restart of
/// its role at the hello.
fn times_from_events(out: &Path, deliveries: &mut [Delivery]) {
    let events = read_events(out);
    for d in deliveries.iter_mut() {
        let (Some(pid), Some(at)) = (d.pid, d.fault_unix_ns) else {
            continue;
        };
        let replaced = |e: &&RoleEvent| {
            e.old_pid == u64::from(pid) && (e.kind.binds() || e.kind == EventKind::ShadowEnded)
        };
        let at_hello = |e: &&RoleEvent| {
            e.old_pid == 0 && e.step == 0 && e.kind == EventKind::Restart && e.role == d.target.role
        };
        if let Some(e) = events
            .iter()
            .find(replaced)
            .or_else(|| events.iter().find(at_hello))
        {
            let ms = |t: u128| t.saturating_sub(at) as f64 / 1e6;
            d.detection_ms = Some(ms(e.seen_unix_ns));
            d.recovery_ms = Some(ms(e.bound_unix_ns));
        }
    }
}

/// Files the run left in `/dev/shm` (its prefix from the manifest), removed, as a failure.
fn shm_leftovers(out: &Path) -> Option<String> {
    let text = std::fs::read_to_string(out.join("manifest.json")).ok()?;
    let m: serde_json::Value = serde_json::from_str(&text).ok()?;
    let prefix = m["iceoryx2"]["prefix"].as_str().filter(|p| !p.is_empty())?;
    let left = crate::base::isolation::shm_files_with_prefix(prefix);
    if left.is_empty() {
        return None;
    }
    for f in &left {
        let _ = std::fs::remove_file(f);
    }
    Some(format!(
        "the run left {} files in /dev/shm ({prefix}*; removed)",
        left.len()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fault_counts_only_when_delivered_to_a_pid_and_answered_by_an_event() {
        let delivery = |pid, detection_ms, missed: Option<&str>| Delivery {
            target: Target {
                role: "plant".into(),
                fault: Fault::Stop,
            },
            pid,
            step: Some(3),
            detection_ms,
            recovery_ms: None,
            missed: missed.map(str::to_string),
            fault_unix_ns: pid.map(|_| 1),
        };
        assert_eq!(unanswered(&delivery(Some(7), Some(12.0), None)), None);
        assert_eq!(
            unanswered(&delivery(Some(7), None, None)).as_deref(),
            Some("plant: stop to pid 7: no role event answered it")
        );
        assert_eq!(
            unanswered(&delivery(None, None, Some("no pid of `plant` in the run"))).as_deref(),
            Some("plant: stop: no pid of `plant` in the run")
        );
        assert_eq!(
            Outcome::Undelivered("plant: stop: gone".into()).to_string(),
            "fault not delivered: plant: stop: gone"
        );
        assert!(Outcome::Undelivered(String::new()).is_failure());
    }

    #[test]
    fn a_failure_is_named_by_the_launchers_last_error_and_the_schedulers_own() {
        let dir =
            std::env::temp_dir().join(format!("lockstep-chaos-reason-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let err = dir.join("launcher.err");
        std::fs::write(
            &err,
            "app run: service `a` (pid 1) was killed; restarting it\napp: error: scheduler: cannot open topic `t`\napp: error: b: stopped by SIGTERM\napp: error: the run failed (see the scheduler's report above)\n",
        )
        .unwrap();
        assert_eq!(
            failure_reason(None, &err),
            "the run failed (see the scheduler's report above): scheduler: cannot open topic `t`"
        );
        std::fs::write(&err, "app: error: run held at step 3: `a` is dead\n").unwrap();
        assert_eq!(
            failure_reason(None, &err),
            "run held at step 3: `a` is dead"
        );
        std::fs::write(&err, "").unwrap();
        assert_eq!(failure_reason(None, &err), "the launcher did not end");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
