//! Golden records: the SHA-256 of every paper case's record, pinned. A change of these
//! hashes is a change of the simulation's numbers; a refactor (moving the bus into its own
//! crate, say) must leave them as they are. When the physics changes on purpose, rerun with
//! `REFUEL_PRINT_GOLDEN=1` and paste the printed table (and say why in the commit).

use sha2::{Digest, Sha256};
use std::path::Path;
use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_refuel");

/// (case directory, SHA-256 of `record/*.csv` concatenated in file-name order, first 16 hex).
const PINNED: [(&str, &str); 9] = [
    ("paper-t1-a1", "dafae1314666932f"),
    ("paper-t1-a2", "3860fa81fef5c71e"),
    ("paper-t1-a3", "d7f821553a0c700e"),
    ("paper-t2-a1", "ca9916ceed73faaa"),
    ("paper-t2-a2", "4690f2201ad1d022"),
    ("paper-t2-a3", "660e833f8632206b"),
    ("paper-t3-a1", "9e2178f6591f0ad3"),
    ("paper-t3-a2", "14855b484a54caf3"),
    ("paper-t3-a3", "1b6616c0be8511e8"),
];

/// SHA-256 of the CSV files of `<run>/record/`, concatenated in file-name order.
fn record_hash(run: &Path) -> String {
    let mut files: Vec<_> = std::fs::read_dir(run.join("record"))
        .unwrap_or_else(|e| panic!("{}: {e}", run.display()))
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{} has no CSV record", run.display());
    let mut h = Sha256::new();
    for f in &files {
        h.update(std::fs::read(f).expect("read record"));
    }
    h.finalize()[..8]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[test]
fn the_nine_paper_cases_record_the_pinned_bytes() {
    let dir = std::env::temp_dir().join(format!("refuel-golden-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(EXE)
        .args(["run", "--all", "--in-process", "--no-figures", "--out"])
        .arg(&dir)
        .output()
        .expect("spawn refuel");
    assert!(
        out.status.success(),
        "refuel run --all failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: Vec<(&str, String)> = PINNED
        .iter()
        .map(|(case, _)| (*case, record_hash(&dir.join(case))))
        .collect();
    if std::env::var_os("REFUEL_PRINT_GOLDEN").is_some() {
        for (case, h) in &got {
            println!("    (\"{case}\", \"{h}\"),");
        }
    }
    let differing: Vec<String> = PINNED
        .iter()
        .zip(&got)
        .filter(|((_, want), (_, have))| want != have)
        .map(|((case, want), (_, have))| format!("{case}: pinned {want}, recorded {have}"))
        .collect();
    assert!(
        differing.is_empty(),
        "records differ from the pinned ones:\n{}",
        differing.join("\n")
    );
    let _ = std::fs::remove_dir_all(&dir);
}
