//! The internal verbs `service` and `scheduler`, spawned by the launcher.

use super::App;
use crate::assemble::{build_recorder_as, build_role_as, build_shadow, AssembleError, Binding};
use crate::dataflow::FlowPlan;
use crate::foreign::Callbacks;
use crate::isolation::BusIsolation;
use crate::pin::pin_to_cpu;
use crate::progress::StepProbe;
use crate::protocol::paced_window;
use crate::registry::{RECORDER, SCHEDULER};
use crate::scenario::{OnCrash, Overrides, Scenario, ScenarioError};
use crate::scheduler::{install_signal_handlers, Scheduler, Takeover, EVENT_LOG};
use crate::service_loop::{run_loop, LoopEnd, LoopSpec};
use crate::wait::{WaitStrategy, WaitTuning};
use iceoryx2::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;

/// What every spawned process is told.
#[derive(Debug, Clone, clap::Args)]
pub struct Common {
    /// Scenario file.
    #[arg(long)]
    pub scenario: PathBuf,
    /// iceoryx2 prefix of the run.
    #[arg(long)]
    pub prefix: String,
    /// iceoryx2 root path of the run.
    #[arg(long)]
    pub root: PathBuf,
    /// Run directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Wait strategy.
    #[arg(long)]
    pub wait: WaitStrategy,
    /// Run length override, s.
    #[arg(long = "t-end")]
    pub t_end: Option<f64>,
    /// Crash policy override.
    #[arg(long)]
    pub on_crash: Option<OnCrash>,
}

impl Common {
    /// The scenario overrides these arguments carry.
    #[must_use]
    pub fn overrides(&self) -> Overrides {
        Overrides {
            t_end_s: self.t_end,
            wait: Some(self.wait),
            paced: false,
            on_crash: self.on_crash,
        }
    }
}

/// Arguments of `service`.
#[derive(Debug, clap::Args)]
pub struct ServiceArgs {
    /// Role to serve (`recorder` for the recorder).
    #[arg(long)]
    pub role: String,
    /// Binding epoch this process serves (0 at start; a swapped-in process serves a higher one).
    #[arg(long, default_value_t = 0)]
    pub epoch: u32,
    /// Join a running run: announce with an unsolicited hello and take the role over from
    /// its last state on the bus at the step boundary the scheduler binds us at.
    #[arg(long)]
    pub takeover: bool,
    /// With --takeover: run as a shadow beside the live process (publish on
    /// `<topic>/shadow`, record it in `<run>/shadow/`, never bound).
    #[arg(long, requires = "takeover")]
    pub shadow: bool,
    /// Shared arguments.
    #[command(flatten)]
    pub common: Common,
}

/// Arguments of `scheduler`.
#[derive(Debug, clap::Args)]
pub struct SchedulerArgs {
    /// Pace: virtual seconds per wall second (default: as fast as possible).
    #[arg(long)]
    pub pace: Option<f64>,
    /// Replace the dead scheduler of the run as this epoch (1 for the first replacement):
    /// take the run over mid-step instead of starting it.
    #[arg(long, requires_all = ["takeover_from", "seen_unix_ns"])]
    pub takeover_epoch: Option<u32>,
    /// With --takeover-epoch: the dead scheduler's pid.
    #[arg(long)]
    pub takeover_from: Option<u64>,
    /// With --takeover-epoch: when the launcher saw it end, ns since the Unix epoch.
    #[arg(long)]
    pub seen_unix_ns: Option<u128>,
    /// With --takeover-epoch: how it ended.
    #[arg(long, default_value = "")]
    pub takeover_reason: String,
    /// Shared arguments.
    #[command(flatten)]
    pub common: Common,
}

fn isolation(app: &App, c: &Common) -> BusIsolation {
    BusIsolation {
        namespace: app.namespace.clone(),
        prefix: c.prefix.clone(),
        root: c.root.clone(),
    }
}

fn load(app: &App, c: &Common) -> Result<Scenario, ScenarioError> {
    Scenario::load(&c.scenario, &app.registry, c.overrides())
}

fn pin(scenario: &Scenario, role: &str) -> anyhow::Result<()> {
    if let Some(cpu) = scenario.run.pinning.get(role) {
        pin_to_cpu(*cpu).map_err(|e| anyhow::anyhow!("{role}: {e}"))?;
    }
    Ok(())
}

/// Serves one role until the run stops. A scenario this build cannot accept (e.g. a
/// foreign layout of a topic) is answered in the hello, so the scheduler names the role.
pub fn run_service(app: &App, args: &ServiceArgs) -> anyhow::Result<ExitCode> {
    serve(app, args, None)
}

