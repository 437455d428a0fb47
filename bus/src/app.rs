//! An application on the bus: its namespace, its services and where its source is. The
//! command line ([`crate::cli`]) and the launcher run it.

use crate::names::{Namespace, NamespaceError};
use crate::registry::Registry;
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
    pub(crate) about: String,
}

impl App {
    /// An application named `namespace` with the services of `registry`.
    pub fn new(namespace: &str, registry: Registry) -> Result<Self, NamespaceError> {
        Ok(Self {
            namespace: Namespace::new(namespace)?,
            registry,
            source_dir: None,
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
}
