//! Helpers for the end-to-end tests: scratch directories, scenario variants, running the
//! fixture binary, reading records.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicU32, Ordering};

/// The fixture scenario text.
#[must_use]
pub fn fixture_scenario() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenarios/bus-fixture.toml"),
    )
    .expect("bus/tests/scenarios/bus-fixture.toml")
}

/// A scratch directory, removed when dropped unless the test is failing (kept to inspect).
#[derive(Debug)]
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// A fresh scratch directory under the system temp dir.
#[must_use]
pub fn scratch(name: &str) -> Scratch {
    static N: AtomicU32 = AtomicU32::new(0);
    let dir = std::env::temp_dir().join(format!(
        "refuel-tests-{}-{}-{name}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    Scratch(dir)
}

/// Writes `text` as `<dir>/<name>.toml`.
#[must_use]
pub fn write_scenario(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write scenario");
    path
}

/// Runs `exe run --scenario <scenario> --out <out> <extra...>`.
#[must_use]
pub fn run(exe: &str, scenario: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(exe)
        .arg("run")
        .arg("--scenario")
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("spawn the fixture binary")
}

/// Every file of `<out>/record/`, by name.
///
/// # Panics
/// If `<out>/record/` is missing, unreadable or holds no file: a run that left no record
/// never passes as one with an empty record (two missing records would compare equal).
#[must_use]
pub fn read_record(out: &Path) -> BTreeMap<String, Vec<u8>> {
    let dir = out.join("record");
    let entries = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("the run left no record: cannot read {}: {e}", dir.display()));
    let record: BTreeMap<String, Vec<u8>> = entries
        .map(|e| {
            let e = e.unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()));
            let bytes = std::fs::read(e.path())
                .unwrap_or_else(|err| panic!("cannot read {}: {err}", e.path().display()));
            (e.file_name().to_string_lossy().into_owned(), bytes)
        })
        .collect();
    assert!(
        !record.is_empty(),
        "the run left an empty record: {} holds no file",
        dir.display()
    );
    record
}

/// The run's manifest.
#[must_use]
pub fn manifest(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("manifest.json")).expect("manifest.json");
    serde_json::from_str(&text).expect("manifest is JSON")
}

/// Parses a record CSV into header and rows of fields.
#[must_use]
pub fn csv(bytes: &[u8]) -> (Vec<String>, Vec<Vec<String>>) {
    let text = String::from_utf8(bytes.to_vec()).expect("UTF-8 record");
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(str::to_string)
        .collect();
    (
        header,
        lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect(),
    )
}

/// stderr of a finished command, as text.
#[must_use]
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The fixture binary's namespace on the bus.
pub const NAMESPACE: &str = "refuel-fixture";

/// A fresh isolation in the fixture's namespace (tests that run the bus in threads).
#[must_use]
pub fn isolation() -> lockstep::BusIsolation {
    lockstep::BusIsolation::fresh(&lockstep::Namespace::new(NAMESPACE).expect("valid"))
}
