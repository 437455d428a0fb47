//! Mutations of a real input file: byte flips, truncations, line (key) deletions and
//! duplications, values replaced by numeric extremes, wrong types, huge arrays and unicode,
//! junk lines. Each is a proptest value, so a failing input shrinks to fewer and simpler
//! mutations.

use proptest::prelude::*;
use proptest::sample::Index;

/// Values a `key = value` line may be given: numeric extremes, TOML's special floats, integers
/// beyond every integer type, wrong types, unicode and sizes no data file has.
pub const EXTREME_VALUES: &[&str] = &[
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e309",
    "5e-324",
    "-5e-324",
    "1e-308",
    "0",
    "-0",
    "-0.0",
    "+0.0",
    "nan",
    "+nan",
    "-nan",
    "inf",
    "+inf",
    "-inf",
    "-1",
    "1",
    "2",
    "3",
    "4",
    "4096",
    "1e18",
    "1.8e19",
    "1e300",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551615",
    "0x7fffffffffffffff",
    "0o777",
    "0b1",
    "1_000",
    "01",
    "1.",
    ".5",
    "1e",
    "true",
    "false",
    "\"\"",
    "\"text\"",
    "\"ü✈\u{202e}名\u{1F6E9}\"",
    "\"\\u0000\"",
    "'lit'",
    "'''multi\nline'''",
    "[]",
    "[1, 2, 3]",
    "[1.0, \"mixed\", true]",
    "[[]]",
    "[nan, inf, -inf]",
    "{}",
    "{ a = 1 }",
    "{ a = { b = { c = [1e308] } } }",
    "1979-05-27T07:32:00Z",
    "1979-05-27",
    "07:32:00",
    "=",
    "",
];

/// Lines inserted as they are: table headers, array-of-tables, dotted and quoted keys,
/// broken syntax, unicode keys.
pub const JUNK_LINES: &[&str] = &[
    "[run]",
    "[schedule]",
    "[roles]",
    "[[roles]]",
    "[roles.x]",
    "[roles.\"\"]",
    "[roles.scheduler]",
    "[run.pinning]",
    "[mass]",
    "[geometry]",
    "[wing]",
    "[receiver]",
    "[aero]",
    "[[wing]]",
    "x = 1",
    "\"\" = 1",
    "run.dt_s = 0.01",
    "a.b.c.d = 1",
    "schedule = 1",
    "= 1",
    "[",
    "]",
    "[[",
    "\"unterminated",
    "ключ = 1",
    "✈ = 2",
    "\"✈\u{202e}\" = 3",
    "'' = 4",
    "#",
    "\t",
    "\u{feff}",
    "\r",
    "key = \"\\x\"",
];

/// Characters inserted at a random character boundary.
pub const UNICODE: &[&str] = &[
    "ü",
    "名",
    "✈",
    "\u{1F6E9}",
    "\u{202e}",
    "\u{200b}",
    "\u{feff}",
    "\u{0}",
    "\u{7f}",
    "\u{fffd}",
    "\r",
    "\n",
    "\"",
    "'",
    "[",
    "]",
    "=",
    "#",
    ",",
    "{",
    "}",
    "\\",
    ".",
];

/// One mutation; positions are [`Index`]es into the current text, resolved when applied.
#[derive(Debug, Clone)]
pub enum Mutation {
    /// XOR one byte with a nonzero mask (may make the text invalid UTF-8).
    FlipByte {
        /// Byte.
        at: Index,
        /// Mask.
        xor: u8,
    },
    /// Cut the text at a byte.
    Truncate {
        /// Where.
        at: Index,
    },
    /// Delete a line (a key, a table header).
    DeleteLine {
        /// Which.
        at: Index,
    },
    /// Duplicate a line in place (a duplicate key or table).
    DuplicateLine {
        /// Which.
        at: Index,
    },
    /// Swap two lines (a key moved to another table).
    SwapLines {
        /// One.
        a: Index,
        /// The other.
        b: Index,
    },
    /// Append a copy of the table a line belongs to (a duplicated table).
    DuplicateTable {
        /// A line inside it.
        at: Index,
    },
    /// Replace the value of a `key = value` line by one of [`EXTREME_VALUES`].
    SetValue {
        /// Which key line.
        at: Index,
        /// Which value.
        value: Index,
    },
    /// Replace the value of a `key = value` line by a huge array or string, or deep nesting.
    SetHuge {
        /// Which key line.
        at: Index,
        /// Which shape.
        shape: u8,
        /// Its size.
        size: u16,
    },
    /// Delete one `k = v` item of an inline table or one element of an array.
    DeleteItem {
        /// Which comma-separated item in the text.
        at: Index,
    },
    /// Rename the key of a `key = value` line (suffix, case, unicode, emptied).
    RenameKey {
        /// Which key line.
        at: Index,
        /// How.
        how: u8,
    },
    /// Insert one of [`JUNK_LINES`].
    InsertLine {
        /// Before which line.
        at: Index,
        /// Which.
        line: Index,
    },
    /// Insert one of [`UNICODE`] at a character boundary.
    InsertChar {
        /// Where.
        at: Index,
        /// Which.
        which: Index,
    },
    /// Insert raw bytes (anything, invalid UTF-8 included).
    InsertBytes {
        /// Where.
        at: Index,
        /// What.
        bytes: Vec<u8>,
    },
}

