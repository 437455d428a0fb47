//! Locating keys in a TOML data file, for errors that name file, line and key
//! (`data/aircraft/ice.toml:12: key `mass.mass_kg``), and the check every data file passes:
//! each number finite. Text in, positions out: no I/O.

use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// Where a parse error is: 1-based line and dotted key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// 1-based line (the table's when the key is missing from it).
    pub line: usize,
    /// Dotted key: the enclosing `[table]` and the key on the line, or `field` when the error
    /// names one (a missing or unknown field); `-` when the line holds neither.
    pub key: String,
    /// The line's text, escaped and cut to 60 characters, when `key` is `-` and the line is
    /// not blank: a broken line (`[mass`) is quoted, since it has no key to name.
    pub text: Option<String>,
}

impl Location {
    /// The location of byte `offset` of `text`, with its dotted `key` (`-` for none).
    fn new(text: &str, offset: usize, key: String) -> Self {
        let quoted = (key == "-").then(|| line_text(text, offset)).flatten();
        Self {
            line: line_of(text, offset),
            key,
            text: quoted,
        }
    }
}

/// The text of the line holding byte `offset`, escaped and cut to 60 characters (`None` for
/// a blank line). The scenario parser of the bus quotes its broken lines the same way.
fn line_text(text: &str, offset: usize) -> Option<String> {
    let offset = floor_char_boundary(text, offset);
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("").trim();
    if line.is_empty() {
        return None;
    }
    let escaped: String = line.escape_debug().collect();
    Some(match escaped.char_indices().nth(60) {
        Some((cut, _)) => format!("{}…", &escaped[..cut]),
        None => escaped,
    })
}

impl std::fmt::Display for Location {
    /// `:<line>: key `<key>`` (``:<line>: at `<text>` `` when the line holds no key), to
    /// follow a file name.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, ":{}", self.line)?;
        if self.key != "-" {
            write!(f, ": key `{}`", self.key)?;
        } else if let Some(text) = &self.text {
            write!(f, ": at `{text}`")?;
        }
        Ok(())
    }
}

/// `origin:<line>` of dotted `key` in `text` (`origin` alone if the file does not spell the
/// key): the file name an error about a key's value carries.
#[must_use]
pub fn at_key(origin: &str, text: &str, key: &str) -> String {
    let key = key.split('[').next().unwrap_or(key);
    match key_line(text, key) {
        Some(line) => format!("{origin}:{line}"),
        None => origin.to_string(),
    }
}

/// The file's bytes as text; bytes that are not UTF-8 give an `InvalidData` error naming the
/// first bad byte, and the location (line, key) of the valid text before it.
///
/// # Errors
/// The bytes are not UTF-8.
pub fn utf8_text(bytes: Vec<u8>) -> Result<String, (Location, std::io::Error)> {
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let valid = String::from_utf8_lossy(&e.as_bytes()[..at]).into_owned();
        let table = table_at(&valid, at);
        let line_start = valid.rfind('\n').map_or(0, |i| i + 1);
        let on_line = valid[line_start..]
            .split_once('=')
            .map(|(k, _)| k.trim().to_string())
            .filter(|k| is_key(k));
        let key = match (table, on_line) {
            (Some(t), Some(k)) => format!("{t}.{k}"),
            (None, Some(k)) => k,
            (Some(t), None) => t,
            (None, None) => "-".into(),
        };
        (
            Location::new(&valid, at, key),
            std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("the file is not valid UTF-8 (byte {at})"),
            ),
        )
    })
}

/// 1-based line of byte `offset` (clamped to the text).
#[must_use]
pub fn line_of(text: &str, offset: usize) -> usize {
    let offset = floor_char_boundary(text, offset);
    text[..offset].bytes().filter(|b| *b == b'\n').count() + 1
}

