//! The chaos harness (issue 14, item 7): `chaos` faults participants and the recorder of
//! real fixture runs while they step, swap and shadow, and finds every record byte-identical
//! to the undisturbed run's, listing each trial; its flags are checked before anything runs.
//! So are faults of participants and the recorder at the start (before the hello, in the
//! init) and in the stop. (The scheduler is left out here: `recovery_scheduler.rs` covers it.)

use crate::support::harness::{fixture_scenario, scratch, write_scenario};
use std::path::Path;
use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_lockstep-fixture");

/// The fixture scenario with 1 s stage deadlines (a stopped process is ended sooner).
fn quick_deadlines() -> String {
    fixture_scenario().replace(
        "stage_timeout_s = 5.0",
        "stage_timeout_s = 1.0\nconnect_timeout_s = 2.0",
    )
}

/// Runs `chaos` over the participants and the recorder of the scenario at `path` (8 s runs)
/// with `args` (trials, seed, phases), writing the trials to `out` and the tables to
/// `report`; checks that it succeeded with every one of its `trials` identical, and returns
/// the rows of the report's trial table.
fn chaos_all_identical(
    path: &Path,
    out: &Path,
    report: &Path,
    trials: usize,
    args: &[&str],
) -> Vec<String> {
    let o = Command::new(EXE)
        .args(["chaos", "--trials", &trials.to_string(), "--t-end", "8"])
        .args(["--roles", "participants,recorder"])
        .args(args)
        .arg("--scenario")
        .arg(path)
        .arg("--out")
        .arg(out)
        .arg("--report")
        .arg(report)
        .output()
        .expect("spawn refuel-fixture chaos");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.contains(&format!(
            "| **all** | | {trials} | | 100 % ({trials} of {trials}) |"
        )),
        "{stdout}"
    );
    let md = std::fs::read_to_string(report).expect("the report");
    let rows: Vec<String> = md
        .split("### Trials")
        .nth(1)
        .expect("the trial table")
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| trial"))
        .map(str::to_string)
        .collect();
    assert_eq!(rows.len(), trials, "{md}");
    rows
}

/// The faults of a trial-table `row`, each checked delivered: `(phase, fault)` for each
/// `<role>: <fault> at step N, pid P` (or `before step 0`) of its faults cell, with a
/// detection time in ms for each in its detection cell. (A draw whose fault was not
/// delivered is re-drawn and named in the row's last cell; the row shows the last draw.)
fn delivered_faults(row: &str) -> Vec<(String, String)> {
    let cells: Vec<&str> = row.trim_matches('|').split(" | ").map(str::trim).collect();
    assert_eq!(cells.len(), 8, "{row}");
    if cells[7] != "-" {
        eprintln!("re-drawn: {row}");
        assert!(cells[7].starts_with("fault not delivered: "), "{row}");
    }
    let (phase, faults, detection) = (cells[1], cells[2], cells[5]);
    let detection: Vec<f64> = detection
        .split(", ")
        .map(|ms| {
            ms.parse()
                .unwrap_or_else(|_| panic!("no detection time: {row}"))
        })
        .collect();
    let faults: Vec<(String, String)> = faults
        .split("; ")
        .map(|f| {
            let (_role, what) = f.split_once(": ").unwrap_or_else(|| panic!("{row}"));
            let (fault, rest) = what.split_once(' ').unwrap_or_else(|| panic!("{row}"));
            assert!(["kill", "stop"].contains(&fault), "{row}");
            let (at, pid) = rest
                .split_once(", pid ")
                .unwrap_or_else(|| panic!("not delivered to a pid: {row}"));
            assert!(
                at == "before step 0"
                    || at
                        .strip_prefix("at step ")
                        .is_some_and(|s| s.parse::<u64>().is_ok()),
                "{row}"
            );
            assert!(pid.parse::<u32>().is_ok_and(|p| p > 0), "{row}");
            (phase.to_string(), fault.to_string())
        })
        .collect();
    assert_eq!(detection.len(), faults.len(), "{row}");
    faults
}

#[test]
fn faults_of_participants_and_the_recorder_leave_every_record_identical() {
    let dir = scratch("chaos");
    let path = write_scenario(&dir, "s", &quick_deadlines());
    let out = dir.join("chaos");
    let report = dir.join("chaos.md");
    let rows = chaos_all_identical(
        &path,
        &out,
        &report,
        6,
        &["--seed", "5", "--phases", "stepping,swap,shadow"],
    );
    for (i, row) in rows.iter().enumerate() {
        assert!(row.starts_with(&format!("| {i} | ")), "{row}");
        assert!(row.contains("| identical |"), "{row}");
        assert!(!row.contains("scheduler"), "{row}");
        assert!(!delivered_faults(row).is_empty(), "{row}");
    }
    // 4 roles x 3 phases: the six trials take six different (role, phase) cells, so more
    // than one phase is exercised, and the swaps and shadows took effect.
    let phases: std::collections::BTreeSet<&str> =
        rows.iter().filter_map(|r| r.split(" | ").nth(1)).collect();
    assert!(phases.len() >= 2, "{phases:?}");
    for row in rows.iter().filter(|r| r.contains(" | swap | ")) {
        assert!(row.contains("bound to pid"), "{row}");
    }
    for row in rows.iter().filter(|r| r.contains(" | shadow | ")) {
        assert!(
            row.contains(" is pid ") && row.contains(": shadow of `"),
            "{row}"
        );
    }
    assert!(
        !out.exists(),
        "the passing trials' and the reference's directories are removed"
    );
}

