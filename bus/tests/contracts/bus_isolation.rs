//! Show 4: two runs at once on one machine, on the same topic names, do not see each other
//! and both give their own correct record.

use crate::support::harness::{
    fixture_scenario, manifest, read_record, run, scratch, stderr, write_scenario,
};
use lockstep::base::progress::Progress;
use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_lockstep-fixture");

#[test]
fn two_simultaneous_runs_are_isolated_and_both_correct() {
    let dir = scratch("isolation");
    let a = write_scenario(&dir, "a", &fixture_scenario());
    let b_text = fixture_scenario()
        .replace("kp_npm = 8.0", "kp_npm = 5.0")
        .replace("pos0_m = 0.25", "pos0_m = -0.75");
    let b = write_scenario(&dir, "b", &b_text);
    // Paced (20 s of virtual time at 10 per wall s: about 2 s each), so that both step at
    // once however the machine schedules their start; the pace changes no record.
    let start = |scenario: &std::path::Path, out: &str| {
        Command::new(EXE)
            .args(["run", "--wait", "hybrid", "--pace", "10", "--scenario"])
            .arg(scenario)
            .arg("--out")
            .arg(dir.join(out))
            .spawn()
            .unwrap()
    };
    let (mut ra, mut rb) = (start(&a, "a"), start(&b, "b"));
    // Simultaneous: at some instant both runs are going (neither launcher has ended) and
    // past their first step (their progress files, read together; a finished run's progress
    // file stays at its last step, so the launchers' ends are checked too).
    let mut both_stepping = 0u32;
    let (mut a_done, mut b_done) = (None, None);
    while a_done.is_none() || b_done.is_none() {
        a_done = a_done.or_else(|| ra.try_wait().unwrap());
        b_done = b_done.or_else(|| rb.try_wait().unwrap());
        let stepping = |out: &str| {
            Progress::read(&dir.join(out)).is_some_and(|p| p.step > 0 && p.step < p.n_steps)
        };
        if a_done.is_none() && b_done.is_none() && stepping("a") && stepping("b") {
            both_stepping += 1;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert!(a_done.unwrap().success(), "run a failed");
    assert!(b_done.unwrap().success(), "run b failed");
    eprintln!("both runs stepping at {both_stepping} of the 5 ms polls");
    assert!(
        both_stepping >= 10,
        "the two runs did not step at the same time"
    );

    let (pa, pb) = (manifest(&dir.join("a")), manifest(&dir.join("b")));
    assert_ne!(pa["iceoryx2"]["prefix"], pb["iceoryx2"]["prefix"]);
    for (scenario, out) in [(&a, "a"), (&b, "b")] {
        let ip = dir.join(format!("{out}-ip"));
        let o = run(EXE, scenario, &ip, &["--in-process"]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            read_record(&dir.join(out)) == read_record(&ip),
            "run {out}: record differs from its in-process reference"
        );
        let prefix = manifest(&dir.join(out))["iceoryx2"]["prefix"]
            .as_str()
            .unwrap()
            .to_string();
        assert!(lockstep::base::isolation::shm_files_with_prefix(&prefix).is_empty());
    }
    assert!(
        read_record(&dir.join("a")) != read_record(&dir.join("b")),
        "the two runs must differ"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
