//! Control design and runtime pieces shared by the tanker autopilot and the receiver
//! stationkeeping controller.
//!
//! - [`care`]: the continuous algebraic Riccati equation (matrix sign function + Newton-Kleinman).
//! - [`lqi`]: LQR with integral action on the plant augmented with tracking-error integrals.
//! - [`report`]: the JSON design dump of one scheduling point.
//! - [`schedule`]: bilinear gain scheduling on (airspeed, yaw rate), allocation-free at run time.
//! - [`filter`]: chains of first-order lags (command shaping and scheduling filters).

pub mod care;
pub mod filter;
pub mod lqi;
pub mod report;
pub mod schedule;
