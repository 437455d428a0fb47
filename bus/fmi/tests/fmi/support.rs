//! Shared test fixtures: our own test FMUs (tests/c: models.c, failing.c and their
//! modelDescription.xml files, built once per test run by tests/c/build.sh), scratch
//! directories, the repository's Python, zips.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

pub const MODELS: [&str; 5] = [
    "BouncingBall",
    "Dahlquist",
    "Feedthrough",
    "Stair",
    "VanDerPol",
];

pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `bus/fmi/tests/c`: the test FMUs' sources, modelDescription.xml files and build.sh.
pub fn c_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c")
}

/// Runs `tests/c/build.sh out`: `out/{2.0,3.0}/<Model>.fmu` for every model of [`MODELS`]
/// and `out/2.0/Failing.fmu` (cc -shared -fPIC -O2; zipped by python3's zipfile).
pub fn build_test_fmus(out: &Path) {
    let script = c_dir().join("build.sh");
    let run = Command::new("bash")
        .arg(&script)
        .arg(out)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", script.display()));
    assert!(
        run.status.success(),
        "{} failed ({}):\n{}{}",
        script.display(),
        run.status,
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
}

/// CARGO_TARGET_TMPDIR/test-fmus, built on first use (tests run on threads, the OnceLock
/// makes the others wait).
fn fmus_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("test-fmus");
        build_test_fmus(&out);
        out
    })
}

/// Our test FMU `model` (one of [`MODELS`], or "Failing" for "2.0") for `version` ("2.0"
/// or "3.0").
pub fn test_fmu(version: &str, model: &str) -> PathBuf {
    let p = fmus_dir().join(version).join(format!("{model}.fmu"));
    assert!(p.is_file(), "{} was not built", p.display());
    p
}

/// A fresh directory under CARGO_TARGET_TMPDIR.
pub fn scratch(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    static CLEANED: OnceLock<()> = OnceLock::new();
    let root = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let own = format!("scratch-{}-", std::process::id());
    // Earlier runs' scratch directories go (each run keeps its own for a look afterwards).
    CLEANED.get_or_init(|| {
        for entry in std::fs::read_dir(root).into_iter().flatten().flatten() {
            let file_name = entry.file_name().to_string_lossy().into_owned();
            if file_name.starts_with("scratch-") && !file_name.starts_with(&own) {
                let _ = std::fs::remove_dir_all(entry.path());
            }
        }
    });
    let dir = root.join(format!("{own}{}-{name}", N.fetch_add(1, Ordering::Relaxed)));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The repository's virtual environment's Python (scripts/setup.sh makes it).
pub fn python() -> PathBuf {
    let py = repo().join(".venv/bin/python");
    assert!(
        py.is_file(),
        "{} is missing: run scripts/setup.sh (it makes .venv with fmpy)",
        py.display()
    );
    py
}

/// The entries (name, bytes) of a zip file.
pub fn read_zip(path: &Path) -> Vec<(String, Vec<u8>)> {
    let mut archive = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut out = Vec::new();
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i).unwrap();
        if entry.is_dir() {
            continue;
        }
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        out.push((entry.name().unwrap().to_string(), bytes));
    }
    out
}

/// Writes `entries` as a zip file (stored, not compressed) at `path`.
pub fn write_zip(path: &Path, entries: &[(String, Vec<u8>)]) {
    let mut w = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .unix_permissions(0o755);
    for (name, bytes) in entries {
        w.start_file(name.as_str(), opts).unwrap();
        w.write_all(bytes).unwrap();
    }
    w.finish().unwrap();
}

/// A copy of our test FMU with its modelDescription.xml passed through `edit`.
pub fn edited_fmu(
    version: &str,
    model: &str,
    name: &str,
    edit: impl Fn(&str) -> String,
) -> PathBuf {
    let mut entries = read_zip(&test_fmu(version, model));
    let md = entries
        .iter_mut()
        .find(|(n, _)| n == "modelDescription.xml")
        .expect("modelDescription.xml");
    let edited = edit(std::str::from_utf8(&md.1).unwrap());
    assert_ne!(edited.as_bytes(), &md.1[..], "the edit changed nothing");
    md.1 = edited.into_bytes();
    let path = scratch(name).join(format!("{model}.fmu"));
    write_zip(&path, &entries);
    path
}
