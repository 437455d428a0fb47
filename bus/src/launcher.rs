//! The launcher behind `run`: validates the scenario, spawns the scheduler and one process
//! per role (the binary spawns itself), watches their pids, writes the manifest, and removes
//! every iceoryx2 file of the run at the end, also after a failure.

use crate::app::App;
use crate::in_process::InProcessRun;
use crate::isolation::BusIsolation;
use crate::progress::{ProgressView, StepProbe};
use crate::registry::{RECORDER, SCHEDULER};
use crate::scenario::{OnCrash, Overrides, Scenario};
use crate::supervisor::{Death, Supervisor};
use anyhow::{bail, Context};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// What `run` was asked to do.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Scenario file.
    pub scenario: PathBuf,
    /// Output directory (default `runs/<UTC timestamp>-<scenario name>/`).
    pub out: Option<PathBuf>,
    /// Overrides of the scenario's `[run]`.
    pub overrides: Overrides,
    /// Run every service in this process.
    pub in_process: bool,
    /// Pace: virtual seconds per wall second (None: as fast as possible).
    pub pace: Option<f64>,
    /// Leave only `record/run.mcap` (no CSV export after the run).
    pub no_csv: bool,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Output directory.
    pub out: PathBuf,
    /// Steps run.
    pub n_steps: u64,
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_interrupt(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// `YYYYmmddTHHMMSSZ` of now (UTC).
#[must_use]
pub fn utc_timestamp() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}T{:02}{:02}{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    Command::new("git")
        .args(args)
        .current_dir(dir)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

/// Revision of the application's source tree (`+dirty` with uncommitted changes), or of the
/// scenario's directory when that tree is not known or gone.
fn git_revision(source: Option<&Path>, scenario_dir: &Path) -> String {
    source
        .into_iter()
        .chain([scenario_dir])
        .find_map(|dir| {
            let rev = git(dir, &["rev-parse", "HEAD"])?;
            let dirty = git(dir, &["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            Some(if dirty { format!("{rev}+dirty") } else { rev })
        })
        .unwrap_or_else(|| "unknown".to_string())
}

fn write_manifest(
    app: &App,
    out: &Path,
    scenario: &Scenario,
    isolation: &BusIsolation,
    mode: &str,
    pids: &BTreeMap<String, u32>,
    result: &str,
) -> anyhow::Result<()> {
    let manifest = serde_json::json!({
        "scenario": { "name": scenario.name, "path": scenario.path.display().to_string() },
        "application": app.namespace.as_str(),
        "git_revision": git_revision(app.source_dir.as_deref(), scenario.path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))),
        "schema_hash": crate::assemble::schema_hash(scenario),
        "topics": scenario.topics.iter().map(|t| serde_json::json!({"name": t.name, "writer": t.writer, "type_name": t.type_name})).collect::<Vec<_>>(),
        "dt_s": scenario.run.dt_s,
        "n_steps": scenario.run.n_steps,
        "wait": scenario.run.wait.as_str(),
        "pinning": scenario.run.pinning,
        "mode": mode,
        "iceoryx2": { "prefix": isolation.prefix, "root_path": isolation.root.display().to_string() },
        "pids": pids,
        "result": result,
        "events": crate::scheduler::read_events(out),
    });
    let path = out.join("manifest.json");
    std::fs::write(&path, serde_json::to_string_pretty(&manifest)? + "\n")
        .with_context(|| format!("writing {}", path.display()))
}

/// Removes a run's iceoryx2 files when dropped.
struct RemoveOnDrop<'a>(&'a BusIsolation);

impl Drop for RemoveOnDrop<'_> {
    fn drop(&mut self) {
        self.0.remove_files();
    }
}

