//! Bus samples: the [`Topic`] trait every sample implements, the [`topic!`](crate::topic!)
//! macro that declares one, its field table ([`field`]), the layout hash its type name
//! carries ([`layout`]), and the C header and Python module made from the tables
//! ([`generate`]).

pub mod field;
pub mod generate;
pub mod layout;

pub mod declared;

pub use field::{Field, FieldKind, FieldType, Value};
pub use layout::{layout_hash, layout_text, split_type_name, TypeNameParts};

/// A bus sample: `#[repr(C)]`, plain old data (only `f64`, `u64`, `i64`, `u32`, `bool`, `[f64; N]` fields;
/// control samples may also carry `[u8; N]` text),
/// starting with its step stamp `step: u64`. Declare one with [`topic!`](macro@crate::topic).
pub trait Topic:
    iceoryx2::prelude::ZeroCopySend + Copy + Default + core::fmt::Debug + Send + 'static
{
    /// iceoryx2 type name `<namespace>::<Name>/v<N>/<hash16>`.
    const TYPE_NAME: &'static str;
    /// One-line description of the sample.
    const DOC: &'static str;
    /// Every field in declaration order; index 0 is the stamp `step`.
    const FIELDS: &'static [Field];

    /// Step stamp: the virtual step k this sample belongs to.
    fn stamp(&self) -> u64;
    /// Sets the step stamp.
    fn set_stamp(&mut self, k: u64);

    /// The Rust struct name.
    #[must_use]
    fn struct_name() -> &'static str {
        let base = split_type_name(Self::TYPE_NAME).map_or(Self::TYPE_NAME, |p| p.base);
        let base = base.rsplit("::").next().unwrap_or(base);
        base.split('/').next().unwrap_or(base)
    }

    /// Layout hash recomputed from [`Topic::FIELDS`] and the size (what the name should carry).
    #[must_use]
    fn computed_layout_hash() -> u64 {
        let base = split_type_name(Self::TYPE_NAME).map_or(Self::TYPE_NAME, |p| p.base);
        layout_hash(base, Self::FIELDS, core::mem::size_of::<Self>())
    }
}

/// The value of one scalar of kind `kind` from its bytes (`scalar_size` of them).
fn decode(kind: FieldKind, b: &[u8]) -> Value {
    let word = |b: &[u8]| <[u8; 8]>::try_from(&b[..8]).expect("an 8-byte scalar");
    match kind {
        FieldKind::F64 | FieldKind::F64Array(_) => Value::F64(f64::from_ne_bytes(word(b))),
        FieldKind::U64 => Value::U64(u64::from_ne_bytes(word(b))),
        FieldKind::I64 => Value::I64(i64::from_ne_bytes(word(b))),
        FieldKind::U32 => Value::U32(u32::from_ne_bytes(
            b[..4].try_into().expect("a 4-byte scalar"),
        )),
        FieldKind::Bool => Value::Bool(b[0] != 0),
        FieldKind::Bytes(_) => Value::U8(b[0]),
    }
}

/// Calls `f(field, element index, value)` for every scalar of the sample `bytes` laid out as
/// `fields` say, stamp included.
///
/// # Panics
/// If a field lies beyond `bytes` (a table that does not describe the sample).
pub fn visit_raw(fields: &[Field], bytes: &[u8], mut f: impl FnMut(&Field, usize, Value)) {
    for field in fields {
        let size = field.kind.scalar_size();
        for i in 0..field.kind.len() {
            let at = field.offset + i * size;
            f(field, i, decode(field.kind, &bytes[at..at + size]));
        }
    }
}

/// Calls `f(field, element index, value)` for every scalar of `sample`, stamp included.
pub fn visit_values<T: Topic>(sample: &T, mut f: impl FnMut(&Field, usize, Value)) {
    let base = core::ptr::from_ref(sample).cast::<u8>();
    for field in T::FIELDS {
        let size = field.kind.scalar_size();
        for i in 0..field.kind.len() {
            let at = field.offset + i * size;
            debug_assert!(at + size <= core::mem::size_of::<T>());
            let mut b = [0u8; 8];
            // SAFETY: `at .. at + size` lies inside the struct (offset_of! plus element index
            // < len) and inside one field (the table is generated from the struct declaration
            // by `topic!`), whose bytes are initialised plain data; no padding is read.
            unsafe { core::ptr::copy_nonoverlapping(base.add(at), b.as_mut_ptr(), size) };
            f(field, i, decode(field.kind, &b));
        }
    }
}

/// What the bus refuses in a sample before it is sent: a float that is not finite, or a
/// `bool` byte other than 0 and 1.
#[derive(Debug, Clone, PartialEq)]
pub struct BadValue {
    /// The field, with `[i]` for an array element.
    pub field: String,
    /// The value as read (`NaN`, `inf`, `bool byte 7`).
    pub value: String,
}

