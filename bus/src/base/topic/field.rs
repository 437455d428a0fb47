//! The field table: one row per struct field, from which every derived artefact is made.

/// The type of one field of a bus sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldKind {
    /// `f64`, IEEE 754 binary64.
    F64,
    /// `u64`.
    U64,
    /// `i64`.
    I64,
    /// `u32`.
    U32,
    /// `bool`: one byte, 0 or 1.
    Bool,
    /// `[f64; N]`.
    F64Array(usize),
    /// `[u8; N]`: text (UTF-8, NUL-padded); only in control samples, never recorded.
    Bytes(usize),
}

impl FieldKind {
    /// Number of scalar values in the field (1, or N for an array).
    #[must_use]
    pub const fn len(self) -> usize {
        match self {
            FieldKind::F64Array(n) | FieldKind::Bytes(n) => n,
            _ => 1,
        }
    }

    /// Always false: a field holds at least one value (zero-length arrays are refused at compile time).
    #[must_use]
    pub const fn is_empty(self) -> bool {
        false
    }

    /// Size of one scalar in bytes.
    #[must_use]
    pub const fn scalar_size(self) -> usize {
        match self {
            FieldKind::U32 => 4,
            FieldKind::Bytes(_) | FieldKind::Bool => 1,
            _ => 8,
        }
    }

    /// Spelling used in the layout hash and in declared topics: `f64`, `u64`, `i64`, `u32`,
    /// `bool`, `[f64;N]`, `[u8;N]`.
    pub fn write_spelling(self, out: &mut String) {
        match self {
            FieldKind::F64 => out.push_str("f64"),
            FieldKind::U64 => out.push_str("u64"),
            FieldKind::I64 => out.push_str("i64"),
            FieldKind::U32 => out.push_str("u32"),
            FieldKind::Bool => out.push_str("bool"),
            FieldKind::F64Array(n) => out.push_str(&format!("[f64;{n}]")),
            FieldKind::Bytes(n) => out.push_str(&format!("[u8;{n}]")),
        }
    }
}

/// A Rust type that may be a bus sample field.
pub trait FieldType: Copy {
    /// The field kind of this type.
    const KIND: FieldKind;
}

impl FieldType for f64 {
    const KIND: FieldKind = FieldKind::F64;
}
impl FieldType for u64 {
    const KIND: FieldKind = FieldKind::U64;
}
impl FieldType for i64 {
    const KIND: FieldKind = FieldKind::I64;
}
impl FieldType for u32 {
    const KIND: FieldKind = FieldKind::U32;
}
impl FieldType for bool {
    const KIND: FieldKind = FieldKind::Bool;
}
impl<const N: usize> FieldType for [f64; N] {
    const KIND: FieldKind = {
        assert!(N > 0, "a bus array field needs at least one element");
        FieldKind::F64Array(N)
    };
}

impl<const N: usize> FieldType for [u8; N] {
    const KIND: FieldKind = {
        assert!(N > 0, "a bus byte field needs at least one element");
        FieldKind::Bytes(N)
    };
}

/// One field of a bus sample: name, type, byte offset, unit and documentation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    /// Rust field name (also the CSV column, C member and Python field name).
    pub name: &'static str,
    /// Field type.
    pub kind: FieldKind,
    /// Byte offset inside the `#[repr(C)]` struct (`core::mem::offset_of!`).
    pub offset: usize,
    /// Unit, SI (`"m"`, `"rad/s"`, `"1"` for dimensionless, `"step"` for counters).
    pub unit: &'static str,
    /// Documentation: meaning and frame.
    pub doc: &'static str,
}

/// One scalar read out of a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A float.
    F64(f64),
    /// An unsigned 64-bit integer.
    U64(u64),
    /// A signed 64-bit integer.
    I64(i64),
    /// An unsigned 32-bit integer.
    U32(u32),
    /// A boolean.
    Bool(bool),
    /// One byte of a text field.
    U8(u8),
}

/// Whether `name` is a valid ROS 2 message field name (the record's schema takes no other).
#[must_use]
pub fn is_ros2_field_name(name: &str) -> bool {
    let b = name.as_bytes();
    !b.is_empty()
        && b[0].is_ascii_lowercase()
        && b.iter()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == b'_')
        && !name.contains("__")
        && !name.ends_with('_')
}
