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
//! - [`App`] is the command line an application completes with its registry and its own
//!   verbs: `run` (the launcher: one process per role, the scheduler, the recorder),
//!   `status`, `swap`. [`prelude`] has what a service author needs.
//! - A scenario's `[groups]` (or `run --groups`) puts roles into one process each group,
//!   run in stage order by direct calls, the record unchanged.
//!
//! ## The layers, in the order a step flows
//!
//! | folder | what |
//! |---|---|
//! | `platform/` | POSIX shared memory, CPU pinning, `/proc` |
//! | `base/` | the sample ([`topic!`]), faults, names, a run's isolation, pacing, trust |
//! | `transport/` | the shared words, iceoryx2 ports, mailboxes, control samples |
//! | `wait/` | spin, block, hybrid, futex, auto |
//! | `record/` | the record format (MCAP, CSV), read without a running bus |
//! | `step/` | the [`Participant`] trait and the `Stepper` seam every runner drives; raw participants on declared topics |
//! | `fmu/` | FMU roles: an FMI 2.0 / 3.0 co-simulation FMU as a raw participant |
//! | `app/` | an application: its namespace and registry of services |
//! | `scenario/` | the scenario file: roles, declared topics, stages, run settings |
//! | `dataflow/` | the step protocol: the release gate and each role's lane |
//! | `assembly/` | steppers built from a scenario; every role in one process |
//! | `testing/` | fault injection for tests (hidden) |
//! | `serve/` | the participant process: its loop and its statistics |
//! | `scheduler/` | virtual time, boundaries, swaps, restarts, dead peers |
//! | `launcher/` | spawning, supervision, restarts, pinned inputs, logs |
//! | `cli/` | the command line's verbs, and the live tools |
//! | `ffi/` | the C ABI for participants in C and Python |
//!
//! The bus knows nothing of any application: the [`Namespace`] an application gives names
//! its files, services and messages.
#![warn(missing_docs)]

// The layers, bottom-up. Those inside the API are `#[doc(hidden)]`: the bus's contract
// tests, benchmarks and sibling crates reach them; a service author needs only the
// prelude and the re-exports below (`cargo doc -p lockstep` shows those and the
// documented modules).

// POSIX shared memory, CPU pinning, /proc.
#[doc(hidden)]
pub mod platform;

// The sample, faults, names, a run's isolation, pacing, trust.
#[doc(hidden)]
pub mod base;

// Shared words, iceoryx2 ports, mailboxes, control samples.
#[doc(hidden)]
pub mod transport;

// Wait strategies.
pub mod wait;

// The record format, read without a running bus.
pub mod record;

// The Participant trait and the Stepper seam.
#[doc(hidden)]
pub mod step;

// FMU roles (FMI 2.0 and 3.0 co-simulation).
pub mod fmu;

// An application: namespace and registry.
#[doc(hidden)]
pub mod app;

// The scenario file.
pub mod scenario;

// The step protocol: release gate and lanes.
#[doc(hidden)]
pub mod dataflow;

// Steppers from a scenario; every role in one process.
#[doc(hidden)]
pub mod assembly;

// Fault injection for tests.
#[doc(hidden)]
pub mod testing;

// The participant process.
#[doc(hidden)]
pub mod serve;

// The scheduler process.
#[doc(hidden)]
pub mod scheduler;

// Spawning, supervision, restarts.
#[doc(hidden)]
pub mod launcher;

// The command line.
pub mod cli;

// The C ABI.
pub mod ffi;

pub mod prelude;

pub use app::registry::Registry;
pub use app::App;
pub use base::fault::{Fault, FaultKind};
pub use base::isolation::BusIsolation;
pub use base::names::Namespace;
pub use base::topic::{self, Field, FieldKind, Topic, Value};
pub use platform::shm::ShmError;
pub use scenario::Scenario;
pub use step::participant::{BuildContext, BuildError, InputSet, Participant, StepError};
pub use wait::WaitStrategy;

#[doc(hidden)]
pub use iceoryx2;