/// Runs a scenario (multi-process, or in-process with `opts.in_process`).
pub fn run(app: &App, opts: &RunOptions) -> anyhow::Result<RunReport> {
    let scenario = Scenario::load(&opts.scenario, &app.registry, opts.overrides)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    crate::assemble::check_roles(&scenario, &app.registry).map_err(|e| anyhow::anyhow!("{e}"))?;
    let out = opts.out.clone().unwrap_or_else(|| {
        PathBuf::from("runs").join(format!("{}-{}", utc_timestamp(), scenario.name))
    });
    let record = out.join("record");
    std::fs::create_dir_all(&record).with_context(|| format!("creating {}", record.display()))?;
    crate::logs::log_to(&out, "launcher");
    std::fs::write(out.join("scenario.toml"), &scenario.source).context("copying the scenario")?;
    let isolation = BusIsolation::fresh(&app.namespace);
    // Removes the run's files also if the launcher unwinds (e.g. its stderr pipe closed).
    let files = RemoveOnDrop(&isolation);
    let result = if opts.in_process {
        run_in_process(app, &scenario, &isolation, &out, opts)
    } else {
        run_processes(app, &scenario, &isolation, &out, opts)
    };
    drop(files);
    let leftovers = isolation.shm_leftovers();
    if !leftovers.is_empty() {
        bail!("teardown left files in /dev/shm: {leftovers:?}");
    }
    result.map(|n_steps| RunReport { out, n_steps })
}

/// After the run, off the step path: the record's CSV export (`record/<topic>.csv`), also
/// of a run that failed (its record holds the steps before the held one).
fn export_record_csv(out: &Path, skip: bool) -> anyhow::Result<()> {
    if skip {
        return Ok(());
    }
    crate::record::export_run_csv(out)
        .map(|_| ())
        .map_err(|e| anyhow::anyhow!("exporting the record as CSV: {e}"))
}

fn run_in_process(
    app: &App,
    scenario: &Scenario,
    isolation: &BusIsolation,
    out: &Path,
    opts: &RunOptions,
) -> anyhow::Result<u64> {
    let pace = opts.pace;
    let pids = BTreeMap::from([("in-process".to_string(), std::process::id())]);
    write_manifest(
        app,
        out,
        scenario,
        isolation,
        "in-process",
        &pids,
        "running",
    )?;
    let view = ProgressView::new(scenario.run.n_steps);
    let mut probe = StepProbe::new(scenario.run.dt_s, scenario.run.n_steps, pace, Some(out))
        .with_context(|| format!("writing {}", out.join("progress").display()))?;
    let outcome = InProcessRun::new(scenario, &app.registry, isolation, &out.join("record"))
        .map_err(|e| anyhow::anyhow!("{e}"))
        .and_then(|mut run| {
            // SAFETY: the handler only stores to an atomic.
            unsafe {
                libc::signal(
                    libc::SIGINT,
                    on_interrupt as *const () as libc::sighandler_t,
                )
            };
            run.run_until_probed(&INTERRUPTED, &mut |k| {
                probe.at_step(k);
                view.set(k);
            })
            .map_err(|f| anyhow::anyhow!("run held at step {}: {f}", f.step))
        });
    let result = outcome.as_ref().map_or_else(
        |e| format!("failed: {e}"),
        |n| format!("completed {n} steps"),
    );
    view.finish();
    let exported = export_record_csv(out, opts.no_csv);
    write_manifest(app, out, scenario, isolation, "in-process", &pids, &result)?;
    outcome.and_then(|n| exported.map(|()| n))
}

struct Proc {
    role: String,
    child: Child,
    exit: Option<std::process::ExitStatus>,
    /// Its unsuccessful end does not fail the run (restarted after a crash, or a swap
    /// candidate that was never bound).
    excused: bool,
}

fn describe(status: std::process::ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(c), _) => format!("exited with code {c}"),
        (None, Some(9)) => "was killed by signal 9 (SIGKILL)".to_string(),
        (None, Some(s)) => format!("was killed by signal {s}"),
        _ => "ended".to_string(),
    }
}

