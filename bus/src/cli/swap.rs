//! `swap ROLE [--run RUN]`: asks the launcher of a running run to start a candidate for a
//! role; the scheduler binds it at the next step boundary after its hello (the old process
//! gets a stop tick of its own epoch and exits cleanly) and the candidate's first step
//! restores from the role's last sample on the bus (see the supervisor (`supervisor.rs`) for the request
//! channel, [`crate::transport::mailbox`] for the state). Waits for the outcome and prints it.
//!
//! `--set key=value` (repeatable) starts the candidate with those parameters of the role's
//! service changed (the value is a TOML literal: `3`, `0.5`, `"text"`, `[1, 2]`); a value the
//! service refuses makes the candidate's hello a refusal, and the old process keeps the role.

use super::App;
use crate::launcher::supervisor::{requests_dir, SwapRequest, SwapSpawned};
use crate::scenario::{Overrides, Scenario};
use crate::scheduler::{read_events, EventKind};
use crate::step::participant::BuildContext;
use anyhow::{bail, Context};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Arguments of `swap`.
#[derive(Debug, clap::Args)]
pub struct SwapArgs {
    /// Role to swap (e.g. `receiver-control`).
    pub role: String,
    /// The run.
    #[command(flatten)]
    pub run: crate::cli::run_dir::RunDir,
    /// A parameter of the role's service to change in the candidate, `KEY=VALUE` (VALUE a
    /// TOML literal); repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_set)]
    pub set: Vec<(String, toml::Value)>,
    /// Serve the role by this foreign command in the candidate (a participant in another
    /// language, words split at spaces, started in the scenario's directory), e.g.
    /// `--exec "python3 controller.py"`.
    #[arg(long, value_name = "CMD", conflicts_with = "no_exec")]
    pub exec: Option<String>,
    /// Serve the role by the service's own (Rust) implementation in the candidate, whatever
    /// command served it before.
    #[arg(long)]
    pub no_exec: bool,
    /// Binary to run the candidate with (a user's build); default this one.
    #[arg(long)]
    pub exe: Option<PathBuf>,
    /// Run the candidate as a shadow: beside the live process, on the same inputs, its
    /// commands recorded in `<run>/shadow/` and not applied (divergence at the end of the run
    /// in `<run>/shadow/divergence.md`).
    #[arg(long, conflicts_with = "promote")]
    pub shadow: bool,
    /// Make the role's shadow live at the next step boundary (its state carries over).
    #[arg(long)]
    pub promote: bool,
    /// How long to wait for the outcome, s.
    #[arg(long, default_value_t = 30.0)]
    pub timeout_s: f64,
}

