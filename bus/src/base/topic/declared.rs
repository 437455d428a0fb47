//! Topics declared in data (a scenario's `[topics.<name>]`) instead of a compiled
//! [`topic!`](crate::topic!): the same layout rules (`#[repr(C)]`: `step: u64` first, each
//! field at the next multiple of its alignment, the size a multiple of 8), so the same layout
//! hash and iceoryx2 type name as a compiled topic with the same base name and fields.
//! A declared topic's table lives for the process (its strings are leaked; the table is
//! interned, so a scenario parsed again hands out the same one).

use crate::base::topic::generate::TopicInfo;
use crate::base::topic::{layout_hash, Field, FieldKind};
use std::sync::Mutex;

/// One field as declared: its name, kind spelling (`""` for the default `f64`), unit and doc.
#[derive(Debug, Clone, Copy)]
pub struct FieldDecl<'a> {
    /// Field name: a C identifier, not `step`.
    pub name: &'a str,
    /// `f64` (also `""`), `i64`, `u64`, `u32`, `bool` or `[f64; N]`.
    pub kind: &'a str,
    /// Unit (`"1"` if dimensionless).
    pub unit: &'a str,
    /// Meaning and frame.
    pub doc: &'a str,
}

/// A declaration the bus refuses.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DeclareError {
    /// The type name is not `<namespace>::<Name>/v<N>`.
    #[error("type `{0}` is not `<namespace>::<Name>/v<N>` (Name a C identifier, N a number), e.g. \"demo::State/v1\"")]
    TypeName(String),
    /// No field.
    #[error("a topic needs at least one field besides `step`")]
    NoFields,
    /// Field `index` (0-based in `fields`) is refused; `key` is `name` or `kind`.
    #[error("{message}")]
    Field {
        /// Index in the `fields` array.
        index: usize,
        /// `name` or `kind`.
        key: &'static str,
        /// Why.
        message: String,
    },
}

/// The kinds a declared field may have, as the error messages list them.
pub const KINDS: &str = "f64 (the default), i64, u64, u32, bool, [f64; N]";

/// The field kind spelled `s`: see [`KINDS`].
///
/// # Errors
/// Another spelling: the message lists the kinds.
pub fn parse_kind(s: &str) -> Result<FieldKind, String> {
    let t: String = s.chars().filter(|c| !c.is_whitespace()).collect();
    Ok(match t.as_str() {
        "" | "f64" => FieldKind::F64,
        "i64" => FieldKind::I64,
        "u64" => FieldKind::U64,
        "u32" => FieldKind::U32,
        "bool" => FieldKind::Bool,
        _ => {
            let n = t
                .strip_prefix("[f64;")
                .and_then(|r| r.strip_suffix(']'))
                .and_then(|n| n.parse::<usize>().ok())
                .filter(|n| (1..=4096).contains(n));
            match n {
                Some(n) => FieldKind::F64Array(n),
                None => return Err(format!("kind `{s}` is not one of {KINDS} (N in 1..=4096)")),
            }
        }
    })
}

fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    c.next()
        .is_some_and(|f| f.is_ascii_alphabetic() || f == '_')
        && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
}

/// The default type base of a topic declared without `type`: `declared::<Name>/v1`, Name the
/// topic name in CamelCase (`mass-state` gives `declared::MassState/v1`).
#[must_use]
pub fn default_type_base(topic: &str) -> String {
    let mut name = String::new();
    for part in topic.split(|c: char| !c.is_ascii_alphanumeric()) {
        let mut c = part.chars();
        if let Some(f) = c.next() {
            name.push(f.to_ascii_uppercase());
            name.extend(c);
        }
    }
    if !name.starts_with(|c: char| c.is_ascii_alphabetic()) {
        name.insert(0, 'T');
    }
    format!("declared::{name}/v1")
}