fn run_processes(
    app: &App,
    scenario: &Scenario,
    isolation: &BusIsolation,
    out: &Path,
    opts: &RunOptions,
) -> anyhow::Result<u64> {
    let exe = std::env::current_exe().context("finding this binary")?;
    let wait = scenario.run.wait;
    let common = |cmd: &mut Command| {
        cmd.arg("--scenario")
            .arg(&opts.scenario)
            .arg("--prefix")
            .arg(&isolation.prefix)
            .arg("--root")
            .arg(&isolation.root)
            .arg("--out")
            .arg(out)
            .arg("--wait")
            .arg(wait.as_str());
        if let Some(t) = opts.overrides.t_end_s {
            cmd.arg("--t-end").arg(t.to_string());
        }
    };
    // SAFETY: the handler only stores to an atomic.
    unsafe {
        libc::signal(
            libc::SIGINT,
            on_interrupt as *const () as libc::sighandler_t,
        )
    };
    let mut procs: Vec<Proc> = Vec::new();
    let mut roles: Vec<String> = scenario.stages.iter().flatten().cloned().collect();
    roles.push(RECORDER.into());
    let mut spawn = |role: &str, sub: &str| -> anyhow::Result<()> {
        let mut cmd = Command::new(&exe);
        cmd.arg(sub);
        if sub == "service" {
            cmd.arg("--role").arg(role);
        }
        common(&mut cmd);
        if let (true, Some(pace)) = (sub == SCHEDULER, opts.pace) {
            cmd.arg("--pace").arg(pace.to_string());
        }
        let child = cmd.spawn().with_context(|| format!("spawning {role}"))?;
        procs.push(Proc {
            role: role.to_string(),
            child,
            exit: None,
            excused: false,
        });
        Ok(())
    };
    let spawned = roles
        .iter()
        .try_for_each(|r| spawn(r, "service"))
        .and_then(|()| spawn(SCHEDULER, SCHEDULER));
    let pids: BTreeMap<String, u32> = procs
        .iter()
        .map(|p| (p.role.clone(), p.child.id()))
        .collect();
    if let Err(e) = spawned {
        kill_all(&mut procs, libc::SIGKILL);
        reap(&mut procs, Duration::from_secs(2));
        return Err(e);
    }
    if let Err(e) = write_manifest(
        app,
        out,
        scenario,
        isolation,
        "multi-process",
        &pids,
        "running",
    ) {
        kill_all(&mut procs, libc::SIGKILL);
        reap(&mut procs, Duration::from_secs(2));
        return Err(e);
    }
    let mut takeover_args: Vec<std::ffi::OsString> = vec![
        "--prefix".into(),
        isolation.prefix.clone().into(),
        "--root".into(),
        isolation.root.clone().into(),
        "--out".into(),
        out.into(),
        "--wait".into(),
        wait.as_str().into(),
    ];
    if let Some(t) = opts.overrides.t_end_s {
        takeover_args.extend(["--t-end".into(), t.to_string().into()]);
    }
    let mut supervisor = Supervisor::new(
        exe.clone(),
        opts.scenario.clone(),
        takeover_args,
        out.to_path_buf(),
        scenario.run.on_crash == OnCrash::Restart,
        scenario.stages.iter().flatten().cloned().collect(),
    );
    let mut view = ProgressView::new(scenario.run.n_steps);
    let ns = app.namespace.as_str();
    let outcome = supervise(
        ns,
        &mut procs,
        &mut || view.update_from(out),
        &mut supervisor,
    );
    view.finish();
    let result = outcome.as_ref().map_or_else(
        |e| format!("failed: {e}"),
        |()| format!("completed {} steps", scenario.run.n_steps),
    );
    let exported = export_record_csv(out, opts.no_csv);
    if let Some(text) = crate::supervisor::shadow_divergence(out) {
        eprintln!(
            "{ns} run: shadow records compared ({}):\n{text}",
            out.join("shadow/divergence.md").display()
        );
    }
    // Every process that took a role over, as `<role>@<epoch>`.
    let mut pids = pids;
    for p in &supervisor.spawned {
        pids.insert(format!("{}@{}", p.role, p.epoch), p.pid as u32);
    }
    write_manifest(
        app,
        out,
        scenario,
        isolation,
        "multi-process",
        &pids,
        &result,
    )?;
    outcome.and(exported).map(|()| scenario.run.n_steps)
}

fn kill_all(procs: &mut [Proc], signal: libc::c_int) {
    for p in procs.iter().filter(|p| p.exit.is_none()) {
        // SAFETY: signalling our own child by pid; it is not reaped yet, so the pid is ours.
        unsafe { libc::kill(p.child.id() as libc::pid_t, signal) };
    }
}

