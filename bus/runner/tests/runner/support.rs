//! What the runner's tests share: the `lockstep` binary, scratch directories, runs and their
//! records.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

pub const EXE: &str = env!("CARGO_BIN_EXE_lockstep");

pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A directory of this test process, removed when the test passes.
pub struct Scratch(pub PathBuf);

impl Scratch {
    pub fn new(name: &str) -> Self {
        let d = std::env::temp_dir().join(format!("lockstep-runner-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Self(d)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// PATH with the venv's `python3` (where lockstep-bus is installed) first.
pub fn venv_path() -> String {
    let venv_bin = repo().join(".venv/bin");
    format!(
        "{}:{}",
        venv_bin.display(),
        std::env::var("PATH").unwrap_or_default()
    )
}

/// `lockstep run --scenario S --out D EXTRA...`, to its end.
pub fn run(scenario: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(EXE)
        .arg("run")
        .arg("--scenario")
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .args(extra)
        .env("PATH", venv_path())
        .output()
        .expect("spawn lockstep")
}

/// A paced run (`--pace 4`), started: the caller waits for it.
pub fn start_paced(scenario: &Path, out: &Path) -> Child {
    Command::new(EXE)
        .args(["run", "--pace", "4", "--scenario"])
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .env("PATH", venv_path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn manifest(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap()
}

/// Every file of a run's record, by name.
pub fn record(out: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(out.join("record"))
        .unwrap()
        .flatten()
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

pub fn wait_for_step(run_dir: &Path, k: u64) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while Instant::now() < deadline {
        if lockstep::base::progress::Progress::read(run_dir).is_some_and(|p| p.step >= k) {
            return;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    panic!("the run in {} did not reach step {k}", run_dir.display());
}

extern "C" {
    #[link_name = "kill"]
    fn libc_kill(pid: i32, sig: i32) -> i32;
}

/// SIGKILLs the process of `role` in the run `out` (a child of a run this test started);
/// returns its pid.
pub fn kill_role(out: &Path, role: &str) -> u64 {
    let pid = manifest(out)["pids"][role].as_i64().unwrap();
    // SAFETY: kill(2) on a pid of the run this test started.
    assert_eq!(unsafe { libc_kill(pid as i32, 9) }, 0);
    pid as u64
}

/// `lockstep swap ROLE --run OUT ARGS...`, which must succeed.
pub fn swap(out: &Path, role: &str, args: &[&str]) {
    let o = Command::new(EXE)
        .args(["swap", role, "--run"])
        .arg(out)
        .args(args)
        .env("PATH", venv_path())
        .output()
        .unwrap();
    assert!(o.status.success(), "swap {role} {args:?}: {}", stderr(&o));
}

/// The run in `out` had exactly one event: `role` restarted after its process `pid` was
/// killed, at a step at or after `from` (and before the run's `n_steps`).
pub fn assert_restarted_once(out: &Path, role: &str, pid: u64, from: u64) {
    let events = lockstep::scheduler::read_events(out);
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(
        (events[0].kind, events[0].role.as_str(), events[0].old_pid),
        (lockstep::scheduler::EventKind::Restart, role, pid),
        "{events:?}"
    );
    let n = manifest(out)["n_steps"].as_u64().unwrap();
    assert!((from..n).contains(&events[0].step), "{events:?}");
}
