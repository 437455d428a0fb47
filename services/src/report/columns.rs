//! A recorded topic read back as named columns of f64.

use anyhow::{bail, Context, Result};
use std::collections::HashMap;
use std::path::Path;

/// One `record/<topic>.csv`, column-major.
#[derive(Debug, Clone)]
pub struct Columns {
    names: Vec<String>,
    index: HashMap<String, usize>,
    data: Vec<Vec<f64>>,
}

impl Columns {
    /// Reads `<record_dir>/<topic>.csv`.
    pub fn read(record_dir: &Path, topic: &str) -> Result<Self> {
        let path = record_dir.join(format!("{}.csv", topic.replace('/', "_")));
        let mut rd =
            csv::Reader::from_path(&path).with_context(|| format!("reading {}", path.display()))?;
        let headers = rd.headers()?.clone();
        let index: HashMap<String, usize> = headers
            .iter()
            .enumerate()
            .map(|(i, h)| (h.to_string(), i))
            .collect();
        let mut data = vec![Vec::new(); headers.len()];
        for (line, rec) in rd.records().enumerate() {
            let rec = rec.with_context(|| format!("{}: row {}", path.display(), line + 2))?;
            for (i, field) in rec.iter().enumerate() {
                let v: f64 = field.parse().with_context(|| {
                    format!(
                        "{}: row {}, column {}: `{field}` is not a number",
                        path.display(),
                        line + 2,
                        headers.get(i).unwrap_or("?")
                    )
                })?;
                data[i].push(v);
            }
        }
        let names = headers.iter().map(str::to_string).collect();
        Ok(Self { names, index, data })
    }

    /// The column names, in the file's order.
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
        let rs = Columns::read(record_dir, "receiver-state")?;
        let rc = Columns::read(record_dir, "receiver-control")?;
        let rf = Columns::read(record_dir, "reference")?;
        let ts = Columns::read(record_dir, "tanker-state")?;
        let wk = Columns::read(record_dir, "wake")?;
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
    fn reads_columns_by_name_and_names_a_bad_cell() {
        let dir = std::env::temp_dir().join(format!("refuel-columns-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.csv"), "step,t,x_0\n0,0,1.5\n1,0.01,-2e-3\n").unwrap();
        let c = Columns::read(&dir, "a").unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!(c.col("x_0").unwrap(), &[1.5, -2e-3]);
        assert!(c
            .col("y")
            .unwrap_err()
            .to_string()
            .contains("no column `y`"));
        std::fs::write(dir.join("b.csv"), "step,t\n0,zz\n").unwrap();
        let e = format!("{:#}", Columns::read(&dir, "b").unwrap_err());
        assert!(e.contains("row 2, column t"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
