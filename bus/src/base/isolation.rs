//! The isolation of one run: its namespace, iceoryx2 file prefix and root path.

use crate::base::names::Namespace;
use iceoryx2::config::Config;
use iceoryx2::prelude::*;
use std::path::{Path as StdPath, PathBuf};

/// The iceoryx2 config of a run could not be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum IsolationError {
    /// The prefix is not a valid file name.
    #[error("iceoryx2 prefix `{prefix}` is not a valid file name: {detail}")]
    Prefix {
        /// The prefix.
        prefix: String,
        /// iceoryx2's reason.
        detail: String,
    },
    /// The root is not a valid path.
    #[error("iceoryx2 root path `{root}` is not valid: {detail}")]
    Root {
        /// The root path.
        root: String,
        /// iceoryx2's reason.
        detail: String,
    },
}

/// The isolation of one run: the application's namespace, the iceoryx2 file prefix and
/// root path. Two runs with different prefixes never see each other's services.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BusIsolation {
    /// The application's namespace (service names, messages).
    pub namespace: Namespace,
    /// Prefix of every iceoryx2 file and shared-memory object of the run (in `/dev/shm` and
    /// under the root path).
    pub prefix: String,
    /// iceoryx2 root path of the run (node and service directories).
    pub root: PathBuf,
}

impl BusIsolation {
    /// A fresh isolation for a run started now by this process: an id of 10 hex digits
    /// (FNV-1a of the pid and the wall clock in ns), prefix `<namespace>_<id>_`, root
    /// `/tmp/<namespace>-<uid>/<id>/`. Short on purpose: iceoryx2's event sockets live at
    /// `<root><prefix><33 digits>.event`, and a Unix socket path holds at most 107 bytes
    /// (hence the namespace's 16 characters).
    #[must_use]
    pub fn fresh(namespace: &Namespace) -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let seed = (u128::from(std::process::id()) << 96) ^ nanos;
        let hash = seed
            .to_le_bytes()
            .iter()
            .fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
                (h ^ u64::from(*b)).wrapping_mul(0x100_0000_01b3)
            });
        let id = format!("{:010x}", hash & 0xff_ffff_ffff);
        let prefix = format!("{namespace}_{id}_");
        let root = namespace.iceoryx2_base().join(&id);
        Self {
            namespace: namespace.clone(),
            prefix,
            root,
        }
    }

    /// The iceoryx2 config of the run: the global config with this prefix and root path.
    pub fn config(&self) -> Result<Config, IsolationError> {
        let mut config = Config::global_config().clone();
        config.global.prefix =
            FileName::new(self.prefix.as_bytes()).map_err(|e| IsolationError::Prefix {
                prefix: self.prefix.clone(),
                detail: format!("{e:?}"),
            })?;
        let root = format!("{}/", self.root.display());
        let root = Path::new(root.as_bytes()).map_err(|e| IsolationError::Root {
            root: self.root.display().to_string(),
            detail: format!("{e:?}"),
        })?;
        config.global.set_root_path(&root);
        // A dead process's resources stay until the scheduler removes them once the recorder
        // has recorded its last step (or the run's teardown removes every file): its samples
        // queued at a lagging recorder, or sent in the step it died in, are still read after
        // its replacement started. iceoryx2 would otherwise clean them up on every node
        // creation, destruction and service opening.
        config.global.node.cleanup_dead_nodes_on_creation = false;
        config.global.node.cleanup_dead_nodes_on_destruction = false;
        config.global.service.cleanup_dead_nodes_on_open = false;
        Ok(config)
    }

    /// The run's id: its root directory's name.
    fn id(&self) -> String {
        self.root
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    /// The launcher's claim on the run: `<base>/<id>.launcher`, holding its pid.
    fn claim_path(&self) -> Option<PathBuf> {
        Some(self.root.parent()?.join(format!("{}.launcher", self.id())))
    }

    /// Creates the run's root (and the user's base directory) owner-only (0700), and the
    /// launcher's claim holding this process's pid, so that a later run can tell a dead
    /// launcher's files from a live one's ([`sweep_stale`]).
    pub fn claim(&self) -> std::io::Result<()> {
        use std::os::unix::fs::DirBuilderExt;
        if let Some(base) = self.root.parent() {
            std::fs::DirBuilder::new()
                .recursive(true)
                .mode(0o700)
                .create(base)?;
        }
        std::fs::DirBuilder::new().mode(0o700).create(&self.root)?;
        if let Some(claim) = self.claim_path() {
            std::fs::write(claim, format!("{}\n", std::process::id()))?;
        }
        Ok(())
    }

    /// Removes every file of the run: `/dev/shm/<prefix>*`, the root path and the launcher's
    /// claim. Returns what it removed.
    pub fn remove_files(&self) -> Vec<PathBuf> {
        let mut removed = Vec::new();
        for dir in [StdPath::new("/dev/shm"), StdPath::new("/tmp")] {
            if let Ok(entries) = std::fs::read_dir(dir) {
                for e in entries.flatten() {
                    if e.file_name().to_string_lossy().starts_with(&self.prefix) {
                        let p = e.path();
                        let ok = if p.is_dir() {
                            std::fs::remove_dir_all(&p)
                        } else {
                            std::fs::remove_file(&p)
                        };
                        if ok.is_ok() {
                            removed.push(p);
                        }
                    }
                }
            }
        }
        if self.root.exists() && std::fs::remove_dir_all(&self.root).is_ok() {
            removed.push(self.root.clone());
        }
        if let Some(claim) = self.claim_path().filter(|c| c.exists()) {
            if std::fs::remove_file(&claim).is_ok() {
                removed.push(claim);
            }
        }
        removed
    }

    /// Files of the run still in `/dev/shm`.
    #[must_use]
    pub fn shm_leftovers(&self) -> Vec<PathBuf> {
        shm_files_with_prefix(&self.prefix)
    }
}

/// Files in `/dev/shm` whose name starts with `prefix`.
#[must_use]
pub fn shm_files_with_prefix(prefix: &str) -> Vec<PathBuf> {
    std::fs::read_dir("/dev/shm")
        .map(|rd| {
            rd.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
                .map(|e| e.path())
                .collect()
        })
        .unwrap_or_default()
}

/// Removes the files of `namespace`'s runs whose launcher is dead (killed without its
/// cleanup): for each claim `<base>/<id>.launcher` whose pid is gone, `/dev/shm/<ns>_<id>_*`,
/// the root `<base>/<id>` and the claim. Returns what it removed.
#[must_use]
pub fn sweep_stale(namespace: &Namespace) -> Vec<PathBuf> {
    let base = namespace.iceoryx2_base();
    let Ok(entries) = std::fs::read_dir(&base) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(id) = name.strip_suffix(".launcher") else {
            continue;
        };
        let pid: u64 = std::fs::read_to_string(e.path())
            .ok()
            .and_then(|t| t.trim().parse().ok())
            .unwrap_or(0);
        if crate::platform::procfs::pid_alive(pid) {
            continue;
        }
        let stale = BusIsolation {
            namespace: namespace.clone(),
            prefix: format!("{namespace}_{id}_"),
            root: base.join(id),
        };
        removed.extend(stale.remove_files());
    }
    removed
}
