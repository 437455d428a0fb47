//! The record read from Python (the virtual environment `scripts/setup.sh` makes):
//! - a decoder nobody here wrote (`mcap` with `mcap-ros2-support`, from PyPI) decodes every
//!   channel of the default run, every value equal to the CSV export bit for bit;
//! - the repository's package (`pip install ./python`) reads a live run and then the same
//!   run finished, its live samples and record equal to the CSV export.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const EXE: &str = env!("CARGO_BIN_EXE_refuel");

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The Python of the repository's virtual environment.
fn python() -> PathBuf {
    let py = repo().join(".venv/bin/python");
    assert!(
        py.exists(),
        "{} is missing: run scripts/setup.sh (it makes the virtual environment the Python tests use)",
        py.display()
    );
    py
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("refuel-py-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn text(o: &Output) -> String {
    format!(
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn a_reference_decoder_reads_every_channel_of_the_default_run_equal_to_the_csv_export() {
    let out = scratch("reference");
    let o = Command::new(EXE)
        .args(["run", "--in-process", "--no-figures", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let n = manifest["n_steps"].as_u64().unwrap();
    let o = Command::new(python())
        .arg(repo().join("python/tests/check_reference_reader.py"))
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    for topic in [
        "reference",
        "tanker-control",
        "tanker-state",
        "receiver-control",
        "receiver-state",
        "wake",
    ] {
        assert!(
            t.contains(&format!("{topic}: {n} messages"))
                || t.contains(&format!("{topic}: {} messages", n + 1)),
            "{topic}: {t}"
        );
        assert!(t.contains("every value equal"), "{topic}: {t}");
    }
    // Four command topics of n messages, two state topics of n + 1.
    let total = 6 * n + 2;
    assert!(
        t.contains(&format!("checked {total} messages on 6 channels")),
        "{t}"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn the_python_package_reads_a_live_run_and_the_finished_record() {
    let out = scratch("package");
    let mut run = Command::new(EXE)
        .args([
            "run",
            "--pace",
            "10",
            "--t-end",
            "40",
            "--no-figures",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the run steps (its manifest says running and the progress file moved).
    let start = Instant::now();
    while !std::fs::read_to_string(out.join("progress")).is_ok_and(|p| !p.is_empty()) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = Command::new(python())
        .arg(repo().join("python/tests/check_package.py"))
        .arg(&out)
        .output()
        .unwrap();
    let status = run.wait().unwrap();
    assert!(status.success(), "the run failed");
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("live: 50 samples of receiver-state"), "{t}");
    assert!(
        t.contains("finished: 6 topics") && t.contains("the 50 live samples equal to the record"),
        "{t}"
    );
    let prefix = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    let prefix = prefix
        .split("\"prefix\": \"")
        .nth(1)
        .and_then(|p| p.split('"').next())
        .unwrap()
        .to_string();
    let left: Vec<_> = std::fs::read_dir("/dev/shm")
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .collect();
    assert!(left.is_empty(), "left in /dev/shm: {left:?}");
    std::fs::remove_dir_all(&out).unwrap();
}
