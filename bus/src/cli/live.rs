//! A run seen from outside, by the live tools (`topic`, `top`, `logs`) and replay: its
//! manifest, its iceoryx2 isolation, and read-only subscribers with a small buffer. A viewer
//! never slows the run: the data topics are created without safe overflow and their
//! publishers discard a sample for a subscriber whose buffer is full
//! ([`crate::transport::ports::publisher`]), so a slow or stopped viewer loses samples, never blocks a
//! writer.

use crate::app::App;
use crate::base::isolation::BusIsolation;
use crate::base::topic::generate::TopicInfo;
use crate::record::SampleReader;
use crate::transport::ports::create_node;
use anyhow::{bail, Context};
use iceoryx2::prelude::*;
use std::path::{Path, PathBuf};

/// Samples a viewer's subscriber holds (it drops the newest beyond).
pub const VIEWER_BUFFER: usize = 8;

/// One topic of a run, from its manifest.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunTopic {
    /// Topic name.
    pub name: String,
    /// Role writing it.
    pub writer: String,
    /// iceoryx2 type name.
    pub type_name: String,
}

/// A run directory and its manifest.
#[derive(Debug, Clone)]
pub struct RunView {
    /// The run directory.
    pub dir: PathBuf,
    /// The manifest as read.
    pub manifest: serde_json::Value,
    /// The run's topics.
    pub topics: Vec<RunTopic>,
    /// The run's iceoryx2 prefix.
    pub prefix: String,
    /// The run's iceoryx2 root path.
    pub root: PathBuf,
}

