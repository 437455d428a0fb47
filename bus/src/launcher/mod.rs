//! The launcher behind `run`: validates the scenario, spawns the scheduler and one process
//! per role or process group (the binary spawns itself), watches their pids, writes the manifest, and removes
//! every iceoryx2 file of the run at the end, also after a failure.

mod error;
pub mod logs;
pub mod pinned;
pub(crate) mod spawn;
pub mod start_over;
mod start_watch;
pub(crate) mod supervisor;

use crate::app::registry::{RECORDER, SCHEDULER};
use crate::app::App;
use crate::assembly::in_process::{Control, InProcessRun};
use crate::base::isolation::BusIsolation;
use crate::base::progress::{ProgressView, StepProbe};
use crate::launcher::spawn::{RoleProcess, Spawner};
use crate::launcher::start_over::{StartOver, START_OVER_EXIT};
use crate::launcher::supervisor::{Death, Supervisor};
use crate::scenario::{OnCrash, Overrides, Scenario};
use error::io;
pub use error::LaunchError;
use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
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
    /// Replace a run that the output directory holds already.
    pub force: bool,
    /// Leave only `record/run.mcap` (no CSV export after the run).
    pub no_csv: bool,
}

/// What a run leaves in its directory (beside `scenario.toml`), removed by `--force`.
pub const RUN_FILES: [&str; 9] = [
    "manifest.json",
    "events.jsonl",
    FAULT_FILE,
    "progress",
    "record",
    "shadow",
    "requests",
    "logs",
    "figures",
];

/// Makes `out` ready for a run: refuses a directory that holds one (it has a
/// `manifest.json`) unless `force`, in which case the old run's files go; creates it
/// owner-only (0700) if it is new.
pub fn prepare_out_dir(out: &Path, force: bool) -> Result<(), LaunchError> {
    if out.join("manifest.json").exists() {
        if !force {
            return Err(LaunchError::RunExists(out.to_path_buf()));
        }
        for name in RUN_FILES {
            let p = out.join(name);
            let removed = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
            removed
                .filter_not_found()
                .map_err(io("--force: cannot remove", &p))?;
        }
    }
    use std::os::unix::fs::DirBuilderExt;
    std::fs::DirBuilder::new()
        .recursive(true)
        .mode(0o700)
        .create(out)
        .map_err(io("creating", out))
}

/// `Err(NotFound)` is no error for a removal.
trait FilterNotFound {
    fn filter_not_found(self) -> std::io::Result<()>;
}

impl FilterNotFound for std::io::Result<()> {
    fn filter_not_found(self) -> std::io::Result<()> {
        match self {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
            other => other,
        }
    }
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Output directory.
    pub out: PathBuf,
    /// Steps run.
    pub n_steps: u64,
    /// Multi-process: the wait strategy and who chose it.
    pub wait: Option<String>,
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// The signal that interrupted the run (SIGINT, SIGTERM or SIGHUP).
static SIGNAL: AtomicI32 = AtomicI32::new(0);

extern "C" fn on_interrupt(signal: libc::c_int) {
    SIGNAL.store(signal, Ordering::SeqCst);
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// SIGINT (Ctrl-C), SIGTERM (`kill PID`, a job control or a test harness) and SIGHUP (the
/// terminal closed) all stop the run in order: the record is flushed up to the held step,
/// the run's files are removed and the manifest says why.
fn install_interrupt_handlers() {
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        // SAFETY: the handler only stores to atomics.
        unsafe { libc::signal(signal, on_interrupt as *const () as libc::sighandler_t) };
    }
}

/// The name of the signal that interrupted the run.
fn interrupting_signal() -> &'static str {
    match SIGNAL.load(Ordering::SeqCst) {
        libc::SIGTERM => "SIGTERM",
        libc::SIGHUP => "SIGHUP",
        _ => "SIGINT (Ctrl-C)",
    }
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

/// What the manifest of a run says beside its result.
struct Manifest<'a> {
    app: &'a App,
    out: &'a Path,
    scenario: &'a Scenario,
    isolation: &'a BusIsolation,
    /// `in-process` or `multi-process`.
    mode: &'a str,
    /// The git revision, asked once (two `git` processes).
    revision: std::cell::OnceCell<String>,
}

