//! # lockstep: a deterministic simulation bus on iceoryx2 shared memory
//!
//! A scheduler drives plant and controller processes in lockstep; each publishes one
//! fixed-layout `#[repr(C)]` sample per step, stamped with the step, through iceoryx2's
//! zero-copy publish-subscribe. The same scenario gives byte-identical records whatever the
//! process timing, the wait strategy or the transport (every role in one process, or one
//! process per role), and a role's process can be swapped live, shadowed, or replaced after
//! a crash without a bit of the record changing.
//!
//! ## A tour
//!
//! - [`topic!`] declares a sample: the struct, its field table ([`Topic::FIELDS`]) and a
//!   layout hash in its type name, from which the record's columns, the NaN check, the C
//!   header and the Python module are made ([`topic::generate`]).
//! - A service implements [`Participant`]: `build` from its typed parameters, `step(k,
//!   inputs) -> output`, `restore` from its last output (its complete state on the bus).
//!   [`Registry::register`] names it.
//! - A [`Scenario`] file names the roles, the service each runs, the topics they read and
//!   write, the stage order, and the run's settings.
//! - [`cli::App`] is the command line an application completes with its registry and its
//!   own verbs: `run` (the launcher: one process per role, the scheduler, the recorder),
//!   `status`, `swap`.
//! - Inside: [`scheduler`] (step boundaries, swaps, restarts, dead peers), [`dataflow`]
//!   (the step protocol in shared words), [`wait`] (spin, block, hybrid, futex),
//!   [`service_loop`] (the participant process), [`recorder`] and [`record`] (the recorder
//!   and its MCAP record, read back and exported as CSV), [`mailbox`]
//!   (last samples for takeover), [`in_process`] (every role in one process).
//!
//! The bus knows nothing of any application: the [`Namespace`] an application gives names
//! its files, services and messages.
#![warn(missing_docs)]

pub mod abandoned;
pub mod app;
pub mod assemble;
pub mod cli;
pub mod control;
pub mod dataflow;
pub mod fault;
pub mod ffi;
pub mod foreign;
pub mod in_process;
pub mod isolation;
pub mod launcher;
pub mod live;
pub mod logs;
pub mod mailbox;
pub mod names;
pub mod participant;
mod phase_fault;
pub mod pin;
pub mod pinned;
pub mod ports;
pub mod process;
pub mod progress;
pub mod protocol;
pub mod record;
pub mod recorder;
pub mod registry;
pub mod scenario;
pub mod scheduler;
pub(crate) mod segment;
pub mod service_loop;
pub mod shadow;
pub(crate) mod shm;
pub(crate) mod spawn;
pub mod start_over;
mod start_watch;
pub mod stats;
pub mod stepper;
pub(crate) mod supervisor;
#[cfg(test)]
mod testkit;
pub mod topic;
pub mod trust;
pub mod wait;
pub mod words;

pub use fault::{Fault, FaultKind};
pub use isolation::BusIsolation;
pub use names::Namespace;
pub use participant::{BuildContext, BuildError, InputSet, Participant, StepError};
pub use registry::Registry;
pub use scenario::Scenario;
pub use shm::ShmError;
pub use topic::{Field, FieldKind, Topic, Value};
pub use wait::WaitStrategy;

#[doc(hidden)]
pub use iceoryx2;
