//! `refuel wake`: placeholder until its issue lands (owned by another engineer).

use std::process::ExitCode;

/// Arguments of `refuel wake` (taken verbatim until the verb exists).
#[derive(Debug, clap::Args)]
pub struct WakeArgs {
    /// Arguments.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    pub args: Vec<String>,
}

/// Says the verb is not built yet, and fails.
pub fn run(_args: WakeArgs) -> anyhow::Result<ExitCode> {
    eprintln!("refuel wake: not built yet");
    Ok(ExitCode::from(2))
}
