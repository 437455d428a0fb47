//! `chaos --trials N --seed S --scenario F`: faults processes of real runs and checks that
//! each record still comes out byte-identical to the undisturbed run's.
//!
//! First the reference: the scenario run once, undisturbed, with the trials' flags. Then per
//! trial (planned from the seed, [`plan`]) a run started as a user starts it (`<this binary>
//! run --scenario F --out <trial dir> --on-crash restart --pace P`); when the trial's phase
//! comes (before the first step, at a step, during a live swap or a shadow, near the stop)
//! one or two processes of any role (participants, recorder, scheduler) get SIGKILL or a
//! SIGSTOP that is never continued (held past the hang deadline). The fault goes by pid, to
//! children of that run's launcher only. Once the run has ended its `record/` (`run.mcap`
//! and the CSV export) is compared byte for byte with the reference's.
//!
//! The swaps and shadows are of the same service with the same parameters, which leave the
//! live record as it is wherever they land (the bus's contract for a swap: the candidate
//! restores from the role's last sample; a shadow's commands are not applied): the same
//! undisturbed reference is what every trial is compared with, and the step a swap or shadow
//! took effect at is in the trial's row.
//!
//! Detection (fault to the run noticing it) and recovery (fault to the replacement bound,
//! steps going on) are read from the role events (`<run>/events.jsonl`: `seen_unix_ns`,
//! `bound_unix_ns`); a fault no event answers (e.g. the scheduler's, which stops the run)
//! has none. Each trial ends identical, differs (the first difference named) or run failed
//! (the launcher's reason); the verb exits 1 if any did not end identical. A passing trial's
//! directory is removed at once; a failing one's is kept (moved to `--keep DIR` if given).

pub mod compare;
pub mod plan;
pub mod table;
pub mod trial;

use super::App;
use crate::app::registry::{RECORDER, SCHEDULER};
use crate::scenario::{Overrides, Scenario};
use anyhow::Context;
use plan::{Fault, Phase, PlanSpace};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;
use trial::{RunCommand, TrialSetup};

/// Arguments of `chaos`.
#[derive(Debug, clap::Args)]
pub struct ChaosArgs {
    /// Number of trials.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub trials: u32,
    /// Seed of the trial plan (the same seed plans the same trials).
    #[arg(long)]
    pub seed: u64,
    /// Scenario file.
    #[arg(long)]
    pub scenario: PathBuf,
    /// Roles to fault, comma-separated: role names of the scenario, `recorder`,
    /// `scheduler`, or `participants` for every role of the schedule (default: all).
    #[arg(long, value_delimiter = ',', value_name = "ROLES")]
    pub roles: Vec<String>,
    /// Faults to draw from, comma-separated: kill (SIGKILL), stop (SIGSTOP, not continued).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "FAULTS",
        default_value = "kill,stop"
    )]
    pub faults: Vec<Fault>,
    /// Phases to draw from, comma-separated: start, stepping, swap, shadow, stop.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "PHASES",
        default_value = "start,stepping,swap,shadow,stop"
    )]
    pub phases: Vec<Phase>,
    /// Run length in seconds of the reference and every trial (overrides the scenario).
    #[arg(long = "t-end", value_name = "S")]
    pub t_end: Option<f64>,
    /// Pace of the trials' runs, virtual s per wall s (default: the run lasts about 3 s),
    /// so that a fault lands at its step; the reference runs unpaced.
    #[arg(long, value_name = "F", value_parser = super::run::parse_pace)]
    pub pace: Option<f64>,
    /// One more argument of `run` for the reference and the trials (repeatable), e.g.
    /// `--run-arg=--no-csv`.
    #[arg(long = "run-arg", value_name = "ARG", allow_hyphen_values = true)]
    pub run_args: Vec<String>,
    /// Directory of the reference and the trials' runs (default `runs/<UTC timestamp>-chaos`;
    /// must be new or empty).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Move each failed trial's directory (and then the reference) here.
    #[arg(long, value_name = "DIR")]
    pub keep: Option<PathBuf>,
    /// Also write the tables as markdown to FILE.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// The longest a trial's run may take, s (then it is stopped and counts as failed).
    #[arg(long, default_value_t = 120.0, value_name = "S")]
    pub trial_timeout_s: f64,
}

/// A flag of `chaos` that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ChaosFlagError {
    /// `--roles` names no role of the scenario.
    #[error("--roles: `{name}` is no role of {scenario} (roles: {known}, or `participants`)")]
    UnknownRole {
        /// The name given.
        name: String,
        /// The scenario file.
        scenario: String,
        /// The roles it has.
        known: String,
    },
    /// `--trial-timeout-s` out of range.
    #[error("--trial-timeout-s: {0} is out of range: allowed > 0 ..= 86400 s")]
    Timeout(f64),
    /// The shadow phase asked for, and no role can be shadowed.
    #[error("--phases: no role of {0} can be shadowed (plants cannot): leave `shadow` out")]
    NoShadowable(String),
    /// A `--run-arg` that `chaos` sets itself, or that takes the processes away.
    #[error("--run-arg {0}: {1}")]
    RunArg(String, &'static str),
    /// `--out` holds files already.
    #[error("--out: {0} is not empty: choose a new directory")]
    OutNotEmpty(String),
}

