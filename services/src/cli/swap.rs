//! `refuel swap`: rebinding a role to a new process at a step boundary (issue 7; the
//! scheduler's role table with pid and epoch is ready for it).

use std::process::ExitCode;

/// Arguments of `refuel swap`.
#[derive(Debug, clap::Args)]
pub struct SwapArgs {
    /// Role to swap.
    pub role: Option<String>,
}

/// Says the verb is not built yet, and fails.
pub fn run(_args: &SwapArgs) -> anyhow::Result<ExitCode> {
    eprintln!("refuel swap: not built yet (issue 7)");
    Ok(ExitCode::from(2))
}
