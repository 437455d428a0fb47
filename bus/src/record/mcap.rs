//! A small MCAP writer (<https://mcap.dev/spec>) for the recorder: zstd chunks, message
//! indexes, a summary (schemas, channels, statistics, chunk, attachment and metadata indexes)
//! with summary offsets, every CRC computed. Nothing wall-clock goes in: the same records in
//! the same order give the same bytes.
//!
//! Hand-written rather than `mcap::Writer` (the `mcap` crate, 0.26, is used to *read* the
//! file back in the tests and the export): that writer allocates on the step path (a message
//! index `Vec` grown per message, a fresh `BTreeMap`, encoder and header `String` per chunk)
//! and starts zstd worker threads by default. This one allocates nothing per message once
//! built: a message is written into a chunk buffer reserved for a whole chunk, its index entry
//! into a per-channel vector reserved for a whole chunk, and a full chunk is compressed by one
//! reused zstd context into a buffer reserved for the worst case (libzstd reuses its workspace
//! across chunks of the same size). The chunk-index part of the summary grows by one record
//! per chunk; it is reserved for the run's expected size, or, given a spill file
//! ([`McapWriter::spill_chunk_indexes_to`]), kept there beyond [`SPILL_AT`] bytes so a long
//! run's memory stays flat (the file's bytes are the same either way).
//!
//! With a [`Journal`] ([`McapWriter::journal_to`]) a kill loses nothing: each committed
//! message goes to the journal too, each written chunk is flushed, and
//! [`McapWriter::resume_on`] continues the file a killed writer left, byte for byte.

use crate::record::journal::Journal;
use std::io::{self, Read, Seek, Write};

/// Chunk-index bytes kept in memory before they go to the spill file, if there is one.
pub const SPILL_AT: usize = 64 * 1024;

/// The MCAP magic, at both ends of the file.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// MCAP record opcodes.
mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const MESSAGE_INDEX: u8 = 0x07;
    pub const CHUNK_INDEX: u8 = 0x08;
    pub const ATTACHMENT: u8 = 0x09;
    pub const ATTACHMENT_INDEX: u8 = 0x0A;
    pub const STATISTICS: u8 = 0x0B;
    pub const METADATA: u8 = 0x0C;
    pub const METADATA_INDEX: u8 = 0x0D;
    pub const SUMMARY_OFFSET: u8 = 0x0E;
    pub const DATA_END: u8 = 0x0F;
}

/// Opcode, length and fixed fields of a message record before its data.
pub const MESSAGE_OVERHEAD: usize = 1 + 8 + 2 + 4 + 8 + 8;

/// How the writer chunks and compresses.
#[derive(Debug, Clone, Copy)]
pub struct McapOptions {
    /// A chunk is closed once its uncompressed records reach this many bytes.
    pub chunk_size: usize,
    /// zstd level of the chunks.
    pub zstd_level: i32,
    /// The largest message payload the writer will be given (reserved once per chunk).
    pub max_message: usize,
    /// Message bytes the file is expected to hold in all (sizes the summary's chunk index).
    pub expected_bytes: u64,
}

impl Default for McapOptions {
    fn default() -> Self {
        Self {
            chunk_size: 128 * 1024,
            zstd_level: -1,
            max_message: 4096,
            expected_bytes: 0,
        }
    }
}

/// Appends MCAP primitives to a byte buffer.
struct Enc<'a>(&'a mut Vec<u8>);

impl Enc<'_> {
    fn u8(&mut self, v: u8) -> &mut Self {
        self.0.push(v);
        self
    }
    fn u16(&mut self, v: u16) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u32(&mut self, v: u32) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u64(&mut self, v: u64) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn str(&mut self, s: &str) -> &mut Self {
        self.u32(s.len() as u32);
        self.0.extend_from_slice(s.as_bytes());
        self
    }
    fn bytes32(&mut self, b: &[u8]) -> &mut Self {
        self.u32(b.len() as u32);
        self.0.extend_from_slice(b);
        self
    }
    fn map(&mut self, entries: &[(&str, &str)]) -> &mut Self {
        let len: usize = entries.iter().map(|(k, v)| 8 + k.len() + v.len()).sum();
        self.u32(len as u32);
        for (k, v) in entries {
            self.str(k).str(v);
        }
        self
    }
}