/// The roles `--roles` names (every role if none), in the scenario's order, deduplicated.
fn resolve_roles(
    given: &[String],
    scenario: &Scenario,
) -> Result<(Vec<String>, Vec<String>), ChaosFlagError> {
    let participants: Vec<String> = scenario.stages.iter().flatten().cloned().collect();
    let mut all = participants.clone();
    all.extend([RECORDER.to_string(), SCHEDULER.to_string()]);
    if given.is_empty() {
        return Ok((all, participants));
    }
    let mut chosen = Vec::new();
    for name in given {
        let names: Vec<String> = if name == "participants" {
            participants.clone()
        } else if all.contains(name) {
            vec![name.clone()]
        } else {
            return Err(ChaosFlagError::UnknownRole {
                name: name.clone(),
                scenario: scenario.path.display().to_string(),
                known: all.join(", "),
            });
        };
        chosen.extend(names);
    }
    let roles = all.into_iter().filter(|r| chosen.contains(r)).collect();
    Ok((roles, participants))
}

/// Moves `dir` into `keep` (if given); returns where it is now.
fn keep_dir(dir: &Path, keep: Option<&Path>) -> PathBuf {
    let Some(keep) = keep else {
        return dir.to_path_buf();
    };
    let to = keep.join(dir.file_name().unwrap_or_default());
    match std::fs::create_dir_all(keep).and_then(|()| std::fs::rename(dir, &to)) {
        Ok(()) => to,
        Err(e) => {
            eprintln!(
                "chaos: cannot move {} to {}: {e}; it stays where it is",
                dir.display(),
                to.display()
            );
            dir.to_path_buf()
        }
    }
}

/// The participants of `scenario` that can be shadowed (not plants).
fn shadowable(app: &App, scenario: &Scenario, participants: &[String]) -> Vec<String> {
    participants
        .iter()
        .filter(|r| {
            scenario
                .roles
                .get(*r)
                .and_then(|x| x.entry(&app.registry))
                .is_some_and(|e| !e.leads)
        })
        .cloned()
        .collect()
}

/// Refuses a `--run-arg` that `chaos` sets itself or that takes the processes away.
fn check_run_args(run_args: &[String]) -> Result<(), ChaosFlagError> {
    for arg in run_args {
        let why = match arg.split('=').next().unwrap_or_default() {
            "--in-process" => "chaos faults processes; this runs every role in one",
            "--out" | "--on-crash" | "--pace" | "--scenario" | "--force" => {
                "chaos sets it for each run (see its own flags)"
            }
            "--t-end" => "give it as chaos's --t-end",
            _ => continue,
        };
        return Err(ChaosFlagError::RunArg(arg.clone(), why));
    }
    Ok(())
}

/// Runs the undisturbed reference into `<dir>/run`; returns its `record/`.
fn run_reference(command: &RunCommand, dir: &Path) -> anyhow::Result<PathBuf> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let (log, out) = (dir.join("launcher"), dir.join("run"));
    let status = command
        .spawn(&out, None, &log)
        .and_then(|mut c| c.wait())
        .context("running the reference")?;
    if !status.success() {
        anyhow::bail!(
            "the undisturbed reference run failed ({}): {}; nothing to compare with",
            out.display(),
            trial::failure_reason(Some(status), &log.with_extension("err"))
        );
    }
    Ok(out.join("record"))
}

/// How many times a trial whose fault was not delivered is drawn again before it counts as
/// failed.
const MAX_REDRAWS: usize = 2;

/// The progress line of a finished trial.
fn trial_line(ns: &str, trials: u32, r: &trial::TrialResult) -> String {
    let targets: Vec<String> = r
        .deliveries
        .iter()
        .map(|d| {
            let at = d.step.map_or(String::new(), |s| format!(" at step {s}"));
            format!("{} {}{at}", d.target.fault, d.target.role)
        })
        .collect();
    format!(
        "{ns} chaos: trial {}/{trials} {}: {}: {}",
        r.plan.index + 1,
        r.plan.phase,
        targets.join(", "),
        r.outcome
    )
}