/// As [`run_service`], the role served by the foreign participant `foreign` if given (the
/// C ABI's `ls_serve`).
pub fn serve(
    app: &App,
    args: &ServiceArgs,
    foreign: Option<Callbacks>,
) -> anyhow::Result<ExitCode> {
    // SAFETY: ignoring SIGINT and SIGHUP: Ctrl-C and a closed terminal reach the whole process
    // group; the launcher stops the run in order.
    unsafe {
        libc::signal(libc::SIGINT, libc::SIG_IGN);
        libc::signal(libc::SIGHUP, libc::SIG_IGN);
    }
    crate::service_loop::install_stop_handler();
    let c = &args.common;
    let role = args.role.as_str();
    let isolation = isolation(app, c);
    let registry = &app.registry;
    let setup = load(app, c);
    if let Ok(scenario) = &setup {
        pin(scenario, role)?;
    }
    let (wait, tuning) = setup.as_ref().map_or((c.wait, WaitTuning::default()), |s| {
        (s.run.wait, s.run.tuning)
    });
    let record_dir = c.out.join("record");
    let names = &app.namespace;
    let plan = match &setup {
        Ok(scenario) if args.shadow => FlowPlan::for_shadow(scenario, names, role),
        Ok(scenario) => FlowPlan::for_role(scenario, names, role),
        Err(_) => Ok(FlowPlan::none()),
    }
    .map_err(|e| anyhow::anyhow!("{role}: {e}"))?;
    let spec = LoopSpec {
        role,
        epoch: args.epoch,
        takeover: args.takeover,
        isolation: &isolation,
        wait,
        tuning,
        plan,
    };
    let end = run_loop(
        spec,
        |config| match &setup {
            Err(e) => Err(AssembleError::Scenario(e.clone())),
            Ok(scenario) if role == RECORDER => build_recorder_as::<ipc::Service>(
                scenario,
                registry,
                config,
                &record_dir,
                args.takeover,
            ),
            Ok(scenario) if args.shadow => {
                build_shadow(scenario, registry, role, config, &c.out, foreign)
            }
            Ok(scenario) => {
                let binding = Binding {
                    foreign,
                    ..Binding::default()
                };
                build_role_as::<ipc::Service>(scenario, registry, role, config, binding)
            }
        },
        &mut |_| {},
    )
    .map_err(|e| anyhow::anyhow!("{role}: {e}"))?;
    match end {
        LoopEnd::Stopped => Ok(ExitCode::SUCCESS),
        LoopEnd::Aborted => Ok(ExitCode::from(3)),
        LoopEnd::Faulted(e) => {
            eprintln!("{} service `{role}`: {e}", app.namespace);
            Ok(ExitCode::from(2))
        }
    }
}

/// Drives the run.
pub fn run_scheduler(app: &App, args: &SchedulerArgs) -> anyhow::Result<ExitCode> {
    install_signal_handlers();
    let scenario = load(app, &args.common).map_err(|e| anyhow::anyhow!("{e}"))?;
    pin(&scenario, SCHEDULER)?;
    let isolation = isolation(app, &args.common);
    if let Some(f) = crate::phase_fault::PhaseFault::of(SCHEDULER) {
        f.at_start();
    }
    let mut scheduler =
        Scheduler::new(&scenario, &isolation).map_err(|e| anyhow::anyhow!("scheduler: {e}"))?;
    scheduler.set_event_log(args.common.out.join(EVENT_LOG));
    if let Some(pace) = args.pace {
        scheduler.set_window(paced_window(pace, scenario.run.dt_s));
    }
    if let (Some(epoch), Some(old_pid), Some(seen_unix_ns)) =
        (args.takeover_epoch, args.takeover_from, args.seen_unix_ns)
    {
        scheduler.set_takeover(Takeover {
            epoch,
            old_pid,
            seen_unix_ns,
            reason: args.takeover_reason.clone(),
            run_dir: args.common.out.clone(),
        });
    }
    let mut probe = StepProbe::new(
        scenario.run.dt_s,
        scenario.run.n_steps,
        args.pace,
        Some(&args.common.out),
    )
    .map_err(|e| {
        anyhow::anyhow!(
            "scheduler: writing progress in {}: {e}",
            args.common.out.display()
        )
    })?;
    match scheduler.run_probed(&mut |k| probe.at_step(k)) {
        Ok(n) => {
            let secs = scheduler.stepping_time().as_secs_f64();
            eprintln!(
                "{} scheduler: completed {n} steps in {secs:.3} s ({:.0} steps/s, wait {})",
                app.namespace,
                n as f64 / secs.max(1e-9),
                scenario.run.wait.as_str()
            );
            Ok(ExitCode::SUCCESS)
        }
        Err(fault) if fault.starts_over() => {
            eprintln!("{} scheduler: {fault}", app.namespace);
            Ok(ExitCode::from(crate::start_over::START_OVER_EXIT))
        }
        Err(fault) => {
            let held = format!("run held at step {}: {fault}", fault.step);
            eprintln!("{} scheduler: {held}", app.namespace);
            let path = args.common.out.join(crate::launcher::FAULT_FILE);
            if let Err(e) = std::fs::write(&path, held + "\n") {
                eprintln!(
                    "{} scheduler: cannot write {}: {e}",
                    app.namespace,
                    path.display()
                );
            }
            Ok(ExitCode::from(2))
        }
    }
}