fn floor_char_boundary(text: &str, offset: usize) -> usize {
    let mut at = offset.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

/// The location of a TOML deserialisation error in `text`: its span's line and the dotted
/// key there (the field the message names, for a missing or unknown field).
#[must_use]
pub fn locate_error(text: &str, error: &toml::de::Error) -> Location {
    let at = error.span().map_or(0, |s| s.start);
    let field = named_field(error.message());
    let table = table_at(text, at);
    let line_start = floor_char_boundary(text, at);
    let line_start = text[..line_start].rfind('\n').map_or(0, |i| i + 1);
    let own = text[line_start..].lines().next().and_then(header);
    let on_line = text[line_start..]
        .lines()
        .next()
        .and_then(|l| l.split_once('='))
        .map(|(k, _)| k.trim().to_string())
        .filter(|k| is_key(k));
    // A field reported at its own table's header (`[foo]`, unknown) is that table.
    if let (Some(t), Some(f)) = (&own, &field) {
        if t.rsplit('.').next().map(str::trim) == Some(f.as_str()) {
            return Location::new(text, at, t.clone());
        }
    }
    let key = field.or(on_line);
    let key = match (table, key) {
        (Some(t), Some(k)) => format!("{t}.{k}"),
        (None, Some(k)) => k,
        (Some(t), None) => t,
        (None, None) => "-".to_string(),
    };
    Location::new(text, at, key)
}

/// The field a serde message names: ``missing field `x` `` or ``unknown field `x`, ...``.
fn named_field(message: &str) -> Option<String> {
    ["missing field `", "unknown field `", "duplicate field `"]
        .iter()
        .find_map(|p| message.strip_prefix(p))
        .and_then(|m| m.split('`').next())
        // An empty field name is TOML's empty quoted key.
        .map(|f| {
            if f.is_empty() {
                "\"\"".to_string()
            } else {
                f.to_string()
            }
        })
}

/// The `[table]` (or `[[table]]`) header above byte `offset`, if any.
fn table_at(text: &str, offset: usize) -> Option<String> {
    let offset = floor_char_boundary(text, offset);
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let own = text[line_start..].lines().next().unwrap_or("");
    // A header line is its own table.
    header(own).or_else(|| text[..line_start].lines().rev().find_map(header))
}

fn header_name(line: &str) -> &str {
    let inner = line.trim_start_matches('[');
    let inner = inner.split(']').next().unwrap_or(inner);
    inner.trim()
}

/// A header line's table (`None` for a broken header: `[`, `[]`, `[a`b]`).
fn header(line: &str) -> Option<String> {
    let l = line.trim();
    let name = header_name(l.strip_prefix('[')?);
    is_key(name).then(|| name.to_string())
}

/// Text that can stand as a key in a message: not empty, none of TOML's punctuation or a
/// backtick (a broken line yields none).
fn is_key(k: &str) -> bool {
    !k.is_empty()
        && !k
            .chars()
            .any(|c| matches!(c, '`' | '[' | ']' | '{' | '}' | '=' | '#' | ',') || c.is_control())
}

/// The 1-based line that sets dotted `key` (`mass.mass_kg`: `mass_kg = ...` under `[mass]`),
/// if the file spells it that way; a key in an inline table gives the line of its table.
#[must_use]
pub fn key_line(text: &str, key: &str) -> Option<usize> {
    let (table, field) = key.rsplit_once('.').unwrap_or(("", key));
    let mut current = String::new();
    let mut table_line = None;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.starts_with('[') {
            current = header_name(line).to_string();
            if current == table {
                table_line = Some(i + 1);
            }
            continue;
        }
        let Some((k, _)) = line.split_once('=') else {
            continue;
        };
        let k = k.trim().trim_matches('"');
        let full = if current.is_empty() {
            k.to_string()
        } else {
            format!("{current}.{k}")
        };
        if full == key || (current == table && k == field) {
            return Some(i + 1);
        }
        if full == table {
            table_line = Some(i + 1);
        }
    }
    table_line
}

/// The first number of the file (in document order) that is not finite (`nan`, `inf`): its
/// dotted key (array elements as `key[i]`), value and 1-based line. Read from the raw
/// document, so numbers no integer type holds do not hide it.
///
/// # Errors
/// The text does not parse as TOML (the typed parse reports that, with its location).
pub fn first_non_finite(text: &str) -> Result<Option<NonFinite>, toml::de::Error> {
    let doc = DeTable::parse(text)?;
    let mut found = None;
    walk_table(doc.get_ref(), "", text, &mut found);
    Ok(found)
}

