//! The tanker-motion feedforward (issue 13): on tanker case 2 it shrinks the turn envelope
//! against the LQR + integral controller of the same build in every allocation case, with
//! no effector on a limit for longer than 0.1 s and peaks at most 1.5 x; and switched on
//! and off mid-turn by a live swap (`--set feedforward=...`) the command jumps by less than
//! the allocation-swap test allows.

use crate::support::{col, csv_rows};
use crate::support::{scratch, wait_step};
use refuel::paper::report_run;
use refuel::report::RunMeasures;
use std::path::Path;
use std::process::{Command, Stdio};

const EXE: &str = env!("CARGO_BIN_EXE_refuel");

fn run_case(out: &Path, tanker: u8, allocation: u8, feedforward: &str) -> RunMeasures {
    let o = Command::new(EXE)
        .args(["run", "--in-process", "--no-figures", "--tanker-case"])
        .arg(tanker.to_string())
        .arg("--allocation")
        .arg(allocation.to_string())
        .args(["--feedforward", feedforward, "--out"])
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    report_run(out, false).unwrap().measures
}

/// Tanker case 2, every allocation: max |dx|, max |dy|, max |dz| in the turn at most half
/// of LQR+I's (issue 13, Show 1; x reaches it with the wake channel,
/// `refuel_receiver::wake_channel`: without it x stayed at 0.51..0.58, the wake's growth
/// with the tanker's load factor); no effector on a limit for more than 0.1 s; each
/// effector's peak at most 1.5 x LQR+I's.
#[test]
fn case_2_feedforward_shrinks_the_turn_envelope_in_every_allocation() {
    let dir = scratch("case2");
    for a in 1..=3u8 {
        let base = run_case(&dir.join(format!("a{a}-none")), 2, a, "none");
        let ff = run_case(&dir.join(format!("a{a}-ff")), 2, a, "tanker-motion");
        assert_eq!((base.turns.len(), ff.turns.len()), (1, 1));
        let (tb, tf) = (&base.turns[0], &ff.turns[0]);
        let ratio: Vec<f64> = (0..3)
            .map(|i| tf.dev_m[i].abs_max() / tb.dev_m[i].abs_max())
            .collect();
        eprintln!(
            "allocation {a}: turn envelope max |dx|, |dy|, |dz| LQR+I {:.3} {:.3} {:.3} m, feedforward {:.3} {:.3} {:.3} m (ratios {:.2} {:.2} {:.2}); peaks {:?} vs {:?} deg; dwell {:?} s",
            tb.dev_m[0].abs_max(),
            tb.dev_m[1].abs_max(),
            tb.dev_m[2].abs_max(),
            tf.dev_m[0].abs_max(),
            tf.dev_m[1].abs_max(),
            tf.dev_m[2].abs_max(),
            ratio[0],
            ratio[1],
            ratio[2],
            base.max_deflection_deg,
            ff.max_deflection_deg,
            ff.limit_dwell_s,
        );
        assert!(ratio[0] <= 0.5, "allocation {a}: x ratio {}", ratio[0]);
        assert!(ratio[1] <= 0.5, "allocation {a}: y ratio {}", ratio[1]);
        assert!(ratio[2] <= 0.5, "allocation {a}: z ratio {}", ratio[2]);
        assert!(ff.limits_ok(0.1), "allocation {a}: {:?}", ff.limit_dwell_s);
        for (i, (&p, &b)) in ff
            .max_deflection_deg
            .iter()
            .zip(&base.max_deflection_deg)
            .enumerate()
        {
            assert!(
                p <= 1.5 * b,
                "allocation {a}: effector {i} peaks at {p} deg against LQR+I's {b} deg"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn swap_set(out: &Path, value: &str) {
    let o = Command::new(EXE)
        .args(["swap", "receiver-control", "--run"])
        .arg(out)
        .args(["--set", &format!("feedforward={value}")])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Feedforward switched on mid-turn (tanker case 1, allocation 1, turn from 200 s) by a live
/// swap with `--set feedforward=tanker-motion`, and off again later in the turn: at both
/// swap steps the command on every input jumps by less than 0.02 rad (throttle: 0.02), the
/// bound of the allocation-swap test (tests/refuel/swap_paper.rs).
#[test]
fn feedforward_switched_on_and_off_mid_turn_by_a_live_swap_is_bumpless() {
    let dir = scratch("swap");
    let path = dir.join("paper.toml");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper-t1-a1.toml"),
        &path,
    )
    .unwrap();
    let out = dir.join("run");
    let child = Command::new(EXE)
        .args([
            "run",
            "--no-figures",
            "--pace",
            "30",
            "--t-end",
            "300",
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
    swap_set(&out, "tanker-motion");
    wait_step(&out, 25_000);
    swap_set(&out, "none");
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let events = m["events"].as_array().unwrap().clone();
    assert_eq!(events.len(), 2, "{events:?}");
    // The two swaps bound, of the controller, each with the feedforward it was asked for.
    for e in &events {
        assert_eq!(
            (e["kind"].as_str(), e["role"].as_str()),
            (Some("swap"), Some("receiver-control")),
            "{events:?}"
        );
    }
    let feedforward: Vec<&str> = m["epochs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["params"]["feedforward"].as_str().unwrap_or("(unset)"))
        .collect();
    assert_eq!(feedforward, ["tanker-motion", "none"], "{}", m["epochs"]);
    let (h, u) = csv_rows(&out, "receiver-control");
    // The feedforward acted in between: until the first swap the commands are those of the
    // same run without swaps (in-process), from it they differ.
    let base_out = dir.join("base");
    let o = Command::new(EXE)
        .args([
            "run",
            "--in-process",
            "--no-figures",
            "--t-end",
            "300",
            "--scenario",
        ])
        .arg(&path)
        .arg("--out")
        .arg(&base_out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (hb, b) = csv_rows(&base_out, "receiver-control");
    assert_eq!((&h, u.len()), (&hb, b.len()));
    let (on, off) = (
        events[0]["step"].as_u64().unwrap() as usize,
        events[1]["step"].as_u64().unwrap() as usize,
    );
    assert!(on < off, "{events:?}");
    assert!(
        u[..on] == b[..on],
        "the commands before the swap on are the undisturbed run's"
    );
    let acted = (on..off).filter(|&k| u[k] != b[k]).count();
    eprintln!(
        "feedforward on: {acted} of {} steps' commands differ from the run without it",
        off - on
    );
    assert!(
        acted > (off - on) / 2,
        "the feedforward changed {acted} of {} steps",
        off - on
    );
    let names = [
        "deflection_cmd_rad_0",
        "deflection_cmd_rad_1",
        "deflection_cmd_rad_2",
        "deflection_cmd_rad_3",
        "deflection_cmd_rad_4",
        "throttle_cmd",
    ];
    for (e, what) in events.iter().zip(["on", "off"]) {
        let k = e["step"].as_u64().unwrap() as usize;
        assert!((21_000..29_000).contains(&k), "swap {what} at {k}");
        for name in names {
            let c = col(&h, name);
            let jump = (u[k][c] - u[k - 1][c]).abs();
            eprintln!("feedforward {what} at step {k}: {name} jumps by {jump:.3e}");
            assert!(jump < 0.02, "{name} jumps by {jump} switching {what}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The feedforward's wake file (`feedforward_wake`): the project's data/wake.toml given by
/// path gives the default's samples byte for byte, a changed copy other commands (the key is
/// read), and a file that is not there stops the run naming the key and the file.
#[test]
fn the_feedforward_wake_file_is_the_one_named_and_a_missing_one_is_named() {
    let dir = scratch("ff-wake");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join("scenarios/paper-t1-a1.toml")).unwrap();
    let with = |extra: &str| {
        text.replace(
            "params = { allocation = 1 }",
            &format!("params = {{ allocation = 1, feedforward = \"tanker-motion\"{extra} }}"),
        )
    };
    let wake = root.join("data/wake.toml").canonicalize().unwrap();
    let run = |name: &str, scenario: String| {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, scenario).unwrap();
        Command::new(EXE)
            .args([
                "run",
                "--in-process",
                "--no-figures",
                "--t-end",
                "20",
                "--scenario",
            ])
            .arg(&path)
            .arg("--out")
            .arg(dir.join(name))
            .output()
            .unwrap()
    };
    // Every topic's samples (the CSV export; run.mcap also holds the scenario's text).
    let record = |name: &str| -> Vec<(std::ffi::OsString, Vec<u8>)> {
        let mut files: Vec<_> = std::fs::read_dir(dir.join(name).join("record"))
            .unwrap()
            .flatten()
            .filter(|e| e.path().extension().is_some_and(|x| x == "csv"))
            .map(|e| (e.file_name(), std::fs::read(e.path()).unwrap()))
            .collect();
        files.sort();
        assert!(files.len() >= 6, "{} topics", files.len());
        files
    };
    let o = run("default", with(""));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(
        "named",
        with(&format!(", feedforward_wake = \"{}\"", wake.display())),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(record("default") == record("named"), "the records differ");
    let changed = dir.join("wider-cores.toml");
    let wake_text = std::fs::read_to_string(&wake).unwrap();
    let wider = wake_text.replacen(
        "core_radius_over_span = 0.03",
        "core_radius_over_span = 0.05",
        1,
    );
    assert_ne!(wider, wake_text);
    std::fs::write(&changed, wider).unwrap();
    let o = run(
        "changed",
        with(&format!(", feedforward_wake = \"{}\"", changed.display())),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        record("default") != record("changed"),
        "the changed wake file was not read"
    );
    let o = run(
        "missing",
        with(", feedforward_wake = \"no-such-wake.toml\""),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("`feedforward_wake`") && err.contains("no-such-wake.toml"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
