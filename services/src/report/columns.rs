//! A recorded topic read back as named columns of f64 (from the run's MCAP record).

use anyhow::{bail, Result};
use lockstep::record::{RecordFile, RECORD_FILE};
use std::collections::HashMap;
use std::path::Path;

fn open(record_dir: &Path) -> Result<RecordFile> {
    Ok(RecordFile::open(&record_dir.join(RECORD_FILE))?)
}

impl From<lockstep::record::Columns> for Columns {
    fn from(c: lockstep::record::Columns) -> Self {
        let index = c
            .names
            .iter()
            .enumerate()
            .map(|(i, h)| (h.clone(), i))
            .collect();
        Self {
            names: c.names,
            index,
            data: c.data,
        }
    }
}

/// One recorded topic, column-major (columns as in `record/<topic>.csv`).
#[derive(Debug, Clone)]
pub struct Columns {
    names: Vec<String>,
    index: HashMap<String, usize>,
    data: Vec<Vec<f64>>,
}

impl Columns {
    /// Reads `topic` from the record `<record_dir>/run.mcap`.
    pub fn read(record_dir: &Path, topic: &str) -> Result<Self> {
        let record = open(record_dir)?;
        Ok(Self::from(record.columns(topic)?))
    }

    /// The column names, in the record's order.
    #[must_use]
    pub fn names(&self) -> Vec<&str> {
        self.names.iter().map(String::as_str).collect()
    }

    /// Number of rows.
    #[must_use]
    pub fn len(&self) -> usize {
        self.data.first().map_or(0, Vec::len)
    }

    /// True when there are no rows.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column `name`.
    pub fn col(&self, name: &str) -> Result<&[f64]> {
        match self.index.get(name) {
            Some(&i) => Ok(&self.data[i]),
            None => bail!("the record has no column `{name}`"),
        }
    }

    /// The column `name` mapped by `f`, truncated to `n` rows.
    pub fn map(&self, name: &str, n: usize, f: impl Fn(f64) -> f64) -> Result<Vec<f64>> {
        Ok(self.col(name)?.iter().take(n).map(|&v| f(v)).collect())
    }
}

/// The five topics of a paper run, read back together.
#[derive(Debug, Clone)]
pub struct PaperRecord {
    /// `receiver-state`.
    pub rs: Columns,
    /// `receiver-control`.
    pub rc: Columns,
    /// `reference`.
    pub rf: Columns,
    /// `tanker-state`.
    pub ts: Columns,
    /// `wake`.
    pub wk: Columns,
    /// Rows common to all five (the plant states have one more, the final state).
    pub n: usize,
}

impl PaperRecord {
    /// Reads the record in `record_dir`.
    pub fn read(record_dir: &Path) -> Result<Self> {
        let topics = [
            "receiver-state",
            "receiver-control",
            "reference",
            "tanker-state",
            "wake",
        ];
        let [rs, rc, rf, ts, wk] = open(record_dir)?
            .columns_of(&topics)?
            .into_iter()
            .map(Columns::from)
            .collect::<Vec<_>>()
            .try_into()
            .map_err(|_| anyhow::anyhow!("five topics asked, another number read"))?;
        let n = [&rs, &rc, &rf, &ts, &wk]
            .iter()
            .map(|c| c.len())
            .min()
            .unwrap_or(0);
        Ok(Self {
            rs,
            rc,
            rf,
            ts,
            wk,
            n,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_columns_by_name_from_the_record_and_names_a_missing_topic() {
        use lockstep::record::mcap::{McapOptions, McapWriter};
        let dir = std::env::temp_dir().join(format!("refuel-columns-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = std::fs::File::create(dir.join(RECORD_FILE)).unwrap();
        let mut w = McapWriter::new(file, "ros2", "test", McapOptions::default()).unwrap();
        w.add_metadata("run", &[("dt_s", "0.01")]).unwrap();
        let schema = w
            .add_schema("t/msg/A", "ros2msg", b"uint64 step\nfloat64[1] x\n")
            .unwrap();
        let ch = w.add_channel(schema, "a", "cdr", &[], 20).unwrap();
        for (k, x) in [(0u64, 1.5f64), (1, -2e-3)] {
            let buf = w.begin_message(ch, k as u32, k, k, 20);
            buf[4..12].copy_from_slice(&k.to_le_bytes());
            buf[12..20].copy_from_slice(&x.to_le_bytes());
            w.commit_message().unwrap();
        }
        w.finish().unwrap();
        let c = Columns::read(&dir, "a").unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!(c.col("x_0").unwrap(), &[1.5, -2e-3]);
        assert_eq!(c.col("t").unwrap(), &[0.0, 0.01]);
        assert!(c
            .col("y")
            .unwrap_err()
            .to_string()
            .contains("no column `y`"));
        let e = format!("{:#}", Columns::read(&dir, "b").unwrap_err());
        assert!(e.contains("no channel `b` (the record has a)"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
