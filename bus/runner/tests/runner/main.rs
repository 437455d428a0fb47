//! The `lockstep` binary's tests, one binary: declared topics and exec roles
//! (`examples/declared`), FMU roles against FMPy and the bus's contracts on them.

mod declared;
mod fmu;
mod support;
