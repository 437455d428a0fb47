//! Every sample type refuel records is plain little-endian CDR as laid out in memory (the
//! record's messages are the samples' bytes behind the CDR header): its fields sit where CDR
//! puts them, and an independent CDR encoding of a sample with distinct values equals its
//! bytes.

use lockstep::record::cdr::prove;
use refuel_schema::physics::{
    ReceiverControl, ReceiverState, Reference, TankerControl, TankerState, Wake,
};

#[test]
fn every_recorded_type_is_plain_cdr() {
    for (name, result) in [
        ("Reference", prove::<Reference>()),
        ("TankerControl", prove::<TankerControl>()),
        ("TankerState", prove::<TankerState>()),
        ("ReceiverControl", prove::<ReceiverControl>()),
        ("ReceiverState", prove::<ReceiverState>()),
        ("Wake", prove::<Wake>()),
    ] {
        assert_eq!(result, Ok(()), "{name}");
    }
}

/// ReceiverControl ends in a u32: the struct has 4 bytes of trailing padding, which CDR
/// does not have and the message carries as zeros.
#[test]
fn a_trailing_u32_leaves_only_zero_padding() {
    let c: ReceiverControl = lockstep::record::cdr::distinct_sample(3);
    let bytes = lockstep::record::cdr::sample_bytes(&c);
    let cdr = lockstep::record::cdr::encode(&c);
    assert_eq!(bytes.len() - cdr.len(), 4);
    assert_eq!(&bytes[cdr.len()..], &[0, 0, 0, 0]);
}
