//! Shows 2 and 3: a wrong stamp, a NaN and a foreign layout are refused with names; a
//! SIGKILLed participant (or Ctrl-C) stops the run within a bound, names service and step,
//! keeps the record up to that step and leaves nothing in /dev/shm.

use crate::support::harness::{
    fixture_scenario, manifest, read_record, run, scratch, stderr, write_scenario,
};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const EXE: &str = env!("CARGO_BIN_EXE_lockstep-fixture");

fn variant(replace: &str, with: &str) -> String {
    let text = fixture_scenario();
    assert!(text.contains(replace), "fixture scenario lacks `{replace}`");
    text.replace(replace, with)
}

fn assert_no_shm(out: &Path) {
    let prefix = manifest(out)["iceoryx2"]["prefix"]
        .as_str()
        .unwrap()
        .to_string();
    let left = lockstep::base::isolation::shm_files_with_prefix(&prefix);
    assert!(left.is_empty(), "left in /dev/shm: {left:?}");
}

fn held_step(err: &str) -> u64 {
    let at = err
        .find("run held at step ")
        .unwrap_or_else(|| panic!("no held step in: {err}"));
    err[at + 17..]
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

fn rows(bytes: &[u8]) -> Vec<&[u8]> {
    bytes
        .split(|b| *b == b'\n')
        .filter(|l| !l.is_empty())
        .collect()
}

#[test]
fn overwritten_stamp_is_refused_naming_topic_stamps_service_and_step() {
    let dir = scratch("stamp");
    let s = write_scenario(
        &dir,
        "s",
        &variant(
            "vel0_mps = -0.1 }",
            "vel0_mps = -0.1, wrong_stamp_at_step = 500 }",
        ),
    );
    let out = dir.join("out");
    let o = run(EXE, &s, &out, &[]);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("service `plant` at step 500: overwrote the stamp of its sample on topic `fix/plant-state`: stamped 502, expected stamp 501"),
        "{err}"
    );
    assert_eq!(held_step(&err), 500);
    // The record is kept up to the held step: steps 0..=499 of the control topic.
    let rec = read_record(&out);
    assert_eq!(rows(&rec["fix_control.csv"]).len(), 1 + 500);
    assert_no_shm(&out);
}

#[test]
fn non_finite_output_is_refused_naming_the_field() {
    let dir = scratch("nan");
    let s = write_scenario(
        &dir,
        "s",
        &variant(
            "max_force_n = 6.0 }",
            "max_force_n = 6.0, nan_at_step = 300 }",
        ),
    );
    for extra in [&[][..], &["--in-process"][..]] {
        let out = dir.join(format!("out{}", extra.len()));
        let o = run(EXE, &s, &out, extra);
        let err = stderr(&o);
        assert!(!o.status.success());
        assert!(
            err.contains("service `controller` at step 300: published a non-finite value NaN in field `fix/control.force_n`"),
            "{extra:?}: {err}"
        );
        assert_no_shm(&out);
    }
}

#[test]
fn stalled_participant_misses_the_stage_deadline_and_is_named() {
    let dir = scratch("deadline");
    let text = variant(
        "omega_radps = 0.7 }",
        "omega_radps = 0.7, stall = [400, 3.0] }",
    )
    .replace("stage_timeout_s = 5.0", "stage_timeout_s = 0.5");
    let s = write_scenario(&dir, "s", &text);
    let out = dir.join("out");
    let start = Instant::now();
    let o = run(EXE, &s, &out, &["--wait", "futex"]);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(err.contains("run held at step 400: service `reference` at step 400: missed the stage deadline of 0.5 s"), "{err}");
    assert!(start.elapsed() < Duration::from_secs(10));
    assert_eq!(rows(&read_record(&out)["fix_reference.csv"]).len(), 1 + 400);
    assert_no_shm(&out);
}

#[test]
fn participant_built_with_another_layout_is_refused_naming_type_and_both_hashes() {
    let dir = scratch("layout");
    let s = write_scenario(&dir, "s", &fixture_scenario());
    let out = dir.join("out");
    let o = Command::new(EXE)
        .args(["run", "--scenario"])
        .arg(&s)
        .arg("--out")
        .arg(&out)
        .env("REFUEL_FIXTURE_REORDERED_ROLE", "plant")
        .output()
        .unwrap();
    let err = stderr(&o);
    assert!(!o.status.success());
    // The foreign process answers its hello with the refusal; the scheduler names it.
    assert!(
        err.contains("run held at step 0: service `plant` at step 0:"),
        "{err}"
    );
    assert!(
        err.contains("type refuel::FixPlantState/v1 has layout hash"),
        "{err}"
    );
    assert!(
        err.contains("ff5be025bebba1a3") && err.contains("a046c6d99e9d9db7"),
        "{err}"
    );
    assert_no_shm(&out);
}

