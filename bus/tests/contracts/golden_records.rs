//! Golden record of the bus fixture scenario: the SHA-256 of its record, pinned, in-process
//! and multi-process. The bus's own numbers (a double integrator under a PD controller)
//! change only if the bus delivers other samples.

use crate::support::harness::{fixture_scenario, run, scratch, stderr, write_scenario};
use sha2::{Digest, Sha256};
use std::path::Path;

const EXE: &str = env!("CARGO_BIN_EXE_lockstep-fixture");

/// SHA-256 of `record/*.csv` of the fixture scenario, concatenated in file-name order.
const PINNED: &str = "7809a0a4b611979ed28cc7e742e9f6ee94809f97850d10caf53c2735fce21526";

fn record_hash(run: &Path) -> String {
    let mut files: Vec<_> = std::fs::read_dir(run.join("record"))
        .expect("record dir")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 3, "one CSV per topic: {files:?}");
    let mut h = Sha256::new();
    for f in &files {
        h.update(std::fs::read(f).expect("read record"));
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn the_fixture_scenario_records_the_pinned_bytes_in_process_and_multi_process() {
    let dir = scratch("golden");
    let scenario = write_scenario(&dir, "bus-fixture", &fixture_scenario());
    for (name, extra) in [
        ("in-process", &["--in-process"][..]),
        ("multi-process", &[][..]),
    ] {
        let out = dir.join(name);
        let o = run(EXE, &scenario, &out, extra);
        assert!(o.status.success(), "{name} run failed: {}", stderr(&o));
        assert_eq!(
            record_hash(&out),
            PINNED,
            "{name} record differs from the pinned one"
        );
    }
}
