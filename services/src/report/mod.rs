//! After a paper-scenario run: read the record back, compute the paper's measures
//! (stationkeeping envelopes during the turn, effector usage, wake pattern, throttle rise),
//! write `summary.md` and the figures. Pure post-processing: nothing here touches the bus.

pub mod columns;
pub mod figures;
pub mod measures;
pub mod mirror;
pub mod summary;

pub use measures::RunMeasures;