/// Any mutation.
pub fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        2 => (any::<Index>(), 1u8..).prop_map(|(at, xor)| Mutation::FlipByte { at, xor }),
        1 => any::<Index>().prop_map(|at| Mutation::Truncate { at }),
        2 => any::<Index>().prop_map(|at| Mutation::DeleteLine { at }),
        2 => any::<Index>().prop_map(|at| Mutation::DuplicateLine { at }),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SwapLines { a, b }),
        1 => any::<Index>().prop_map(|at| Mutation::DuplicateTable { at }),
        6 => (any::<Index>(), any::<Index>()).prop_map(|(at, value)| Mutation::SetValue { at, value }),
        1 => (any::<Index>(), 0u8..4, any::<u16>()).prop_map(|(at, shape, size)| Mutation::SetHuge { at, shape, size }),
        2 => any::<Index>().prop_map(|at| Mutation::DeleteItem { at }),
        2 => (any::<Index>(), any::<u8>()).prop_map(|(at, how)| Mutation::RenameKey { at, how }),
        2 => (any::<Index>(), any::<Index>()).prop_map(|(at, line)| Mutation::InsertLine { at, line }),
        2 => (any::<Index>(), any::<Index>()).prop_map(|(at, which)| Mutation::InsertChar { at, which }),
        1 => (any::<Index>(), proptest::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(at, bytes)| Mutation::InsertBytes { at, bytes }),
    ]
}

fn split_lines(bytes: &[u8]) -> Vec<Vec<u8>> {
    bytes.split(|b| *b == b'\n').map(<[u8]>::to_vec).collect()
}

fn join_lines(lines: &[Vec<u8>]) -> Vec<u8> {
    lines.join(&b'\n')
}

/// Lines of the form `key = value` (not comments, not headers), by index.
fn key_lines(lines: &[Vec<u8>]) -> Vec<usize> {
    lines
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_ascii_start();
            !t.starts_with(b"#") && !t.starts_with(b"[") && l.contains(&b'=')
        })
        .map(|(i, _)| i)
        .collect()
}

/// Where the value of a `key = value` line starts and ends (before a trailing comment).
fn value_range(line: &[u8]) -> Option<(usize, usize)> {
    let eq = line.iter().position(|b| *b == b'=')?;
    let start = eq + 1;
    // A trailing `# comment` outside quotes ends the value.
    let mut in_str = None;
    let mut end = line.len();
    for (i, &b) in line.iter().enumerate().skip(start) {
        match (in_str, b) {
            (None, b'"' | b'\'') => in_str = Some(b),
            (Some(q), c) if c == q => in_str = None,
            (None, b'#') => {
                end = i;
                break;
            }
            _ => {}
        }
    }
    Some((start, end))
}

fn huge(shape: u8, size: u16) -> Vec<u8> {
    let n = usize::from(size) % 20_000 + 1;
    match shape {
        0 => format!("[{}]", vec!["1e308"; n].join(", ")).into_bytes(),
        1 => format!("\"{}\"", "✈".repeat(n)).into_bytes(),
        // Nesting deep enough to matter, shallow enough not to overflow a parser's stack
        // (the TOML parser's own limit is what the input meets first).
        2 => {
            let depth = n % 300 + 1;
            format!("{}1{}", "[".repeat(depth), "]".repeat(depth)).into_bytes()
        }
        _ => {
            let depth = n % 300 + 1;
            format!("{}1{}", "{ a = ".repeat(depth), " }".repeat(depth)).into_bytes()
        }
    }
}

fn char_boundary(bytes: &[u8], mut at: usize) -> usize {
    // Step back to the start of a UTF-8 sequence (a byte that is not 0b10xx_xxxx).
    while at > 0 && at < bytes.len() && bytes[at] & 0xC0 == 0x80 {
        at -= 1;
    }
    at
}

