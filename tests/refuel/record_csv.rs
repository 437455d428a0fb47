//! The record's CSV export read back, shared by the tests that compare commands and states
//! around a live change.

use std::path::Path;

/// Header and rows of `<out>/record/<topic>.csv`, every cell parsed as a number.
pub(crate) fn csv_rows(out: &Path, topic: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(out.join("record").join(format!("{topic}.csv"))).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The column of `name` in `header`.
pub(crate) fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}