impl Manifest<'_> {
    /// Writes `<out>/manifest.json` with the processes that served the roles and `result`.
    fn write(
        &self,
        pids: &BTreeMap<String, u32>,
        epochs: &[crate::launcher::supervisor::Spawned],
        result: &str,
    ) -> Result<(), LaunchError> {
        let (app, scenario, isolation) = (self.app, self.scenario, self.isolation);
        let scenario_dir = scenario
            .path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let manifest = serde_json::json!({
            "scenario": { "name": scenario.name, "path": scenario.path.display().to_string() },
            "application": app.namespace.as_str(),
            "git_revision": self.revision.get_or_init(|| git_revision(app.source_dir.as_deref(), scenario_dir)),
            "schema_hash": crate::assembly::assemble::schema_hash(scenario),
            "roles": scenario.roles.iter().map(|(name, r)| {
                let mut role = serde_json::json!({"service": r.service, "exec": r.exec, "params": r.params});
                if let Some(fmu) = r.declared.as_ref().and_then(|d| d.fmu.as_deref()) {
                    role["fmu"] = fmu_facts(fmu);
                }
                (name.clone(), role)
            }).collect::<serde_json::Map<_, _>>(),
            "topics": scenario.topics.iter().map(|t| serde_json::json!({"name": t.name, "writer": t.writer, "type_name": t.type_name})).collect::<Vec<_>>(),
            "dt_s": scenario.run.dt_s,
            "n_steps": scenario.run.n_steps,
            "wait": scenario.run.wait.as_str(),
            "wait_origin": scenario.run.wait_origin,
            "pinning": scenario.run.pinning,
            "groups": scenario.groups,
            "groups_origin": scenario.groups_origin,
            "auto_pinning": scenario.run.auto_pinning,
            "mode": self.mode,
            "iceoryx2": { "prefix": isolation.prefix, "root_path": isolation.root.display().to_string() },
            "pids": pids,
            "epochs": epochs,
            "result": result,
            "events": crate::scheduler::read_events(self.out),
        });
        let path = self.out.join("manifest.json");
        let text = serde_json::to_string_pretty(&manifest).unwrap_or_default();
        std::fs::write(&path, text + "\n").map_err(io("writing", &path))
    }
}

/// An FMU role's file, FMI version and how a takeover (swap, restart) restores it, from its
/// description (no code of the FMU runs here).
fn fmu_facts(fmu: &crate::fmu::FmuSpec) -> serde_json::Value {
    match lockstep_fmi::read_description(&fmu.path) {
        Ok(md) => serde_json::json!({
            "file": fmu.path.display().to_string(),
            "fmi_version": match md.fmi_version { lockstep_fmi::FmiVersion::V2 => "2.0", lockstep_fmi::FmiVersion::V3 => "3.0" },
            "model": md.model_name,
            "takeover": if md.can_get_and_set_state && md.can_serialize_state {
                "restores the serialised FMU state of the step, else re-simulates from t0 on the logged inputs"
            } else {
                "re-simulates from t0 on the logged inputs"
            },
        }),
        Err(e) => {
            serde_json::json!({ "file": fmu.path.display().to_string(), "error": e.to_string() })
        }
    }
}

/// Removes a run's iceoryx2 files when dropped.
struct RemoveOnDrop<'a>(&'a BusIsolation);

impl Drop for RemoveOnDrop<'_> {
    fn drop(&mut self) {
        self.0.remove_files();
    }
}

/// Runs a scenario (multi-process, or in-process with `opts.in_process`).
pub fn run(app: &App, opts: &RunOptions) -> Result<RunReport, LaunchError> {
    let scenario = Scenario::load(&opts.scenario, &app.registry, opts.overrides.clone())?;
    crate::assembly::assemble::check_roles(&scenario, &app.registry)?;
    let out = opts.out.clone().unwrap_or_else(|| {
        PathBuf::from("runs").join(format!("{}-{}", utc_timestamp(), scenario.name))
    });
    prepare_out_dir(&out, opts.force)?;
    let record = out.join("record");
    std::fs::create_dir_all(&record).map_err(io("creating", &record))?;
    crate::launcher::logs::log_to(&out, "launcher");
    let copy = out.join("scenario.toml");
    std::fs::write(&copy, &scenario.source).map_err(io("copying the scenario to", &copy))?;
    if let (true, Some((role, _))) = (
        opts.in_process,
        scenario.roles.iter().find(|(_, r)| r.exec.is_some()),
    ) {
        return Err(LaunchError::ForeignInProcess(role.clone()));
    }
    for f in crate::base::isolation::sweep_stale(&app.namespace) {
        eprintln!(
            "{} run: removed {} (a run whose launcher is gone)",
            app.namespace,
            f.display()
        );
    }
    let isolation = BusIsolation::fresh(&app.namespace);
    // Removes the run's files also if the launcher unwinds (e.g. its stderr pipe closed).
    let files = RemoveOnDrop(&isolation);
    isolation.claim().map_err(io("creating", &isolation.root))?;
    let result = if opts.in_process {
        run_in_process(app, &scenario, &isolation, &out, opts)
    } else {
        run_processes(app, &scenario, &isolation, &out, opts)
    };
    drop(files);
    let leftovers = isolation.shm_leftovers();
    if !leftovers.is_empty() {
        return Err(LaunchError::Leftovers(leftovers));
    }
    let wait =
        (!opts.in_process).then(|| format!("{} ({})", scenario.run.wait, scenario.run.wait_origin));
    result.map(|n_steps| RunReport { out, n_steps, wait })
}