fn read_manifest(dir: &Path) -> anyhow::Result<serde_json::Value> {
    let path = dir.join("manifest.json");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

impl RunView {
    /// Reads the manifest of the run `dir`.
    pub fn open(dir: &Path) -> anyhow::Result<Self> {
        let dir = dir.to_path_buf();
        let manifest = read_manifest(&dir)?;
        let path = dir.join("manifest.json");
        let field = |v: &serde_json::Value, key: &str| -> anyhow::Result<String> {
            v[key]
                .as_str()
                .map(str::to_string)
                .with_context(|| format!("{}: no string `{key}`", path.display()))
        };
        let topics = manifest["topics"]
            .as_array()
            .with_context(|| format!("{}: no `topics` list", path.display()))?
            .iter()
            .map(|t| {
                Ok(RunTopic {
                    name: field(t, "name")?,
                    writer: field(t, "writer")?,
                    type_name: field(t, "type_name")?,
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let iox = &manifest["iceoryx2"];
        let prefix = field(iox, "prefix").context("key iceoryx2.prefix")?;
        let root = PathBuf::from(field(iox, "root_path").context("key iceoryx2.root_path")?);
        Ok(Self {
            dir,
            manifest,
            topics,
            prefix,
            root,
        })
    }

    /// Whether the run still steps (its manifest, read again, says `running`).
    #[must_use]
    pub fn is_running(&self) -> bool {
        read_manifest(&self.dir).is_ok_and(|m| m["result"] == "running")
    }

    /// The manifest's `result` as it is now.
    #[must_use]
    pub fn result(&self) -> String {
        read_manifest(&self.dir)
            .ok()
            .and_then(|m| m["result"].as_str().map(str::to_string))
            .unwrap_or_else(|| "?".to_string())
    }

    /// The topic named `name`.
    pub fn topic(&self, name: &str) -> anyhow::Result<&RunTopic> {
        self.topics
            .iter()
            .find(|t| t.name == name)
            .with_context(|| {
                format!(
                    "{}: the run has no topic `{name}` (topics: {})",
                    self.dir.join("manifest.json").display(),
                    self.topics
                        .iter()
                        .map(|t| t.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
    }

    /// The run's isolation in `app`'s namespace.
    #[must_use]
    pub fn isolation(&self, app: &App) -> BusIsolation {
        BusIsolation {
            namespace: app.namespace.clone(),
            prefix: self.prefix.clone(),
            root: self.root.clone(),
        }
    }

    /// A node on the run's bus named `viewer-<what>-<pid>`; refused once the run has ended
    /// (a node made after the run's teardown would leave a file in /dev/shm).
    pub fn viewer_node(&self, app: &App, what: &str) -> anyhow::Result<Node<ipc::Service>> {
        if !self.is_running() {
            bail!(
                "{}: the run is not running (result: {}); a finished run's record is in {}",
                self.dir.display(),
                self.result(),
                self.dir.join("record").display()
            );
        }
        let config = self
            .isolation(app)
            .config()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        Ok(create_node::<ipc::Service>(
            &format!("viewer-{what}-{}", std::process::id()),
            &config,
        )?)
    }

    /// A read-only subscriber of `topic` (a buffer of [`VIEWER_BUFFER`]) and its type.
    pub fn reader(
        &self,
        app: &App,
        node: &Node<ipc::Service>,
        topic: &str,
    ) -> anyhow::Result<(Box<dyn SampleReader>, TopicInfo)> {
        let t = self.topic(topic)?;
        let entry = crate::cli::run_dir::topic_entry(app, &self.dir, &t.type_name)
            .with_context(|| format!("topic `{topic}`"))?;
        Ok((entry.reader_ipc(node, topic, VIEWER_BUFFER)?, entry.info))
    }

    /// After a viewer's node is gone: if the run has ended meanwhile, removes what the node
    /// left of the run's files in /dev/shm (the run's own teardown removed the rest).
    pub fn tidy_after_viewer(&self) {
        if !self.is_running() {
            for p in crate::base::isolation::shm_files_with_prefix(&self.prefix) {
                let _ = std::fs::remove_file(p);
            }
        }
    }
}

/// A sample's fields as `name = value unit` lines (arrays as `[a, b, c]`), `fields` only if
/// given (every name checked against the type).
pub fn format_sample(
    info: &TopicInfo,
    bytes: &[u8],
    fields: Option<&[String]>,
) -> anyhow::Result<String> {
    use crate::base::topic::FieldKind;
    use std::fmt::Write as _;
    if let Some(wanted) = fields {
        for w in wanted {
            if !info.fields.iter().any(|f| f.name == w) {
                bail!(
                    "{} has no field `{w}` (fields: {})",
                    info.struct_name,
                    info.fields
                        .iter()
                        .map(|f| f.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
        }
    }
    let mut out = String::new();
    let mut floats = ryu::Buffer::new();
    for f in info.fields.iter().skip(1) {
        if fields.is_some_and(|w| !w.iter().any(|n| n == f.name)) {
            continue;
        }
        let at = |i: usize| f.offset + i * f.kind.scalar_size();
        let f64_at =
            |i: usize| f64::from_ne_bytes(bytes[at(i)..at(i) + 8].try_into().expect("8 bytes"));
        let value = match f.kind {
            FieldKind::F64 => floats.format(f64_at(0)).to_string(),
            FieldKind::F64Array(n) => format!(
                "[{}]",
                (0..n)
                    .map(|i| floats.format(f64_at(i)).to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            FieldKind::U64 => {
                u64::from_ne_bytes(bytes[at(0)..at(0) + 8].try_into().expect("8")).to_string()
            }
            FieldKind::I64 => {
                i64::from_ne_bytes(bytes[at(0)..at(0) + 8].try_into().expect("8")).to_string()
            }
            FieldKind::U32 => {
                u32::from_ne_bytes(bytes[at(0)..at(0) + 4].try_into().expect("4")).to_string()
            }
            FieldKind::Bool => (bytes[at(0)] != 0).to_string(),
            FieldKind::Bytes(n) => String::from_utf8_lossy(&bytes[at(0)..at(0) + n])
                .trim_end_matches('\0')
                .to_string(),
        };
        let _ = writeln!(out, "  {} = {value} [{}]", f.name, f.unit);
    }
    Ok(out)
}
