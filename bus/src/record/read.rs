//! Reading a record back (`record/run.mcap`) with the `mcap` crate: its channels with the
//! layout their `ros2msg` schema gives (channels of another message encoding, which an
//! application may add after the run, are skipped), the run's facts and scenario, every message in file
//! order, and a topic as named columns. The CSV export, the replay and the application's
//! reports read records through this.

use crate::base::topic::FieldKind;
use crate::record::cdr::cdr_offsets;
use crate::record::{RECORD_FILE, RUN_METADATA, SCENARIO_ATTACHMENT};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A record could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not a valid MCAP file.
    #[error("{path} is not a valid MCAP record: {detail}")]
    Mcap {
        /// The file.
        path: PathBuf,
        /// The reader's reason.
        detail: String,
    },
    /// A channel's schema or a message does not fit the record's format.
    #[error("{path}: channel `{topic}`: {detail}")]
    Channel {
        /// The file.
        path: PathBuf,
        /// The channel's topic.
        topic: String,
        /// What is wrong.
        detail: String,
    },
    /// Something the record must hold is not there.
    #[error("{path}: {what}")]
    Missing {
        /// The file.
        path: PathBuf,
        /// What.
        what: String,
    },
}

/// One field of a recorded type, from its schema.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LayoutField {
    /// Field name.
    pub name: String,
    /// Field type.
    pub kind: FieldKind,
    /// Byte offset in the message (behind the CDR header).
    pub offset: usize,
    /// Unit (from the schema's comment).
    pub unit: String,
}

/// The layout of a recorded type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// Fields in order; index 0 is the stamp `step`.
    pub fields: Vec<LayoutField>,
    /// End of the last field (a message holds at least this many bytes behind its header).
    pub end: usize,
}

impl Layout {
    /// Parses a `ros2msg` definition as [`crate::base::topic::generate::ros2msg`] writes it.
    pub fn from_ros2msg(text: &str) -> Result<Self, String> {
        let mut parsed = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let (decl, comment) = line.split_once('#').unwrap_or((line, ""));
            let decl = decl.trim();
            if decl.is_empty() {
                continue;
            }
            let mut words = decl.split_whitespace();
            let (Some(ty), Some(name), None) = (words.next(), words.next(), words.next()) else {
                return Err(format!("line {}: `{decl}` is not `<type> <name>`", n + 1));
            };
            let (base, len) = match ty.split_once('[') {
                Some((b, rest)) => {
                    let n_text = rest.strip_suffix(']').unwrap_or("");
                    let len: usize = n_text.parse().map_err(|_| {
                        format!("line {}: `{ty}` is not a fixed-size array type", n + 1)
                    })?;
                    (b, Some(len))
                }
                None => (ty, None),
            };
            let kind = match (base, len) {
                ("float64", None) => FieldKind::F64,
                ("float64", Some(n)) => FieldKind::F64Array(n),
                ("uint64", None) => FieldKind::U64,
                ("int64", None) => FieldKind::I64,
                ("bool", None) => FieldKind::Bool,
                ("uint32", None) => FieldKind::U32,
                ("uint8", Some(n)) => FieldKind::Bytes(n),
                _ => {
                    return Err(format!(
                        "line {}: type `{ty}` is not one a bus sample has (float64, float64[N], uint64, int64, uint32, bool, uint8[N])",
                        n + 1
                    ))
                }
            };
            let unit = comment
                .trim()
                .strip_prefix('[')
                .and_then(|c| c.split_once(']'))
                .map_or("", |(u, _)| u)
                .to_string();
            parsed.push((name.to_string(), kind, unit));
        }
        if parsed.first().map(|(n, k, _)| (n.as_str(), *k)) != Some(("step", FieldKind::U64)) {
            return Err("the first field is not `uint64 step`".to_string());
        }
        let (offsets, end) = cdr_offsets(parsed.iter().map(|(_, k, _)| *k));
        let fields = parsed
            .into_iter()
            .zip(offsets)
            .map(|((name, kind, unit), offset)| LayoutField {
                name,
                kind,
                offset,
                unit,
            })
            .collect();
        Ok(Self { fields, end })
    }

    /// The stamp of a message payload (behind the header).
    #[must_use]
    pub fn stamp(payload: &[u8]) -> u64 {
        u64::from_le_bytes(payload[..8].try_into().expect("8 bytes"))
    }

    /// Calls `f(field, element, value)` for every scalar of `payload` (stamp included).
    pub fn visit(&self, payload: &[u8], mut f: impl FnMut(&LayoutField, usize, crate::Value)) {
        use crate::Value;
        for field in &self.fields {
            for i in 0..field.kind.len() {
                let at = field.offset + i * field.kind.scalar_size();
                let b = |n: usize| &payload[at..at + n];
                let v = match field.kind {
                    FieldKind::F64 | FieldKind::F64Array(_) => {
                        Value::F64(f64::from_le_bytes(b(8).try_into().expect("8")))
                    }
                    FieldKind::U64 => Value::U64(u64::from_le_bytes(b(8).try_into().expect("8"))),
                    FieldKind::I64 => Value::I64(i64::from_le_bytes(b(8).try_into().expect("8"))),
                    FieldKind::U32 => Value::U32(u32::from_le_bytes(b(4).try_into().expect("4"))),
                    FieldKind::Bool => Value::Bool(payload[at] != 0),
                    FieldKind::Bytes(_) => Value::U8(payload[at]),
                };
                f(field, i, v);
            }
        }
    }

    /// Column names as the CSV export writes them: `step`, `t`, then every field but the
    /// stamp, array element i of field `a` as `a_i` (text fields are not columns).
    #[must_use]
    pub fn column_names(&self) -> Vec<String> {
        let mut names = vec!["step".to_string(), "t".to_string()];
        for f in &self.fields[1..] {
            match f.kind {
                FieldKind::F64Array(n) => names.extend((0..n).map(|i| format!("{}_{i}", f.name))),
                FieldKind::Bytes(_) => {}
                _ => names.push(f.name.clone()),
            }
        }
        names
    }
}