/// The first value of the sample `bytes` (laid out as `fields`) the bus refuses: see [`BadValue`].
#[must_use]
pub fn first_bad_value(fields: &[Field], bytes: &[u8]) -> Option<BadValue> {
    let mut found = None;
    visit_raw(fields, bytes, |field, i, v| {
        if found.is_some() {
            return;
        }
        let name = || {
            if field.kind.len() > 1 {
                format!("{}[{i}]", field.name)
            } else {
                field.name.to_string()
            }
        };
        match v {
            Value::F64(x) if !x.is_finite() => {
                found = Some(BadValue {
                    field: name(),
                    value: x.to_string(),
                });
            }
            Value::Bool(_) => {
                let byte = bytes[field.offset];
                if byte > 1 {
                    found = Some(BadValue {
                        field: name(),
                        value: format!("bool byte {byte}"),
                    });
                }
            }
            _ => {}
        }
    });
    found
}

/// The first non-finite float in `sample`: field and element index.
#[must_use]
pub fn first_non_finite<T: Topic>(sample: &T) -> Option<(&'static Field, usize)> {
    let base = core::ptr::from_ref(sample).cast::<u8>();
    for field in T::FIELDS {
        if !matches!(field.kind, FieldKind::F64 | FieldKind::F64Array(_)) {
            continue;
        }
        for i in 0..field.kind.len() {
            // SAFETY: as in `visit_values`: an f64 at an offset inside the struct.
            let v = unsafe {
                base.add(field.offset + i * 8)
                    .cast::<f64>()
                    .read_unaligned()
            };
            if !v.is_finite() {
                return Some((field, i));
            }
        }
    }
    None
}

/// Declares a bus sample: the `#[repr(C)]` struct (with `step: u64` added first), its
/// `ZeroCopySend` impl carrying the type name, and its [`Topic`] impl with the field table.
///
/// ```
/// lockstep::topic! {
///     /// Position of a test mass.
///     pub struct Mass = "demo::Mass/v1/0000000000000000" {
///         /// Position along x, inertial frame.
///         pos_m: f64 = "m",
///     }
/// }
/// # use lockstep::Topic;
/// assert_eq!(Mass::FIELDS[1].name, "pos_m");
/// ```
#[macro_export]
macro_rules! topic {
    (
        $(#[doc = $sdoc:literal])*
        $vis:vis struct $name:ident = $type_name:literal {
            $(
                $(#[doc = $fdoc:literal])*
                $field:ident : $fty:ty = $unit:literal
            ),* $(,)?
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[repr(C)]
        $vis struct $name {
            /// Step stamp: the virtual step k this sample belongs to (t = k * dt).
            pub step: u64,
            $(
                $(#[doc = $fdoc])*
                #[doc = concat!("\n\nUnit: ", $unit, ".")]
                pub $field: $fty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                // SAFETY: every field is f64, u64, i64, u32, bool or an array of them, for which all-zero bits are valid.
                unsafe { core::mem::zeroed() }
            }
        }

        // SAFETY: `#[repr(C)]`, only plain numeric fields (enforced by `FieldType` bounds in the
        // field table), no pointers; the type name carries the layout hash.
        unsafe impl $crate::iceoryx2::prelude::ZeroCopySend for $name {
            unsafe fn type_name() -> &'static str {
                $type_name
            }
        }

        impl $crate::base::topic::Topic for $name {
            const TYPE_NAME: &'static str = $type_name;
            const DOC: &'static str = concat!($($sdoc),*);
            const FIELDS: &'static [$crate::base::topic::Field] = &[
                $crate::base::topic::Field {
                    name: "step",
                    kind: $crate::base::topic::FieldKind::U64,
                    offset: core::mem::offset_of!($name, step),
                    unit: "step",
                    doc: "Step stamp: the virtual step k this sample belongs to (t = k * dt).",
                },
                $(
                    $crate::base::topic::Field {
                        name: stringify!($field),
                        kind: <$fty as $crate::base::topic::FieldType>::KIND,
                        offset: core::mem::offset_of!($name, $field),
                        unit: $unit,
                        doc: concat!($($fdoc),*),
                    },
                )*
            ];

            fn stamp(&self) -> u64 {
                self.step
            }

            fn set_stamp(&mut self, k: u64) {
                self.step = k;
            }
        }
    };
}

/// Checks that the hash in `T`'s type name is the one its field table gives; the error names
/// the type and both hashes.
pub fn check_type_name<T: Topic>() -> Result<(), String> {
    let parts = split_type_name(T::TYPE_NAME).ok_or_else(|| {
        format!(
            "type name {} does not end in /<16 hex digits>",
            T::TYPE_NAME
        )
    })?;
    let computed = format!("{:016x}", T::computed_layout_hash());
    if parts.hash_hex == computed {
        Ok(())
    } else {
        Err(format!(
            "stale layout hash in type name {}: the name says {}, the field table gives {computed}",
            T::TYPE_NAME,
            parts.hash_hex
        ))
    }
}