/// A number that is not finite, where the file has it.
#[derive(Debug, Clone, PartialEq)]
pub struct NonFinite {
    /// Dotted key (`aero.c_yaw_da`, `design.speeds_mps[1]`).
    pub key: String,
    /// The value.
    pub value: f64,
    /// 1-based line.
    pub line: usize,
}

fn walk_table(t: &DeTable<'_>, path: &str, text: &str, found: &mut Option<NonFinite>) {
    let mut entries: Vec<_> = t.iter().collect();
    entries.sort_by_key(|(_, v)| v.span().start);
    for (k, v) in entries {
        let p = if path.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{path}.{}", k.get_ref())
        };
        walk(v, &p, text, found);
    }
}

fn walk(v: &Spanned<DeValue<'_>>, path: &str, text: &str, found: &mut Option<NonFinite>) {
    if found.is_some() {
        return;
    }
    match v.get_ref() {
        DeValue::Float(f) => {
            let value = f.as_str().parse::<f64>().unwrap_or(f64::NAN);
            if !value.is_finite() {
                *found = Some(NonFinite {
                    key: path.to_string(),
                    value,
                    line: line_of(text, v.span().start),
                });
            }
        }
        DeValue::Table(t) => walk_table(t, path, text, found),
        DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                walk(item, &format!("{path}[{i}]"), text, found);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str =
        "# head\n[mass]\nmass_kg = 1.0\n\n[design]\nspeeds = [1.0, nan]\nsub = { a = inf }\n";

    #[test]
    fn key_line_finds_the_key_under_its_table() {
        assert_eq!(key_line(TEXT, "mass.mass_kg"), Some(3));
        assert_eq!(key_line(TEXT, "design.speeds"), Some(6));
        // A key inside an inline table: the table's line.
        assert_eq!(key_line(TEXT, "design.sub.a"), Some(7));
        // A key the file lacks: its table's header.
        assert_eq!(key_line(TEXT, "mass.ixx_kgm2"), Some(2));
        assert_eq!(key_line(TEXT, "nowhere.x"), None);
    }

    #[test]
    fn the_first_non_finite_number_is_named_with_its_index_and_line() {
        let f = first_non_finite(TEXT).unwrap().unwrap();
        assert_eq!((f.key.as_str(), f.line), ("design.speeds[1]", 6));
        assert!(f.value.is_nan());
        assert_eq!(first_non_finite("a = 1.0\n").unwrap(), None);
    }

    #[test]
    fn a_non_finite_number_is_found_beside_an_integer_no_type_holds() {
        // The typed parse reads 18446744073709551615 as an f64; a `toml::Table` cannot hold
        // it and refused the whole file, hiding the `nan` (found by fuzzing).
        let text = "[m]\nixz = nan\nbig = 18446744073709551615\n";
        let f = first_non_finite(text).unwrap().unwrap();
        assert_eq!((f.key.as_str(), f.line), ("m.ixz", 2));
    }

    #[test]
    fn a_parse_error_is_located_at_its_line_and_key() {
        let e = toml::from_str::<toml::Table>("[mass]\nmass_kg = = 1\n").unwrap_err();
        assert_eq!(
            locate_error("[mass]\nmass_kg = = 1\n", &e),
            Location {
                line: 2,
                key: "mass.mass_kg".into(),
                text: None,
            }
        );
    }

    #[test]
    fn a_broken_line_with_no_key_to_name_is_quoted() {
        // Found by fuzzing: a header broken before any table has no key to name.
        let text = "# top\n[ma\0ss\nmass_kg = 1\n";
        let e = toml::from_str::<toml::Table>(text).unwrap_err();
        let at = locate_error(text, &e);
        assert_eq!((at.line, at.key.as_str()), (2, "-"));
        assert_eq!(at.to_string(), ":2: at `[ma\\0ss`");
        let long = format!("[\0{}", "x".repeat(100));
        let e = toml::from_str::<toml::Table>(&long).unwrap_err();
        let shown = locate_error(&long, &e).to_string();
        assert!(
            shown.ends_with("x…`") && shown.chars().count() < 80,
            "{shown}"
        );
    }
}
