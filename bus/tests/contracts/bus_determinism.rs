//! Show 1: the multi-process record is byte-identical to the in-process one, for every wait
//! strategy, pinned or not, also with the other core loaded by a busy process; and the
//! record obeys the plant's exact update. "The record" is `record/run.mcap` and its CSV
//! export, compared byte for byte (a pinned scenario is another scenario file, which the MCAP
//! carries as an attachment: there the messages and the CSV files are compared).

use crate::support::fixtures::{DoubleIntegrator, FixPlantState};
use crate::support::harness::{
    csv, fixture_scenario, manifest, read_record, run, scratch, stderr, write_scenario,
};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Child, Command};

const EXE: &str = env!("CARGO_BIN_EXE_lockstep-fixture");

fn record_of(dir: &Path, scenario: &Path, name: &str, extra: &[&str]) -> BTreeMap<String, Vec<u8>> {
    let out = dir.join(name);
    let o = run(EXE, scenario, &out, extra);
    assert!(o.status.success(), "run {name} failed: {}", stderr(&o));
    let prefix = manifest(&out)["iceoryx2"]["prefix"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        lockstep::base::isolation::shm_files_with_prefix(&prefix).is_empty(),
        "run {name} left /dev/shm files"
    );
    read_record(&out)
}

/// Every message of an MCAP record: (topic, log time, bytes).
fn messages(mcap: &[u8]) -> Vec<(String, u64, Vec<u8>)> {
    let file = std::env::temp_dir().join(format!("refuel-messages-{}.mcap", std::process::id()));
    std::fs::write(&file, mcap).unwrap();
    let record = lockstep::record::RecordFile::open(&file).unwrap();
    let mut all = Vec::new();
    record
        .messages(|c, t, payload| all.push((c.topic.clone(), t, payload.to_vec())))
        .unwrap();
    std::fs::remove_file(&file).unwrap();
    assert!(all.len() > 6000, "{} messages", all.len());
    all
}

struct Busy(Child);

impl Busy {
    fn start() -> Self {
        Self(
            Command::new("sh")
                .arg("-c")
                .arg("while :; do :; done")
                .spawn()
                .expect("busy loop"),
        )
    }
}

impl Drop for Busy {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn multi_process_records_equal_in_process_for_every_wait_strategy_also_under_load() {
    let dir = scratch("determinism");
    let scenario = write_scenario(&dir, "bus-fixture", &fixture_scenario());
    let reference = record_of(&dir, &scenario, "in-process", &["--in-process"]);
    assert_eq!(reference.len(), 4, "one CSV per topic and run.mcap");
    assert!(reference.contains_key("run.mcap"));
    for wait in ["block", "spin", "hybrid", "futex"] {
        let rec = record_of(&dir, &scenario, wait, &["--wait", wait]);
        assert!(
            rec == reference,
            "wait {wait}: the multi-process record differs from the in-process one"
        );
    }
    // Pinned: every process on CPU 0, or split over CPUs 0 and 1.
    for (name, pins) in [
        (
            "pinned-one-core",
            "{ scheduler = 0, reference = 0, controller = 0, plant = 0, recorder = 0 }",
        ),
        (
            "pinned-split",
            "{ scheduler = 0, reference = 1, controller = 0, plant = 1, recorder = 0 }",
        ),
    ] {
        let text = fixture_scenario().replace(
            "stage_timeout_s = 5.0",
            &format!("stage_timeout_s = 5.0\npinning = {pins}"),
        );
        let pinned = write_scenario(&dir, name, &text);
        let mut rec = record_of(&dir, &pinned, name, &["--wait", "futex"]);
        let mut csv_only = reference.clone();
        let (mcap, mcap_ref) = (rec.remove("run.mcap"), csv_only.remove("run.mcap"));
        assert!(
            rec == csv_only,
            "{name}: the multi-process CSV export differs from the in-process one"
        );
        assert!(
            messages(&mcap.unwrap()) == messages(&mcap_ref.unwrap()),
            "{name}: the multi-process MCAP messages differ from the in-process ones"
        );
        assert_eq!(
            manifest(&dir.join(name))["pinning"]["plant"],
            if name == "pinned-split" { 1 } else { 0 }
        );
    }
    let _busy = Busy::start();
    for wait in ["block", "spin", "hybrid", "futex"] {
        let rec = record_of(
            &dir,
            &scenario,
            &format!("{wait}-loaded"),
            &["--wait", wait, "--t-end", "10"],
        );
        let short = record_of(
            &dir,
            &scenario,
            &format!("{wait}-loaded-ip"),
            &["--in-process", "--t-end", "10"],
        );
        assert!(
            rec == short,
            "wait {wait} under load: the multi-process record differs from the in-process one"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn record_obeys_the_plant_update_and_covers_every_step() {
    let dir = scratch("physics");
    let scenario = write_scenario(&dir, "bus-fixture", &fixture_scenario());
    let rec = record_of(&dir, &scenario, "ip", &["--in-process"]);
    let (xh, xs) = csv(&rec["fix_plant-state.csv"]);
    let (uh, us) = csv(&rec["fix_control.csv"]);
    assert_eq!(xh, ["step", "t", "pos_m", "vel_mps", "state_0", "state_1"]);
    assert_eq!(uh, ["step", "t", "force_n", "saturated"]);
    // 2000 steps: controls for k = 0..1999, states for k = 0..2000 (the final state too).
    assert_eq!(us.len(), 2000);
    assert_eq!(xs.len(), 2001);
    let f = |s: &str| s.parse::<f64>().unwrap();
    for (k, u) in us.iter().enumerate() {
        assert_eq!(u[0], k.to_string());
        assert_eq!(
            f(&u[1]).to_bits(),
            (k as f64 * 0.01).to_bits(),
            "t = k * dt, not accumulated"
        );
        let (x0, v0) = (f(&xs[k][2]), f(&xs[k][3]));
        let (x1, v1) = DoubleIntegrator::<FixPlantState>::advance(x0, v0, f(&u[2]), 2.0, 0.01);
        assert_eq!(
            (f(&xs[k + 1][2]).to_bits(), f(&xs[k + 1][3]).to_bits()),
            (x1.to_bits(), v1.to_bits()),
            "step {k}"
        );
    }
    // PD closes the loop: the mass ends near the reference.
    let (_, rs) = csv(&rec["fix_reference.csv"]);
    let err = (f(&xs[1999][2]) - f(&rs[1999][2])).abs();
    assert!(err < 0.5, "tracking error {err} m");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_stage_of_two_roles_is_one_barrier_and_stays_deterministic() {
    let dir = scratch("two-in-a-stage");
    let text = fixture_scenario().replace("[\"plant\"]]", "[\"plant\", \"lag\"]]")
        + "\n[roles.lag]\nservice = \"control-lag\"\nreads = [\"fix/control\"]\nwrites = \"fix/lag\"\nparams = { alpha = 0.25 }\n";
    let scenario = write_scenario(&dir, "two", &text);
    let ip = record_of(&dir, &scenario, "ip", &["--in-process", "--t-end", "5"]);
    assert_eq!(ip.len(), 5, "four CSV files and run.mcap");
    for wait in ["futex", "block"] {
        let mp = record_of(&dir, &scenario, wait, &["--wait", wait, "--t-end", "5"]);
        assert!(mp == ip, "{wait}: record differs from the in-process one");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
