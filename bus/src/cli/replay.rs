//! `replay RUN [--pace F] [--out DIR]`: publishes a recorded run (`RUN/record/run.mcap`) on a
//! fresh bus, with the same topics and types, at F virtual seconds per wall second, so the
//! live tools (`topic`, with `--run DIR`) and outside clients (the Python package,
//! `open_run(DIR)`) can watch it again. `DIR` (default `RUN/replay`) gets a manifest like a
//! run's (mode `replay`); the bus's files are removed at the end.

use super::App;
use crate::base::isolation::BusIsolation;
use crate::record::{RecordFile, SampleWriter};
use crate::transport::ports::create_node;
use anyhow::Context;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Arguments of `replay`.
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The run whose record to play (its `record/run.mcap`).
    #[command(flatten)]
    pub run: crate::cli::run_dir::RunDir,
    /// Virtual seconds per wall second.
    #[arg(long, default_value_t = 1.0, value_parser = super::run::parse_pace)]
    pub pace: f64,
    /// Directory of the replay's manifest (default `RUN/replay`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl ReplayArgs {
    /// The directory of the replay's manifest: `--out`, else `RUN/replay`.
    #[must_use]
    pub fn out_dir(&self, run: &Path) -> PathBuf {
        self.out.clone().unwrap_or_else(|| run.join("replay"))
    }
}

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_interrupt(_: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
}

fn write_manifest(
    out: &Path,
    record: &RecordFile,
    run: &Path,
    iso: &BusIsolation,
    result: &str,
) -> anyhow::Result<()> {
    let facts = record.facts();
    let manifest = serde_json::json!({
        "scenario": { "name": facts.get("scenario"), "path": "" },
        "mode": "replay",
        "replay_of": run.display().to_string(),
        "topics": record.channels().iter().map(|c| serde_json::json!({"name": c.topic, "writer": c.writer, "type_name": c.type_name})).collect::<Vec<_>>(),
        "dt_s": record.dt_s()?,
        "n_steps": facts.get("n_steps").and_then(|n| n.parse::<u64>().ok()),
        "iceoryx2": { "prefix": iso.prefix, "root_path": iso.root.display().to_string() },
        "pids": { "replay": std::process::id() },
        "result": result,
    });
    let path = out.join("manifest.json");
    std::fs::write(&path, serde_json::to_string_pretty(&manifest)? + "\n")
        .with_context(|| format!("writing {}", path.display()))
}

struct Remove(BusIsolation);

impl Drop for Remove {
    fn drop(&mut self) {
        self.0.remove_files();
    }
}

/// Plays the record.
pub fn run(app: &App, args: &ReplayArgs) -> anyhow::Result<ExitCode> {
    let run = args.run.resolve()?;
    let record = RecordFile::open_run(&run)?;
    let out = args.out_dir(&run);
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    crate::launcher::logs::log_to(&out, "replay");
    let iso = BusIsolation::fresh(&app.namespace);
    let guard = Remove(iso.clone());
    let config = iso.config().map_err(|e| anyhow::anyhow!("{e}"))?;
    let node = create_node::<iceoryx2::prelude::ipc::Service>("replay", &config)?;
    let mut writers: BTreeMap<u16, Box<dyn SampleWriter>> = BTreeMap::new();
    for c in record.channels() {
        let entry =
            crate::cli::run_dir::topic_entry(app, &run, &c.type_name).with_context(|| {
                format!(
                    "{}: channel `{}` (type {})",
                    record.path().display(),
                    c.topic,
                    c.type_name
                )
            })?;
        writers.insert(c.id, entry.writer(&node, &c.topic)?);
    }
    write_manifest(&out, &record, &run, &iso, "running")?;
    // SAFETY: the handler only stores to an atomic.
    unsafe {
        libc::signal(
            libc::SIGINT,
            on_interrupt as *const () as libc::sighandler_t,
        )
    };
    let start = Instant::now();
    let mut published = 0u64;
    let mut failed: Option<String> = None;
    record.messages(|c, log_time, payload| {
        if failed.is_some() || STOP.load(Ordering::Relaxed) {
            return;
        }
        let due = Duration::from_secs_f64(log_time as f64 * 1e-9 / args.pace);
        let now = start.elapsed();
        if due > now {
            std::thread::sleep(due - now);
        }
        if let Some(w) = writers.get_mut(&c.id) {
            let size = w.size();
            match payload.get(..size).map(|b| w.publish(b)) {
                Some(Ok(())) => published += 1,
                Some(Err(e)) => failed = Some(e),
                None => {
                    failed = Some(format!(
                        "a message of `{}` is shorter than its sample",
                        c.topic
                    ))
                }
            }
        }
    })?;
    let result = match (&failed, STOP.load(Ordering::Relaxed)) {
        (Some(e), _) => format!("failed: {e}"),
        (None, true) => format!("interrupted after {published} samples"),
        (None, false) => format!("completed {published} samples"),
    };
    tracing::info!("replay {result}");
    write_manifest(&out, &record, &run, &iso, &result)?;
    drop(writers);
    drop(node);
    drop(guard);
    println!(
        "{} replay: {result} of {} in {:.2} s",
        app.namespace,
        run.display(),
        start.elapsed().as_secs_f64()
    );
    match failed {
        Some(e) => Err(anyhow::anyhow!(e)),
        None => Ok(ExitCode::SUCCESS),
    }
}