/// Parses `KEY=VALUE`, VALUE a TOML literal (a bare word is taken as a string).
pub fn parse_set(s: &str) -> Result<(String, toml::Value), String> {
    let (key, value) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}` is not KEY=VALUE"))?;
    let key = key.trim();
    if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(format!("`{key}` is not a parameter name"));
    }
    let value = value.trim();
    let parsed = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    Ok((key.to_string(), parsed))
}

/// What a candidate changes in its role's scenario entry.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RoleChange {
    /// `params.<key> = value`.
    pub set: Vec<(String, toml::Value)>,
    /// `Some(Some(cmd))`: `exec = cmd`; `Some(None)`: no `exec`; `None`: as it is.
    pub exec: Option<Option<Vec<String>>>,
}

impl RoleChange {
    /// True if nothing changes.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.set.is_empty() && self.exec.is_none()
    }
}

/// The scenario `base` with `change` applied to `role`, written beside the request `id` of
/// `run`; returns its path.
pub fn scenario_with_change(
    base: &Path,
    run: &Path,
    role: &str,
    change: &RoleChange,
    id: &str,
) -> anyhow::Result<PathBuf> {
    let path = base;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut doc: toml::Table =
        toml::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let entry = doc
        .get_mut("roles")
        .and_then(|r| r.get_mut(role))
        .and_then(toml::Value::as_table_mut)
        .with_context(|| format!("{}: no [roles.{role}]", path.display()))?;
    match &change.exec {
        Some(Some(cmd)) => {
            let words = cmd.iter().cloned().map(toml::Value::String).collect();
            entry.insert("exec".into(), toml::Value::Array(words));
        }
        Some(None) => {
            entry.remove("exec");
        }
        None => {}
    }
    let params = entry
        .entry("params")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let params = params
        .as_table_mut()
        .with_context(|| format!("{}: roles.{role}.params is not a table", path.display()))?;
    for (key, value) in &change.set {
        params.insert(key.clone(), value.clone());
    }
    let out = requests_dir(run).join(format!("{id}.scenario.toml"));
    std::fs::write(&out, toml::to_string(&doc)?)
        .with_context(|| format!("writing {}", out.display()))?;
    Ok(out)
}

/// Builds the candidate's role from its scenario once, as the launcher does before a run: a
/// parameter the service refuses (an unknown key, a value out of its limits) is named here,
/// before any process starts.
fn check_candidate(app: &App, scenario: &Path, role: &str) -> anyhow::Result<()> {
    let sc = Scenario::load(scenario, &app.registry, Overrides::default())
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let r = sc
        .roles
        .get(role)
        .with_context(|| format!("the scenario has no role `{role}`"))?;
    let entry = r
        .entry(&app.registry)
        .with_context(|| format!("unknown service `{}`", r.service))?;
    let ctx = BuildContext {
        role: role.to_string(),
        dt_s: sc.run.dt_s,
        scenario_path: sc.path.clone(),
        params: r.params.clone(),
    };
    let ports = crate::step::stepper::RolePorts {
        reads: r.reads.clone(),
        writes: r.writes.clone(),
        restore_from: None,
    };
    entry
        .check(&ctx, &ports)
        .map_err(|e| anyhow::anyhow!("{e}"))
}

/// Sends the request, waits for the scheduler's verdict, prints it.
pub fn run(app: &App, args: &SwapArgs) -> anyhow::Result<ExitCode> {
    let ns = &app.namespace;
    let run = args.run.resolve()?;
    let manifest_path = run.join("manifest.json");
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&manifest_path)
            .with_context(|| format!("reading {}", manifest_path.display()))?,
    )
    .with_context(|| format!("parsing {}", manifest_path.display()))?;
    if manifest["result"] != "running" || manifest["mode"] != "multi-process" {
        bail!(
            "{} is not a running multi-process run (result: {}, mode: {})",
            run.display(),
            manifest["result"],
            manifest["mode"]
        );
    }
    let dir = requests_dir(&run);
    crate::base::trust::create_private_dir(&dir)
        .with_context(|| format!("creating {}", dir.display()))?;
    let id = format!(
        "{:020}-{}",
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos()),
        std::process::id()
    );
    let change = RoleChange {
        set: args.set.clone(),
        exec: match (&args.exec, args.no_exec) {
            (Some(cmd), _) => Some(Some(cmd.split_whitespace().map(str::to_string).collect())),
            (None, true) => Some(None),
            (None, false) => None,
        },
    };
    if args.promote && !change.is_empty() {
        bail!("--promote makes the shadow's own configuration live; it takes no --set, --exec or --no-exec");
    }
    let scenario = if change.is_empty() {
        None
    } else {
        // Relative `exec` paths and data files resolve against the run's scenario copy's
        // directory, so the candidate's scenario is written there too.
        Some(scenario_with_change(
            &run.join("scenario.toml"),
            &run,
            &args.role,
            &change,
            &id,
        )?)
    };
    if let Some(candidate) = &scenario {
        if let Err(e) = check_candidate(app, candidate, &args.role) {
            let old = manifest["pids"][&args.role].as_u64().unwrap_or(0);
            eprintln!(
                "{ns} swap: refused the candidate for `{}`: {e}; pid {old} keeps the role",
                args.role
            );
            return Ok(ExitCode::from(2));
        }
    }
    let exe = args
        .exe
        .as_ref()
        .map(|e| std::fs::canonicalize(e).with_context(|| format!("--exe {}", e.display())))
        .transpose()?;
    let request = SwapRequest {
        role: args.role.clone(),
        exe,
        scenario,
        shadow: args.shadow,
        promote: args.promote,
    };
    let tmp = dir.join(format!("{id}.tmp"));
    std::fs::write(&tmp, serde_json::to_string(&request)?)?;
    std::fs::rename(&tmp, dir.join(format!("{id}.request.json")))?;
    let deadline = Instant::now() + Duration::from_secs_f64(args.timeout_s);
    let answer = dir.join(format!("{id}.spawned.json"));
    let spawned: SwapSpawned = loop {
        if let Ok(text) = std::fs::read_to_string(&answer) {
            break serde_json::from_str(&text)?;
        }
        if Instant::now() > deadline {
            bail!("the launcher of {} did not take the request", run.display());
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    if let Some(e) = spawned.error {
        bail!("{e}");
    }
    eprintln!(
        "{ns} swap: candidate for `{}` started (pid {}, epoch {})",
        args.role, spawned.pid, spawned.epoch
    );
    loop {
        if let Some(e) = read_events(&run)
            .into_iter()
            .find(|e| e.new_pid == spawned.pid)
        {
            return match e.kind {
                EventKind::Refused => {
                    eprintln!(
                        "{ns} swap: refused `{}` candidate pid {} at step {}: {}; pid {} keeps the role",
                        args.role, spawned.pid, e.step, e.reason, e.old_pid
                    );
                    Ok(ExitCode::from(2))
                }
                EventKind::Shadow => {
                    println!(
                        "{ns} swap: shadow of `{}` is pid {} (epoch {}) from step {}, beside pid {}",
                        args.role, spawned.pid, spawned.epoch, e.step, e.old_pid
                    );
                    Ok(ExitCode::SUCCESS)
                }
                _ => {
                    println!(
                        "{ns} swap: `{}` bound to pid {} (epoch {}) from step {}; pid {} retired",
                        args.role, spawned.pid, spawned.epoch, e.step, e.old_pid
                    );
                    Ok(ExitCode::SUCCESS)
                }
            };
        }
        let ended = std::fs::read_to_string(&manifest_path)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .is_some_and(|m| m["result"] != "running");
        if ended && read_events(&run).iter().all(|e| e.new_pid != spawned.pid) {
            bail!(
                "the run ended before candidate pid {} was bound; nothing was swapped",
                spawned.pid
            );
        }
        if Instant::now() > deadline {
            bail!(
                "no verdict on candidate pid {} within {} s",
                spawned.pid,
                args.timeout_s
            );
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}
