//! What a run must say when a foreign participant misbehaves on purpose
//! (`bus/python/lockstep_faults.py` injects the fault): one table for the tests of every
//! application with Python participants, each including this file with
//! `#[path = "<repo>/bus/tests/support/foreign_faults.rs"] mod foreign_faults;`.

/// The fault modes of `lockstep_faults.py`.
pub const MODES: [&str; 5] = ["raise", "exit", "hang", "stamp", "nan"];

/// For a participant of `role` faulting in `mode` at `step`: the `[run]` lines its run needs
/// and the texts the run's stderr must hold (`nan_field`: `topic.field` the NaN is written
/// into).
#[must_use]
pub fn expectations(
    mode: &str,
    role: &str,
    step: u64,
    nan_field: &str,
) -> (&'static str, Vec<String>) {
    let at = format!("service `{role}` at step {step}");
    match mode {
        "raise" => (
            "",
            vec![at, format!("ValueError: injected failure at step {step}")],
        ),
        "exit" => (
            "",
            vec![
                format!("`{role}`"),
                "participant is dead".into(),
                "exited with code 7".into(),
            ],
        ),
        "hang" => (
            "stage_timeout_s = 1.0",
            vec![at, "missed the stage deadline of 1 s".into()],
        ),
        "stamp" => (
            "",
            vec![at, format!("stamped {}, expected stamp {step}", step + 5)],
        ),
        "nan" => (
            "",
            vec![at, format!("non-finite value NaN in field `{nan_field}`")],
        ),
        _ => panic!("no fault mode `{mode}`: choose one of {MODES:?}"),
    }
}
