//! The isolation of one run: its namespace, iceoryx2 file prefix and root path.

use crate::names::Namespace;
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
    /// `/tmp/<namespace>-iox2/<id>/`. Short on purpose: iceoryx2's event sockets live at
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
        Ok(config)
    }

    /// Removes every file of the run: `/dev/shm/<prefix>*` and the root path. Returns what it removed.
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
