//! Pinned inputs: a process that takes a role over mid-run (a crash restart, a swap without
//! `--scenario` or `--exe`) runs what the run started with, not what the files hold now.
//!
//! - At start the launcher copies the scenario, byte for byte, and every file a role's
//!   `params` names by a relative path (a data file: any string value naming an existing
//!   file beside the scenario) and every role's `fmu` into `<run>/pinned/`, keeping their relative layout (a path
//!   with `..` gets as many directory levels above the copied scenario), so the copy
//!   resolves its files to the copies. Absolute paths are not copied (documented).
//! - It hashes its own binary (SHA-256, in a thread: about 0.3 s for 125 MiB, off the start
//!   path) into `<run>/pinned/exe.sha256`; before a replacement is started from that binary,
//!   [`ExeHash::check`] refuses it if the file changed (same size, modification time and
//!   inode: unchanged without rehashing). A swap given `--exe` asked for another binary.

use sha2::{Digest, Sha256};
use std::io::Read;
use std::os::unix::fs::MetadataExt;
use std::path::{Component, Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// Directory of the run's pinned inputs.
pub const PINNED_DIR: &str = "pinned";
/// File of the run's binary hash, in [`PINNED_DIR`].
pub const EXE_HASH_FILE: &str = "exe.sha256";

/// The inputs could not be pinned.
#[derive(Debug, thiserror::Error)]
pub enum PinError {
    /// A file could not be read, or its copy written.
    #[error("pinning {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

/// What was pinned.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pinned {
    /// The scenario's copy.
    pub scenario: PathBuf,
    /// The data files copied (their paths as the scenario names them).
    pub files: Vec<String>,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> PinError + '_ {
    move |source| PinError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Every string in a TOML value (tables and arrays walked).
fn strings<'a>(v: &'a toml::Value, out: &mut Vec<&'a str>) {
    match v {
        toml::Value::String(s) => out.push(s),
        toml::Value::Array(a) => a.iter().for_each(|x| strings(x, out)),
        toml::Value::Table(t) => t.values().for_each(|x| strings(x, out)),
        _ => {}
    }
}

/// The relative paths named in the roles' `params` and `fmu` of `text` that are files beside
/// `dir`.
fn data_files(text: &str, dir: &Path) -> Vec<String> {
    let Ok(doc) = toml::from_str::<toml::Table>(text) else {
        return Vec::new();
    };
    let mut found = Vec::new();
    if let Some(roles) = doc.get("roles").and_then(toml::Value::as_table) {
        for role in roles.values() {
            // Its data files, and an FMU role's FMU.
            for key in ["params", "fmu"] {
                if let Some(v) = role.get(key) {
                    strings(v, &mut found);
                }
            }
        }
    }
    let mut files: Vec<String> = found
        .into_iter()
        .filter(|s| Path::new(s).is_relative() && dir.join(s).is_file())
        .map(str::to_string)
        .collect();
    files.sort();
    files.dedup();
    files
}

/// `base/rel` with `.` and `..` resolved lexically.
fn inside(base: &Path, rel: &Path) -> Option<PathBuf> {
    let mut p = base.to_path_buf();
    for c in rel.components() {
        match c {
            Component::Normal(x) => p.push(x),
            Component::CurDir => {}
            Component::ParentDir => {
                if !p.pop() {
                    return None;
                }
            }
            _ => return None,
        }
    }
    Some(p)
}

/// Copies the scenario `scenario` and its data files into `<out>/pinned/` (see the module).
pub fn pin_inputs(scenario: &Path, out: &Path) -> Result<Pinned, PinError> {
    let text = std::fs::read(scenario).map_err(io(scenario))?;
    let dir = scenario.parent().unwrap_or_else(|| Path::new("."));
    let files = data_files(&String::from_utf8_lossy(&text), dir);
    let depth = files
        .iter()
        .map(|f| {
            Path::new(f)
                .components()
                .take_while(|c| matches!(c, Component::ParentDir | Component::CurDir))
                .filter(|c| matches!(c, Component::ParentDir))
                .count()
        })
        .max()
        .unwrap_or(0);
    let root = out.join(PINNED_DIR);
    let home = (0..depth).fold(root.clone(), |p, _| p.join("up"));
    std::fs::create_dir_all(&home).map_err(io(&home))?;
    let name = scenario
        .file_name()
        .unwrap_or_else(|| "scenario.toml".as_ref());
    let copy = home.join(name);
    std::fs::write(&copy, &text).map_err(io(&copy))?;
    let mut pinned = Vec::new();
    for f in files {
        // A path climbing out and back down (`../x/../../y`) that leaves the pinned root
        // is not copied.
        let Some(to) = inside(&home, Path::new(&f)).filter(|p| p.starts_with(&root)) else {
            continue;
        };
        if let Some(parent) = to.parent() {
            std::fs::create_dir_all(parent).map_err(io(parent))?;
        }
        let from = dir.join(&f);
        std::fs::copy(&from, &to).map_err(io(&from))?;
        pinned.push(f);
    }
    Ok(Pinned {
        scenario: copy,
        files: pinned,
    })
}

/// SHA-256 of a file, hex.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 20];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// Size, modification time and inode: a rebuilt binary changes one of them.
fn stamp(path: &Path) -> Option<(u64, i64, i64, u64, u64)> {
    let m = std::fs::metadata(path).ok()?;
    Some((m.len(), m.mtime(), m.mtime_nsec(), m.ino(), m.dev()))
}

/// The hash of the run's binary as it started, and the check of a replacement's.
pub struct ExeHash {
    path: PathBuf,
    stamp: Option<(u64, i64, i64, u64, u64)>,
    hash: Arc<OnceLock<Result<String, String>>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl ExeHash {
    /// Starts hashing `exe` in a thread; the hash goes to `record` too once known.
    #[must_use]
    pub fn start(exe: &Path, record: Option<PathBuf>) -> Self {
        let hash = Arc::new(OnceLock::new());
        let (h, path) = (hash.clone(), exe.to_path_buf());
        let thread = std::thread::spawn(move || {
            let result = sha256_file(&path).map_err(|e| format!("{}: {e}", path.display()));
            if let (Ok(hex), Some(file)) = (&result, record) {
                let _ = std::fs::write(file, format!("{hex}  {}\n", path.display()));
            }
            let _ = h.set(result);
        });
        Self {
            path: exe.to_path_buf(),
            stamp: stamp(exe),
            hash,
            thread: Some(thread),
        }
    }

    /// The binary's hash at start (waits for it).
    pub fn at_start(&mut self) -> Result<String, String> {
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        self.hash
            .get()
            .cloned()
            .unwrap_or_else(|| Err("the hash thread ended without a hash".into()))
    }

    /// Ok if the binary is the one the run started with; else why a replacement from it
    /// would differ.
    pub fn check(&mut self) -> Result<(), String> {
        if self.stamp.is_some() && stamp(&self.path) == self.stamp {
            return Ok(());
        }
        let then = self.at_start()?;
        let now = sha256_file(&self.path).map_err(|e| format!("{}: {e}", self.path.display()))?;
        if now == then {
            return Ok(());
        }
        Err(format!(
            "the binary {} changed since the run started (sha256 {then}, now {now}); a replacement would run another build (a swap with --exe may ask for one)",
            self.path.display()
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("lspinned-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn the_scenario_and_its_relative_data_files_are_copied_where_the_copy_finds_them() {
        let d = tmp("copy");
        std::fs::create_dir_all(d.join("s/data")).unwrap();
        std::fs::create_dir_all(d.join("shared")).unwrap();
        std::fs::write(d.join("s/data/a.toml"), "a = 1\n").unwrap();
        std::fs::write(d.join("shared/b.toml"), "b = 2\n").unwrap();
        let text = "[roles.x]\nservice = \"x\"\nparams = { aircraft = \"data/a.toml\", wake = \"../shared/b.toml\", note = \"not a file\", n = 3 }\n";
        std::fs::write(d.join("s/run.toml"), text).unwrap();
        let out = d.join("out");
        let p = pin_inputs(&d.join("s/run.toml"), &out).unwrap();
        assert_eq!(p.files, ["../shared/b.toml", "data/a.toml"]);
        assert_eq!(p.scenario, out.join("pinned/up/run.toml"));
        assert_eq!(std::fs::read_to_string(&p.scenario).unwrap(), text);
        let home = p.scenario.parent().unwrap();
        assert_eq!(
            std::fs::read_to_string(home.join("data/a.toml")).unwrap(),
            "a = 1\n"
        );
        assert_eq!(
            std::fs::read_to_string(home.join("../shared/b.toml")).unwrap(),
            "b = 2\n"
        );
        // Edited after pinning: the copies keep what the run started with.
        std::fs::write(d.join("s/data/a.toml"), "a = 9\n").unwrap();
        assert_eq!(
            std::fs::read_to_string(home.join("data/a.toml")).unwrap(),
            "a = 1\n"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_changed_binary_is_refused_naming_both_hashes_and_an_unchanged_one_passes() {
        let d = tmp("exe");
        let exe = d.join("bin");
        std::fs::write(&exe, b"build one").unwrap();
        let mut h = ExeHash::start(&exe, Some(d.join(EXE_HASH_FILE)));
        assert_eq!(h.check(), Ok(()));
        let then = h.at_start().unwrap();
        assert_eq!(then, sha256_file(&exe).unwrap());
        assert!(std::fs::read_to_string(d.join(EXE_HASH_FILE))
            .unwrap()
            .starts_with(&then));
        std::thread::sleep(std::time::Duration::from_millis(20));
        std::fs::write(&exe, b"build two").unwrap();
        let err = h.check().unwrap_err();
        let now = sha256_file(&exe).unwrap();
        assert!(err.contains(&then) && err.contains(&now), "{err}");
        assert!(err.contains("changed since the run started"), "{err}");
        // Touched but the same bytes: still the same build.
        std::fs::write(&exe, b"build one").unwrap();
        assert_eq!(h.check(), Ok(()));
        std::fs::remove_dir_all(&d).unwrap();
    }
}