fn reap(procs: &mut [Proc], within: Duration) {
    let end = Instant::now() + within;
    loop {
        for p in procs.iter_mut().filter(|p| p.exit.is_none()) {
            if let Ok(Some(s)) = p.child.try_wait() {
                p.exit = Some(s);
            }
        }
        if procs.iter().all(|p| p.exit.is_some()) || Instant::now() > end {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    kill_all(procs, libc::SIGKILL);
    for p in procs.iter_mut().filter(|p| p.exit.is_none()) {
        p.exit = p.child.wait().ok();
    }
}

/// Watches the children until the scheduler ends; a child that dies first gives the scheduler
/// [`DEAD_PEER_GRACE`] to report it, then everything is stopped.
fn supervise(
    ns: &str,
    procs: &mut Vec<Proc>,
    tick: &mut dyn FnMut(),
    supervisor: &mut Supervisor,
) -> anyhow::Result<()> {
    let sched = procs.len() - 1;
    let mut first_death: Option<(Instant, String)> = None;
    let mut terminated_at: Option<Instant> = None;
    loop {
        let mut started = Vec::new();
        for p in procs.iter_mut().filter(|p| p.exit.is_none()) {
            if let Ok(Some(s)) = p.child.try_wait() {
                p.exit = Some(s);
                if p.role != SCHEDULER && !s.success() && first_death.is_none() {
                    let replacement =
                        match supervisor.on_death(&p.role, u64::from(p.child.id()), s.code()) {
                            Death::Restarted(c) => Some(Some(c)),
                            Death::Harmless => Some(None),
                            Death::Fatal => None,
                        };
                    if let Some(replacement) = replacement {
                        eprintln!(
                            "{ns} run: service `{}` (pid {}) {}{}",
                            p.role,
                            p.child.id(),
                            describe(s),
                            if replacement.is_some() {
                                "; restarting it"
                            } else {
                                ""
                            }
                        );
                        p.excused = true;
                        started.extend(replacement.map(|c| (p.role.clone(), c)));
                        continue;
                    }
                    first_death = Some((
                        Instant::now(),
                        format!(
                            "service `{}` (pid {}) {}",
                            p.role,
                            p.child.id(),
                            describe(s)
                        ),
                    ));
                }
            }
        }
        started.extend(supervisor.poll_requests());
        procs.extend(started.into_iter().map(|(role, child)| Proc {
            role,
            child,
            exit: None,
            excused: false,
        }));
        if procs[sched].exit.is_some() {
            break;
        }
        let interrupted = INTERRUPTED.load(Ordering::SeqCst);
        let grace_over = first_death
            .as_ref()
            .is_some_and(|(t, _)| t.elapsed() > DEAD_PEER_GRACE);
        if (interrupted || grace_over) && terminated_at.is_none() {
            // SAFETY: our own unreaped child.
            unsafe { libc::kill(procs[sched].child.id() as libc::pid_t, libc::SIGTERM) };
            terminated_at = Some(Instant::now());
        }
        if terminated_at.is_some_and(|t| t.elapsed() > Duration::from_secs(3)) {
            break;
        }
        tick();
        std::thread::sleep(Duration::from_millis(2));
    }
    if !procs[sched].exit.is_some_and(|s| s.success()) {
        // The scheduler is gone without stopping the run: ask the rest to abort (the
        // recorder flushes) before reaping.
        kill_all(procs, libc::SIGTERM);
    }
    reap(procs, Duration::from_secs(3));
    let mut report = String::new();
    for p in procs.iter() {
        if let Some(s) = p.exit {
            report.push_str(&format!(
                "  {} (pid {}) {}\n",
                p.role,
                p.child.id(),
                describe(s)
            ));
        }
    }
    eprint!("{ns} run: process exits:\n{report}");
    tracing::info!("process exits:\n{report}");
    let sched_ok = procs[sched].exit.is_some_and(|s| s.success());
    let all_ok = procs
        .iter()
        .filter(|p| !p.excused)
        .all(|p| p.exit.is_some_and(|s| s.success()));
    if INTERRUPTED.load(Ordering::SeqCst) {
        bail!("interrupted by Ctrl-C; the record is flushed up to the held step");
    }
    match (sched_ok && all_ok, first_death) {
        (true, _) => Ok(()),
        (false, Some((_, death))) => {
            bail!("{death}; the run stopped (see the scheduler's report above)")
        }
        (false, None) => match procs[sched].exit {
            Some(s) if s.code().is_none() => bail!(
                "the scheduler (pid {}) {}; the other services were told to stop and flush",
                procs[sched].child.id(),
                describe(s)
            ),
            _ => bail!("the run failed (see the scheduler's report above)"),
        },
    }
}

/// How long the scheduler has, after the launcher saw a child die, to report it itself.
pub const DEAD_PEER_GRACE: Duration = Duration::from_secs(2);
