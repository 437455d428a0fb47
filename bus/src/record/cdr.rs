//! A record message is the sample's bytes behind the 4-byte CDR encapsulation header: that
//! is a correct CDR encoding only if the `#[repr(C)]` layout of the type *is* plain CDR
//! (XCDR1, little endian): every field at the offset CDR's alignment rule gives it (a
//! primitive aligned to its own size, counted from the end of the header; a fixed array
//! aligned to its element), in declaration order, with nothing after the last field but the
//! struct's trailing padding. [`check_layout`] verifies that from the field table (the
//! recorder refuses a type that fails it) and [`encode`] is an independent CDR encoder over
//! the values, which the tests compare with [`sample_bytes`] for every type.

use crate::base::topic::generate::TopicInfo;
use crate::base::topic::{visit_values, FieldKind, Topic, Value};

/// The CDR encapsulation header of a plain little-endian message (`CDR_LE`, options 0).
#[cfg(target_endian = "little")]
pub const CDR_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// The CDR encapsulation header of a plain big-endian message (`CDR_BE`, options 0).
#[cfg(target_endian = "big")]
pub const CDR_HEADER: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

/// A type whose `#[repr(C)]` layout is not its plain CDR encoding.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CdrError {
    /// A field is not where CDR puts it.
    #[error("{type_name}: field `{field}` is at offset {offset}, plain CDR puts it at {cdr}; the record cannot carry this layout as CDR")]
    Offset {
        /// The type.
        type_name: String,
        /// The field.
        field: String,
        /// Its offset in the struct.
        offset: usize,
        /// Its offset in CDR.
        cdr: usize,
    },
    /// The struct has more than trailing padding after its last field.
    #[error("{type_name}: {size} bytes, but its fields end at {end}")]
    Size {
        /// The type.
        type_name: String,
        /// `size_of`.
        size: usize,
        /// End of the last field in CDR.
        end: usize,
    },
    /// A field name that ROS 2 message definitions do not accept.
    #[error("{type_name}: field `{field}` is not a ROS 2 field name (lower case letters, digits and single underscores, starting with a letter)")]
    FieldName {
        /// The type.
        type_name: String,
        /// The field.
        field: String,
    },
}

/// CDR offsets of a sequence of field kinds, and the end of the last one.
#[must_use]
pub fn cdr_offsets(kinds: impl IntoIterator<Item = FieldKind>) -> (Vec<usize>, usize) {
    let mut at = 0usize;
    let offsets = kinds
        .into_iter()
        .map(|k| {
            let align = k.scalar_size();
            at = at.div_ceil(align) * align;
            let here = at;
            at += k.len() * k.scalar_size();
            here
        })
        .collect();
    (offsets, at)
}

pub use crate::base::topic::field::is_ros2_field_name;

/// Checks that the layout of `t` is its plain CDR encoding (see the module doc).
pub fn check_layout(t: &TopicInfo) -> Result<(), CdrError> {
    let (offsets, end) = cdr_offsets(t.fields.iter().map(|f| f.kind));
    for (f, cdr) in t.fields.iter().zip(offsets) {
        if f.offset != cdr {
            return Err(CdrError::Offset {
                type_name: t.type_name.to_string(),
                field: f.name.to_string(),
                offset: f.offset,
                cdr,
            });
        }
        if !is_ros2_field_name(f.name) {
            return Err(CdrError::FieldName {
                type_name: t.type_name.to_string(),
                field: f.name.to_string(),
            });
        }
    }
    // Only the struct's trailing padding (to its 8-byte alignment) may follow.
    if end > t.size || t.size - end >= 8 {
        return Err(CdrError::Size {
            type_name: t.type_name.to_string(),
            size: t.size,
            end,
        });
    }
    Ok(())
}

/// Calls `copy(a, b)` for each run `[a, b)` of consecutive field bytes of a sample laid out
/// as `fields` (the padding between runs is never in one).
fn field_runs(fields: &[crate::base::topic::Field], mut copy: impl FnMut(usize, usize)) {
    let mut run: Option<(usize, usize)> = None;
    for f in fields {
        let (a, b) = (f.offset, f.offset + f.kind.len() * f.kind.scalar_size());
        run = match run {
            Some((s, e)) if e == a => Some((s, b)),
            Some((s, e)) => {
                copy(s, e);
                Some((a, b))
            }
            None => Some((a, b)),
        };
    }
    if let Some((s, e)) = run {
        copy(s, e);
    }
}

/// Copies the bytes of every field of `sample` to the same offsets of `out` (`size_of::<T>()`
/// bytes); the padding bytes of `out` are left as they are (zero, when `out` was zeroed).
/// Allocation-free: consecutive fields are copied as one run.
pub fn copy_fields<T: Topic>(sample: &T, out: &mut [u8]) {
    assert_eq!(out.len(), core::mem::size_of::<T>());
    let base = core::ptr::from_ref(sample).cast::<u8>();
    field_runs(T::FIELDS, |a, b| {
        // SAFETY: [a, b) covers initialised fields inside the struct (offsets and sizes from
        // the field table `topic!` generates), never its padding.
        let src = unsafe { core::slice::from_raw_parts(base.add(a), b - a) };
        out[a..b].copy_from_slice(src);
    });
}

/// As [`copy_fields`] for a sample given as bytes laid out as `fields` (a declared topic's).
pub fn copy_fields_raw(fields: &[crate::base::topic::Field], sample: &[u8], out: &mut [u8]) {
    field_runs(fields, |a, b| out[a..b].copy_from_slice(&sample[a..b]));
}

