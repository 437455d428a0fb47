//! `export csv`: a record's topics as `record/<topic>.csv`, columns `step,t,<fields...>`,
//! floats in the shortest text that parses back to the same bits (`ryu`), integers with
//! `itoa`: the same bytes the recorder wrote directly before it wrote MCAP (the golden
//! record tests pin them).

use crate::record::read::{Layout, ReadError, RecordChannel, RecordFile};
use std::collections::BTreeMap;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The CSV export could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The record could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// A CSV file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The CSV file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

/// The CSV file name of a topic (`/` written `_`).
#[must_use]
pub fn csv_file_name(topic: &str) -> String {
    format!("{}.csv", topic.replace('/', "_"))
}

/// Writes one CSV row of a message payload (allocation-free).
pub fn write_row_raw(
    out: &mut impl Write,
    layout: &Layout,
    payload: &[u8],
    dt_s: f64,
) -> std::io::Result<()> {
    super::csv::write_row_of(out, Layout::stamp(payload), dt_s, |emit| {
        layout.visit(payload, |field, _, value| emit(field.offset == 0, value));
    })
}

/// Writes `<dir>/<topic>.csv` for every channel of `record` (a header only for a channel
/// without messages); returns the files written. The channels are split over two threads
/// (each reads the record and formats its own topics): the export runs after the steps, and
/// on two cores it takes about half the wall time.
pub fn export_csv(record: &RecordFile, dir: &Path) -> Result<Vec<PathBuf>, ExportError> {
    let dt_s = record.dt_s()?;
    std::fs::create_dir_all(dir).map_err(|source| ExportError::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    // Two groups of channels of about equal bytes per step.
    let mut channels: Vec<&RecordChannel> = record.channels().iter().collect();
    channels.sort_by_key(|c| std::cmp::Reverse(c.layout.end));
    let mut groups: [(usize, Vec<&RecordChannel>); 2] = [(0, Vec::new()), (0, Vec::new())];
    for c in channels {
        let g = usize::from(groups[1].0 < groups[0].0);
        groups[g].0 += c.layout.end;
        groups[g].1.push(c);
    }
    let results: Vec<Result<Vec<PathBuf>, ExportError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = groups
            .iter()
            .filter(|(_, g)| !g.is_empty())
            .map(|(_, g)| scope.spawn(move || export_channels(record, g, dir, dt_s)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("export thread"))
            .collect()
    });
    let mut written = Vec::new();
    for r in results {
        written.extend(r?);
    }
    written.sort();
    Ok(written)
}

/// Writes the CSV files of `channels`.
fn export_channels(
    record: &RecordFile,
    channels: &[&RecordChannel],
    dir: &Path,
    dt_s: f64,
) -> Result<Vec<PathBuf>, ExportError> {
    let mut files: BTreeMap<u16, (PathBuf, BufWriter<std::fs::File>)> = BTreeMap::new();
    for c in channels {
        let path = dir.join(csv_file_name(&c.topic));
        let write_error = |source| ExportError::Write {
            path: path.clone(),
            source,
        };
        let file = std::fs::File::create(&path).map_err(write_error)?;
        let mut out = BufWriter::with_capacity(1 << 16, file);
        writeln!(out, "{}", c.layout.column_names().join(",")).map_err(write_error)?;
        files.insert(c.id, (path, out));
    }
    let mut failed: Option<ExportError> = None;
    record.messages(|c: &RecordChannel, _, payload| {
        if failed.is_some() {
            return;
        }
        if let Some((path, out)) = files.get_mut(&c.id) {
            if let Err(source) = write_row_raw(out, &c.layout, payload, dt_s) {
                failed = Some(ExportError::Write {
                    path: path.clone(),
                    source,
                });
            }
        }
    })?;
    if let Some(e) = failed {
        return Err(e);
    }
    let mut written = Vec::new();
    for (_, (path, mut out)) in files {
        out.flush().map_err(|source| ExportError::Write {
            path: path.clone(),
            source,
        })?;
        written.push(path);
    }
    Ok(written)
}

/// Exports the record of the run in `run_dir` to `<run_dir>/record/*.csv`.
pub fn export_run_csv(run_dir: &Path) -> Result<Vec<PathBuf>, ExportError> {
    let record = RecordFile::open_run(run_dir)?;
    export_csv(&record, &run_dir.join("record"))
}