fn check_type_base(base: &str) -> Result<&str, DeclareError> {
    let bad = || DeclareError::TypeName(base.to_string());
    let (path, version) = base.rsplit_once('/').ok_or_else(bad)?;
    let v = version.strip_prefix('v').ok_or_else(bad)?;
    if v.is_empty() || !v.bytes().all(|b| b.is_ascii_digit()) {
        return Err(bad());
    }
    let (namespace, name) = path.rsplit_once("::").ok_or_else(bad)?;
    if namespace.is_empty() || !namespace.split("::").all(is_identifier) || !is_identifier(name) {
        return Err(bad());
    }
    Ok(name)
}

static INTERNED: Mutex<Vec<TopicInfo>> = Mutex::new(Vec::new());

fn leak(s: &str) -> &'static str {
    Box::leak(s.to_string().into_boxed_str())
}

/// The table of a topic of type base `type_base` (`<namespace>::<Name>/v<N>`) with `fields`
/// after the stamp: laid out as `#[repr(C)]` would, its type name carrying the layout hash.
///
/// # Errors
/// A malformed type base, no field, a field name that is not a C identifier (or `step`, or
/// given twice), an unknown kind.
pub fn declare(
    type_base: &str,
    doc: &str,
    fields: &[FieldDecl<'_>],
) -> Result<TopicInfo, DeclareError> {
    let struct_name = check_type_base(type_base)?;
    if fields.is_empty() {
        return Err(DeclareError::NoFields);
    }
    let mut table = vec![Field {
        name: "step",
        kind: FieldKind::U64,
        offset: 0,
        unit: "step",
        doc: "Step stamp: the virtual step k this sample belongs to (t = k * dt).",
    }];
    let mut at: usize = 8;
    for (index, f) in fields.iter().enumerate() {
        let refuse = |key, message| DeclareError::Field {
            index,
            key,
            message,
        };
        if !is_identifier(f.name) {
            return Err(refuse(
                "name",
                format!(
                    "`{}` is not a C identifier (letters, digits, `_`; not first a digit)",
                    f.name
                ),
            ));
        }
        if !crate::base::topic::field::is_ros2_field_name(f.name) {
            return Err(refuse("name", format!(
                "`{}` is not a field name the record's schema (ROS 2 msg) takes: lower case letters, digits and single underscores, starting with a letter (an FMU role binds a variable of another name with `map`)",
                f.name
            )));
        }
        if table.iter().any(|t| t.name == f.name) {
            return Err(refuse(
                "name",
                if f.name == "step" {
                    "`step` is the stamp every sample begins with; name the field otherwise"
                        .to_string()
                } else {
                    format!("field `{}` is declared twice", f.name)
                },
            ));
        }
        let kind = parse_kind(f.kind).map_err(|m| refuse("kind", m))?;
        let align = kind.scalar_size();
        at = at.next_multiple_of(align);
        table.push(Field {
            name: leak(f.name),
            kind,
            offset: at,
            unit: leak(f.unit),
            doc: leak(f.doc),
        });
        at += align * kind.len();
    }
    let size = at.next_multiple_of(8);
    let hash = layout_hash(type_base, &table, size);
    let type_name = format!("{type_base}/{hash:016x}");
    let mut interned = INTERNED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(known) = interned
        .iter()
        .find(|t| t.type_name == type_name && t.doc == doc && same_docs(t.fields, &table))
    {
        return Ok(*known);
    }
    let fields: &'static [Field] = Box::leak(table.into_boxed_slice());
    let info = TopicInfo {
        struct_name: leak(struct_name),
        type_name: leak(&type_name),
        doc: leak(doc),
        fields,
        size,
    };
    interned.push(info);
    Ok(info)
}

fn same_docs(a: &[Field], b: &[Field]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.unit == y.unit && x.doc == y.doc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::topic::Topic;

    crate::topic! {
        /// A compiled twin of the declared topic below.
        pub struct Twin = "demo::Twin/v1/3a312ab8327c8241" {
            /// a.
            a: f64 = "m",
            /// n.
            n: u32 = "1",
            /// flag.
            on: bool = "1",
            /// v.
            v: [f64; 3] = "m/s",
            /// i.
            i: i64 = "1",
        }
    }

    fn twin_decl() -> Vec<FieldDecl<'static>> {
        vec![
            FieldDecl {
                name: "a",
                kind: "",
                unit: "m",
                doc: "a.",
            },
            FieldDecl {
                name: "n",
                kind: "u32",
                unit: "1",
                doc: "n.",
            },
            FieldDecl {
                name: "on",
                kind: "bool",
                unit: "1",
                doc: "flag.",
            },
            FieldDecl {
                name: "v",
                kind: "[f64; 3]",
                unit: "m/s",
                doc: "v.",
            },
            FieldDecl {
                name: "i",
                kind: "i64",
                unit: "1",
                doc: "i.",
            },
        ]
    }

    #[test]
    fn a_declared_topic_is_the_compiled_one_with_the_same_fields() {
        let info = declare(
            "demo::Twin/v1",
            "A compiled twin of the declared topic below.",
            &twin_decl(),
        )
        .unwrap();
        let row = |f: &Field| (f.name, f.kind, f.offset, f.unit, f.doc.trim());
        assert_eq!(
            info.fields.iter().map(row).collect::<Vec<_>>(),
            Twin::FIELDS.iter().map(row).collect::<Vec<_>>(),
            "names, kinds, offsets, units and docs"
        );
        assert_eq!(info.size, core::mem::size_of::<Twin>());
        assert_eq!(info.type_name, Twin::TYPE_NAME, "same layout hash");
        assert_eq!(info.struct_name, "Twin");
        crate::base::topic::check_type_name::<Twin>().unwrap();
        // Interned: declaring it again gives the same table, not another copy.
        let again = declare(
            "demo::Twin/v1",
            "A compiled twin of the declared topic below.",
            &twin_decl(),
        )
        .unwrap();
        assert!(core::ptr::eq(info.fields, again.fields));
    }

    #[test]
    fn a_reordered_field_changes_the_hash() {
        let mut d = twin_decl();
        d.swap(0, 4);
        let info = declare("demo::Twin/v1", "", &d).unwrap();
        assert_ne!(info.type_name, Twin::TYPE_NAME);
        assert!(info.type_name.starts_with("demo::Twin/v1/"));
    }

    #[test]
    fn bad_declarations_are_named() {
        let f = |name, kind| FieldDecl {
            name,
            kind,
            unit: "1",
            doc: "",
        };
        let err = |d: &[FieldDecl<'_>]| declare("demo::X/v1", "", d).unwrap_err().to_string();
        assert!(err(&[f("2x", "")]).contains("`2x` is not a C identifier"));
        assert!(err(&[f("Speed", "")])
            .contains("`Speed` is not a field name the record's schema (ROS 2 msg) takes"));
        assert!(err(&[f("a__b", "")]).contains("`a__b` is not a field name"));
        assert!(err(&[f("step", "")]).contains("`step` is the stamp"));
        assert!(err(&[f("a", ""), f("a", "")]).contains("field `a` is declared twice"));
        assert!(err(&[f("a", "f32")])
            .contains("kind `f32` is not one of f64 (the default), i64, u64, u32, bool, [f64; N]"));
        assert!(err(&[f("a", "[f64; 0]")]).contains("N in 1..=4096"));
        assert_eq!(
            declare("demo::X/v1", "", &[]).unwrap_err(),
            DeclareError::NoFields
        );
        for bad in [
            "X",
            "demo::X",
            "demo::X/1",
            "demo::X/v",
            "::X/v1",
            "demo::2X/v1",
        ] {
            assert_eq!(
                declare(bad, "", &[f("a", "")]).unwrap_err(),
                DeclareError::TypeName(bad.to_string())
            );
        }
        assert!(matches!(
            declare("demo::X/v1", "", &[f("a", ""), f("b", "u8")]),
            Err(DeclareError::Field {
                index: 1,
                key: "kind",
                ..
            })
        ));
    }

    #[test]
    fn default_type_names_are_camel_case() {
        assert_eq!(default_type_base("mass-state"), "declared::MassState/v1");
        assert_eq!(default_type_base("vdp"), "declared::Vdp/v1");
        assert_eq!(default_type_base("2d_pos"), "declared::T2dPos/v1");
    }
}
