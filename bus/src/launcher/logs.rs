//! Per-process log files: every process of a run logs through `tracing` to
//! `<run>/logs/<name>.log` (`launcher`, `scheduler`, `<role>`, `<role>@<epoch>` for a process
//! swapped in or restarted, `<role>.shadow@<epoch>`), iceoryx2's own log routed there too;
//! the console keeps the launcher's summary. `logs ROLE` prints them.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, Once};

/// The log directory of a run.
#[must_use]
pub fn log_dir(run_dir: &Path) -> PathBuf {
    run_dir.join("logs")
}

/// The log file of process `name` in a run.
#[must_use]
pub fn log_path(run_dir: &Path, name: &str) -> PathBuf {
    log_dir(run_dir).join(format!("{name}.log"))
}

/// The file this process logs to (swapped when one process runs several runs, `run --all`).
static FILE: Mutex<Option<File>> = Mutex::new(None);
static INSTALL: Once = Once::new();

struct FileWriter;

impl Write for FileWriter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match FILE.lock().ok().as_deref_mut().and_then(Option::as_mut) {
            Some(f) => f.write(buf),
            None => Ok(buf.len()),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match FILE.lock().ok().as_deref_mut().and_then(Option::as_mut) {
            Some(f) => f.flush(),
            None => Ok(()),
        }
    }
}

/// iceoryx2's log, forwarded to `tracing`.
struct Iceoryx2ToTracing;

impl iceoryx2_log::Log for Iceoryx2ToTracing {
    fn log(
        &self,
        level: iceoryx2_log::LogLevel,
        origin: core::fmt::Arguments,
        message: core::fmt::Arguments,
    ) {
        use iceoryx2_log::LogLevel as L;
        match level {
            L::Trace | L::Debug => tracing::debug!(target: "iceoryx2", "{origin}: {message}"),
            L::Info => tracing::info!(target: "iceoryx2", "{origin}: {message}"),
            L::Warn => tracing::warn!(target: "iceoryx2", "{origin}: {message}"),
            L::Error | L::Fatal => tracing::error!(target: "iceoryx2", "{origin}: {message}"),
        }
    }
}

static ICEORYX2_LOG: Iceoryx2ToTracing = Iceoryx2ToTracing;

/// Makes this process log to `<run>/logs/<name>.log` (appended: a role's restarts add to
/// it). The first call installs the subscriber and routes iceoryx2's log (warnings and
/// worse) into it; a later call moves the log to another file. A log that cannot be opened
/// is reported on stderr and the process goes on without one.
pub fn log_to(run_dir: &Path, name: &str) {
    let path = log_path(run_dir, name);
    let file = std::fs::create_dir_all(log_dir(run_dir)).and_then(|()| {
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
    });
    match file {
        Ok(f) => {
            if let Ok(mut slot) = FILE.lock() {
                *slot = Some(f);
            }
        }
        Err(e) => eprintln!("cannot open the log {}: {e}", path.display()),
    }
    INSTALL.call_once(|| {
        let _ = tracing_subscriber::fmt()
            .with_writer(|| FileWriter)
            .with_ansi(false)
            .with_target(true)
            .with_max_level(tracing::Level::INFO)
            .try_init();
        iceoryx2_log::set_logger(&ICEORYX2_LOG);
        iceoryx2_log::set_log_level(iceoryx2_log::LogLevel::Warn);
    });
    tracing::info!(
        pid = std::process::id(),
        "{name} started: {}",
        std::env::args().collect::<Vec<_>>().join(" ")
    );
}

/// The log files of `role` in a run, oldest process first: `<role>.log`, then the swapped-in
/// and restarted processes `<role>@<epoch>.log` by epoch, then shadows.
#[must_use]
pub fn role_logs(run_dir: &Path, role: &str) -> Vec<PathBuf> {
    let mut found: Vec<(u32, u8, PathBuf)> = std::fs::read_dir(log_dir(run_dir))
        .map(|rd| {
            rd.flatten()
                .filter_map(|e| {
                    let name = e.file_name().to_string_lossy().into_owned();
                    let stem = name.strip_suffix(".log")?;
                    let (base, epoch) = stem.split_once('@').unwrap_or((stem, "0"));
                    let (base, shadow) = match base.strip_suffix(".shadow") {
                        Some(b) => (b, 1),
                        None => (base, 0),
                    };
                    (base == role).then(|| (epoch.parse().unwrap_or(0), shadow, e.path()))
                })
                .collect()
        })
        .unwrap_or_default();
    found.sort();
    found.into_iter().map(|(_, _, p)| p).collect()
}