/// Builds one record (opcode, length, content) in a fresh buffer.
fn record(opcode: u8, content: impl FnOnce(&mut Enc<'_>)) -> Vec<u8> {
    let mut buf = vec![opcode, 0, 0, 0, 0, 0, 0, 0, 0];
    content(&mut Enc(&mut buf));
    let len = (buf.len() - 9) as u64;
    buf[1..9].copy_from_slice(&len.to_le_bytes());
    buf
}

/// A chunk's entry in the summary's chunk index.
struct ChunkEntry {
    start_time: u64,
    end_time: u64,
    chunk_start: u64,
    chunk_length: u64,
    index_length: u64,
    compressed: u64,
    uncompressed: u64,
}

/// Appends the chunk index record of `c` to `ci`; `indexes`: (channel, offset of its message
/// index) in channel order.
fn push_chunk_index(
    ci: &mut Vec<u8>,
    c: &ChunkEntry,
    indexes: impl Iterator<Item = (u16, u64)> + Clone,
) {
    let mut e = Enc(ci);
    let ci_start = e.0.len();
    e.u8(op::CHUNK_INDEX).u64(0);
    e.u64(c.start_time)
        .u64(c.end_time)
        .u64(c.chunk_start)
        .u64(c.chunk_length)
        .u32((indexes.clone().count() * 10) as u32);
    for (id, at) in indexes {
        e.u16(id).u64(at);
    }
    e.u64(c.index_length)
        .str(COMPRESSION)
        .u64(c.compressed)
        .u64(c.uncompressed);
    let ci_len = (e.0.len() - ci_start - 9) as u64;
    ci[ci_start + 1..ci_start + 9].copy_from_slice(&ci_len.to_le_bytes());
}

/// Chunk compression named in the file.
const COMPRESSION: &str = "zstd";

fn le_u64(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
}

fn le_u32(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

/// A chunk read back while resuming, with its message indexes.
struct ReadChunk {
    entry: ChunkEntry,
    /// (channel, offset of its message index, messages, offset in the chunk of the last).
    indexes: Vec<(u16, u64, u64, u64)>,
}

/// A writer that counts its position and keeps a CRC of everything written.
struct Out<W: Write> {
    inner: W,
    pos: u64,
    crc: crc32fast::Hasher,
}

impl<W: Write> Out<W> {
    fn write(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.inner.write_all(bytes)?;
        self.crc.update(bytes);
        self.pos += bytes.len() as u64;
        Ok(())
    }
}

/// One channel's bookkeeping.
struct ChannelBook {
    id: u16,
    /// (log time, offset in the chunk's records) of this chunk's messages.
    index: Vec<(u64, u64)>,
    /// Messages written in all.
    count: u64,
}

/// An MCAP file being written: header, schemas, channels, metadata and attachments first,
/// then messages (in chunks), then [`McapWriter::finish`] writes the summary and footer.
pub struct McapWriter<W: Write> {
    out: Out<W>,
    opts: McapOptions,
    compressor: zstd::bulk::Compressor<'static>,
    chunk: Vec<u8>,
    compressed: Vec<u8>,
    chunk_bounds: Option<(u64, u64)>,
    /// Start in `chunk` of the message being written ([`McapWriter::begin_message`]).
    pending: Option<usize>,
    channels: Vec<ChannelBook>,
    /// Schema and channel records, repeated in the summary.
    summary_schemas: Vec<u8>,
    summary_channels: Vec<u8>,
    summary_chunk_indexes: Vec<u8>,
    /// Where chunk-index bytes beyond [`SPILL_AT`] go, and how many went.
    chunk_index_spill: Option<(std::fs::File, u64)>,
    summary_attachment_indexes: Vec<u8>,
    summary_metadata_indexes: Vec<u8>,
    counts: Counts,
    finished: bool,
    /// The open chunk's durable copy, if any.
    journal: Option<Journal>,
    /// Channel of the message committed last.
    last_channel: Option<u16>,
}

#[derive(Default)]
struct Counts {
    messages: u64,
    schemas: u16,
    attachments: u32,
    metadata: u32,
    chunks: u32,
    bounds: Option<(u64, u64)>,
}

fn widen(bounds: Option<(u64, u64)>, t: u64) -> Option<(u64, u64)> {
    Some(bounds.map_or((t, t), |(a, b)| (a.min(t), b.max(t))))
}

impl<W: Write> McapWriter<W> {
    /// Starts a file on `out`: magic and header (profile `profile`, library `library`).
    pub fn new(out: W, profile: &str, library: &str, opts: McapOptions) -> io::Result<Self> {
        let mut compressor = zstd::bulk::Compressor::new(opts.zstd_level)?;
        // One thread, no worker pool: the recorder's core is the one it is given.
        compressor.set_parameter(zstd::zstd_safe::CParameter::NbWorkers(0))?;
        compressor.include_checksum(false)?;
        compressor.include_contentsize(true)?;
        let chunk_cap = opts.chunk_size + MESSAGE_OVERHEAD + opts.max_message;
        let chunks = opts.expected_bytes / opts.chunk_size.max(1) as u64 + 2;
        let mut w = Self {
            out: Out {
                inner: out,
                pos: 0,
                crc: crc32fast::Hasher::new(),
            },
            opts,
            compressor,
            chunk: Vec::with_capacity(chunk_cap),
            compressed: Vec::with_capacity(zstd::zstd_safe::compress_bound(chunk_cap)),
            chunk_bounds: None,
            pending: None,
            channels: Vec::new(),
            summary_schemas: Vec::new(),
            summary_channels: Vec::new(),
            // A chunk index is about 80 bytes and 10 per channel; reserved generously.
            summary_chunk_indexes: Vec::with_capacity(2 * chunks as usize * 256),
            chunk_index_spill: None,
            summary_attachment_indexes: Vec::new(),
            summary_metadata_indexes: Vec::new(),
            counts: Counts::default(),
            finished: false,
            journal: None,
            last_channel: None,
        };
        w.out.write(MAGIC)?;
        let header = record(op::HEADER, |e| {
            e.str(profile).str(library);
        });
        w.out.write(&header)?;
        Ok(w)
    }

    /// Adds a schema (before any message); returns its id (1, 2, ...).
    pub fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> io::Result<u16> {
        self.counts.schemas += 1;
        let id = self.counts.schemas;
        let rec = record(op::SCHEMA, |e| {
            e.u16(id).str(name).str(encoding).bytes32(data);
        });
        self.out.write(&rec)?;
        self.summary_schemas.extend_from_slice(&rec);
        Ok(id)
    }

    /// Adds a channel (before any message); returns its id (0, 1, ...). `metadata` is
    /// written in the order given; `message_size` (payload bytes) sizes its chunk index.
    pub fn add_channel(
        &mut self,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
        metadata: &[(&str, &str)],
        message_size: usize,
    ) -> io::Result<u16> {
        let id = self.channels.len() as u16;
        let rec = record(op::CHANNEL, |e| {
            e.u16(id)
                .u16(schema_id)
                .str(topic)
                .str(message_encoding)
                .map(metadata);
        });
        self.out.write(&rec)?;
        self.summary_channels.extend_from_slice(&rec);
        let per_chunk = self.opts.chunk_size / (MESSAGE_OVERHEAD + message_size).max(1) + 2;
        self.channels.push(ChannelBook {
            id,
            index: Vec::with_capacity(per_chunk),
            count: 0,
        });
        Ok(id)
    }

    /// Adds a metadata record `name` (before any message).
    pub fn add_metadata(&mut self, name: &str, entries: &[(&str, &str)]) -> io::Result<()> {
        let offset = self.out.pos;
        let rec = record(op::METADATA, |e| {
            e.str(name).map(entries);
        });
        self.out.write(&rec)?;
        self.counts.metadata += 1;
        Enc(&mut self.summary_metadata_indexes)
            .u8(op::METADATA_INDEX)
            .u64((8 + 8 + 4 + name.len()) as u64)
            .u64(offset)
            .u64(rec.len() as u64)
            .str(name);
        Ok(())
    }

    /// Adds an attachment (before any message), with times 0: nothing wall-clock goes in.
    pub fn add_attachment(&mut self, name: &str, media_type: &str, data: &[u8]) -> io::Result<()> {
        let offset = self.out.pos;
        let mut rec = record(op::ATTACHMENT, |e| {
            e.u64(0)
                .u64(0)
                .str(name)
                .str(media_type)
                .u64(data.len() as u64);
            e.0.extend_from_slice(data);
        });
        // The CRC covers every field before it (log time .. data).
        let crc = crc32fast::hash(&rec[9..]);
        rec.extend_from_slice(&crc.to_le_bytes());
        let len = (rec.len() - 9) as u64;
        rec[1..9].copy_from_slice(&len.to_le_bytes());
        self.out.write(&rec)?;
        self.counts.attachments += 1;
        let content = 8 + 8 + 8 + 8 + 8 + 4 + name.len() + 4 + media_type.len();
        Enc(&mut self.summary_attachment_indexes)
            .u8(op::ATTACHMENT_INDEX)
            .u64(content as u64)
            .u64(offset)
            .u64(rec.len() as u64)
            .u64(0)
            .u64(0)
            .u64(data.len() as u64)
            .str(name)
            .str(media_type);
        Ok(())
    }

    /// Starts a message of `len` payload bytes on `channel` and returns the payload to fill
    /// (zeroed). Follow with [`McapWriter::commit_message`] or [`McapWriter::discard_message`].
    pub fn begin_message(
        &mut self,
        channel: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        len: usize,
    ) -> &mut [u8] {
        debug_assert!(self.pending.is_none(), "a message is already begun");
        let start = self.chunk.len();
        self.pending = Some(start);
        let mut e = Enc(&mut self.chunk);
        e.u8(op::MESSAGE)
            .u64((2 + 4 + 8 + 8 + len) as u64)
            .u16(channel)
            .u32(sequence)
            .u64(log_time)
            .u64(publish_time);
        let data = self.chunk.len();
        self.chunk.resize(data + len, 0);
        &mut self.chunk[data..]
    }

    /// Drops the message begun last (its sample was not there).
    pub fn discard_message(&mut self) {
        if let Some(start) = self.pending.take() {
            self.chunk.truncate(start);
        }
    }

    /// Keeps the message begun last; a full chunk is compressed and written.
    pub fn commit_message(&mut self) -> io::Result<()> {
        let Some(start) = self.pending.take() else {
            return Ok(());
        };
        let rec = &self.chunk[start..];
        let channel = u16::from_le_bytes([rec[9], rec[10]]);
        let log_time = u64::from_le_bytes(rec[15..23].try_into().expect("8 bytes"));
        let book = &mut self.channels[usize::from(channel)];
        book.index.push((log_time, start as u64));
        book.count += 1;
        self.counts.messages += 1;
        self.counts.bounds = widen(self.counts.bounds, log_time);
        self.chunk_bounds = widen(self.chunk_bounds, log_time);
        self.last_channel = Some(channel);
        if let Some(j) = &self.journal {
            j.append(start, &self.chunk[start..]);
        }
        if self.chunk.len() >= self.opts.chunk_size {
            self.write_chunk()?;
        }
        Ok(())
    }

    /// Compresses and writes the open chunk and its message indexes (nothing if empty).
    fn write_chunk(&mut self) -> io::Result<()> {
        let Some((start_time, end_time)) = self.chunk_bounds.take() else {
            return Ok(());
        };
        self.compressed.clear();
        self.compressor
            .compress_to_buffer(&self.chunk, &mut self.compressed)?;
        let chunk_start = self.out.pos;
        let compression = COMPRESSION;
        let content_len = 8 + 8 + 8 + 4 + 4 + compression.len() + 8 + self.compressed.len();
        let mut head = [0u8; 9 + 8 + 8 + 8 + 4 + 4 + 4 + 8];
        {
            let mut at = 0;
            let mut put = |b: &[u8]| {
                head[at..at + b.len()].copy_from_slice(b);
                at += b.len();
            };
            put(&[op::CHUNK]);
            put(&(content_len as u64).to_le_bytes());
            put(&start_time.to_le_bytes());
            put(&end_time.to_le_bytes());
            put(&(self.chunk.len() as u64).to_le_bytes());
            put(&crc32fast::hash(&self.chunk).to_le_bytes());
            put(&(compression.len() as u32).to_le_bytes());
            put(compression.as_bytes());
            put(&(self.compressed.len() as u64).to_le_bytes());
        }
        self.out.write(&head)?;
        self.out.write(&self.compressed)?;
        let chunk_length = self.out.pos - chunk_start;
        // Message indexes, one per channel with messages in the chunk, in channel order.
        let index_start = self.out.pos;
        let with_messages = self.channels.iter().filter(|c| !c.index.is_empty());
        let index_length: u64 = with_messages
            .clone()
            .map(|c| (9 + 2 + 4 + 16 * c.index.len()) as u64)
            .sum();
        let entries = with_messages.scan(index_start, |pos, c| {
            let at = *pos;
            *pos += (9 + 2 + 4 + 16 * c.index.len()) as u64;
            Some((c.id, at))
        });
        let entry = ChunkEntry {
            start_time,
            end_time,
            chunk_start,
            chunk_length,
            index_length,
            compressed: self.compressed.len() as u64,
            uncompressed: self.chunk.len() as u64,
        };
        push_chunk_index(&mut self.summary_chunk_indexes, &entry, entries);
        let pos = index_start + index_length;
        for c in self.channels.iter_mut().filter(|c| !c.index.is_empty()) {
            let n = c.index.len();
            let mut head = [0u8; 9 + 2 + 4];
            head[0] = op::MESSAGE_INDEX;
            head[1..9].copy_from_slice(&((2 + 4 + 16 * n) as u64).to_le_bytes());
            head[9..11].copy_from_slice(&c.id.to_le_bytes());
            head[11..15].copy_from_slice(&((16 * n) as u32).to_le_bytes());
            self.out.write(&head)?;
            for (t, off) in c.index.drain(..) {
                let mut entry = [0u8; 16];
                entry[..8].copy_from_slice(&t.to_le_bytes());
                entry[8..].copy_from_slice(&off.to_le_bytes());
                self.out.write(&entry)?;
            }
        }
        debug_assert_eq!(self.out.pos, pos);
        self.counts.chunks += 1;
        self.chunk.clear();
        if let Some(j) = &self.journal {
            // The chunk is in the file before the journal lets it go.
            self.out.inner.flush()?;
            j.rollover(self.out.pos);
        }
        self.spill_chunk_indexes()
    }

    /// From now on, keeps the summary's chunk indexes beyond [`SPILL_AT`] bytes in `file`
    /// (read and write, empty; best unlinked already, so a kill leaves nothing) instead of
    /// in memory: the memory a run takes no longer grows with its length.
    pub fn spill_chunk_indexes_to(&mut self, file: std::fs::File) {
        self.summary_chunk_indexes.shrink_to(2 * SPILL_AT);
        self.chunk_index_spill = Some((file, 0));
    }

    /// Moves the chunk indexes in memory to the spill file once they exceed [`SPILL_AT`].
    fn spill_chunk_indexes(&mut self) -> io::Result<()> {
        if let Some((file, spilled)) = &mut self.chunk_index_spill {
            if self.summary_chunk_indexes.len() > SPILL_AT {
                file.write_all(&self.summary_chunk_indexes)?;
                *spilled += self.summary_chunk_indexes.len() as u64;
                self.summary_chunk_indexes.clear();
            }
        }
        Ok(())
    }

    /// Writes the open chunk, the data end, the summary, the summary offsets, the footer and
    /// the closing magic, then flushes. Later calls do nothing.
    pub fn finish(&mut self) -> io::Result<()> {
        if self.finished {
            return Ok(());
        }
        // The journal keeps the state before the summary: a writer killed while finishing is
        // resumed from there.
        self.journal = None;
        self.discard_message();
        self.write_chunk()?;
        self.finished = true;
        let data_crc = self.out.crc.clone().finalize();
        let mut data_end = [0u8; 13];
        data_end[0] = op::DATA_END;
        data_end[1..9].copy_from_slice(&4u64.to_le_bytes());
        data_end[9..].copy_from_slice(&data_crc.to_le_bytes());
        self.out.write(&data_end)?;
        // The summary is CRC'd on its own.
        self.out.crc = crc32fast::Hasher::new();
        let summary_start = self.out.pos;
        let mut offsets: Vec<(u8, u64, u64)> = Vec::new();
        let stats = {
            let (t0, t1) = self.counts.bounds.unwrap_or((0, 0));
            record(op::STATISTICS, |e| {
                e.u64(self.counts.messages)
                    .u16(self.counts.schemas)
                    .u32(self.channels.len() as u32)
                    .u32(self.counts.attachments)
                    .u32(self.counts.metadata)
                    .u32(self.counts.chunks)
                    .u64(t0)
                    .u64(t1)
                    .u32((self.channels.iter().filter(|c| c.count > 0).count() * 10) as u32);
                for c in self.channels.iter().filter(|c| c.count > 0) {
                    e.u16(c.id).u64(c.count);
                }
            })
        };
        let groups: [(u8, &[u8]); 6] = [
            (op::SCHEMA, &self.summary_schemas),
            (op::CHANNEL, &self.summary_channels),
            (op::STATISTICS, &stats),
            (op::CHUNK_INDEX, &self.summary_chunk_indexes),
            (op::ATTACHMENT_INDEX, &self.summary_attachment_indexes),
            (op::METADATA_INDEX, &self.summary_metadata_indexes),
        ];
        for (opcode, bytes) in groups {
            // Spilled chunk indexes come before those still in memory.
            let spilled = match (&mut self.chunk_index_spill, opcode) {
                (Some((file, n)), op::CHUNK_INDEX) => Some((file, *n)),
                _ => None,
            };
            let spilled_len = spilled.as_ref().map_or(0, |(_, n)| *n);
            if !bytes.is_empty() || spilled_len > 0 {
                offsets.push((opcode, self.out.pos, spilled_len + bytes.len() as u64));
                if let Some((file, n)) = spilled {
                    file.rewind()?;
                    let mut block = vec![0u8; SPILL_AT];
                    let mut left = n;
                    while left > 0 {
                        let take = left.min(SPILL_AT as u64) as usize;
                        file.read_exact(&mut block[..take])?;
                        self.out.write(&block[..take])?;
                        left -= take as u64;
                    }
                }
                self.out.write(bytes)?;
            }
        }
        let summary_offset_start = self.out.pos;
        for (opcode, start, len) in offsets {
            let rec = record(op::SUMMARY_OFFSET, |e| {
                e.u8(opcode).u64(start).u64(len);
            });
            self.out.write(&rec)?;
        }
        let mut footer = [0u8; 9 + 8 + 8];
        footer[0] = op::FOOTER;
        footer[1..9].copy_from_slice(&20u64.to_le_bytes());
        footer[9..17].copy_from_slice(&summary_start.to_le_bytes());
        footer[17..25].copy_from_slice(&summary_offset_start.to_le_bytes());
        self.out.write(&footer)?;
        let summary_crc = self.out.crc.clone().finalize();
        self.out.write(&summary_crc.to_le_bytes())?;
        self.out.write(MAGIC)?;
        self.out.inner.flush()
    }

    /// The same writer on another sink (the bytes written so far are not copied).
    fn with_inner<V: Write>(self, inner: V) -> McapWriter<V> {
        McapWriter {
            out: Out {
                inner,
                pos: self.out.pos,
                crc: self.out.crc,
            },
            opts: self.opts,
            compressor: self.compressor,
            chunk: self.chunk,
            compressed: self.compressed,
            chunk_bounds: self.chunk_bounds,
            pending: self.pending,
            channels: self.channels,
            summary_schemas: self.summary_schemas,
            summary_channels: self.summary_channels,
            summary_chunk_indexes: self.summary_chunk_indexes,
            chunk_index_spill: self.chunk_index_spill,
            summary_attachment_indexes: self.summary_attachment_indexes,
            summary_metadata_indexes: self.summary_metadata_indexes,
            counts: self.counts,
            finished: self.finished,
            journal: self.journal,
            last_channel: self.last_channel,
        }
    }

    /// Keeps the open chunk in `journal` from now on (the file is flushed first).
    pub fn journal_to(&mut self, journal: Journal) -> io::Result<()> {
        self.out.inner.flush()?;
        journal.rollover(self.out.pos);
        self.journal = Some(journal);
        Ok(())
    }

    /// Messages committed in all, and the channel of the last one.
    #[must_use]
    pub fn committed(&self) -> (u64, Option<u16>) {
        (self.counts.messages, self.last_channel)
    }

    /// Reads back the chunks and message indexes of `data` (the file from byte `base`, after
    /// its head) into the summary's bookkeeping.
    fn read_chunks(&mut self, data: &[u8], base: u64) -> Result<(), String> {
        let mut chunks: Vec<ReadChunk> = Vec::new();
        let mut p = 0usize;
        let cut = |at: usize| format!("a record cut short at byte {}", base + at as u64);
        while p < data.len() {
            let opcode = data[p];
            let len = le_u64(data, p + 1).ok_or_else(|| cut(p))? as usize;
            let end = (p + 9).checked_add(len).ok_or_else(|| cut(p))?;
            let c = data.get(p + 9..end).ok_or_else(|| cut(p))?;
            let at = base + p as u64;
            match opcode {
                op::CHUNK => {
                    let n = le_u32(c, 28).ok_or_else(|| cut(p))? as usize;
                    let get = |i| le_u64(c, i).ok_or_else(|| cut(p));
                    chunks.push(ReadChunk {
                        entry: ChunkEntry {
                            start_time: get(0)?,
                            end_time: get(8)?,
                            chunk_start: at,
                            chunk_length: end as u64 - p as u64,
                            index_length: 0,
                            compressed: get(32 + n)?,
                            uncompressed: get(16)?,
                        },
                        indexes: Vec::new(),
                    });
                }
                op::MESSAGE_INDEX => {
                    let chunk = chunks
                        .last_mut()
                        .ok_or_else(|| format!("a message index before any chunk at byte {at}"))?;
                    let id = c
                        .get(..2)
                        .map(|b| u16::from_le_bytes([b[0], b[1]]))
                        .ok_or_else(|| cut(p))?;
                    if usize::from(id) >= self.channels.len() {
                        return Err(format!("channel {id} at byte {at} is not this run's"));
                    }
                    let n = u64::from(le_u32(c, 2).ok_or_else(|| cut(p))? / 16);
                    let last = (0..n as usize)
                        .filter_map(|i| le_u64(c, 6 + 16 * i + 8))
                        .max()
                        .unwrap_or(0);
                    chunk.indexes.push((id, at, n, last));
                    chunk.entry.index_length += end as u64 - p as u64;
                }
                other => {
                    return Err(format!(
                        "record 0x{other:02x} at byte {at} among the chunks"
                    ))
                }
            }
            p = end;
        }
        for chunk in &chunks {
            let entries = chunk.indexes.iter().map(|&(id, at, _, _)| (id, at));
            push_chunk_index(&mut self.summary_chunk_indexes, &chunk.entry, entries);
            for &(id, _, n, _) in &chunk.indexes {
                self.channels[usize::from(id)].count += n;
                self.counts.messages += n;
            }
            self.counts.chunks += 1;
            self.counts.bounds = widen(self.counts.bounds, chunk.entry.start_time);
            self.counts.bounds = widen(self.counts.bounds, chunk.entry.end_time);
        }
        self.last_channel = chunks
            .last()
            .and_then(|c| c.indexes.iter().max_by_key(|i| i.3).map(|i| i.0));
        Ok(())
    }

    /// Bytes written so far (the open chunk not included).
    #[must_use]
    pub fn position(&self) -> u64 {
        self.out.pos
    }

    /// The underlying writer.
    pub fn get_mut(&mut self) -> &mut W {
        &mut self.out.inner
    }
}

impl McapWriter<Vec<u8>> {
    /// Moves the file begun in memory (its head: header, schemas, channels, metadata,
    /// attachments) onto `sink`, writing it there.
    pub fn start_on<V: Write>(self, mut sink: V) -> io::Result<McapWriter<V>> {
        sink.write_all(&self.out.inner)?;
        Ok(self.with_inner(sink))
    }

    /// Continues on `sink` the file a killed writer left: `prefix` is its first
    /// `journal`-named bytes (they must begin with the head begun here; `sink` is at their
    /// end, the rest cut off), then the journal's open chunk is committed again. The file
    /// then grows exactly as the killed writer's would have.
    pub fn resume_on<V: Write>(
        self,
        sink: V,
        prefix: &[u8],
        journal: Journal,
    ) -> Result<McapWriter<V>, String> {
        let head = self.out.inner.len();
        if prefix.get(..head) != Some(&self.out.inner[..]) {
            return Err(format!(
                "its first {head} bytes (header, schemas, channels, metadata, scenario) differ from this run's"
            ));
        }
        let mut w = self.with_inner(sink);
        w.read_chunks(&prefix[head..], head as u64)?;
        w.out.pos = prefix.len() as u64;
        w.out.crc = crc32fast::Hasher::new();
        w.out.crc.update(prefix);
        let open = journal.state().1.to_vec();
        w.journal = Some(journal);
        let mut p = 0;
        while p < open.len() {
            let len = le_u64(&open, p + 1)
                .filter(|_| open[p] == op::MESSAGE)
                .ok_or_else(|| format!("the journal's open chunk is cut at byte {p}"))?
                as usize;
            let rec = open
                .get(p..p + 9 + len)
                .ok_or_else(|| format!("the journal's open chunk is cut at byte {p}"))?;
            w.pending = Some(w.chunk.len());
            w.chunk.extend_from_slice(rec);
            w.commit_message().map_err(|e| e.to_string())?;
            p += rec.len();
        }
        Ok(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Written by this writer, read by the `mcap` crate: every message back in order, chunk
    /// CRCs valid, the summary's statistics, chunk indexes, metadata and attachment right.
    #[test]
    fn the_mcap_crate_reads_back_every_record_and_the_summary() {
        let opts = McapOptions {
            chunk_size: 4096,
            zstd_level: 1,
            max_message: 64,
            expected_bytes: 0,
        };
        let mut w = McapWriter::new(Vec::new(), "ros2", "test", opts).unwrap();
        w.add_metadata("run", &[("dt_s", "0.01"), ("n", "3")])
            .unwrap();
        w.add_attachment("scenario.toml", "application/toml", b"[run]\n")
            .unwrap();
        let s = w
            .add_schema("t/msg/A", "ros2msg", b"uint64 step\n")
            .unwrap();
        let a = w.add_channel(s, "a", "cdr", &[("k", "v")], 12).unwrap();
        let b = w.add_channel(s, "b", "cdr", &[], 12).unwrap();
        for k in 0..2000u64 {
            for ch in [a, b] {
                let buf = w.begin_message(ch, k as u32, k * 10, k * 10, 12);
                buf[4..].copy_from_slice(&k.to_le_bytes());
                w.commit_message().unwrap();
            }
            // A begun and discarded message leaves nothing.
            let _ = w.begin_message(a, 0, 0, 0, 12);
            w.discard_message();
        }
        w.finish().unwrap();
        let bytes = w.get_mut().clone();
        let options = mcap::read::Options::ValidateChunkCrcs.into();
        let msgs: Vec<_> = mcap::MessageStream::new_with_options(&bytes, options)
            .unwrap()
            .map(Result::unwrap)
            .collect();
        assert_eq!(msgs.len(), 4000);
        for (i, m) in msgs.iter().enumerate() {
            let k = (i / 2) as u64;
            assert_eq!(m.channel.topic, if i % 2 == 0 { "a" } else { "b" });
            assert_eq!((m.log_time, m.sequence), (k * 10, k as u32));
            assert_eq!(m.data[4..], k.to_le_bytes());
        }
        assert_eq!(msgs[0].channel.metadata["k"], "v");
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let stats = summary.stats.as_ref().unwrap();
        assert_eq!(stats.message_count, 4000);
        assert_eq!(
            (stats.message_start_time, stats.message_end_time),
            (0, 19_990)
        );
        assert_eq!(stats.channel_message_counts[&a], 2000);
        assert_eq!(stats.chunk_count as usize, summary.chunk_indexes.len());
        assert!(summary.chunk_indexes.len() > 10);
        // Every chunk's message indexes list its messages.
        let idx = summary
            .read_message_indexes(&bytes, &summary.chunk_indexes[3])
            .unwrap();
        assert_eq!(idx.len(), 2);
        let meta = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
        assert_eq!(meta.metadata["n"], "3");
        let att = mcap::read::attachment(&bytes, &summary.attachment_indexes[0]).unwrap();
        assert_eq!(&att.data[..], b"[run]\n");
    }

    /// The file, and the most chunk-index bytes held in memory while writing it.
    fn written(spill: Option<std::fs::File>) -> (Vec<u8>, usize) {
        let opts = McapOptions {
            chunk_size: 512,
            zstd_level: 1,
            max_message: 64,
            expected_bytes: 0,
        };
        let mut w = McapWriter::new(Vec::new(), "ros2", "test", opts).unwrap();
        if let Some(f) = spill {
            w.spill_chunk_indexes_to(f);
        }
        let s = w
            .add_schema("t/msg/A", "ros2msg", b"uint64 step\n")
            .unwrap();
        let a = w.add_channel(s, "a", "cdr", &[], 12).unwrap();
        let mut held = 0;
        for k in 0..40_000u64 {
            let buf = w.begin_message(a, k as u32, k, k, 12);
            buf[4..].copy_from_slice(&k.to_le_bytes());
            w.commit_message().unwrap();
            held = held.max(w.summary_chunk_indexes.len());
        }
        w.finish().unwrap();
        (w.get_mut().clone(), held)
    }

    /// Chunk indexes kept in a spill file give the same bytes as those kept in memory, and
    /// memory holds at most [`SPILL_AT`] bytes of them (plus one record) however many chunks.
    #[test]
    fn spilled_chunk_indexes_give_the_same_file() {
        let path = std::env::temp_dir().join(format!("mcap-spill-{}", std::process::id()));
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&path)
            .unwrap();
        std::fs::remove_file(&path).unwrap();
        let (in_memory, held_all) = written(None);
        let (spilled, held) = written(Some(file));
        let summary = mcap::Summary::read(&in_memory).unwrap().unwrap();
        // Enough chunks that their indexes went to the file several times over.
        assert!(held_all > 4 * SPILL_AT, "{held_all} bytes of chunk indexes");
        assert!(
            held <= SPILL_AT + 256,
            "{held} bytes held with a spill file"
        );
        assert_eq!(
            summary.chunk_indexes.len(),
            summary.stats.unwrap().chunk_count as usize
        );
        assert!(spilled == in_memory, "the spilled file differs");
        let msgs = mcap::MessageStream::new(&spilled).unwrap().count();
        assert_eq!(msgs, 40_000);
    }

    fn head(opts: McapOptions) -> (McapWriter<Vec<u8>>, [u16; 2]) {
        let mut w = McapWriter::new(Vec::new(), "ros2", "test", opts).unwrap();
        w.add_metadata("run", &[("n", "3")]).unwrap();
        let s = w
            .add_schema("t/msg/A", "ros2msg", b"uint64 step\n")
            .unwrap();
        let a = w.add_channel(s, "a", "cdr", &[], 12).unwrap();
        let b = w.add_channel(s, "b", "cdr", &[], 12).unwrap();
        (w, [a, b])
    }

    fn put<W: Write>(w: &mut McapWriter<W>, ch: u16, k: u64) {
        let buf = w.begin_message(ch, k as u32, k * 10, k * 10, 12);
        buf[4..].copy_from_slice(&k.to_le_bytes());
        w.commit_message().unwrap();
    }

    /// A writer killed after any message (its buffered bytes lost, nothing flushed but what
    /// a written chunk flushed) is continued from the file and its journal: the file ends
    /// byte-identical to the undisturbed one's.
    #[test]
    fn a_killed_writer_is_continued_from_its_journal_byte_for_byte() {
        let opts = McapOptions {
            chunk_size: 1024,
            zstd_level: 1,
            max_message: 64,
            expected_bytes: 0,
        };
        // A message is 39 bytes: a chunk closes after every 27th.
        let n = 400u64;
        let (w, [a, b]) = head(opts);
        let mut w = w.start_on(Vec::new()).unwrap();
        for k in 0..n {
            put(&mut w, a, k);
            put(&mut w, b, k);
        }
        w.finish().unwrap();
        let want = w.get_mut().clone();
        let dir = std::env::temp_dir().join(format!("lsmcapresume{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (file, journal) = (dir.join("r.mcap"), dir.join("r.journal"));
        let capacity = opts.chunk_size + MESSAGE_OVERHEAD + opts.max_message;
        for kill_after in [0, 1, 26, 27, 28, 53, 54, 55, 250, 2 * n - 1] {
            let _ = std::fs::remove_file(&journal);
            let (w, _) = head(opts);
            let sink = std::io::BufWriter::new(std::fs::File::create(&file).unwrap());
            let mut w = w.start_on(sink).unwrap();
            w.journal_to(Journal::create(&journal, capacity).unwrap())
                .unwrap();
            for m in 0..kill_after {
                put(&mut w, [a, b][(m % 2) as usize], m / 2);
            }
            // The kill: the buffered bytes go with the process.
            std::mem::forget(w);
            let j = Journal::open(&journal, capacity).unwrap();
            let len = j.state().0 as usize;
            let mut bytes = std::fs::read(&file).unwrap();
            assert!(bytes.len() >= len);
            bytes.truncate(len);
            let mut f = std::fs::OpenOptions::new().write(true).open(&file).unwrap();
            f.set_len(len as u64).unwrap();
            std::io::Seek::seek(&mut f, std::io::SeekFrom::End(0)).unwrap();
            let (w, _) = head(opts);
            let mut w = w.resume_on(std::io::BufWriter::new(f), &bytes, j).unwrap();
            let (done, last) = w.committed();
            assert_eq!(done, kill_after, "every committed message is kept");
            assert_eq!(
                last,
                kill_after.checked_sub(1).map(|m| [a, b][(m % 2) as usize])
            );
            for m in kill_after..2 * n {
                put(&mut w, [a, b][(m % 2) as usize], m / 2);
            }
            w.finish().unwrap();
            drop(w);
            assert!(
                std::fs::read(&file).unwrap() == want,
                "killed after {kill_after} messages: the continued file differs"
            );
        }
        // Another head (another scenario) is refused.
        let j = Journal::open(&journal, capacity).unwrap();
        let mut w = McapWriter::new(Vec::new(), "ros2", "other", opts).unwrap();
        w.add_metadata("run", &[("n", "4")]).unwrap();
        let err = w.resume_on(Vec::new(), &want, j).err().unwrap();
        assert!(err.contains("differ from this run's"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
