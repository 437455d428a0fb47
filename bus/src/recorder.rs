//! The recorder (a [`Stepper`] beside the steps, see [`crate::record`] for the file): every topic of the run, every step, into one MCAP file
//! (`record/run.mcap`). One channel per topic (schema `ros2msg` from the field table,
//! message encoding `cdr`), each message the sample's bytes behind the CDR header, log and
//! publish time k dt in ns; the scenario and the run's deterministic facts go in as an
//! attachment and a metadata record. Nothing wall-clock goes in: the same scenario gives
//! the same file in-process and multi-process, for every wait strategy.

use crate::fault::FaultKind;
use crate::record::cdr::{check_layout, CDR_HEADER};
use crate::record::mcap::{McapOptions, McapWriter, MESSAGE_OVERHEAD};
use crate::record::{
    log_time_ns, RecordMeta, RecordedTopic, RecorderError, SampleReader, PROFILE, RECORD_FILE,
    RUN_METADATA, SCENARIO_ATTACHMENT,
};
use crate::stepper::Stepper;
use crate::topic::generate::{ros2msg, ros2msg_name};
use iceoryx2::prelude::*;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

struct Channel {
    topic: String,
    id: u16,
    size: usize,
    reader: Box<dyn SampleReader>,
}

/// The recorder stepper: records step k of every topic once every role has done it.
pub struct McapRecorder<S: Service> {
    channels: Vec<Channel>,
    writer: McapWriter<BufWriter<File>>,
    path: PathBuf,
    dt_s: f64,
    _node: Node<S>,
}

/// zstd level of the record's chunks: -1 (the fastest standard level), about twice as fast
/// as level 1 on these records at nearly the same ratio (2.65 against 2.69 on 1 MiB of the
/// default run, `zstd -b1` against `zstd --fast=1 -b`, 128 KiB blocks).
pub const ZSTD_LEVEL: i32 = -1;
/// Uncompressed bytes of a chunk: small enough that compressing one (a fraction of a
/// millisecond) stays within the recorder's allowed lag.
pub const CHUNK_SIZE: usize = 128 * 1024;

impl<S: Service> McapRecorder<S> {
    /// Creates `<dir>/run.mcap` with a channel per topic (subscribers created on `node`).
    pub fn create(
        node: Node<S>,
        topics: Vec<RecordedTopic>,
        dir: &Path,
        dt_s: f64,
        n_steps: u64,
        meta: &RecordMeta,
    ) -> Result<Self, RecorderError> {
        let path = dir.join(RECORD_FILE);
        let file_error = |source| RecorderError::File {
            path: path.clone(),
            source,
        };
        for t in &topics {
            check_layout(&t.info)?;
        }
        let max_message = topics.iter().map(|t| t.info.size + 4).max().unwrap_or(0);
        let per_step: usize = topics
            .iter()
            .map(|t| t.info.size + 4 + MESSAGE_OVERHEAD)
            .sum();
        let opts = McapOptions {
            chunk_size: CHUNK_SIZE,
            zstd_level: ZSTD_LEVEL,
            max_message,
            expected_bytes: per_step as u64 * (n_steps + 1),
        };
        let file = File::create(&path).map_err(file_error)?;
        let library = concat!("lockstep ", env!("CARGO_PKG_VERSION"));
        let mut w = McapWriter::new(
            BufWriter::with_capacity(1 << 16, file),
            PROFILE,
            library,
            opts,
        )
        .map_err(file_error)?;
        // The summary's chunk indexes grow with the run: beyond 64 KiB they wait in a file
        // (unlinked at once: a killed recorder leaves nothing), not in memory.
        let spill = dir.join(format!(".{RECORD_FILE}.chunk-indexes"));
        let spill_file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(&spill)
            .and_then(|f| std::fs::remove_file(&spill).map(|()| f))
            .map_err(|source| RecorderError::File {
                path: spill.clone(),
                source,
            })?;
        w.spill_chunk_indexes_to(spill_file);
        let mut facts: Vec<(&str, &str)> = meta
            .facts
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        facts.sort_unstable();
        w.add_metadata(RUN_METADATA, &facts).map_err(file_error)?;
        w.add_attachment(
            SCENARIO_ATTACHMENT,
            "application/toml",
            meta.scenario.as_bytes(),
        )
        .map_err(file_error)?;
        let mut channels = Vec::new();
        let mut schemas: Vec<(&str, u16)> = Vec::new();
        for t in topics {
            let schema = match schemas.iter().find(|(n, _)| *n == t.info.type_name) {
                Some((_, id)) => *id,
                None => {
                    let id = w
                        .add_schema(
                            &ros2msg_name(&t.info),
                            "ros2msg",
                            ros2msg(&t.info).as_bytes(),
                        )
                        .map_err(file_error)?;
                    schemas.push((t.info.type_name, id));
                    id
                }
            };
            let id = w
                .add_channel(
                    schema,
                    &t.topic,
                    "cdr",
                    &[("type_name", t.info.type_name), ("writer", &t.writer)],
                    t.info.size + 4,
                )
                .map_err(file_error)?;
            channels.push(Channel {
                topic: t.topic,
                id,
                size: t.info.size,
                reader: t.reader,
            });
        }
        Ok(Self {
            channels,
            writer: w,
            path,
            dt_s,
            _node: node,
        })
    }

    /// Records the sample stamped `k` of channel `i`; with `last`, a missing one is fine.
    fn record_one(&mut self, i: usize, k: u64, last: bool) -> Result<(), FaultKind> {
        let c = &mut self.channels[i];
        let t = log_time_ns(k, self.dt_s);
        let buf = self.writer.begin_message(c.id, k as u32, t, t, 4 + c.size);
        buf[..4].copy_from_slice(&CDR_HEADER);
        let fault = match c.reader.take_into(&mut buf[4..]) {
            Ok(Some(s)) if s == k => {
                return self.writer.commit_message().map_err(|e| {
                    FaultKind::Transport(format!("writing {}: {e}", self.path.display()))
                })
            }
            Ok(Some(got)) => FaultKind::WrongStamp {
                topic: c.topic.clone(),
                expected: k,
                got,
            },
            Ok(None) if last => {
                self.writer.discard_message();
                return Ok(());
            }
            Ok(None) => FaultKind::MissingSample {
                topic: c.topic.clone(),
                expected: k,
            },
            Err(e) => FaultKind::Transport(e),
        };
        self.writer.discard_message();
        Err(fault)
    }

    fn finish(&mut self) -> Result<(), FaultKind> {
        self.writer
            .finish()
            .map_err(|e| FaultKind::Transport(format!("writing {}: {e}", self.path.display())))
    }
}

impl<S: Service> Stepper for McapRecorder<S> {
    fn hello(&self) -> String {
        self.channels
            .iter()
            .map(|c| format!("r {} *\n", c.topic))
            .collect()
    }

    fn init(&mut self) -> Result<(), FaultKind> {
        Ok(())
    }

    fn step(&mut self, k: u64) -> Result<(), FaultKind> {
        (0..self.channels.len()).try_for_each(|i| self.record_one(i, k, false))
    }

    fn stop(&mut self, k_end: u64) -> Result<(), FaultKind> {
        (0..self.channels.len()).try_for_each(|i| self.record_one(i, k_end, true))?;
        self.finish()
    }

    fn abort(&mut self) {
        let _ = self.finish();
    }
}

impl<S: Service> Drop for McapRecorder<S> {
    fn drop(&mut self) {
        let _ = self.writer.finish();
    }
}