/// After the run, off the step path: the record's CSV export (`record/<topic>.csv`), also
/// of a run that failed (its record holds the steps before the held one).
fn export_record_csv(out: &Path, skip: bool) -> Result<(), LaunchError> {
    if skip {
        return Ok(());
    }
    crate::record::export_run_csv(out)?;
    Ok(())
}

fn run_in_process(
    app: &App,
    scenario: &Scenario,
    isolation: &BusIsolation,
    out: &Path,
    opts: &RunOptions,
) -> Result<u64, LaunchError> {
    let pace = opts.pace;
    let pids = BTreeMap::from([("in-process".to_string(), std::process::id())]);
    let manifest = Manifest {
        app,
        out,
        scenario,
        isolation,
        mode: "in-process",
        revision: std::cell::OnceCell::new(),
    };
    manifest.write(&pids, &[], "running")?;
    let view = ProgressView::new(scenario.run.n_steps);
    let mut probe = StepProbe::new(scenario.run.dt_s, scenario.run.n_steps, pace, Some(out))
        .map_err(io("writing", &out.join("progress")))?;
    let outcome = InProcessRun::new(scenario, &app.registry, isolation, &out.join("record"))
        .map_err(LaunchError::from)
        .and_then(|mut run| {
            install_interrupt_handlers();
            let mut at_step = |k| {
                probe.at_step(k);
                view.set(k);
            };
            let ran = run.run(Control {
                stop: Some(&INTERRUPTED),
                probe: Some(&mut at_step),
            });
            if let Ok(n) = ran {
                // As the scheduler says it of a multi-process run (the benchmarks read it).
                let secs = run.stepping_time().as_secs_f64();
                eprintln!(
                    "{} in-process: completed {n} steps in {secs:.3} s ({:.0} steps/s)",
                    app.namespace,
                    n as f64 / secs.max(1e-9)
                );
            }
            ran.map_err(|f| {
                if INTERRUPTED.load(Ordering::SeqCst) {
                    LaunchError::Interrupted {
                        signal: interrupting_signal().to_string(),
                        held: format!(" (run held at step {})", f.step),
                    }
                } else {
                    LaunchError::Failed(format!("run held at step {}: {f}", f.step))
                }
            })
        });
    let result = outcome.as_ref().map_or_else(
        |e| format!("failed: {e}"),
        |n| format!("completed {n} steps"),
    );
    view.finish();
    let exported = export_record_csv(out, opts.no_csv);
    manifest.write(&pids, &[], &result)?;
    outcome.and_then(|n| exported.map(|()| n))
}

struct Proc {
    role: String,
    child: Child,
    /// A foreign process (an `exec` role): its command, and the log its output goes to.
    foreign: Option<(String, String)>,
    exit: Option<std::process::ExitStatus>,
    /// Its unsuccessful end does not fail the run (restarted after a crash, or a swap
    /// candidate that was never bound).
    excused: bool,
    /// A process group's process: the roles it serves.
    members: Option<Vec<String>>,
}

impl Proc {
    fn new(role: &str, child: Child) -> Self {
        Self {
            role: role.to_string(),
            child,
            foreign: None,
            exit: None,
            excused: false,
            members: None,
        }
    }
}

/// The command and log name of the foreign process `pid` (one of `spawned`, or of the start:
/// `exec` of `role`, epoch 0).
fn foreign_of(
    role: &str,
    pid: u32,
    exec: Option<&[String]>,
    spawned: &[crate::launcher::supervisor::Spawned],
) -> Option<(String, String)> {
    use crate::serve::process::process_log_name;
    match spawned.iter().find(|s| s.pid == u64::from(pid)) {
        Some(s) => s.exec.as_ref().map(|x| {
            let shadow = s.reason == "shadow";
            (x.join(" "), process_log_name(role, s.epoch, shadow))
        }),
        None => exec.map(|x| (x.join(" "), process_log_name(role, 0, false))),
    }
}

/// Lines of a foreign process's log shown when it dies (its traceback, said once).
const FOREIGN_TAIL_LINES: usize = 15;

