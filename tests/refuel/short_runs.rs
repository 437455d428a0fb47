//! Short multi-process runs: every wait strategy records all of a 5-step run (the recorder
//! stops before the participants, whose ending took its queued samples with them), a run
//! too short to measure succeeds and says so, and the default wait says who chose it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const EXE: &str = env!("CARGO_BIN_EXE_refuel");

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("refuel-short-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(out: &Path, args: &[&str]) -> Output {
    Command::new(EXE)
        .args(["run", "--no-figures", "--out"])
        .arg(out)
        .args(args)
        .output()
        .expect("spawn refuel")
}

fn ok(o: &Output) -> String {
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "refuel failed:\nstdout:\n{stdout}\nstderr:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    stdout
}

/// The rows of `record/<topic>.csv` (header excluded).
fn rows(dir: &Path, topic: &str) -> usize {
    let text = std::fs::read_to_string(dir.join("record").join(format!("{topic}.csv")))
        .unwrap_or_else(|e| panic!("{}: {topic}.csv: {e}", dir.display()));
    text.lines().count() - 1
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
}

#[test]
fn a_five_step_run_records_every_step_with_every_wait() {
    // Before the fix, block failed 4 runs of 4 with "no sample on topic .. for step 0".
    for wait in ["block", "futex", "hybrid", "spin"] {
        for rep in 0..2 {
            let dir = scratch(&format!("five-{wait}-{rep}"));
            ok(&run(&dir, &["--t-end", "0.05", "--wait", wait]));
            // Commands for steps 0..4; states for 0..5 (the plants' final state).
            assert_eq!(rows(&dir, "reference"), 5, "{wait}: reference");
            assert_eq!(
                rows(&dir, "receiver-control"),
                5,
                "{wait}: receiver-control"
            );
            assert_eq!(rows(&dir, "wake"), 5, "{wait}: wake");
            assert_eq!(rows(&dir, "tanker-state"), 6, "{wait}: tanker-state");
            assert_eq!(rows(&dir, "receiver-state"), 6, "{wait}: receiver-state");
            assert_eq!(manifest(&dir)["wait"], wait);
            assert_eq!(manifest(&dir)["wait_origin"], "--wait");
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}

#[test]
fn a_run_too_short_to_measure_succeeds_and_says_so() {
    let dir = scratch("one");
    let stdout = ok(&run(&dir, &["--t-end", "0.01"]));
    assert!(
        stdout.contains("no summary: 1 steps are too few for the paper's measures (at least 3)"),
        "{stdout}"
    );
    assert!(!dir.join("summary.md").exists());
    assert_eq!(rows(&dir, "receiver-state"), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_default_wait_is_chosen_at_start_and_named() {
    let dir = scratch("auto");
    let stdout = ok(&run(&dir, &["--t-end", "0.05"]));
    let m = manifest(&dir);
    let origin = m["wait_origin"].as_str().unwrap().to_string();
    let cpus = std::thread::available_parallelism().unwrap().get();
    // 6 roles, the scheduler and the recorder. With fewer cores than processes the choice
    // depends on what else was runnable when the run started, which only the run saw: the
    // rule its `wait_origin` names decides, and that rule must be the one for these cores.
    let rule = origin
        .split_once(" CPUs, ")
        .map_or("", |(_, r)| r)
        .to_string();
    let want = if cpus >= 8 {
        assert!(rule.starts_with("a core per process: spin"), "{origin}");
        "spin"
    } else if rule.starts_with("more processes than cores, nothing else runnable: spin") {
        "spin"
    } else {
        let others = rule
            .strip_prefix("more processes than cores, ")
            .and_then(|r| r.split_once(" other tasks runnable: spin 50 us at most, then sleep"))
            .and_then(|(n, _)| n.parse::<usize>().ok());
        let unknown = rule.starts_with("more processes than cores, other work unknown: spin 50 us");
        assert!(unknown || others.is_some_and(|n| n > 0), "{origin}");
        "hybrid"
    };
    assert!(origin.ends_with(&format!("-> {want}")), "{origin}");
    assert_eq!(m["wait"], want, "{origin}");
    assert!(
        origin.starts_with(&format!("auto: 8 processes on {cpus} CPUs")),
        "{origin}"
    );
    assert!(
        stdout.contains(&format!("wait {want} ({origin})")),
        "{stdout}"
    );
    // Paced, the default sleeps between steps whatever the cores.
    let paced = scratch("auto-paced");
    ok(&run(&paced, &["--t-end", "0.05", "--pace", "50"]));
    let m = manifest(&paced);
    assert_eq!(m["wait"], "futex");
    assert!(
        m["wait_origin"].as_str().unwrap().contains("paced"),
        "{}",
        m["wait_origin"]
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&paced);
}
