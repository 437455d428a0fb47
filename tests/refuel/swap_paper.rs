//! Issue 7 on the paper's scenario (tanker case 1, allocation 1), real processes: a swap of
//! the receiver controller for the same build, and SIGKILL of the receiver controller, the
//! vortex service and the receiver plant under `on_crash = "restart"`, each leave the record
//! byte-identical to the uninterrupted in-process run.

use crate::support::{col, csv_rows};
use crate::support::{manifest, scratch, wait_step};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

const EXE: &str = env!("CARGO_BIN_EXE_refuel");
const T_END_S: &str = "100";

/// The paper scenario (t1, a1) with the restart policy.
fn scenario(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper-t1-a1.toml");
    let text = std::fs::read_to_string(root).unwrap();
    let text = text.replacen("[run]\n", "[run]\non_crash = \"restart\"\n", 1);
    let path = dir.join("paper.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn record(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir.join("record"))
        .expect("record dir")
        .flatten()
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

fn baseline(dir: &Path, path: &Path) -> BTreeMap<String, Vec<u8>> {
    let base = dir.join("base");
    let o = Command::new(EXE)
        .args([
            "run",
            "--in-process",
            "--no-figures",
            "--t-end",
            T_END_S,
            "--scenario",
        ])
        .arg(path)
        .arg("--out")
        .arg(&base)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    record(&base)
}

/// A paced multi-process run (25 virtual s per wall s: 4 s), so each action lands mid-run.
fn start(path: &Path, out: &Path) -> Child {
    Command::new(EXE)
        .args([
            "run",
            "--no-figures",
            "--pace",
            "25",
            "--t-end",
            T_END_S,
            "--scenario",
        ])
        .arg(path)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn finish(child: Child) -> Output {
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

#[test]
fn paper_run_survives_sigkill_of_receiver_control_vortex_and_receiver_plant_bit_exactly() {
    let dir = scratch("crash");
    let path = scenario(&dir);
    let base = baseline(&dir, &path);
    let out = dir.join("crash");
    let child = start(&path, &out);
    let victims = [
        ("receiver-control", 1500),
        ("vortex", 4000),
        ("receiver-plant", 7000),
    ];
    for (role, at) in victims {
        wait_step(&out, at);
        let pid = manifest(&out)["pids"][role].as_u64().unwrap();
        // SAFETY: signalling a process of the run we started.
        assert_eq!(unsafe { libc::kill(pid as libc::pid_t, libc::SIGKILL) }, 0);
    }
    finish(child);
    let events = manifest(&out)["events"].as_array().unwrap().clone();
    assert_eq!(events.len(), 3, "{events:?}");
    for (e, (role, at)) in events.iter().zip(victims) {
        assert_eq!(e["kind"], "restart", "{e}");
        assert_eq!(e["role"], role);
        assert!(e["step"].as_u64().unwrap() >= at, "{e}");
        let held_ms = (e["bound_unix_ns"].as_u64().unwrap() - e["seen_unix_ns"].as_u64().unwrap())
            as f64
            / 1e6;
        eprintln!(
            "restart of {role} at step {}: held {held_ms:.1} ms",
            e["step"]
        );
    }
    assert!(
        record(&out) == base,
        "the record after three restarts differs"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn paper_receiver_controller_swapped_for_the_same_build_records_the_same_bits() {
    let dir = scratch("swap");
    let path = scenario(&dir);
    let base = baseline(&dir, &path);
    let out = dir.join("swap");
    let child = start(&path, &out);
    wait_step(&out, 3000);
    let o = Command::new(EXE)
        .args(["swap", "receiver-control", "--run"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    finish(child);
    let events = manifest(&out)["events"].as_array().unwrap().clone();
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0]["kind"], "swap");
    assert!(events[0]["step"].as_u64().unwrap() >= 3000);
    assert!(record(&out) == base, "the record after a swap differs");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Allocation 1 -> 3 in the middle of the tanker's turn (turn command from 200 s): the new
/// controller's integrals are initialised bumplessly (see services/src/physics/bumpless.rs);
/// the command jump at the swap is printed and bounded, and the receiver stays within
/// 1.5 m of its reference (the stationkeeping envelope at contact) to the end.
#[test]
fn allocation_1_to_3_mid_turn_is_bumpless_and_keeps_station() {
    let dir = scratch("alloc13");
    let path = scenario(&dir);
    let out = dir.join("run");
    let child = Command::new(EXE)
        .args([
            "run",
            "--no-figures",
            "--pace",
            "30",
            "--t-end",
            "280",
            "--scenario",
        ])
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_step(&out, 21_000);
    let o = Command::new(EXE)
        .args(["swap", "receiver-control", "--allocation", "3", "--run"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    finish(child);
    let events = manifest(&out)["events"].as_array().unwrap().clone();
    assert_eq!(events.len(), 1, "{events:?}");
    let k = events[0]["step"].as_u64().unwrap() as usize;
    assert!((21_000..27_000).contains(&k), "swap at {k}");

    let (h, u) = csv_rows(&out, "receiver-control");
    let alloc = col(&h, "allocation");
    assert!(u[..k].iter().all(|r| r[alloc] == 1.0));
    assert!(u[k..].iter().all(|r| r[alloc] == 3.0));
    // Case 3 inputs: elevon, thrust vectoring dy, dz, throttle.
    let names = [
        "deflection_cmd_rad_0",
        "deflection_cmd_rad_3",
        "deflection_cmd_rad_4",
        "throttle_cmd",
    ];
    for name in names {
        let c = col(&h, name);
        let jump = (u[k][c] - u[k - 1][c]).abs();
        let before = (k - 200..k)
            .map(|j| (u[j][c] - u[j - 1][c]).abs())
            .fold(0.0, f64::max);
        let after = (k + 1..k + 200)
            .map(|j| (u[j][c] - u[j - 1][c]).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{name}: jump at the swap {jump:.3e}, largest step change in the 2 s before {before:.3e}, after {after:.3e}"
        );
        // The least-squares residual depends on where in the turn the swap lands
        // (measured 2e-6 .. 1.2e-3 rad); 0.02 rad (1.1 deg) bounds it with margin.
        assert!(jump < 0.02, "{name} jumps by {jump} at the swap");
    }
    let (hs, x) = csv_rows(&out, "receiver-state");
    let (hr, r) = csv_rows(&out, "reference");
    let mut worst = 0.0f64;
    for j in k..r.len() {
        let e2: f64 = (0..3)
            .map(|i| {
                let d = x[j][col(&hs, &format!("xi_bt_m_{i}"))]
                    - r[j][col(&hr, &format!("xi_ref_bt_m_{i}"))];
                d * d
            })
            .sum();
        worst = worst.max(e2.sqrt());
    }
    eprintln!("largest distance from the reference after the swap: {worst:.3} m");
    assert!(worst < 1.5, "left the envelope: {worst} m");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A shadow of the receiver controller in allocation case 3 runs beside the live case-1
/// controller: its commands differ (the divergence table says by how much) and are not
/// applied: the record is the run without a shadow, bit for bit.
#[test]
fn paper_shadow_of_another_allocation_diverges_without_touching_the_run() {
    let dir = scratch("shadow");
    let path = scenario(&dir);
    let base = baseline(&dir, &path);
    let out = dir.join("shadow-run");
    let child = start(&path, &out);
    wait_step(&out, 2000);
    let o = Command::new(EXE)
        .args([
            "swap",
            "receiver-control",
            "--shadow",
            "--allocation",
            "3",
            "--run",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    finish(child);
    assert!(record(&out) == base, "a shadow changed the record");
    let (h, rows) = csv_rows(&out, "../shadow/receiver-control_shadow");
    let alloc = col(&h, "allocation");
    assert!(rows.len() > 1000 && rows.iter().all(|r| r[alloc] == 3.0));
    let divergence = std::fs::read_to_string(out.join("shadow/divergence.md")).unwrap();
    eprintln!("{divergence}");
    let line = divergence
        .lines()
        .find(|l| l.starts_with("| deflection_cmd_rad_2 |"))
        .unwrap();
    // Case 3 does not use the clamshell; case 1 does: the shadow's clamshell command differs.
    let d: f64 = line.split('|').nth(2).unwrap().trim().parse().unwrap();
    assert!(d > 0.0, "{line}");
    std::fs::remove_dir_all(&dir).unwrap();
}
