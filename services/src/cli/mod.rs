//! The `refuel` command line: one binary, one verb per file; it spawns itself for every
//! service (`refuel service ...`) and the scheduler (`refuel scheduler ...`).

pub mod design;
pub mod run;
pub mod service;
pub mod status;
pub mod swap;
pub mod wake;

use crate::runtime::registry::Registry;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// refuel: aerial refuelling in racetrack manoeuvres, simulated on a lockstep iceoryx2 bus.
#[derive(Debug, Parser)]
#[command(name = "refuel", version, about)]
pub struct Cli {
    /// The verb.
    #[command(subcommand)]
    pub command: Command,
}

/// The verbs.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario: spawn the scheduler and one process per role, record every topic.
    Run(run::RunArgs),
    /// Show the manifest of a run directory.
    Status(status::StatusArgs),
    /// Design the gain-scheduled controllers.
    Design(design::DesignArgs),
    /// Evaluate the tanker's wake.
    Wake(wake::WakeArgs),
    /// Swap the process behind a role at a step boundary.
    Swap(swap::SwapArgs),
    /// (internal) Serve one role; spawned by `refuel run`.
    #[command(hide = true)]
    Service(service::ServiceArgs),
    /// (internal) The scheduler; spawned by `refuel run`.
    #[command(hide = true)]
    Scheduler(service::SchedulerArgs),
}

/// Parses the command line and runs the verb with the services of `registry`.
pub fn main_with(registry: &Registry) -> ExitCode {
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run::run(registry, &args),
        Command::Status(args) => status::run(&args),
        Command::Design(args) => design::run(args),
        Command::Wake(args) => wake::run(args),
        Command::Swap(args) => swap::run(&args),
        Command::Service(args) => service::run_service(registry, &args),
        Command::Scheduler(args) => service::run_scheduler(registry, &args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("refuel: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