/// One channel of a record.
#[derive(Debug, Clone)]
pub struct RecordChannel {
    /// MCAP channel id.
    pub id: u16,
    /// Topic.
    pub topic: String,
    /// iceoryx2 type name of its samples.
    pub type_name: String,
    /// Role that wrote it.
    pub writer: String,
    /// Schema name (`<namespace>/msg/<Struct>`).
    pub schema_name: String,
    /// Layout of its messages.
    pub layout: Layout,
}

/// A topic read back as named columns of f64 (integers converted), in step order.
#[derive(Debug, Clone)]
pub struct Columns {
    /// Column names ([`Layout::column_names`]).
    pub names: Vec<String>,
    /// One vector per column.
    pub data: Vec<Vec<f64>>,
}

/// A record file, read whole into memory.
pub struct RecordFile {
    path: PathBuf,
    bytes: Vec<u8>,
    channels: Vec<RecordChannel>,
    facts: BTreeMap<String, String>,
    scenario: Option<String>,
}

impl std::fmt::Debug for RecordFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecordFile")
            .field("path", &self.path)
            .field("channels", &self.channels)
            .finish_non_exhaustive()
    }
}

/// The record file of the run in `run_dir` (`<run_dir>/record/run.mcap`).
#[must_use]
pub fn record_path(run_dir: &Path) -> PathBuf {
    run_dir.join("record").join(RECORD_FILE)
}

impl RecordFile {
    /// Reads the record of the run in `run_dir`.
    pub fn open_run(run_dir: &Path) -> Result<Self, ReadError> {
        Self::open(&record_path(run_dir))
    }

    /// Reads a record file: its channels (with their layouts), facts and scenario.
    pub fn open(path: &Path) -> Result<Self, ReadError> {
        let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mcap_error = |e: mcap::McapError| ReadError::Mcap {
            path: path.to_path_buf(),
            detail: e.to_string(),
        };
        let mut schemas: BTreeMap<u16, (String, String, Vec<u8>)> = BTreeMap::new();
        let mut channels = Vec::new();
        let mut facts = BTreeMap::new();
        let mut scenario = None;
        for rec in mcap::read::LinearReader::new(&bytes).map_err(mcap_error)? {
            match rec.map_err(mcap_error)? {
                mcap::records::Record::Schema { header, data } => {
                    schemas.insert(header.id, (header.name, header.encoding, data.into_owned()));
                }
                mcap::records::Record::Channel(c) => {
                    let channel_error = |detail: String| ReadError::Channel {
                        path: path.to_path_buf(),
                        topic: c.topic.clone(),
                        detail,
                    };
                    // A channel of another message encoding (an application's derived
                    // channels, e.g. protobuf scene messages) is not a bus topic: skipped.
                    if c.message_encoding != "cdr" {
                        continue;
                    }
                    let (name, encoding, data) = schemas
                        .get(&c.schema_id)
                        .ok_or_else(|| channel_error(format!("no schema {}", c.schema_id)))?;
                    if encoding != "ros2msg" {
                        return Err(channel_error(format!(
                            "schema encoding `{encoding}` and message encoding `{}`; a record has ros2msg and cdr",
                            c.message_encoding
                        )));
                    }
                    let text = String::from_utf8_lossy(data);
                    let layout = Layout::from_ros2msg(&text)
                        .map_err(|e| channel_error(format!("schema {name}: {e}")))?;
                    let meta = |k: &str| c.metadata.get(k).cloned().unwrap_or_default();
                    channels.push(RecordChannel {
                        id: c.id,
                        topic: c.topic.clone(),
                        type_name: meta("type_name"),
                        writer: meta("writer"),
                        schema_name: name.clone(),
                        layout,
                    });
                }
                // The summary repeats schemas and channels: the data section is enough.
                mcap::records::Record::DataEnd(_) => break,
                mcap::records::Record::Metadata(m) if m.name == RUN_METADATA => {
                    facts = m.metadata;
                }
                mcap::records::Record::Attachment { header, data, .. }
                    if header.name == SCENARIO_ATTACHMENT =>
                {
                    scenario = Some(String::from_utf8_lossy(&data).into_owned());
                }
                _ => {}
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            bytes,
            channels,
            facts,
            scenario,
        })
    }

