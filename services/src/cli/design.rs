//! `refuel design`: placeholder until its issue lands (owned by another engineer).

use std::process::ExitCode;

/// Arguments of `refuel design` (taken verbatim until the verb exists).
#[derive(Debug, clap::Args)]
pub struct DesignArgs {
    /// Arguments.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    pub args: Vec<String>,
}

/// Says the verb is not built yet, and fails.
pub fn run(_args: DesignArgs) -> anyhow::Result<ExitCode> {
    eprintln!("refuel design: not built yet");
    Ok(ExitCode::from(2))
}
