//! Shared helpers of the refuel benchmark binaries.
//!
//! - [`clock`]: a system-wide monotonic clock in integer nanoseconds, readable in every process,
//!   so a one-way latency can be measured across a process boundary.
//! - [`latency`]: an hdrhistogram of latencies in ns, its percentile summary and rate.
//! - [`hgrm`]: the HdrHistogram percentile-distribution text format (`.hgrm`).
//! - [`report`]: prints a measurement, writes its `.hgrm` file and appends a row to the
//!   run's `summary.tsv`, from which `scripts/bench-bus.sh` builds the markdown table.
//! - [`futex`]: raw Linux futex wait/wake on a shared `AtomicU32`.
//! - [`iox`]: a per-run iceoryx2 prefix and root path, and its removal.
//! - [`args`]: the clap arguments every benchmark binary shares.
//! - [`fuzz`]: the proptest-driven fuzzer of scenario and data files (`fuzz_inputs`).
#![warn(missing_docs)]

pub mod args;
pub mod clock;
pub mod futex;
pub mod fuzz;
pub mod hgrm;
pub mod iox;
pub mod latency;
pub mod report;