/// `; its output (logs/N.log):` and the last lines of the log of a foreign process that
/// ended, or nothing if it wrote none.
fn foreign_output(out: &Path, log: &str) -> String {
    let path = crate::launcher::logs::log_path(out, log);
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    if lines.is_empty() {
        return String::new();
    }
    let tail = &lines[lines.len().saturating_sub(FOREIGN_TAIL_LINES)..];
    format!(
        ". The last lines of its output ({}):\n    {}",
        path.display(),
        tail.join("\n    ")
    )
}

/// "before step 0" if no step of the run was released yet.
fn when(out: &Path) -> &'static str {
    match crate::base::progress::Progress::read(out) {
        Some(p) if p.step > 0 => "",
        _ => " before the first step",
    }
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
) -> Result<u64, LaunchError> {
    let exe = std::env::current_exe().map_err(io("finding", Path::new("this binary")))?;
    // What a replacement runs: the scenario and data as loaded now, this build.
    let pinned = crate::launcher::pinned::pin_inputs(&opts.scenario, out)?;
    // Swap requests come only from the run's user, through an owner-only directory.
    let requests = crate::launcher::supervisor::requests_dir(out);
    crate::base::trust::create_private_dir(&requests).map_err(io("creating", &requests))?;
    let exe_hash = crate::launcher::pinned::ExeHash::start(
        &exe,
        Some(
            out.join(crate::launcher::pinned::PINNED_DIR)
                .join(crate::launcher::pinned::EXE_HASH_FILE),
        ),
    );
    let mut common: Vec<OsString> = vec![
        "--prefix".into(),
        isolation.prefix.clone().into(),
        "--root".into(),
        isolation.root.clone().into(),
        "--out".into(),
        std::path::absolute(out)
            .unwrap_or_else(|_| out.to_path_buf())
            .into(),
        "--wait".into(),
        scenario.run.wait.as_str().into(),
    ];
    if let Some(t) = opts.overrides.t_end_s {
        common.extend(["--t-end".into(), t.to_string().into()]);
    }
    if let Some(policy) = opts.overrides.on_crash {
        common.extend(["--on-crash".into(), policy.as_str().into()]);
    }
    if opts.overrides.groups.is_some() {
        // As resolved here (`auto` depends on the CPUs this process may use).
        common.extend([
            "--groups".into(),
            scenario.groups_override().to_string().into(),
        ]);
    }
    let workdir = std::path::absolute(&opts.scenario)
        .ok()
        .and_then(|p| p.parent().map(Path::to_path_buf))
        .unwrap_or_else(|| PathBuf::from("."));
    check_foreign_roles(app, scenario, &exe)?;
    let mut spawner = Spawner {
        cdylib: app.cdylib_path(&exe),
        out: out.to_path_buf(),
        exe,
        common,
        workdir,
        first_start: true,
        cpus: scenario.run.auto_pinning.clone(),
    };
    install_interrupt_handlers();
    let manifest = Manifest {
        app,
        out,
        scenario,
        isolation,
        mode: "multi-process",
        revision: std::cell::OnceCell::new(),
    };
    let ns = app.namespace.as_str();
    let mut supervisor = Supervisor::new(
        spawner.clone(),
        pinned.scenario.clone(),
        out.to_path_buf(),
        scenario.run.on_crash == OnCrash::Restart,
        scenario.stages.iter().flatten().cloned().collect(),
    );
    supervisor.set_groups(scenario.groups.clone());
    supervisor.pin_exe(exe_hash);
    supervisor.set_pace(opts.pace);
    let mut scenario_path = opts.scenario.clone();
    // Why the start is begun again (logged once the new scheduler has a pid).
    let mut begun_again = None;
    loop {
        let (mut procs, pids) = spawn_all(&spawner, scenario, &scenario_path, opts.pace)?;
        if let Some(why) = begun_again.take() {
            crate::launcher::start_over::log_start_over(out, &why, pids[SCHEDULER]);
        }
        if let Err(e) = manifest.write(&pids, &[], "running") {
            kill_all(&mut procs, libc::SIGKILL);
            reap(&mut procs, Duration::from_secs(2));
            return Err(e);
        }
        let mut view = ProgressView::new(scenario.run.n_steps);
        let watch = SchedulerWatch::new(
            out,
            opts.pace.is_some(),
            scenario.run.stage_timeout + scenario.run.connect_timeout + Duration::from_secs(5),
        );
        let outcome = supervise(
            ns,
            out,
            &mut procs,
            &mut || view.update_from(out),
            &mut supervisor,
            watch,
            crate::launcher::start_watch::StartWatch::new(out, scenario.run.connect_timeout),
        );
        view.finish();
        let outcome = match outcome {
            Ok(Supervised::StartOver(why)) => {
                let written = [FAULT_FILE, "progress", "shadow"];
                crate::launcher::start_over::clear_start(out, isolation, &written)
                    .map_err(io("clearing, to begin the start again,", out))?;
                eprintln!(
                    "{ns} run: the scheduler (pid {}) {} before step 0 was released: every process ended; the start begins again",
                    why.old_pid, why.reason
                );
                spawner.first_start = false;
                scenario_path.clone_from(&pinned.scenario);
                supervisor.begin_again(spawner.clone());
                begun_again = Some(why);
                continue;
            }
            Ok(Supervised::Ended) => Ok(()),
            Err(e) => Err(e),
        };
        let result = outcome.as_ref().map_or_else(
            |e| format!("failed: {e}"),
            |()| format!("completed {} steps", scenario.run.n_steps),
        );
        let exported = export_record_csv(out, opts.no_csv);
        if let Some(text) = crate::launcher::supervisor::shadow_divergence(out) {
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
        manifest.write(&pids, &supervisor.spawned, &result)?;
        return outcome.and(exported).map(|()| scenario.run.n_steps);
    }
}

/// Spawns the process of every role or process group (in stage order, the recorder's
/// last), then the scheduler; on an error ends those spawned. Returns them and their pids by
/// role (and by group).
fn spawn_all(
    spawner: &Spawner,
    loaded: &Scenario,
    scenario: &Path,
    pace: Option<f64>,
) -> Result<(Vec<Proc>, BTreeMap<String, u32>), LaunchError> {
    let mut procs: Vec<Proc> = Vec::new();
    let mut spawned: Result<(), LaunchError> = Ok(());
    let mut processes = loaded.processes();
    processes.push((RECORDER, vec![RECORDER]));
    for (process, members) in processes {
        let role = process;
        let group = loaded.groups.contains_key(role);
        let exec = loaded.roles.get(role).and_then(|r| r.exec.as_deref());
        let process = RoleProcess {
            role,
            group,
            scenario,
            exec,
            exe: None,
            join: None,
        };
        match spawner.role(&process) {
            Ok(child) => {
                let mut proc = Proc::new(role, child);
                proc.foreign = foreign_of(role, proc.child.id(), exec, &[]);
                if group {
                    proc.members = Some(members.iter().map(|m| (*m).to_string()).collect());
                }
                procs.push(proc);
            }
            Err(e) => {
                spawned = Err(LaunchError::Spawn {
                    what: match group {
                        true => format!("group `{role}` ({})", members.join(", ")),
                        false => format!(
                            "role `{role}` ({})",
                            exec.map_or_else(|| "service".to_string(), |x| x.join(" "))
                        ),
                    },
                    source: e,
                });
                break;
            }
        }
    }
    if spawned.is_ok() {
        match spawner.scheduler(scenario, pace, &[]) {
            Ok(child) => procs.push(Proc::new(SCHEDULER, child)),
            Err(source) => {
                spawned = Err(LaunchError::Spawn {
                    what: "the scheduler".to_string(),
                    source,
                });
            }
        }
    }
    if let Err(e) = spawned {
        kill_all(&mut procs, libc::SIGKILL);
        reap(&mut procs, Duration::from_secs(2));
        return Err(e);
    }
    // A group's pid under its name and under each of its roles (the manifest's `pids` names
    // every role's process).
    let mut pids: BTreeMap<String, u32> = procs
        .iter()
        .map(|p| (p.role.clone(), p.child.id()))
        .collect();
    for (group, members) in &loaded.groups {
        if let Some(&pid) = pids.get(group) {
            pids.extend(members.iter().map(|m| (m.clone(), pid)));
        }
    }
    Ok((procs, pids))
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
/// [`DEAD_PEER_GRACE`] to report it, then everything is stopped. A scheduler that crashes
/// (a signal or a panic ended it) or hangs is replaced under policy `restart` (see
/// [`Supervisor::on_scheduler_death`]).
fn supervise(
    ns: &str,
    out: &Path,
    procs: &mut Vec<Proc>,
    tick: &mut dyn FnMut(),
    supervisor: &mut Supervisor,
    mut watch: SchedulerWatch,
    mut start: crate::launcher::start_watch::StartWatch,
) -> Result<Supervised, LaunchError> {
    let sched = procs.len() - 1;
    // The first scheduler death of this start (the one a start begun again is for).
    let mut scheduler_death: Option<StartOver> = None;
    // The scheduler ended without its stop once the record was finished.
    let mut ended_after_record = false;
    let mut first_death: Option<(Instant, String)> = None;
    // The last lines a foreign process that died wrote (its traceback), said once at the end.
    let mut death_output = String::new();
    let mut terminated_at: Option<Instant> = None;
    // A hung scheduler ended for a replacement: why, and when it was seen.
    let mut hung_scheduler: Option<(String, u128)> = None;
    loop {
        if let (None, None, Some(hung)) = (
            &first_death,
            &hung_scheduler,
            watch.hung(procs[sched].child.id()),
        ) {
            let seen = crate::scheduler::events::unix_ns();
            // SAFETY: our own unreaped child; it does not answer a SIGTERM while stopped.
            unsafe { libc::kill(procs[sched].child.id() as libc::pid_t, libc::SIGKILL) };
            if supervisor.restarts() {
                eprintln!(
                    "{ns} run: the scheduler (pid {}) {hung}: ending it for a replacement",
                    procs[sched].child.id()
                );
                hung_scheduler = Some((format!("{hung}; ended by the launcher"), seen));
            } else {
                let death = format!(
                    "the scheduler (pid {}) {hung}: ended it; the run stopped",
                    procs[sched].child.id()
                );
                eprintln!("{ns} run: {death}");
                first_death = Some((Instant::now(), death));
            }
        }
        if supervisor.restarts() {
            let live = procs
                .iter()
                .filter(|p| p.exit.is_none() && p.role != SCHEDULER)
                .map(|p| p.child.id());
            for pid in start.overdue(live) {
                eprintln!(
                    "{ns} run: pid {pid} was stopped for longer than the connect deadline before the first step: ending it for a replacement"
                );
                // SAFETY: our own unreaped child (it is stopped: only SIGKILL ends it).
                unsafe { libc::kill(pid as libc::pid_t, libc::SIGKILL) };
            }
        }
        let mut started = Vec::new();
        for p in procs.iter_mut().filter(|p| p.exit.is_none()) {
            if let Ok(Some(s)) = p.child.try_wait() {
                p.exit = Some(s);
                if p.role != SCHEDULER && !s.success() && first_death.is_none() {
                    let pid = u64::from(p.child.id());
                    let mut why = None;
                    let replacement =
                        match supervisor.on_death(&p.role, pid, s.code(), &describe(s)) {
                            Death::Restarted(c) => Some(Some(c)),
                            Death::Harmless => Some(None),
                            Death::Fatal(reason) => {
                                why = reason;
                                None
                            }
                        };
                    if let Some(replacement) = replacement {
                        let what = match &p.members {
                            Some(m) => format!("group `{}` ({})", p.role, m.join(", ")),
                            None => format!("service `{}`", p.role),
                        };
                        eprintln!(
                            "{ns} run: {what} (pid {}) {}{}",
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
                    let mut death = match (&p.foreign, &p.members) {
                        (_, Some(members)) => format!(
                            "the process of group `{}` (pid {}, serving {}) {}: a dead peer",
                            p.role,
                            p.child.id(),
                            members.join(", "),
                            describe(s)
                        ),
                        (Some((command, _)), None) => format!(
                            "foreign participant `{}` ({command}, pid {}) {}{}",
                            p.role,
                            p.child.id(),
                            describe(s),
                            when(out),
                        ),
                        (None, None) => format!(
                            "service `{}` (pid {}) {}",
                            p.role,
                            p.child.id(),
                            describe(s)
                        ),
                    };
                    if let Some(why) = why {
                        death.push_str(&format!("; {why}"));
                        eprintln!("{ns} run: {death}");
                    }
                    if let Some((_, log)) = &p.foreign {
                        death_output = foreign_output(out, log);
                    }
                    first_death = Some((Instant::now(), death));
                }
            }
        }
        started.extend(supervisor.poll_requests());
        let started: Vec<_> = started
            .into_iter()
            .map(|(role, child)| {
                let mut proc = Proc::new(&role, child);
                proc.foreign = foreign_of(&role, proc.child.id(), None, &supervisor.spawned);
                // A group's replacement serves the group's roles.
                proc.members = procs
                    .iter()
                    .find(|p| p.role == role)
                    .and_then(|p| p.members.clone());
                proc
            })
            .collect();
        procs.extend(started);
        if let Some(s) = procs[sched].exit {
            let crashed = s.code().is_none_or(|c| c == PANIC_EXIT);
            let interrupted = INTERRUPTED.load(Ordering::SeqCst);
            let undisturbed = first_death.is_none() && terminated_at.is_none() && !interrupted;
            if let (true, Some(why)) = (
                s.code() == Some(i32::from(START_OVER_EXIT)) && undisturbed,
                scheduler_death.take(),
            ) {
                kill_all(procs, libc::SIGKILL);
                reap(procs, Duration::from_secs(2));
                return Ok(Supervised::StartOver(why));
            }
            if undisturbed && !s.success() && supervisor.restarts() && record_finished(procs) {
                // The recorder exits successfully only after it acknowledged its stop, with
                // every step recorded: nothing is left to the run but ending the rest.
                eprintln!(
                    "{ns} run: the scheduler (pid {}) {} after the recorder had finished the record: the run is complete; ending the other services",
                    procs[sched].child.id(),
                    describe(s)
                );
                ended_after_record = true;
                break;
            }
            if !crashed || !undisturbed {
                break;
            }
            let old_pid = procs[sched].child.id();
            let (exit, seen) = hung_scheduler
                .take()
                .unwrap_or_else(|| (describe(s), crate::scheduler::events::unix_ns()));
            scheduler_death.get_or_insert_with(|| StartOver {
                old_pid: u64::from(old_pid),
                reason: exit.clone(),
                seen_unix_ns: seen,
            });
            match supervisor.on_scheduler_death(u64::from(old_pid), &exit, seen) {
                Death::Restarted(child) => {
                    eprintln!(
                        "{ns} run: the scheduler (pid {old_pid}) {exit}; restarting it (pid {})",
                        child.id()
                    );
                    let mut old = std::mem::replace(&mut procs[sched], Proc::new(SCHEDULER, child));
                    old.excused = true;
                    procs.push(old);
                    watch.restarted();
                }
                Death::Fatal(Some(why)) => {
                    let death = format!("the scheduler (pid {old_pid}) {exit}; {why}");
                    eprintln!("{ns} run: {death}");
                    first_death = Some((Instant::now(), death));
                    break;
                }
                Death::Fatal(None) | Death::Harmless => break,
            }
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
    let stopped_cleanly = procs[sched].exit.is_some_and(|s| s.success());
    if !stopped_cleanly {
        // The scheduler is gone without stopping the run: ask the rest to abort (the
        // recorder flushes) before reaping.
        kill_all(procs, libc::SIGTERM);
    } else if supervisor.restarts() {
        // A replacement started for a death after its predecessor's stop was never bound:
        // nobody stops it.
        for p in procs
            .iter()
            .filter(|p| p.exit.is_none() && supervisor.unbound_replacement(p.child.id().into()))
        {
            // SAFETY: our own unreaped child.
            unsafe { libc::kill(p.child.id() as libc::pid_t, libc::SIGTERM) };
        }
    }
    reap(procs, Duration::from_secs(3));
    if stopped_cleanly && supervisor.restarts() {
        // The scheduler stopped the run: every bound process acknowledged its stop, and the
        // recorder finished the record before its ack. A process that died or hung after
        // that (or a replacement never bound) changes nothing of the run (policy `restart`).
        for p in procs
            .iter_mut()
            .filter(|p| !p.excused && !p.exit.is_some_and(|s| s.success()))
        {
            eprintln!(
                "{ns} run: service `{}` (pid {}) ended after the run's stop ({}): ignored",
                p.role,
                p.child.id(),
                p.exit.map_or_else(|| "ended".to_string(), describe)
            );
            p.excused = true;
        }
    }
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
    // The scheduler's own account of a held run names the role, step and reason.
    let held = std::fs::read_to_string(out.join(FAULT_FILE))
        .ok()
        .filter(|t| !t.trim().is_empty());
    if INTERRUPTED.load(Ordering::SeqCst) {
        // `run held at step K` of the scheduler's account.
        let at = held
            .as_deref()
            .and_then(|t| t.split(':').next())
            .filter(|t| t.starts_with("run held at step "))
            .map(|t| format!(" ({t})"))
            .unwrap_or_default();
        return Err(LaunchError::Interrupted {
            signal: interrupting_signal().to_string(),
            held: at,
        });
    }
    // When the launcher stopped the run (a death it would not restart), its account wins.
    let launcher_stopped = terminated_at.is_some() && first_death.is_some();
    match (sched_ok && all_ok, first_death) {
        (true, _) => Ok(Supervised::Ended),
        (false, None) if ended_after_record => {
            // A replacement's account of the roles gone after their stop is no fault.
            let _ = std::fs::remove_file(out.join(FAULT_FILE));
            Ok(Supervised::Ended)
        }
        (false, _) if held.is_some() && !launcher_stopped => Err(LaunchError::Failed(
            held.unwrap_or_default().trim().to_string(),
        )),
        (false, Some((_, death))) => Err(LaunchError::Failed(if launcher_stopped {
            format!("{death}; the run stopped{death_output}")
        } else {
            format!("{death}; the run stopped (see the scheduler's report above){death_output}")
        })),
        (false, None) => match procs[sched].exit {
            Some(s) if s.code().is_none() => Err(LaunchError::Failed(format!(
                "the scheduler (pid {}) {}; the other services were told to stop and flush",
                procs[sched].child.id(),
                describe(s)
            ))),
            _ => Err(LaunchError::Failed(
                "the run failed (see the scheduler's report above)".to_string(),
            )),
        },
    }
}

/// True if the run's recorder (of its latest epoch) exited successfully: it does so only
/// after acknowledging its stop, the record finished.
fn record_finished(procs: &[Proc]) -> bool {
    procs
        .iter()
        .rev()
        .find(|p| p.role == RECORDER)
        .is_some_and(|p| p.exit.is_some_and(|s| s.success()))
}

/// How [`supervise`] ended.
enum Supervised {
    /// The run ended (successfully: a failure is the error).
    Ended,
    /// The scheduler died before step 0: every process is ended, the start is to begin again.
    StartOver(StartOver),
}

/// The launcher's watch over the scheduler: stopped (SIGSTOP, a debugger) for longer than
/// `bound`, or, in an unpaced run, no new progress line for longer than `bound` (the
/// scheduler rewrites `<run>/progress` every 100 ms while steps go on; the longest it waits
/// without a step is a stage deadline or a replacement's connect deadline), it is hung.
struct SchedulerWatch {
    progress: PathBuf,
    paced: bool,
    bound: Duration,
    last_text: String,
    last_change: Instant,
    stopped_since: Option<Instant>,
    next_check: Instant,
}

impl SchedulerWatch {
    /// Watches a replacement from now on.
    fn restarted(&mut self) {
        self.last_text.clear();
        self.last_change = Instant::now();
        self.stopped_since = None;
    }

    fn new(out: &Path, paced: bool, bound: Duration) -> Self {
        Self {
            progress: crate::base::progress::progress_path(out),
            paced,
            bound,
            last_text: String::new(),
            last_change: Instant::now(),
            stopped_since: None,
            next_check: Instant::now(),
        }
    }

    /// Why the scheduler `pid` counts as hung, if it does (checked every 100 ms).
    fn hung(&mut self, pid: u32) -> Option<String> {
        let now = Instant::now();
        if now < self.next_check {
            return None;
        }
        self.next_check = now + Duration::from_millis(100);
        if crate::platform::procfs::pid_stopped(pid) {
            let since = *self.stopped_since.get_or_insert(now);
            if now.duration_since(since) > self.bound {
                return Some(format!(
                    "was stopped for {:.0} s",
                    now.duration_since(since).as_secs_f64()
                ));
            }
        } else {
            self.stopped_since = None;
        }
        let text = std::fs::read_to_string(&self.progress).unwrap_or_default();
        if text != self.last_text {
            self.last_text = text;
            self.last_change = now;
        } else if !self.paced && now.duration_since(self.last_change) > self.bound {
            return Some(format!(
                "made no progress for {:.0} s",
                now.duration_since(self.last_change).as_secs_f64()
            ));
        }
        None
    }
}

/// File of the run directory where the scheduler writes why it held the run (one line).
pub const FAULT_FILE: &str = "fault.txt";

/// The exit code of a Rust panic: a scheduler ending so crashed (as one a signal ended).
const PANIC_EXIT: i32 = 101;

/// How long the scheduler has, after the launcher saw a child die, to report it itself.
pub const DEAD_PEER_GRACE: Duration = Duration::from_secs(2);

/// Refuses a run whose `exec` roles cannot load the application's C ABI library: the
/// application names none ([`App::cdylib`]), or it is not built. Said before any process
/// starts, instead of by each foreign participant's failure.
fn check_foreign_roles(app: &App, scenario: &Scenario, exe: &Path) -> Result<(), LaunchError> {
    let Some(role) = scenario
        .roles
        .iter()
        .find(|(_, r)| r.exec.is_some())
        .map(|(n, _)| n)
    else {
        return Ok(());
    };
    let ns = app.namespace.as_str();
    match app.cdylib_path(exe) {
        None => Err(LaunchError::ForeignLibrary(format!(
            "role `{role}` is served by `exec` (a participant in C or Python), but {ns} names no C ABI library for it to load: the application calls `App::cdylib(\"lib<crate>.so\")` with the `cdylib` of a crate that calls `lockstep::export_c_abi!` (bus/README.md, \"For a newcomer\")"
        ))),
        Some(lib) if !lib.exists() => Err(LaunchError::ForeignLibrary(format!(
            "role `{role}` is served by `exec`, but {ns}'s C ABI library {} is not built (nor in deps/ beside it): build the crate that calls `lockstep::export_c_abi!`",
            lib.display()
        ))),
        Some(_) => Ok(()),
    }
}
