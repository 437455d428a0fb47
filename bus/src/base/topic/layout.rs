//! Layout hash: FNV-1a 64 over the type's base name, every field's name, type and offset, and the size.

use crate::base::topic::Field;

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

fn fnv1a(hash: u64, bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(hash, |h, b| (h ^ u64::from(*b)).wrapping_mul(FNV_PRIME))
}

/// The canonical text the layout hash is computed from:
/// `<base>{name:type@offset;...}size=<bytes>`.
#[must_use]
pub fn layout_text(base_name: &str, fields: &[Field], size: usize) -> String {
    let mut text = String::new();
    text.push_str(base_name);
    text.push('{');
    for f in fields {
        text.push_str(f.name);
        text.push(':');
        f.kind.write_spelling(&mut text);
        text.push('@');
        text.push_str(&f.offset.to_string());
        text.push(';');
    }
    text.push_str("}size=");
    text.push_str(&size.to_string());
    text
}

/// Layout hash of a type: FNV-1a 64 of [`layout_text`].
#[must_use]
pub fn layout_hash(base_name: &str, fields: &[Field], size: usize) -> u64 {
    fnv1a(FNV_OFFSET, layout_text(base_name, fields, size).as_bytes())
}

/// The parts of a bus type name `<namespace>::<Name>/v<N>/<hash16>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TypeNameParts<'a> {
    /// `<namespace>::<Name>/v<N>`: the part the hash does not cover.
    pub base: &'a str,
    /// The 16 hex digits after the last `/`.
    pub hash_hex: &'a str,
}

/// Splits a type name into base and hash; `None` if it does not end in `/<16 hex digits>`.
#[must_use]
pub fn split_type_name(type_name: &str) -> Option<TypeNameParts<'_>> {
    let (base, hash_hex) = type_name.rsplit_once('/')?;
    (hash_hex.len() == 16 && hash_hex.bytes().all(|b| b.is_ascii_hexdigit()))
        .then_some(TypeNameParts { base, hash_hex })
}
