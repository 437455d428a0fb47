//! The internal verbs `refuel service` and `refuel scheduler`, spawned by the launcher.

use crate::runtime::assemble::{build_recorder, build_role, build_role_as};
use crate::runtime::bus::BusIsolation;
use crate::runtime::control::pin_to_cpu;
use crate::runtime::dataflow::FlowPlan;
use crate::runtime::progress::StepProbe;
use crate::runtime::registry::Registry;
use crate::runtime::scheduler::{install_signal_handlers, paced_window, Scheduler};
use crate::runtime::service_loop::{run_participant_with, LoopEnd};
use crate::runtime::shadow::{shadow_dir, shadow_topic, ShadowStepper};
use crate::runtime::stepper::Stepper;
use crate::runtime::wait::WaitStrategy;
use crate::scenario::{Overrides, Scenario};
use iceoryx2::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;

/// File of the run directory the scheduler appends its role events to (one JSON line each).
pub const EVENT_LOG: &str = "events.jsonl";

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
    #[arg(long, value_enum)]
    pub wait: WaitStrategy,
    /// Run length override, s.
    #[arg(long = "t-end")]
    pub t_end: Option<f64>,
}

/// Arguments of `refuel service`.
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
    #[arg(long, requires = "takeover", conflicts_with = "promote")]
    pub shadow: bool,
    /// With --takeover: take the role over from the shadow's last sample.
    #[arg(long, requires = "takeover")]
    pub promote: bool,
    /// Shared arguments.
    #[command(flatten)]
    pub common: Common,
}

/// Arguments of `refuel scheduler`.
#[derive(Debug, clap::Args)]
pub struct SchedulerArgs {
    /// Pace: virtual seconds per wall second (default: as fast as possible).
    #[arg(long)]
    pub pace: Option<f64>,
    /// Shared arguments.
    #[command(flatten)]
    pub common: Common,
}

fn setup(registry: &Registry, c: &Common, role: &str) -> anyhow::Result<(Scenario, BusIsolation)> {
    let scenario = Scenario::load(
        &c.scenario,
        registry,
        Overrides {
            t_end_s: c.t_end,
            wait: Some(c.wait),
        },
    )
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    if let Some(cpu) = scenario.run.pinning.get(role) {
        pin_to_cpu(*cpu).map_err(|e| anyhow::anyhow!("{role}: {e}"))?;
    }
    Ok((
        scenario,
        BusIsolation {
            prefix: c.prefix.clone(),
            root: c.root.clone(),
        },
    ))
}

/// A shadow of `role`: its participant on the shadow topic, restored from the live topic,
/// with a record tap of the shadow topic in `<run>/shadow/`.
fn build_shadow(
    scenario: &Scenario,
    registry: &Registry,
    role: &str,
    config: &iceoryx2::config::Config,
    run: &std::path::Path,
) -> Result<Box<dyn Stepper>, String> {
    let r = scenario
        .roles
        .get(role)
        .ok_or_else(|| format!("scenario has no role `{role}`"))?;
    let entry = registry
        .get(&r.service)
        .ok_or_else(|| format!("unknown service `{}`", r.service))?;
    if entry.leads {
        return Err(format!(
            "role `{role}` publishes next-step states (a plant); only controllers can be shadowed"
        ));
    }
    let topic = shadow_topic(&r.writes);
    let dir = shadow_dir(run);
    std::fs::create_dir_all(&dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    let node =
        crate::runtime::bus::create_node::<ipc::Service>(&format!("{role}.shadow-tap"), config)?;
    let tap = (<ipc::Service as crate::runtime::registry::Transport>::tap_fn(&entry.output))(
        &node,
        &topic,
        &dir,
        scenario.run.dt_s,
    )?;
    let inner = build_role_as::<ipc::Service>(
        scenario,
        registry,
        role,
        config,
        Some(&topic),
        Some(&r.writes),
    )?;
    Ok(Box::new(ShadowStepper::new(inner, tap, node)))
}

/// Serves one role until the run stops. A scenario this build cannot accept (e.g. a
/// foreign layout of a topic) is answered in the hello, so the scheduler names the role.
pub fn run_service(registry: &Registry, args: &ServiceArgs) -> anyhow::Result<ExitCode> {
    // SAFETY: ignoring SIGINT: Ctrl-C goes to the launcher, which stops the run in order.
    unsafe { libc::signal(libc::SIGINT, libc::SIG_IGN) };
    crate::runtime::service_loop::install_stop_handler();
    let c = &args.common;
    let role = args.role.as_str();
    let isolation = BusIsolation {
        prefix: c.prefix.clone(),
        root: c.root.clone(),
    };
    let setup = setup(registry, c, role);
    let (wait, spin) = setup.as_ref().map_or(
        (c.wait, crate::runtime::wait::WaitTuning::default()),
        |(s, _)| (s.run.wait, s.run.tuning),
    );
    let record_dir = c.out.join("record");
    let plan = match &setup {
        Ok((scenario, _)) if args.shadow => FlowPlan::for_shadow(scenario, registry, role),
        Ok((scenario, _)) => FlowPlan::for_role(scenario, registry, role),
        Err(_) => Ok(FlowPlan::none()),
    }
    .map_err(|e| anyhow::anyhow!("{role}: {e}"))?;
    let end = run_participant_with(
        role,
        args.epoch,
        args.takeover,
        &isolation,
        wait,
        spin,
        plan,
        |config| match &setup {
            Err(e) => Err(format!("{e:#}")),
            Ok((scenario, _)) if role == "recorder" => {
                build_recorder::<ipc::Service>(scenario, registry, config, &record_dir)
            }
            Ok((scenario, _)) if args.shadow => {
                build_shadow(scenario, registry, role, config, &c.out)
            }
            Ok((scenario, _)) if args.promote => {
                let writes = &scenario
                    .roles
                    .get(role)
                    .ok_or_else(|| format!("scenario has no role `{role}`"))?
                    .writes;
                build_role_as::<ipc::Service>(
                    scenario,
                    registry,
                    role,
                    config,
                    None,
                    Some(&shadow_topic(writes)),
                )
            }
            Ok((scenario, _)) => build_role::<ipc::Service>(scenario, registry, role, config),
        },
        &mut |_| {},
    )
    .map_err(|e| anyhow::anyhow!("{role}: {e}"))?;
    match end {
        LoopEnd::Stopped => Ok(ExitCode::SUCCESS),
        LoopEnd::Aborted => Ok(ExitCode::from(3)),
        LoopEnd::Faulted(e) => {
            eprintln!("refuel service `{role}`: {e}");
            Ok(ExitCode::from(2))
        }
    }
}

/// Drives the run.
pub fn run_scheduler(registry: &Registry, args: &SchedulerArgs) -> anyhow::Result<ExitCode> {
    install_signal_handlers();
    let (scenario, isolation) = setup(registry, &args.common, "scheduler")?;
    let mut scheduler =
        Scheduler::new(&scenario, &isolation).map_err(|e| anyhow::anyhow!("scheduler: {e}"))?;
    scheduler.set_event_log(args.common.out.join(EVENT_LOG));
    if let Some(pace) = args.pace {
        scheduler.set_window(paced_window(pace, scenario.run.dt_s));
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
                "refuel scheduler: completed {n} steps in {secs:.3} s ({:.0} steps/s, wait {})",
                n as f64 / secs.max(1e-9),
                scenario.run.wait.as_str()
            );
            Ok(ExitCode::SUCCESS)
        }
        Err(fault) => {
            eprintln!("refuel scheduler: run held at step {}: {fault}", fault.step);
            Ok(ExitCode::from(2))
        }
    }
}
