//! `refuel run`: validate a scenario, run it, write `manifest.json` and `record/`.

use crate::launcher::{self, RunOptions};
use crate::runtime::registry::Registry;
use crate::runtime::wait::WaitStrategy;
use crate::scenario::Overrides;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `refuel run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scenario file.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Output directory (default `runs/<UTC timestamp>-<scenario>/`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Wait strategy (overrides the scenario).
    #[arg(long, value_enum)]
    pub wait: Option<WaitStrategy>,
    /// Run length in seconds (overrides the scenario).
    #[arg(long = "t-end")]
    pub t_end: Option<f64>,
    /// Run every service in this process (same code, process-local transport).
    #[arg(long)]
    pub in_process: bool,
}

/// Runs the scenario.
pub fn run(registry: &Registry, args: &RunArgs) -> anyhow::Result<ExitCode> {
    let Some(scenario) = args.scenario.clone() else {
        anyhow::bail!("no default scenario yet: pass --scenario FILE (the paper's cases arrive with the physics services)");
    };
    let opts = RunOptions {
        scenario,
        out: args.out.clone(),
        overrides: Overrides {
            t_end_s: args.t_end,
            wait: args.wait,
        },
        in_process: args.in_process,
    };
    let report = launcher::run(registry, &opts)?;
    println!(
        "refuel run: {} steps, record in {}",
        report.n_steps,
        report.out.join("record").display()
    );
    Ok(ExitCode::SUCCESS)
}
