//! The `lockstep` runner: the bus's [`App`](lockstep::App) with an empty registry. Every role
//! of its scenarios is served by its `exec` command on topics declared in the scenario
//! (`[topics.<name>]`), so a simulation runs with no Rust written: `lockstep run --scenario S`.
//! The library exports the bus's C ABI for those participants.

/// The runner's application: no compiled services, the C ABI in `liblockstep_runner.so`.
///
/// # Panics
/// Never: the namespace is valid and the registry empty.
#[must_use]
pub fn app() -> lockstep::App {
    lockstep::App::new("lockstep", lockstep::Registry::new())
        .expect("a valid namespace")
        .about("lockstep: runs scenarios whose roles are exec participants (Python, C) on topics declared in the scenario")
        .cdylib("liblockstep_runner.so")
}

lockstep::export_c_abi!(app);
