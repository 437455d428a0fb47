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
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        // `-`: the line holds no key and lies outside every table (a comment at the top).
        if self.key != "-" {
            write!(f, ": key `{}`", self.key)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ScenarioError {}

/// The text of the line holding byte `offset`, escaped and cut to 60 characters: what an
/// error quotes when its line holds no key to name (a broken header or key, `[run`).
fn line_text(source: &str, offset: usize) -> Option<String> {
    let offset = floor_char_boundary(source, offset);
    let line_start = source[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = source[line_start..].lines().next().unwrap_or("").trim();
    if line.is_empty() {
        return None;
    }
    let escaped: String = line.escape_debug().collect();
    Some(match escaped.char_indices().nth(60) {
        Some((cut, _)) => format!("{}…", &escaped[..cut]),
        None => escaped,
    })
}

/// `message` prefixed with ``at `<line>`: `` when `key` is `-` (the line at `offset` holds
/// no key and no table precedes it) and the line has text: a broken line is quoted, since
/// it has no key to name.
pub(crate) fn quoting_a_keyless_line(
    key: &str,
    source: &str,
    offset: usize,
    message: String,
) -> String {
    match line_text(source, offset) {
        Some(text) if key == "-" => format!("at `{text}`: {message}"),
        _ => message,
    }
}

/// The dotted key at byte `offset`: the enclosing `[table]` (the line's own, for a header)
/// plus the key on that line (or `field`, for a missing or unknown field reported by name).
pub(crate) fn key_at(source: &str, offset: usize, field: Option<&str>) -> String {
    let offset = floor_char_boundary(source, offset);
    let line_start = source[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = source[line_start..].lines().next().unwrap_or("");
    // A header names its table; a broken one (`[`, `[]`, `[a`b]`) names none.
    let header = |l: &str| {
        let l = l.trim();
        let inner = l.strip_prefix('[')?.trim_start_matches('[');
        let name = inner.split(']').next().unwrap_or(inner).trim();
        is_key(name).then(|| name.to_string())
    };
    let own = header(line);
    let table = own
        .clone()
        .or_else(|| source[..line_start].lines().rev().find_map(header));
    let on_line = line
        .split_once('=')
        .map(|(k, _)| k.trim().to_string())
        .filter(|k| is_key(k) && !k.starts_with('['));
    // An empty field name is TOML's empty quoted key.
    let field = field.map(|f| {
        if f.is_empty() {
            "\"\"".to_string()
        } else {
            f.to_string()
        }
    });
    // A field reported at its own table's header (`[foo]`, unknown) is that table.
    if let (Some(t), Some(f)) = (&own, &field) {
        if t.rsplit('.').next().map(str::trim) == Some(f.as_str()) {
            return t.clone();
        }
    }
    let key = field.or(on_line);
    match (table, key) {
        (Some(t), Some(k)) => format!("{t}.{k}"),
        (None, Some(k)) => k,
        (Some(t), None) => t,
        (None, None) => "-".to_string(),
    }
}

/// Text that can stand as a key in a message: not empty, none of TOML's punctuation or a
/// backtick (a broken line yields none).
fn is_key(k: &str) -> bool {
    !k.is_empty()
        && !k
            .chars()
            .any(|c| matches!(c, '`' | '[' | ']' | '{' | '}' | '=' | '#' | ',') || c.is_control())
}

fn floor_char_boundary(source: &str, offset: usize) -> usize {
    let mut at = offset.min(source.len());
    while !source.is_char_boundary(at) {
        at -= 1;
    }
    at
}

pub(crate) fn line_of(source: &str, offset: usize) -> usize {
    source[..floor_char_boundary(source, offset)]
        .bytes()
        .filter(|b| *b == b'\n')
        .count()
        + 1
}
