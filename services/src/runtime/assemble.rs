//! Building the steppers of a scenario's roles and of the recorder, on either transport.

use crate::runtime::participant::BuildContext;
use crate::runtime::registry::{Registry, Transport};
use crate::runtime::stepper::{RecorderStepper, RoleBindingSpec, Stepper};
use crate::scenario::Scenario;
use iceoryx2::config::Config;
use std::path::Path;

fn context(scenario: &Scenario, role: &str, r: &crate::scenario::Role) -> BuildContext {
    BuildContext {
        role: role.to_string(),
        dt_s: scenario.run.dt_s,
        scenario_path: scenario.path.clone(),
        params: r.params.clone(),
    }
}

/// Builds every role's participant once without ports: bad parameters are refused before
/// anything starts.
pub fn check_roles(scenario: &Scenario, registry: &Registry) -> Result<(), String> {
    for (role, r) in &scenario.roles {
        let entry = registry
            .get(&r.service)
            .ok_or_else(|| format!("unknown service `{}`", r.service))?;
        entry.check(&context(scenario, role, r))?;
    }
    Ok(())
}

/// Builds the participant bound to `role` on transport `S`.
pub fn build_role<S: Transport + 'static>(
    scenario: &Scenario,
    registry: &Registry,
    role: &str,
    config: &Config,
) -> Result<Box<dyn Stepper>, String> {
    build_role_as::<S>(scenario, registry, role, config, None, None)
}

/// As [`build_role`], publishing on `writes` instead of the role's topic (a shadow) and
/// taking a role over from the last sample of `restore_from` (a promoted shadow's topic).
pub fn build_role_as<S: Transport + 'static>(
    scenario: &Scenario,
    registry: &Registry,
    role: &str,
    config: &Config,
    writes: Option<&str>,
    restore_from: Option<&str>,
) -> Result<Box<dyn Stepper>, String> {
    let r = scenario
        .roles
        .get(role)
        .ok_or_else(|| format!("scenario has no role `{role}`"))?;
    let entry = registry
        .get(&r.service)
        .ok_or_else(|| format!("unknown service `{}`", r.service))?;
    let ctx = context(scenario, role, r);
    let spec = RoleBindingSpec {
        reads: r.reads.clone(),
        writes: writes.map_or_else(|| r.writes.clone(), str::to_string),
        restore_from: restore_from.map(str::to_string),
    };
    (S::build_fn(entry))(&ctx, &spec, config)
        .map_err(|e| format!("role `{role}` (service `{}`): {e}", r.service))
}

/// Builds the recorder: one tap per topic of the scenario, files in `record_dir`.
pub fn build_recorder<S: Transport + 'static>(
    scenario: &Scenario,
    registry: &Registry,
    config: &Config,
    record_dir: &Path,
) -> Result<Box<dyn Stepper>, String> {
    std::fs::create_dir_all(record_dir)
        .map_err(|e| format!("cannot create {}: {e}", record_dir.display()))?;
    let node = crate::runtime::bus::create_node::<S>("recorder", config)?;
    let mut taps = Vec::new();
    for topic in &scenario.topics {
        let service = &scenario.roles[&topic.writer].service;
        let entry = registry
            .get(service)
            .ok_or_else(|| format!("unknown service `{service}`"))?;
        let tap = (S::tap_fn(&entry.output))(&node, &topic.name, record_dir, scenario.run.dt_s)?;
        taps.push((topic.name.clone(), tap));
    }
    Ok(Box::new(RecorderStepper::new(node, taps)))
}