/// Names of `items`, comma-separated.
fn listed<T: std::fmt::Display>(items: &[T]) -> String {
    items
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs the chaos trials and prints the tables.
pub fn run(app: &App, args: &ChaosArgs) -> anyhow::Result<ExitCode> {
    let ns = app.namespace.as_str();
    let overrides = Overrides {
        t_end_s: args.t_end,
        ..Overrides::default()
    };
    let scenario = Scenario::load(&args.scenario, &app.registry, overrides)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let (roles, participants) = resolve_roles(&args.roles, &scenario)?;
    let shadowable = shadowable(app, &scenario, &participants);
    if shadowable.is_empty() && args.phases.contains(&Phase::Shadow) {
        return Err(ChaosFlagError::NoShadowable(scenario.path.display().to_string()).into());
    }
    check_run_args(&args.run_args)?;
    if !(args.trial_timeout_s > 0.0 && args.trial_timeout_s <= 86_400.0) {
        return Err(ChaosFlagError::Timeout(args.trial_timeout_s).into());
    }
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("runs").join(format!("{}-chaos", crate::launcher::utc_timestamp()))
    });
    if std::fs::read_dir(&out).is_ok_and(|mut d| d.next().is_some()) {
        return Err(ChaosFlagError::OutNotEmpty(out.display().to_string()).into());
    }
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let out = std::path::absolute(&out).unwrap_or(out);
    let n_steps = scenario.run.n_steps;
    let virtual_s = n_steps as f64 * scenario.run.dt_s;
    let pace = args.pace.unwrap_or((virtual_s / 3.0).clamp(1e-3, 1e6));
    let mut extra: Vec<OsString> = Vec::new();
    if let Some(t) = args.t_end {
        extra.extend(["--t-end".into(), t.to_string().into()]);
    }
    extra.extend(args.run_args.iter().map(OsString::from));
    let command = RunCommand {
        exe: std::env::current_exe().context("finding this binary")?,
        scenario: std::path::absolute(&args.scenario).unwrap_or_else(|_| args.scenario.clone()),
        extra,
    };

    let reference = out.join("reference");
    eprintln!(
        "{ns} chaos: reference run of {} ({n_steps} steps) in {}",
        scenario.name,
        reference.display()
    );
    let reference_record = run_reference(&command, &reference)?;
    let heading = format!(
        "`{ns} chaos --trials {} --seed {}`: scenario {} ({n_steps} steps of {} s), trials paced at {pace:.3} virtual s per wall s, every run `--on-crash restart`; roles {}; faults {}; phases {}.",
        args.trials,
        args.seed,
        scenario.name,
        scenario.run.dt_s,
        listed(&roles),
        listed(&args.faults),
        listed(&args.phases),
    );
    let space = PlanSpace {
        roles,
        participants,
        shadowable,
        faults: args.faults.clone(),
        phases: args.phases.clone(),
        n_steps,
    };
    let setup = TrialSetup {
        run: &command,
        pace,
        timeout: Duration::from_secs_f64(args.trial_timeout_s),
        reference: &reference_record,
    };
    let mut results = Vec::new();
    for first in &plan::plan(args.seed, args.trials, &space) {
        let dir = out.join(format!("trial-{:05}", first.index));
        let (mut p, mut redrawn) = (first.clone(), Vec::new());
        let mut r = loop {
            let r = trial::run_trial(&setup, &p, &dir);
            match &r.outcome {
                trial::Outcome::Undelivered(_) if redrawn.len() < MAX_REDRAWS => {
                    eprintln!("{}: re-drawn", trial_line(ns, args.trials, &r));
                    redrawn.push(r.outcome.to_string());
                    if let Err(e) = std::fs::remove_dir_all(&dir) {
                        eprintln!("{ns} chaos: cannot remove {}: {e}", dir.display());
                    }
                    p = plan::redraw(args.seed, first, redrawn.len() as u32, &space);
                }
                _ => break r,
            }
        };
        r.redrawn = redrawn;
        let mut line = trial_line(ns, args.trials, &r);
        if r.outcome.is_failure() {
            let at = keep_dir(&dir, args.keep.as_deref());
            line.push_str(&format!(" (kept in {})", at.display()));
        } else if let Err(e) = std::fs::remove_dir_all(&dir) {
            eprintln!("{ns} chaos: cannot remove {}: {e}", dir.display());
        }
        eprintln!("{line}");
        results.push(r);
    }
    let failed = results.iter().filter(|r| r.outcome.is_failure()).count();
    if failed == 0 {
        std::fs::remove_dir_all(&reference)
            .with_context(|| format!("removing {}", reference.display()))?;
        let _ = std::fs::remove_dir(&out);
    } else {
        let at = keep_dir(&reference, args.keep.as_deref());
        eprintln!(
            "{ns} chaos: {failed} of {} trials failed; the reference is kept in {}",
            results.len(),
            at.display()
        );
    }

    let summary = table::summary_table(&results);
    println!("{heading}\n\n{summary}");
    if let Some(path) = &args.report {
        let md = format!(
            "{heading}\n\nA trial is identical when every fault drawn for it was delivered (signalled to a pid of the run) and answered (a role event replaced that pid: its detection time), and the run completed with a `record/` (`run.mcap`, the CSV export) byte-identical to the undisturbed run's; a trial whose fault was not delivered or not answered is drawn again (the same role and phase; at most twice, the trial table's last column says why) and fails (`fault not delivered`) if no draw delivers it, so no trial is identical without its fault; the swaps and shadows are of the same service with the same parameters, so the undisturbed run is their reference too. Detection: fault to the run noticing it; recovery: fault to the replacement bound (the role event's times); `-`: no event answered the fault. A trial with two targets counts in both rows.\n\n{summary}\n### Trials\n\n{}",
            table::trial_table(&results)
        );
        std::fs::write(path, md).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
