//! What every layer above uses: the sample ([`topic`]), the clear failure ([`fault`]), the
//! names an application gives its files and services ([`names`]), one run's iceoryx2
//! isolation ([`isolation`]), wall-clock pacing ([`progress`]), and the ownership checks on
//! files a run trusts ([`trust`]).

pub mod fault;
pub mod isolation;
pub mod names;
pub mod progress;
pub mod topic;
pub mod trust;
