//! The fixture topics carry their current layout hash, and the reordered twin differs.

use crate::support::fixtures::{FixControl, FixPlantState, FixPlantStateReordered, FixReference};
use lockstep::base::topic::{check_type_name, split_type_name, Topic};

#[test]
fn fixture_type_names_carry_current_hashes() {
    let errors: Vec<String> = [
        check_type_name::<FixReference>(),
        check_type_name::<FixControl>(),
        check_type_name::<FixPlantState>(),
        check_type_name::<FixPlantStateReordered>(),
    ]
    .into_iter()
    .filter_map(Result::err)
    .collect();
    assert!(errors.is_empty(), "{errors:#?}");
}

#[test]
fn reordered_layout_has_same_base_and_another_hash() {
    let a = split_type_name(FixPlantState::TYPE_NAME).unwrap();
    let b = split_type_name(FixPlantStateReordered::TYPE_NAME).unwrap();
    assert_eq!(a.base, b.base);
    assert_ne!(a.hash_hex, b.hash_hex);
    assert_eq!(
        core::mem::size_of::<FixPlantState>(),
        core::mem::size_of::<FixPlantStateReordered>()
    );
}
