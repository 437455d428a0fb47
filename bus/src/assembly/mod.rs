//! From a scenario to steppers: [`assemble`] builds the stepper of a role (or the recorder,
//! or a shadow) from the registry and the scenario; [`in_process`] runs every role of a
//! scenario in one process, on the same steppers.

pub mod assemble;
pub mod in_process;