    /// The file read.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every channel, in id order.
    #[must_use]
    pub fn channels(&self) -> &[RecordChannel] {
        &self.channels
    }

    /// The channel of `topic`.
    pub fn channel(&self, topic: &str) -> Result<&RecordChannel, ReadError> {
        self.channels
            .iter()
            .find(|c| c.topic == topic)
            .ok_or_else(|| ReadError::Missing {
                path: self.path.clone(),
                what: format!(
                    "no channel `{topic}` (the record has {})",
                    self.channels
                        .iter()
                        .map(|c| c.topic.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
    }

    /// The run's facts (the `run` metadata record).
    #[must_use]
    pub fn facts(&self) -> &BTreeMap<String, String> {
        &self.facts
    }

    /// The scenario as run (the `scenario.toml` attachment).
    #[must_use]
    pub fn scenario(&self) -> Option<&str> {
        self.scenario.as_deref()
    }

    /// The step, s (fact `dt_s`).
    pub fn dt_s(&self) -> Result<f64, ReadError> {
        self.facts
            .get("dt_s")
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| ReadError::Missing {
                path: self.path.clone(),
                what: "no `dt_s` in the run metadata".to_string(),
            })
    }

    /// Calls `f(channel, log_time_ns, payload)` for every message in file order (the payload
    /// behind its 4-byte CDR header, checked to hold the channel's layout).
    pub fn messages(&self, mut f: impl FnMut(&RecordChannel, u64, &[u8])) -> Result<(), ReadError> {
        let mcap_error = |e: mcap::McapError| ReadError::Mcap {
            path: self.path.clone(),
            detail: e.to_string(),
        };
        let by_id: BTreeMap<u16, &RecordChannel> =
            self.channels.iter().map(|c| (c.id, c)).collect();
        let options = mcap::read::Options::ValidateChunkCrcs.into();
        for m in mcap::MessageStream::new_with_options(&self.bytes, options).map_err(mcap_error)? {
            let m = m.map_err(mcap_error)?;
            let Some(c) = by_id.get(&m.channel.id) else {
                continue;
            };
            if m.data.len() < 4 + c.layout.end {
                return Err(ReadError::Channel {
                    path: self.path.clone(),
                    topic: c.topic.clone(),
                    detail: format!(
                        "a message of {} bytes, the layout needs {} behind the header",
                        m.data.len(),
                        c.layout.end
                    ),
                });
            }
            f(c, m.log_time, &m.data[4..]);
        }
        Ok(())
    }

    /// The messages of `topic` as columns ([`Layout::column_names`]), t = k dt.
    pub fn columns(&self, topic: &str) -> Result<Columns, ReadError> {
        let mut all = self.columns_of(&[topic])?;
        Ok(all.remove(0))
    }

    /// The messages of each of `topics` as columns, in one pass over the record.
    pub fn columns_of(&self, topics: &[&str]) -> Result<Vec<Columns>, ReadError> {
        let dt_s = self.dt_s()?;
        let channels = topics
            .iter()
            .map(|t| self.channel(t))
            .collect::<Result<Vec<_>, _>>()?;
        let ids: Vec<u16> = channels.iter().map(|c| c.id).collect();
        let mut out: Vec<Columns> = channels
            .iter()
            .map(|c| {
                let names = c.layout.column_names();
                let data = vec![Vec::new(); names.len()];
                Columns { names, data }
            })
            .collect();
        self.messages(|c, _, payload| {
            let Some(i) = ids.iter().position(|id| *id == c.id) else {
                return;
            };
            let data = &mut out[i].data;
            let k = Layout::stamp(payload);
            data[0].push(k as f64);
            data[1].push(k as f64 * dt_s);
            let mut col = 2;
            c.layout.visit(payload, |field, _, v| {
                if field.offset == 0 {
                    return;
                }
                let x = match v {
                    crate::Value::F64(x) => x,
                    crate::Value::U64(x) => x as f64,
                    crate::Value::U32(x) => f64::from(x),
                    crate::Value::I64(x) => x as f64,
                    crate::Value::Bool(x) => f64::from(u8::from(x)),
                    crate::Value::U8(_) => return,
                };
                data[col].push(x);
                col += 1;
            });
        })?;
        Ok(out)
    }
}
