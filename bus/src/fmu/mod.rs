//! FMU roles: `[roles.<r>] fmu = "model.fmu"` serves a role with an FMI 2.0 or 3.0
//! co-simulation FMU ([`lockstep_fmi`]) in a process of its own, on declared topics.
//!
//! ```toml
//! [roles.plant]
//! fmu = "VanDerPol.fmu"        # relative to the scenario
//! reads = ["control"]          # each FMU input is fed by the read field of its name
//! writes = "vdp"               # a declared topic: each field (but `step`) is the FMU variable of its name
//! map = { u = "control.force" }   # FMU variable = "topic.field" where the names differ
//! params = { mu = 1.5 }        # start values, by name: the modelDescription's type and range checked
//! leads = true                 # the default for an FMU: a plant (doStep(t_k, dt), outputs stamped k + 1)
//! ```
//!
//! A plant (`leads`) publishes its initial outputs (after initialisation at t = 0) at step 0;
//! at step k it sets its inputs from the samples stamped k, calls `doStep(k dt, dt)` and
//! publishes its outputs stamped k + 1. A controller (`leads = false`) sets its inputs,
//! publishes its outputs stamped k, then calls `doStep(k dt, dt)`. Where the FMU serialises
//! its state (`canSerializeFMUstate`), the state after each step is kept in a mailbox beside
//! the output's, and a process taking the role over (swap, restart) restores it exactly.
//! Where it does not (or the state of that step is not there), the new instance re-simulates
//! from t0 on the role's input log ([`crate::transport::input_log`]) and checks the last
//! output. An `exec` command given beside `fmu` serves the role instead of the FMU, on its
//! topics (as `swap ROLE --exec CMD` does live; `--no-exec` hands it back to the FMU).

mod participant;

pub use participant::{build_fmu, check_fmu};

use std::path::PathBuf;

/// An FMU role's binding, from its scenario entry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FmuSpec {
    /// The `.fmu` file (resolved against the scenario's directory).
    pub path: PathBuf,
    /// As written in the scenario.
    pub written: String,
    /// `map`: FMU variable -> (topic, field).
    pub map: Vec<(String, String, String)>,
    /// 1-based line of `fmu = ...`.
    pub line: usize,
    /// 1-based line of `map` (that of `fmu` without one).
    pub map_line: usize,
}
