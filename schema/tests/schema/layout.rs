//! The layout hash in every type name matches the one recomputed from its field table.

use lockstep::base::topic::{layout_hash, split_type_name, FieldKind, Topic};
use lockstep::transport::control::{Ack, Tick};
use refuel_schema::products::product_topics;

#[test]
fn every_product_type_name_carries_its_current_layout_hash() {
    for t in product_topics() {
        let parts = split_type_name(t.type_name)
            .unwrap_or_else(|| panic!("type name {} lacks /<hash16>", t.type_name));
        let computed = format!("{:016x}", layout_hash(parts.base, t.fields, t.size));
        assert_eq!(
            parts.hash_hex, computed,
            "stale layout hash in type name {}: the field table gives {computed}",
            t.type_name
        );
    }
}

#[test]
fn hash_changes_when_two_fields_of_the_same_size_swap() {
    let mut fields = Tick::FIELDS.to_vec();
    let (a, b) = (fields[1].offset, fields[2].offset);
    fields[1].offset = b;
    fields[2].offset = a;
    let size = core::mem::size_of::<Tick>();
    assert_ne!(
        layout_hash("lockstep::Tick/v1", Tick::FIELDS, size),
        layout_hash("lockstep::Tick/v1", &fields, size)
    );
}

#[test]
fn field_table_matches_struct_offsets_and_stamp_comes_first() {
    assert_eq!(Ack::FIELDS[0].name, "step");
    assert_eq!(Ack::FIELDS[0].offset, 0);
    let message = Ack::FIELDS.iter().find(|f| f.name == "message").unwrap();
    assert_eq!(message.kind, FieldKind::Bytes(1024));
    assert_eq!(message.offset, core::mem::offset_of!(Ack, message));
    let end = Ack::FIELDS
        .iter()
        .map(|f| f.offset + f.kind.len() * f.kind.scalar_size())
        .max();
    assert_eq!(end, Some(core::mem::size_of::<Ack>()));
    assert_eq!(Tick::struct_name(), "Tick");
}
