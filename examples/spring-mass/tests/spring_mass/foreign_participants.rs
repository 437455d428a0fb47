//! Participants in Python and C on the bus's C ABI: each serves the controller role in
//! lockstep and records exactly what the Rust controller records; live swaps between the
//! languages and a crash of the Python process leave the record as it was; a misbehaving
//! Python participant gets the faults a Rust one gets.

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

pub(crate) const EXE: &str = env!("CARGO_BIN_EXE_spring-mass");

pub(crate) fn example() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub(crate) struct Scratch(pub(crate) PathBuf);

impl Scratch {
    pub(crate) fn new(name: &str) -> Self {
        let d = std::env::temp_dir().join(format!("spring-mass-{}-{name}", std::process::id()));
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

/// The example's scenario with the controller's `exec` set to `exec` (None: the Rust one)
/// and `[run]` lines added, written into `dir` (the example's directory for relative paths).
pub(crate) fn scenario(dir: &Path, name: &str, exec: Option<&[&str]>, run_extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(example().join("scenario.toml")).unwrap();
    let mut text = text.replace(
        "t_end_s = 10.0       # 1 000 steps",
        &format!("t_end_s = 10.0\n{run_extra}"),
    );
    if let Some(cmd) = exec {
        let words: Vec<String> = cmd.iter().map(|w| format!("{w:?}")).collect();
        text = text.replace(
            "service = \"pd-controller\"",
            &format!("service = \"pd-controller\"\nexec = [{}]", words.join(", ")),
        );
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

pub(crate) fn run(scenario: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(EXE)
        .arg("run")
        .arg("--scenario")
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("spawn spring-mass")
}

pub(crate) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub(crate) fn record_hash(out: &Path) -> String {
    let mut h = Sha256::new();
    for topic in ["force.csv", "mass-state.csv"] {
        h.update(std::fs::read(out.join("record").join(topic)).expect("record"));
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

fn rows(out: &Path, topic: &str) -> usize {
    std::fs::read_to_string(out.join("record").join(format!("{topic}.csv")))
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

fn python_exec() -> Vec<String> {
    vec![
        "python3".into(),
        example().join("python/controller.py").display().to_string(),
    ]
}

pub(crate) fn reference(dir: &Path) -> String {
    let out = dir.join("rust");
    let o = run(&scenario(dir, "rust", None, ""), &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(rows(&out, "force"), 1000);
    record_hash(&out)
}

#[test]
fn python_controller_records_the_rust_controllers_bytes_in_lockstep() {
    let dir = Scratch::new("python");
    let want = reference(&dir.0);
    let py = python_exec();
    let py: Vec<&str> = py.iter().map(String::as_str).collect();
    let s = scenario(&dir.0, "python", Some(&py), "");
    for i in 0..2 {
        let out = dir.0.join(format!("python-{i}"));
        let o = run(&s, &out, &[]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(record_hash(&out), want, "python run {i}");
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap())
                .unwrap();
        assert_eq!(m["roles"]["controller"]["exec"][0], "python3");
    }
}

#[test]
fn c_controller_records_the_rust_controllers_bytes_in_lockstep() {
    let dir = Scratch::new("c");
    let want = reference(&dir.0);
    let bin = dir.0.join("controller");
    let cc = Command::new("cc")
        .args(["-std=c11", "-O2", "-Wall", "-Werror", "-I"])
        .arg(example().join("../../bus/include"))
        .arg("-I")
        .arg(example().join("generated"))
        .arg("-o")
        .arg(&bin)
        .arg(example().join("c/controller.c"))
        .arg("-ldl")
        .output()
        .expect("a C compiler `cc`");
    assert!(
        cc.status.success(),
        "{}",
        String::from_utf8_lossy(&cc.stderr)
    );
    let exec = bin.display().to_string();
    let s = scenario(&dir.0, "c", Some(&[exec.as_str()]), "");
    let out = dir.0.join("c-run");
    let o = run(&s, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(record_hash(&out), want);
}

fn swap(run_dir: &Path, args: &[&str]) {
    let o = Command::new(EXE)
        .args(["swap", "controller", "--run"])
        .arg(run_dir)
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "swap {args:?}: {}", stderr(&o));
}

pub(crate) fn wait_for_step(run_dir: &Path, k: u64) {
    let deadline = Instant::now() + Duration::from_secs(30);
    while Instant::now() < deadline {
        let step = lockstep::base::progress::Progress::read(run_dir).map_or(0, |p| p.step);
        if step >= k {
            return;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    panic!("the run in {} did not reach step {k}", run_dir.display());
}

pub(crate) fn start(scenario: &Path, out: &Path, pace: &str) -> Child {
    Command::new(EXE)
        .arg("run")
        .arg("--scenario")
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .args(["--pace", pace])
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap()
}

#[test]
fn live_swaps_rust_to_python_to_rust_leave_the_record_as_without_swaps() {
    let dir = Scratch::new("swap");
    let want = reference(&dir.0);
    let out = dir.0.join("swapped");
    let child = start(&scenario(&dir.0, "live", None, ""), &out, "4");
    wait_for_step(&out, 150);
    let py = python_exec().join(" ");
    swap(&out, &["--exec", &py]);
    wait_for_step(&out, 500);
    swap(&out, &["--no-exec"]);
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let events = lockstep::scheduler::read_events(&out);
    assert_eq!(events.len(), 2, "{events:?}");
    assert!(
        events[0].step < events[1].step && events[1].step < 1000,
        "{events:?}"
    );
    // Both swaps of the controller; the first bound the Python process, the second a
    // process running no foreign command (the Rust controller).
    for e in &events {
        assert_eq!(
            (e.kind, e.role.as_str()),
            (lockstep::scheduler::EventKind::Swap, "controller"),
            "{events:?}"
        );
    }
    assert!(events[0].step >= 150 && events[1].step >= 500, "{events:?}");
    let m = manifest(&out);
    let epochs = m["epochs"].as_array().unwrap();
    assert_eq!(epochs.len(), 2, "{epochs:?}");
    assert_eq!(
        epochs[0]["pid"].as_u64(),
        Some(events[0].new_pid),
        "{epochs:?}"
    );
    assert_eq!(
        epochs[0]["exec"],
        serde_json::json!(python_exec()),
        "{epochs:?}"
    );
    assert_eq!(
        epochs[1]["pid"].as_u64(),
        Some(events[1].new_pid),
        "{epochs:?}"
    );
    assert!(epochs[1]["exec"].is_null(), "{epochs:?}");
    assert_eq!(record_hash(&out), want);
    // The record whole (run.mcap too): the swapped run's is the unswapped run's.
    assert_same_record(&out, &dir.0.join("rust"));
}

pub(crate) fn manifest(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap()
}

/// Every file of `a`'s record (run.mcap and the CSVs) is `b`'s, byte for byte.
pub(crate) fn assert_same_record(a: &Path, b: &Path) {
    let files = |out: &Path| -> std::collections::BTreeMap<String, Vec<u8>> {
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
    };
    let (x, y) = (files(a), files(b));
    assert!(x.contains_key("run.mcap"), "{:?}", x.keys());
    assert_eq!(x.keys().collect::<Vec<_>>(), y.keys().collect::<Vec<_>>());
    for (name, bytes) in &x {
        assert!(*bytes == y[name], "record/{name} differs");
    }
}

#[test]
fn crashed_python_controller_is_restarted_in_python_and_the_record_is_unchanged() {
    let dir = Scratch::new("crash");
    let want = reference(&dir.0);
    let py = python_exec();
    let py: Vec<&str> = py.iter().map(String::as_str).collect();
    let out = dir.0.join("crashed");
    let child = start(
        &scenario(&dir.0, "crash", Some(&py), "on_crash = \"restart\""),
        &out,
        "4",
    );
    wait_for_step(&out, 200);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let pid = m["pids"]["controller"].as_i64().unwrap();
    // SAFETY: the controller is a child of the run this test started.
    assert_eq!(unsafe { libc_kill(pid as i32, 9) }, 0);
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let events = lockstep::scheduler::read_events(&out);
    assert!(
        events
            .iter()
            .any(|e| e.kind == lockstep::scheduler::EventKind::Restart),
        "{events:?}"
    );
    // One event: the killed pid's role restarted after the kill, by a process running the
    // Python command again.
    assert_eq!(events.len(), 1, "{events:?}");
    let e = &events[0];
    assert_eq!(
        (e.kind, e.role.as_str(), e.old_pid),
        (
            lockstep::scheduler::EventKind::Restart,
            "controller",
            pid as u64
        ),
        "{events:?}"
    );
    assert!((200..1000).contains(&e.step), "{events:?}");
    let m = manifest(&out);
    let epochs = m["epochs"].as_array().unwrap();
    assert_eq!(epochs.len(), 1, "{epochs:?}");
    assert_eq!(
        (epochs[0]["reason"].as_str(), epochs[0]["pid"].as_u64()),
        (Some("restart"), Some(e.new_pid)),
        "{epochs:?}"
    );
    assert_eq!(
        epochs[0]["exec"],
        serde_json::json!(python_exec()),
        "{epochs:?}"
    );
    assert_eq!(record_hash(&out), want);
    // The record whole (run.mcap too) against the same scenario run without the crash.
    let plain = dir.0.join("plain");
    let o = run(&dir.0.join("crash.toml"), &plain, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_record(&out, &plain);
}

extern "C" {
    #[link_name = "kill"]
    pub(crate) fn libc_kill(pid: i32, sig: i32) -> i32;
}

#[path = "../../../../bus/tests/support/foreign_faults.rs"]
mod foreign_faults;

/// A faulty Python controller stops the run (at step 150, or before the first step) with the
/// messages of `foreign_faults::expectations`; the record holds the steps before it.
fn assert_fault(mode: &str) {
    let dir = Scratch::new(&format!("fault-{mode}"));
    let script = example()
        .join("tests/faulty_controller.py")
        .display()
        .to_string();
    let expected = foreign_faults::expectations(mode, "controller", 150, "force.force_n");
    let s = scenario(
        &dir.0,
        mode,
        Some(&["python3", &script, mode, "150"]),
        expected.run_extra,
    );
    let out = dir.0.join("run");
    let o = run(&s, &out, &[]);
    let err = stderr(&o);
    assert!(!o.status.success(), "{mode}: the run must fail:\n{err}");
    expected.check(mode, &err);
    assert_eq!(
        rows(&out, "force") as u64,
        expected.steps_kept,
        "{mode}: force rows kept"
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert!(m["result"].as_str().unwrap().starts_with("failed"), "{m}");
}

#[test]
fn a_python_controller_that_dies_in_its_setup_is_named_with_its_exit_code_and_traceback() {
    assert_fault("setup");
}

#[test]
fn a_python_controller_that_raises_stops_the_run_naming_role_step_and_exception() {
    assert_fault("raise");
}

#[test]
fn a_python_controller_that_exits_is_a_dead_peer() {
    assert_fault("exit");
}

#[test]
fn a_python_controller_that_hangs_misses_its_deadline() {
    assert_fault("hang");
}

#[test]
fn a_python_controller_that_overwrites_its_stamp_is_refused() {
    assert_fault("stamp");
}

#[test]
fn a_python_controller_that_publishes_a_nan_is_named_with_its_field() {
    assert_fault("nan");
}
