//! The fixture's recorded types are plain CDR in memory (the record's messages are their
//! bytes behind the CDR header).

use crate::support::fixtures::{FixControl, FixPlantState, FixReference};
use lockstep::record::cdr::prove;

#[test]
fn every_fixture_type_is_plain_cdr() {
    assert_eq!(prove::<FixReference>(), Ok(()));
    assert_eq!(prove::<FixControl>(), Ok(()));
    assert_eq!(prove::<FixPlantState>(), Ok(()));
}
