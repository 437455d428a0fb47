//! An output directory that holds a run is refused (the old run stays as it was) unless
//! `--force`, which replaces it whole: nothing of the old run mixes into the new one.

use crate::support::harness::{
    fixture_scenario, read_record, run, scratch, stderr, write_scenario,
};

const EXE: &str = env!("CARGO_BIN_EXE_lockstep-fixture");

#[test]
fn a_run_dir_is_not_reused_unless_forced_and_then_replaced_whole() {
    let dir = scratch("outdir");
    let short = fixture_scenario().replacen("t_end_s = 20.0", "t_end_s = 2.0", 1);
    let s = write_scenario(&dir, "s", &short);
    let out = dir.join("out");
    let first = run(EXE, &s, &out, &[]);
    assert!(first.status.success(), "{}", stderr(&first));
    let record = read_record(&out);
    // The MCAP record and its CSV export, one file per topic.
    let names: Vec<&str> = record.keys().map(String::as_str).collect();
    let csv = names.iter().filter(|n| n.ends_with(".csv")).count();
    assert!(csv == 3 && names.contains(&"run.mcap"), "{names:?}");
    std::fs::write(out.join("events.jsonl"), "{\"stale\": true}\n").unwrap();
    std::fs::write(out.join("record/stale.csv"), "step\n").unwrap();

    let again = run(EXE, &s, &out, &[]);
    assert!(!again.status.success());
    let err = stderr(&again);
    assert!(
        err.contains("holds a run already") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(
        read_record(&out).len(),
        record.len() + 1,
        "the refused run touched nothing"
    );

    let forced = run(EXE, &s, &out, &["--force"]);
    assert!(forced.status.success(), "{}", stderr(&forced));
    assert_eq!(
        read_record(&out),
        record,
        "the forced run is the first one, nothing else"
    );
    assert!(
        !out.join("events.jsonl").exists(),
        "the old run's events are gone"
    );
}