impl Mutation {
    /// Applies the mutation to `text`.
    pub fn apply(&self, text: &mut Vec<u8>) {
        match self {
            Self::FlipByte { at, xor } => {
                if !text.is_empty() {
                    let i = at.index(text.len());
                    text[i] ^= xor;
                }
            }
            Self::Truncate { at } => {
                let i = at.index(text.len() + 1);
                text.truncate(i);
            }
            Self::DeleteLine { at } => {
                let mut lines = split_lines(text);
                let i = at.index(lines.len());
                lines.remove(i);
                *text = join_lines(&lines);
            }
            Self::DuplicateLine { at } => {
                let mut lines = split_lines(text);
                let i = at.index(lines.len());
                lines.insert(i, lines[i].clone());
                *text = join_lines(&lines);
            }
            Self::SwapLines { a, b } => {
                let mut lines = split_lines(text);
                let (i, j) = (a.index(lines.len()), b.index(lines.len()));
                lines.swap(i, j);
                *text = join_lines(&lines);
            }
            Self::DuplicateTable { at } => {
                let lines = split_lines(text);
                let i = at.index(lines.len());
                let start = (0..=i)
                    .rev()
                    .find(|&j| lines[j].trim_ascii_start().starts_with(b"["))
                    .unwrap_or(0);
                let end = (i + 1..lines.len())
                    .find(|&j| lines[j].trim_ascii_start().starts_with(b"["))
                    .unwrap_or(lines.len());
                let mut block = lines[start..end].to_vec();
                let mut out = lines;
                out.push(Vec::new());
                out.append(&mut block);
                *text = join_lines(&out);
            }
            Self::SetValue { at, value } => {
                let v = EXTREME_VALUES[value.index(EXTREME_VALUES.len())].as_bytes();
                set_value(text, at, v);
            }
            Self::SetHuge { at, shape, size } => set_value(text, at, &huge(*shape, *size)),
            Self::DeleteItem { at } => {
                let commas: Vec<usize> = text
                    .iter()
                    .enumerate()
                    .filter(|(_, b)| **b == b',')
                    .map(|(i, _)| i)
                    .collect();
                if commas.is_empty() {
                    return;
                }
                let c = commas[at.index(commas.len())];
                // Remove from the comma to the next comma or closing bracket on its line.
                let end = text[c + 1..]
                    .iter()
                    .position(|b| matches!(b, b',' | b'}' | b']' | b'\n'))
                    .map_or(text.len(), |p| c + 1 + p);
                text.drain(c..end);
            }
            Self::RenameKey { at, how } => {
                let mut lines = split_lines(text);
                let keys = key_lines(&lines);
                if keys.is_empty() {
                    return;
                }
                let i = keys[at.index(keys.len())];
                let line = &lines[i];
                let eq = line.iter().position(|b| *b == b'=').unwrap_or(0);
                let key = line[..eq].trim_ascii().to_vec();
                let new: Vec<u8> = match how % 6 {
                    0 => [key.as_slice(), b"_x"].concat(),
                    1 => key.to_ascii_uppercase(),
                    2 => [key.as_slice(), "✈".as_bytes()].concat(),
                    3 => b"\"\"".to_vec(),
                    4 => [b"\"", key.as_slice(), b" \""].concat(),
                    _ => [key.as_slice(), b".sub"].concat(),
                };
                lines[i] = [new.as_slice(), b" ", &line[eq..]].concat();
                *text = join_lines(&lines);
            }
            Self::InsertLine { at, line } => {
                let mut lines = split_lines(text);
                let i = at.index(lines.len() + 1);
                let junk = JUNK_LINES[line.index(JUNK_LINES.len())];
                lines.insert(i, junk.as_bytes().to_vec());
                *text = join_lines(&lines);
            }
            Self::InsertChar { at, which } => {
                let i = char_boundary(text, at.index(text.len() + 1));
                let c = UNICODE[which.index(UNICODE.len())].as_bytes();
                text.splice(i..i, c.iter().copied());
            }
            Self::InsertBytes { at, bytes } => {
                let i = at.index(text.len() + 1);
                text.splice(i..i, bytes.iter().copied());
            }
        }
    }
}

fn set_value(text: &mut Vec<u8>, at: &Index, value: &[u8]) {
    let mut lines = split_lines(text);
    let keys = key_lines(&lines);
    if keys.is_empty() {
        return;
    }
    let i = keys[at.index(keys.len())];
    if let Some((start, end)) = value_range(&lines[i]) {
        let line = &lines[i];
        lines[i] = [&line[..start], b" ", value, b" ", &line[end..]].concat();
        *text = join_lines(&lines);
    }
}

/// Applies `mutations` in order to a copy of `seed`.
#[must_use]
pub fn mutated(seed: &str, mutations: &[Mutation]) -> Vec<u8> {
    let mut text = seed.as_bytes().to_vec();
    for m in mutations {
        m.apply(&mut text);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;

    fn any_index() -> Index {
        any::<Index>()
            .new_tree(&mut TestRunner::deterministic())
            .unwrap()
            .current()
    }

    #[test]
    fn set_value_replaces_the_value_and_keeps_key_and_comment() {
        // One key line: any index picks it.
        let mut t = b"[a]\nx = 1.0   # note\n".to_vec();
        set_value(&mut t, &any_index(), b"nan");
        assert_eq!(String::from_utf8(t).unwrap(), "[a]\nx = nan # note\n");
    }
}