#[test]
fn bus_refuses_to_open_a_topic_with_another_layout_of_its_type() {
    use crate::support::fixtures::{FixPlantState, FixPlantStateReordered};
    use iceoryx2::prelude::*;
    use lockstep::transport::ports::{create_node, publisher, subscriber, PortError};
    let iso = crate::support::harness::isolation();
    let config = iso.config().unwrap();
    let node = create_node::<ipc::Service>("layout-test", &config).unwrap();
    let _ours = publisher::<ipc::Service, FixPlantState>(&node, "fix/plant-state", false).unwrap();
    let theirs =
        subscriber::<ipc::Service, FixPlantStateReordered>(&node, "fix/plant-state", false);
    let err = theirs.expect_err("a foreign layout must be refused");
    assert_eq!(
        err.to_string(),
        "refused topic `fix/plant-state`: type refuel::FixPlantState/v1 has layout hash a046c6d99e9d9db7 in this \
         participant but ff5be025bebba1a3 on the bus; the two were built from different layouts of the same type"
    );
    assert!(matches!(err, PortError::LayoutMismatch { .. }), "{err:?}");
    drop((_ours, node));
    iso.remove_files();
    assert!(iso.shm_leftovers().is_empty());
}

/// Starts a long run, waits until it is stepping, signals one of its processes, and returns
/// (launcher stderr, wall time from the signal to the launcher's exit, run directory).
fn interrupt_run(
    name: &str,
    target_role: &str,
    signal: libc::c_int,
    extra: &[&str],
) -> (
    String,
    Duration,
    std::path::PathBuf,
    crate::support::harness::Scratch,
) {
    let dir = scratch(name);
    let s = write_scenario(&dir, "s", &variant("t_end_s = 20.0", "t_end_s = 20000.0"));
    let out = dir.join("out");
    let child = Command::new(EXE)
        .args(["run", "--scenario"])
        .arg(&s)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .stderr(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let pid = loop {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "run did not start"
        );
        if let Ok(text) = std::fs::read_to_string(out.join("manifest.json")) {
            if let Ok(m) = serde_json::from_str::<serde_json::Value>(&text) {
                if target_role == "launcher" {
                    break child.id();
                }
                break u32::try_from(m["pids"][target_role].as_u64().unwrap()).unwrap();
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    std::thread::sleep(Duration::from_millis(700));
    // SAFETY: signalling a process of our own run by pid.
    unsafe { libc::kill(pid as libc::pid_t, signal) };
    let killed = Instant::now();
    let o = child.wait_with_output().unwrap();
    let took = killed.elapsed();
    assert!(!o.status.success(), "the run must fail");
    (stderr(&o), took, out, dir)
}

/// Bound on the stop after a participant dies: dead-node polling every 20 ms, the launcher's
/// fallback after 2 s, teardown; 5 s covers it with margin on a loaded 2-core machine.
const STOP_BOUND: Duration = Duration::from_secs(5);

fn assert_record_is_prefix_of_in_process(out: &Path, dir: &Path, k: u64) {
    let rec = read_record(out);
    let ip = dir.join("ip");
    let s = out.join("scenario.toml");
    let o = run(
        EXE,
        &s,
        &ip,
        &[
            "--in-process",
            "--t-end",
            &format!("{}", (k + 2) as f64 * 0.01),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let full = read_record(&ip);
    // Every file of the run is on disk (the MCAP record and each topic's CSV), not only
    // those the loop below happens to visit.
    assert_eq!(
        rec.keys().collect::<Vec<_>>(),
        full.keys().collect::<Vec<_>>(),
        "the interrupted run's record lacks a topic (or has an extra one)"
    );
    // The MCAP record was finished (summary and footer) on the abort and holds exactly the
    // messages of its CSV export, checked below row by row.
    let mcap = lockstep::record::RecordFile::open_run(out).expect("a readable run.mcap");
    let mut messages = 0u64;
    mcap.messages(|_, _, _| messages += 1)
        .expect("every message readable");
    let csv_rows: u64 = rec
        .iter()
        .filter(|(f, _)| f.ends_with(".csv"))
        .map(|(_, b)| rows(b).len() as u64 - 1)
        .sum();
    assert_eq!(messages, csv_rows, "MCAP messages vs CSV rows");
    for (topic, bytes) in rec.iter().filter(|(f, _)| f.ends_with(".csv")) {
        let got = rows(bytes);
        // Header plus every step before the held step k.
        assert_eq!(got.len() as u64, 1 + k, "{topic}: rows up to step {k}");
        assert_eq!(
            got[..],
            rows(&full[topic])[..got.len()],
            "{topic}: record differs from the in-process one"
        );
    }
}

#[test]
fn sigkill_of_a_participant_stops_the_run_naming_it_and_keeps_the_record() {
    let (err, took, out, _dir) = interrupt_run("sigkill", "plant", libc::SIGKILL, &[]);
    eprintln!("SIGKILL -> launcher exit: {took:?}\n{err}");
    assert!(took < STOP_BOUND, "stopping took {took:?}");
    assert!(err.contains("service `plant` at step"), "{err}");
    assert!(err.contains("participant is dead"), "{err}");
    assert!(err.contains("killed by signal 9 (SIGKILL)"), "{err}");
    let k = held_step(&err);
    assert!(k > 0);
    assert_record_is_prefix_of_in_process(&out, out.parent().unwrap(), k);
    assert_no_shm(&out);
}

#[test]
fn ctrl_c_sigterm_and_sighup_stop_the_run_in_order_with_the_record_flushed() {
    for (name, signal, said, extra) in [
        ("sigint", libc::SIGINT, "SIGINT", &[][..]),
        (
            "sigint-in-process",
            libc::SIGINT,
            "SIGINT",
            &["--in-process"][..],
        ),
        ("sigterm", libc::SIGTERM, "SIGTERM", &[][..]),
        ("sighup", libc::SIGHUP, "SIGHUP", &[][..]),
    ] {
        let (err, took, out, _dir) = interrupt_run(name, "launcher", signal, extra);
        assert!(took < STOP_BOUND, "{name}: stopping took {took:?}");
        assert!(
            err.contains(&format!("interrupted by {said}")),
            "{name}: {err}"
        );
        let k = held_step(&err);
        assert_record_is_prefix_of_in_process(&out, out.parent().unwrap(), k);
        let m = manifest(&out);
        let result = m["result"].as_str().unwrap();
        assert!(
            result.starts_with("failed: interrupted by"),
            "{name}: {result}"
        );
        let root = std::path::PathBuf::from(m["iceoryx2"]["root_path"].as_str().unwrap());
        assert!(!root.exists(), "{name}: {} left behind", root.display());
        assert_no_shm(&out);
    }
}

/// A launcher killed outright (SIGKILL: no handler runs) leaves its run's files; the next run
/// of the same application removes them, naming what it removed.
#[test]
fn a_later_run_sweeps_the_files_of_a_run_whose_launcher_was_killed() {
    let (_err, _took, out, dir) = interrupt_run("swept", "launcher", libc::SIGKILL, &[]);
    let m = manifest(&out);
    let prefix = m["iceoryx2"]["prefix"].as_str().unwrap().to_string();
    let root = std::path::PathBuf::from(m["iceoryx2"]["root_path"].as_str().unwrap());
    // Every run of the application sweeps the files of a dead launcher, so another test's
    // run could take them before ours: the launcher's claim (`<root>.launcher`, its pid) is
    // pointed at this live test process while its services end, and back at the killed
    // launcher's pid just before the next run.
    let claim = std::path::PathBuf::from(format!("{}.launcher", root.display()));
    let killed = std::fs::read_to_string(&claim)
        .unwrap_or_else(|e| panic!("the killed launcher left no claim {}: {e}", claim.display()));
    std::fs::write(&claim, format!("{}\n", std::process::id())).unwrap();
    // Its services end once they see their parent gone; their shared memory stays.
    let deadline = Instant::now() + Duration::from_secs(10);
    for role in ["reference", "controller", "plant", "recorder", "scheduler"] {
        let pid = m["pids"][role].as_u64().unwrap() as libc::pid_t;
        // SAFETY: signal 0 only checks that the pid exists.
        while unsafe { libc::kill(pid, 0) } == 0 && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(10));
        }
    }
    // The precondition: the killed run's files are there before the next run.
    let left = lockstep::base::isolation::shm_files_with_prefix(&prefix);
    assert!(
        !left.is_empty(),
        "the killed run left no file in /dev/shm ({prefix}*)"
    );
    assert!(root.exists(), "the killed run left no {}", root.display());
    let next = dir.join("next");
    let s = write_scenario(&dir, "short", &variant("t_end_s = 20.0", "t_end_s = 0.5"));
    std::fs::write(&claim, killed).unwrap();
    let o = run(EXE, &s, &next, &[]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        lockstep::base::isolation::shm_files_with_prefix(&prefix).is_empty(),
        "the next run did not sweep {prefix}"
    );
    assert!(!root.exists(), "{} left behind", root.display());
    // ... naming each file it removed.
    for f in left.iter().chain([&root, &claim]) {
        assert!(
            err.contains(&format!(
                "run: removed {} (a run whose launcher is gone)",
                f.display()
            )),
            "{} not named: {err}",
            f.display()
        );
    }
}

#[test]
fn sigkill_of_the_scheduler_stops_every_service_with_the_record_flushed() {
    let (err, took, out, _dir) =
        interrupt_run("sigkill-scheduler", "scheduler", libc::SIGKILL, &[]);
    assert!(took < STOP_BOUND, "stopping took {took:?}");
    assert!(err.contains("the scheduler (pid"), "{err}");
    assert!(err.contains("was killed by signal 9 (SIGKILL)"), "{err}");
    // No held step is known; the recorder flushed every step it recorded, the same count
    // for every topic.
    let rec = read_record(&out);
    let n = rows(&rec["fix_control.csv"]).len() as u64 - 1;
    assert!(n > 0);
    assert_record_is_prefix_of_in_process(&out, out.parent().unwrap(), n);
    assert_no_shm(&out);
}
