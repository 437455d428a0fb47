//! Control design and runtime pieces shared by the tanker autopilot and the receiver
//! stationkeeping controller.
//!
//! - [`care`]: the continuous algebraic Riccati equation (matrix sign function + Newton-Kleinman).
//! - [`lqi`]: LQR with integral action on the plant augmented with tracking-error integrals.
//! - [`report`]: the JSON design dump of one scheduling point.
//! - [`schedule`]: the scheduled laws on (airspeed, yaw rate), allocation-free at run time:
//!   [`envelope_lqi`] (trims over the envelope from [`trim_table`], gains over |yaw rate|,
//!   left turns by [`mirror`] symmetry) and the clamped 2 x 2 [`grid`].
//! - [`envelope`]: the envelope the scheduled controllers are valid in, and its check.
//! - [`filter`]: chains of first-order lags (command shaping and scheduling filters).

pub mod care;
pub mod envelope;
pub mod envelope_lqi;
pub mod filter;
pub mod grid;
pub mod lqi;
pub mod mirror;
pub mod report;
pub mod schedule;
pub mod trim_table;
