//! A bad scenario: the error names the file, the line and the dotted key.

use std::fmt;
use std::path::PathBuf;

/// A bad scenario: file, line, key and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ScenarioError {
    /// Scenario file.
    pub file: PathBuf,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// Key (dotted path) the error is about.
    pub key: String,
    /// What is wrong, as a sentence.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(
                f,
                "{}:{line}: key `{}`: {}",
                self.file.display(),
                self.key,
                self.message
            ),
            None => write!(
                f,
                "{}: key `{}`: {}",
                self.file.display(),
                self.key,
                self.message
            ),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// The dotted key at byte `offset`: the enclosing `[table]` plus the key on that line (or
/// `field`, for an unknown field reported by name).
pub(crate) fn key_at(source: &str, offset: usize, field: Option<&str>) -> String {
    let offset = offset.min(source.len());
    let line_start = source[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = source[line_start..].lines().next().unwrap_or("");
    let table = source[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let on_line = line
        .split_once('=')
        .map(|(k, _)| k.trim().to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('['));
    let key = field.map(str::to_string).or(on_line);
    match (table, key) {
        (Some(t), Some(k)) => format!("{t}.{k}"),
        (None, Some(k)) => k,
        (Some(t), None) => t,
        (None, None) => "-".to_string(),
    }
}

pub(crate) fn line_of(source: &str, offset: usize) -> usize {
    source[..offset.min(source.len())]
        .bytes()
        .filter(|b| *b == b'\n')
        .count()
        + 1
}
