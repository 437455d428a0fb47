//! An application on the bus: its namespace, its services and where its source is. The
//! command line ([`crate::cli`]) and the launcher run it.

pub mod registry;

use crate::app::registry::Registry;
use crate::base::names::{Namespace, NamespaceError};
use std::path::PathBuf;

/// An application on the bus: its namespace, its services and where its source is.
#[derive(Clone)]
pub struct App {
    /// Names the run's files, services and messages.
    pub namespace: Namespace,
    /// The services a scenario may bind roles to.
    pub registry: Registry,
    /// The application's source directory: its git revision goes into every manifest.
    pub source_dir: Option<PathBuf>,
    /// File name of the application's C ABI library (`lib<crate>.so`), found beside the
    /// binary: foreign participants load it ([`crate::ffi`]).
    pub cdylib: Option<String>,
    pub(crate) about: String,
}

impl App {
    /// An application named `namespace` with the services of `registry`.
    ///
    /// # Panics
    /// If a type of `registry` has a stale layout hash, naming every such type at once
    /// ([`Registry::assert_layouts`]).
    pub fn new(namespace: &str, registry: Registry) -> Result<Self, NamespaceError> {
        registry.assert_layouts();
        Ok(Self {
            namespace: Namespace::new(namespace)?,
            registry,
            source_dir: None,
            cdylib: None,
            about: format!("{namespace}: a simulation on the lockstep bus"),
        })
    }

    /// The one-line description in `--help`.
    #[must_use]
    pub fn about(mut self, about: &str) -> Self {
        self.about = about.to_string();
        self
    }

    /// The application's source directory (pass `env!("CARGO_MANIFEST_DIR")`), whose git
    /// revision every manifest records.
    #[must_use]
    pub fn source_dir(mut self, dir: &str) -> Self {
        self.source_dir = Some(PathBuf::from(dir));
        self
    }

    /// The file name of the application's C ABI library (`lib<crate>.so`, built beside the
    /// binary by a `cdylib` crate that calls [`crate::export_c_abi!`]).
    #[must_use]
    pub fn cdylib(mut self, file_name: &str) -> Self {
        self.cdylib = Some(file_name.to_string());
        self
    }

    /// The C ABI library beside the binary `exe`, or in `deps/` beside it (where `cargo
    /// test` leaves it), whichever was built last, if the application names one.
    #[must_use]
    pub fn cdylib_path(&self, exe: &std::path::Path) -> Option<PathBuf> {
        let name = self.cdylib.as_ref()?;
        let dir = exe.parent().unwrap_or_else(|| std::path::Path::new("."));
        let built = |p: &PathBuf| std::fs::metadata(p).and_then(|m| m.modified()).ok();
        let beside = dir.join(name);
        let in_deps = dir.join("deps").join(name);
        Some(match (built(&beside), built(&in_deps)) {
            (Some(a), Some(b)) if b > a => in_deps,
            (None, Some(_)) => in_deps,
            _ => beside,
        })
    }
}
