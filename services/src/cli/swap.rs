//! `refuel swap ROLE`: the bus's `swap` with `--allocation N` for the receiver controller
//! (the same as `--set allocation=N`).

use lockstep::cli::App;
use std::process::ExitCode;

/// Arguments of `refuel swap`.
#[derive(Debug, clap::Args)]
pub struct RefuelSwapArgs {
    /// Receiver allocation case of the candidate (1-3; the same as `--set allocation=N`).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    pub allocation: Option<u8>,
    /// The bus's swap arguments.
    #[command(flatten)]
    pub swap: lockstep::cli::swap::SwapArgs,
}

/// Sends the swap request (see [`lockstep::cli::swap`]).
pub fn run(app: &App, mut args: RefuelSwapArgs) -> anyhow::Result<ExitCode> {
    if let Some(a) = args.allocation {
        args.swap
            .set
            .push(("allocation".into(), toml::Value::Integer(i64::from(a))));
    }
    lockstep::cli::swap::run(app, &args.swap)
}