#[test]
fn faults_at_the_start_and_in_the_stop_leave_every_record_identical() {
    let dir = scratch("chaos-start-stop");
    let path = write_scenario(&dir, "s", &quick_deadlines());
    let report = dir.join("chaos.md");
    let rows = chaos_all_identical(
        &path,
        &dir.join("chaos"),
        &report,
        8,
        &["--seed", "7", "--phases", "start,stop"],
    );
    let md = rows.join("\n");
    assert!(rows.iter().all(|r| r.contains("| identical |")), "{md}");
    // Both phases and both faults were drawn, and every fault drawn was delivered to a pid
    // and answered (a detection time): each (phase, fault) pair occurs delivered.
    for cell in [" | start | ", " | stop | "] {
        assert!(rows.iter().any(|r| r.contains(cell)), "{cell}: {md}");
    }
    let delivered: std::collections::BTreeSet<(String, String)> =
        rows.iter().flat_map(|r| delivered_faults(r)).collect();
    for phase in ["start", "stop"] {
        for fault in ["kill", "stop"] {
            assert!(
                delivered.contains(&(phase.to_string(), fault.to_string())),
                "{fault} in the {phase} phase never delivered: {md}"
            );
        }
    }
}

#[test]
fn bad_flags_are_refused_naming_the_flag_and_its_limits() {
    let dir = scratch("chaos-flags");
    let path = write_scenario(&dir, "s", &quick_deadlines());
    let chaos = |extra: &[&str]| {
        let o = Command::new(EXE)
            .args(["chaos", "--seed", "1"])
            .arg("--scenario")
            .arg(&path)
            .arg("--out")
            .arg(dir.join("out"))
            .args(extra)
            .output()
            .expect("spawn refuel-fixture chaos");
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let err = chaos(&["--trials", "2", "--roles", "controller,pilot"]);
    assert!(
        err.contains("--roles: `pilot` is no role of")
            && err.contains("reference, controller, plant, recorder, scheduler"),
        "{err}"
    );
    let err = chaos(&["--trials", "0"]);
    assert!(err.contains("--trials") && err.contains("0"), "{err}");
    let err = chaos(&["--trials", "2", "--faults", "kill,freeze"]);
    assert!(
        err.contains("freeze") && err.contains("kill, stop"),
        "{err}"
    );
    let err = chaos(&["--trials", "2", "--trial-timeout-s", "0"]);
    assert!(
        err.contains("--trial-timeout-s") && err.contains("86400"),
        "{err}"
    );
    let err = chaos(&["--trials", "2", "--run-arg=--in-process"]);
    assert!(
        err.contains("--run-arg --in-process: chaos faults processes"),
        "{err}"
    );
    assert!(!dir.join("out").exists(), "nothing ran");
}

#[test]
fn a_failed_trial_is_reported_kept_and_fails_the_command() {
    // 0.5 s per trial cannot hold a run paced to last about 3 s: each trial's run is stopped
    // at its deadline and counts as failed, whatever the fault did.
    let dir = scratch("chaos-failing");
    let path = write_scenario(&dir, "s", &quick_deadlines());
    let (out, keep, report) = (dir.join("chaos"), dir.join("kept"), dir.join("chaos.md"));
    let o = Command::new(EXE)
        .args(["chaos", "--trials", "2", "--seed", "3", "--t-end", "8"])
        .args(["--roles", "controller", "--phases", "stepping"])
        .args(["--trial-timeout-s", "0.5"])
        .arg("--scenario")
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .arg("--keep")
        .arg(&keep)
        .arg("--report")
        .arg(&report)
        .output()
        .expect("spawn refuel-fixture chaos");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert_eq!(o.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("| controller | stepping | 2 |")
            && stdout.contains("| 0 % |")
            && stdout.contains("| **all** | | 2 | | 0 % (0 of 2) |"),
        "{stdout}"
    );
    let md = std::fs::read_to_string(&report).expect("the report");
    assert_eq!(
        md.matches("run failed: the run did not end within the trial's time")
            .count(),
        2,
        "{md}"
    );
    for kept in ["trial-00000", "trial-00001", "reference"] {
        assert!(
            keep.join(kept).join("run/manifest.json").exists(),
            "{kept} kept"
        );
    }
}