/// The sample's bytes, padding as zero (what a record message carries behind its header).
#[must_use]
pub fn sample_bytes<T: Topic>(sample: &T) -> Vec<u8> {
    let mut out = vec![0u8; core::mem::size_of::<T>()];
    copy_fields(sample, &mut out);
    out
}

/// An independent plain CDR encoder (XCDR1, host endianness, no header): the values of
/// `sample` in field order, each aligned to its size. Used to prove [`sample_bytes`] is CDR.
#[must_use]
pub fn encode<T: Topic>(sample: &T) -> Vec<u8> {
    let mut out = Vec::new();
    let mut put = |bytes: &[u8]| {
        let align = bytes.len();
        while out.len() % align != 0 {
            out.push(0);
        }
        out.extend_from_slice(bytes);
    };
    visit_values(sample, |_, _, v| match v {
        Value::F64(x) => put(&x.to_ne_bytes()),
        Value::U64(x) => put(&x.to_ne_bytes()),
        Value::I64(x) => put(&x.to_ne_bytes()),
        Value::Bool(x) => put(&[u8::from(x)]),
        Value::U32(x) => put(&x.to_ne_bytes()),
        Value::U8(x) => put(&[x]),
    });
    out
}

/// A sample of `T` whose every scalar is distinct and non-zero (from `seed`): the test value
/// of the CDR proof.
#[must_use]
pub fn distinct_sample<T: Topic>(seed: u64) -> T {
    let mut sample = T::default();
    let base = core::ptr::from_mut(&mut sample).cast::<u8>();
    let mut n = seed;
    for f in T::FIELDS {
        for i in 0..f.kind.len() {
            n += 1;
            let at = f.offset + i * f.kind.scalar_size();
            // SAFETY: writes a scalar of the field's kind at its place inside the struct.
            unsafe {
                match f.kind {
                    FieldKind::F64 | FieldKind::F64Array(_) => {
                        base.add(at).cast::<f64>().write_unaligned(n as f64 + 0.5)
                    }
                    FieldKind::U64 => base.add(at).cast::<u64>().write_unaligned(n << 20 | n),
                    FieldKind::I64 => base
                        .add(at)
                        .cast::<i64>()
                        .write_unaligned(-((n << 20 | n) as i64)),
                    FieldKind::Bool => base.add(at).cast::<bool>().write(n % 2 == 1),
                    FieldKind::U32 => base.add(at).cast::<u32>().write_unaligned(n as u32 | 1),
                    FieldKind::Bytes(_) => base.add(at).write((n % 250) as u8 + 1),
                }
            }
        }
    }
    sample
}

/// Checks [`check_layout`] and that [`sample_bytes`] equals [`encode`] (up to the trailing
/// padding) for a sample with distinct values: the per-type proof that the record's messages
/// are CDR.
pub fn prove<T: Topic>() -> Result<(), String> {
    check_layout(&TopicInfo::of::<T>()).map_err(|e| e.to_string())?;
    let s: T = distinct_sample(7);
    let (bytes, cdr) = (sample_bytes(&s), encode(&s));
    if bytes.len() < cdr.len() || bytes[..cdr.len()] != cdr[..] {
        return Err(format!(
            "{}: the sample's bytes are not its CDR encoding",
            T::TYPE_NAME
        ));
    }
    if bytes[cdr.len()..].iter().any(|b| *b != 0) {
        return Err(format!(
            "{}: non-zero bytes after the CDR end",
            T::TYPE_NAME
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::topic! {
        /// A float, a u32 (padding after it) and an array.
        pub struct Padded = "test::Padded/v1/0000000000000000" {
            /// A float.
            x: f64 = "1",
            /// A count.
            n: u32 = "1",
            /// Two floats.
            a: [f64; 2] = "1",
            /// A last count (trailing padding).
            m: u32 = "1",
        }
    }

    crate::topic! {
        /// Two u32 in a row: no padding between them.
        pub struct Packed = "test::Packed/v1/0000000000000000" {
            /// A count.
            n: u32 = "1",
            /// Another.
            m: u32 = "1",
        }
    }

    #[test]
    fn repr_c_with_padding_is_plain_cdr() {
        prove::<Padded>().unwrap();
        prove::<Packed>().unwrap();
        let s: Padded = distinct_sample(1);
        let b = sample_bytes(&s);
        // The padding after `n` (bytes 20..24) and at the end (44..48) is zero.
        assert_eq!(core::mem::size_of::<Padded>(), 48);
        assert_eq!(&b[20..24], &[0; 4]);
        assert_eq!(&b[44..48], &[0; 4]);
        assert_eq!(encode(&s).len(), 44);
    }

    #[test]
    fn a_layout_cdr_does_not_give_is_refused_naming_the_field() {
        static FIELDS: [crate::base::topic::Field; 2] = [
            crate::base::topic::Field {
                name: "step",
                kind: FieldKind::U64,
                offset: 0,
                unit: "step",
                doc: "",
            },
            crate::base::topic::Field {
                name: "x",
                kind: FieldKind::F64,
                offset: 16,
                unit: "1",
                doc: "",
            },
        ];
        let info = TopicInfo {
            struct_name: "Gap",
            type_name: "t::Gap/v1/0",
            doc: "",
            fields: &FIELDS,
            size: 24,
        };
        let e = check_layout(&info).unwrap_err().to_string();
        assert!(
            e.contains("field `x` is at offset 16, plain CDR puts it at 8"),
            "{e}"
        );
        assert!(!is_ros2_field_name("Bad"));
        assert!(!is_ros2_field_name("a__b"));
        assert!(!is_ros2_field_name("a_"));
        assert!(is_ros2_field_name("pos_i_m"));
    }
}
