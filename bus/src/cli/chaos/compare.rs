//! Byte-for-byte comparison of two runs' records (`<run>/record/`: `run.mcap` and the CSV
//! export, if the run wrote one).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Why a record could not be compared.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// The directory or one of its files could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// What was read.
        path: PathBuf,
        /// Why it failed.
        source: std::io::Error,
    },
    /// The reference holds no file: nothing would be compared.
    #[error("the reference record {0} holds no file")]
    EmptyReference(PathBuf),
}

/// The first difference of a record from the reference, if any.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Difference {
    /// A file of the reference is missing.
    Missing(String),
    /// A file the reference does not have.
    Extra(String),
    /// A file's bytes differ: its length here and in the reference, and the first
    /// differing byte offset.
    Bytes {
        /// File name.
        file: String,
        /// Length in the record, bytes.
        len: u64,
        /// Length in the reference, bytes.
        reference_len: u64,
        /// First differing offset.
        at: u64,
    },
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Missing(n) => write!(f, "record/{n} is missing"),
            Self::Extra(n) => write!(f, "record/{n} is not in the reference"),
            Self::Bytes {
                file,
                len,
                reference_len,
                at,
            } => write!(
                f,
                "record/{file} differs from byte {at} ({len} bytes, the reference {reference_len})"
            ),
        }
    }
}

fn names(dir: &Path) -> Result<BTreeSet<String>, CompareError> {
    let read = |source| CompareError::Read {
        path: dir.to_path_buf(),
        source,
    };
    let mut names = BTreeSet::new();
    for e in std::fs::read_dir(dir).map_err(read)? {
        let e = e.map_err(read)?;
        if e.file_type().map_err(read)?.is_file() {
            names.insert(e.file_name().to_string_lossy().into_owned());
        }
    }
    Ok(names)
}

fn bytes(path: &Path) -> Result<Vec<u8>, CompareError> {
    std::fs::read(path).map_err(|source| CompareError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// Every difference of the record directory `got` from `reference` (empty: identical, every
/// file byte for byte, no file missing or extra).
pub fn compare_records(got: &Path, reference: &Path) -> Result<Vec<Difference>, CompareError> {
    let want = names(reference)?;
    if want.is_empty() {
        return Err(CompareError::EmptyReference(reference.to_path_buf()));
    }
    let have = match names(got) {
        Ok(n) => n,
        Err(CompareError::Read { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
            BTreeSet::new()
        }
        Err(e) => return Err(e),
    };
    let mut diffs = Vec::new();
    for name in want.union(&have) {
        match (want.contains(name), have.contains(name)) {
            (true, false) => diffs.push(Difference::Missing(name.clone())),
            (false, true) => diffs.push(Difference::Extra(name.clone())),
            _ => {
                let (a, b) = (bytes(&got.join(name))?, bytes(&reference.join(name))?);
                if a != b {
                    let at = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
                    diffs.push(Difference::Bytes {
                        file: name.clone(),
                        len: a.len() as u64,
                        reference_len: b.len() as u64,
                        at: at as u64,
                    });
                }
            }
        }
    }
    Ok(diffs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str, files: &[(&str, &[u8])]) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("lockstep-compare-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        for (n, b) in files {
            std::fs::write(d.join(n), b).unwrap();
        }
        d
    }

    #[test]
    fn identical_records_compare_equal_and_every_kind_of_difference_is_caught() {
        let reference = dir("ref", &[("run.mcap", b"abcdef"), ("a.csv", b"1,2\n")]);
        let same = dir("same", &[("run.mcap", b"abcdef"), ("a.csv", b"1,2\n")]);
        assert_eq!(compare_records(&same, &reference).unwrap(), vec![]);

        let flipped = dir("flip", &[("run.mcap", b"abcxef"), ("a.csv", b"1,2\n")]);
        assert_eq!(
            compare_records(&flipped, &reference).unwrap(),
            vec![Difference::Bytes {
                file: "run.mcap".into(),
                len: 6,
                reference_len: 6,
                at: 3
            }]
        );
        let short = dir("short", &[("run.mcap", b"abc"), ("a.csv", b"1,2\n")]);
        let d = compare_records(&short, &reference).unwrap();
        assert_eq!(d.len(), 1);
        assert_eq!(
            d[0].to_string(),
            "record/run.mcap differs from byte 3 (3 bytes, the reference 6)"
        );
        let missing = dir("missing", &[("run.mcap", b"abcdef"), ("b.csv", b"1,2\n")]);
        assert_eq!(
            compare_records(&missing, &reference).unwrap(),
            vec![
                Difference::Missing("a.csv".into()),
                Difference::Extra("b.csv".into())
            ]
        );
        let gone = reference.with_file_name("lockstep-compare-no-such-dir");
        assert_eq!(
            compare_records(&gone, &reference).unwrap(),
            vec![
                Difference::Missing("a.csv".into()),
                Difference::Missing("run.mcap".into())
            ]
        );
        let empty = dir("empty", &[]);
        assert!(matches!(
            compare_records(&same, &empty),
            Err(CompareError::EmptyReference(_))
        ));
        for d in [reference, same, flipped, short, missing, empty] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }
}
