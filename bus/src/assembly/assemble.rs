//! Building the steppers of a scenario's roles, of a shadow and of the recorder, on either
//! transport.

use crate::app::registry::{Registry, Transport, RECORDER};
use crate::record::{RecordError, RecordedTopic, RecorderError};
use crate::scenario::{Role, Scenario, ScenarioError};
use crate::step::foreign::Callbacks;
use crate::step::participant::{BuildContext, BuildError};
use crate::step::recorder::McapRecorder;
use crate::step::shadow::{shadow_dir, shadow_topic, ShadowStepper};
use crate::step::stepper::{CsvRecorder, RolePorts, Stepper, StepperError};
use crate::transport::ports::{create_node, NodeError};
use crate::transport::protocol::RECORDER_BUFFER;
use iceoryx2::config::Config;
use iceoryx2::prelude::*;
use std::path::{Path, PathBuf};

/// A role's stepper could not be built.
#[derive(Debug, thiserror::Error)]
pub enum AssembleError {
    /// The scenario did not load in this process.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The scenario has no such role.
    #[error("scenario has no role `{0}`")]
    UnknownRole(String),
    /// The registry has no such service.
    #[error("unknown service `{0}`")]
    UnknownService(String),
    /// The participant refused its parameters (checked before a run starts): named by the
    /// scenario file, the line and the key of the parameter (of the role's parameter table
    /// when the message names none of its keys).
    #[error(
        "{}:{line}: key `{key}`: role `{role}` (service `{service}`): {}",
        file.display(),
        participant_message(source, file, role)
    )]
    Check {
        /// Scenario file.
        file: Box<Path>,
        /// 1-based line of the parameter (or of the role's parameters).
        line: usize,
        /// Dotted key, `roles.<role>.params[.<key>]`.
        key: Box<str>,
        /// Role.
        role: String,
        /// Service.
        service: String,
        /// Why.
        source: Box<BuildError>,
    },
    /// The stepper could not be built (parameters, ports, mailboxes).
    #[error("role `{role}` (service `{service}`): {source}")]
    Role {
        /// Role.
        role: String,
        /// Service.
        service: String,
        /// Why.
        source: Box<StepperError>,
    },
    /// A plant cannot be shadowed.
    #[error("role `{0}` publishes next-step states (a plant); only controllers can be shadowed")]
    NotShadowable(String),
    /// A directory of the run could not be created.
    #[error("cannot create {path}: {source}")]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The recorder's node could not be created.
    #[error("recorder: {0}")]
    Node(#[from] NodeError),
    /// A record tap could not be created.
    #[error("recorder: {0}")]
    Record(#[from] RecordError),
    /// The record file could not be created.
    #[error("recorder: {0}")]
    Recorder(#[from] RecorderError),
    /// A topic could not be subscribed to.
    #[error("recorder: {0}")]
    Port(#[from] crate::transport::ports::PortError),
}

fn context(scenario: &Scenario, role: &str, r: &Role) -> BuildContext {
    BuildContext {
        role: role.to_string(),
        dt_s: scenario.run.dt_s,
        scenario_path: scenario.path.clone(),
        params: r.params.clone(),
    }
}

fn role_of<'a>(scenario: &'a Scenario, role: &str) -> Result<&'a Role, AssembleError> {
    scenario
        .roles
        .get(role)
        .ok_or_else(|| AssembleError::UnknownRole(role.to_string()))
}

fn entry_of<'a>(
    registry: &'a Registry,
    role: &'a Role,
) -> Result<&'a crate::app::registry::ServiceEntry, AssembleError> {
    role.entry(registry)
        .ok_or_else(|| AssembleError::UnknownService(role.service.clone()))
}

fn create_dir(dir: &Path) -> Result<(), AssembleError> {
    std::fs::create_dir_all(dir).map_err(|source| AssembleError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })
}

/// Builds every role's participant once without ports: bad parameters are refused before
/// anything starts, naming the file, the line and the key.
pub fn check_roles(scenario: &Scenario, registry: &Registry) -> Result<(), AssembleError> {
    for (role, r) in &scenario.roles {
        let ports = RolePorts {
            reads: r.reads.clone(),
            writes: r.writes.clone(),
            restore_from: None,
        };
        entry_of(registry, r)?
            .check(&context(scenario, role, r), &ports)
            .map_err(|source| {
                let param = match &source {
                    BuildError::Param { key, .. } => Some(key.clone()),
                    BuildError::At { .. } => None,
                    other => named_param(&other.to_string(), r),
                };
                let (line, key) = match &source {
                    BuildError::At { line, key, .. } => (*line, key.clone()),
                    _ => (
                        param
                            .as_deref()
                            .and_then(|k| param_line(&scenario.source, r.params_line, k))
                            .unwrap_or(r.params_line),
                        param.map_or_else(
                            || format!("roles.{role}.params"),
                            |k| format!("roles.{role}.params.{k}"),
                        ),
                    ),
                };
                AssembleError::Check {
                    file: scenario.path.clone().into_boxed_path(),
                    line,
                    key: key.into_boxed_str(),
                    role: role.clone(),
                    service: r.service.clone(),
                    source: Box::new(source),
                }
            })?;
    }
    Ok(())
}

/// The participant's message without the file and table (the error names them already).
fn participant_message(source: &BuildError, file: &Path, role: &str) -> String {
    match source {
        BuildError::Param { key, message, .. } => format!("`{key}` {message}"),
        BuildError::Params { message, .. } | BuildError::At { message, .. } => message.clone(),
        BuildError::Mismatch(m) | BuildError::Refused(m) => {
            let m = m
                .strip_prefix(&format!("{}: ", file.display()))
                .unwrap_or(m);
            m.strip_prefix(&format!("[roles.{role}.params]: "))
                .unwrap_or(m)
                .to_string()
        }
    }
}

/// The parameter a participant's message is about: a `quoted` key of the role's parameters
/// or an unknown or missing field the message names, else a parameter named as a word.
fn named_param(message: &str, r: &Role) -> Option<String> {
    let quoted: Vec<&str> = message.split('`').skip(1).step_by(2).collect();
    if let Some(k) = quoted.iter().find(|q| r.params.contains_key(**q)) {
        return Some((*k).to_string());
    }
    for p in ["unknown field `", "missing field `"] {
        if let Some(k) = message
            .split_once(p)
            .and_then(|(_, rest)| rest.split('`').next())
        {
            return Some(k.to_string());
        }
    }
    let words: Vec<&str> = message
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .collect();
    r.params
        .keys()
        .find(|k| words.contains(&k.as_str()))
        .cloned()
}

/// The 1-based line of parameter `key` in a role's parameters starting at `start` (an inline
/// `params = { ... }` line, or a `[roles.<role>.params]` header and the lines below it).
fn param_line(source: &str, start: usize, key: &str) -> Option<usize> {
    let lines: Vec<&str> = source.lines().collect();
    let first = lines.get(start.checked_sub(1)?)?;
    let sets = |l: &str| {
        let l = l.trim_start();
        let l = l.strip_prefix("params.").unwrap_or(l);
        let k = l.split('=').next().unwrap_or("").trim().trim_matches('"');
        l.contains('=') && k == key
    };
    if !first.trim_start().starts_with('[') {
        // Inline (or dotted): the key is on this line, if anywhere.
        return first.contains(key).then_some(start);
    }
    lines
        .iter()
        .enumerate()
        .skip(start)
        .take_while(|(_, l)| !l.trim_start().starts_with('['))
        .find(|(_, l)| sets(l))
        .map(|(i, _)| i + 1)
}

/// How a role's participant is bound beyond its scenario entry (default: as the scenario
/// says, the service's Rust implementation).
#[derive(Debug, Default)]
pub struct RoleOptions<'a> {
    /// Publish on this topic instead of the role's (a shadow).
    pub writes: Option<&'a str>,
    /// Take the role over from the last sample of this topic (a promoted shadow's).
    pub restore_from: Option<&'a str>,
    /// A foreign participant (the C ABI) instead of the service's Rust implementation.
    pub foreign: Option<Callbacks>,
}

/// Builds the participant bound to `role` on transport `S`, as `options` say.
pub fn build_role<S: Transport + 'static>(
    scenario: &Scenario,
    registry: &Registry,
    role: &str,
    config: &Config,
    options: RoleOptions<'_>,
) -> Result<Box<dyn Stepper>, AssembleError> {
    let r = role_of(scenario, role)?;
    let entry = entry_of(registry, r)?;
    let spec = RolePorts {
        reads: r.reads.clone(),
        writes: options
            .writes
            .map_or_else(|| r.writes.clone(), str::to_string),
        restore_from: options.restore_from.map(str::to_string),
    };
    let ctx = context(scenario, role, r);
    let built = match options.foreign {
        Some(callbacks) => entry.build_foreign(&ctx, &spec, config, callbacks),
        None => entry.build::<S>(&ctx, &spec, config),
    };
    built.map_err(|source| AssembleError::Role {
        role: role.to_string(),
        service: r.service.clone(),
        source: Box::new(source),
    })
}

/// A shadow of `role`: its participant (a foreign one with `foreign`) on the shadow topic,
/// with a record tap of the shadow topic in `<run>/shadow/`.
pub fn build_shadow(
    scenario: &Scenario,
    registry: &Registry,
    role: &str,
    config: &Config,
    run: &Path,
    foreign: Option<Callbacks>,
) -> Result<Box<dyn Stepper>, AssembleError> {
    let r = role_of(scenario, role)?;
    let entry = entry_of(registry, r)?;
    if entry.leads {
        return Err(AssembleError::NotShadowable(role.to_string()));
    }
    let topic = shadow_topic(&r.writes);
    let dir = shadow_dir(run);
    create_dir(&dir)?;
    let node = create_node::<ipc::Service>(&format!("{role}.shadow-tap"), config)?;
    let tap = entry
        .output
        .tap::<ipc::Service>(&node, &topic, &dir, scenario.run.dt_s)?;
    let options = RoleOptions {
        writes: Some(&topic),
        restore_from: Some(&r.writes),
        foreign,
    };
    let inner = build_role::<ipc::Service>(scenario, registry, role, config, options)?;
    Ok(Box::new(ShadowStepper::new(inner, tap, node)))
}

/// Builds the recorder: one channel per topic of the scenario in `record_dir/run.mcap`;
/// with `resume`, the replacement of a killed recorder, continuing its file (see
/// [`McapRecorder`]).
pub fn build_recorder<S: Transport + 'static>(
    scenario: &Scenario,
    registry: &Registry,
    config: &Config,
    record_dir: &Path,
    resume: bool,
) -> Result<Box<dyn Stepper>, AssembleError> {
    create_dir(record_dir)?;
    let node = create_node::<S>(RECORDER, config)?;
    let mut topics = Vec::new();
    for topic in &scenario.topics {
        let entry = entry_of(registry, &scenario.roles[&topic.writer])?;
        let reader = entry
            .output
            .step_reader::<S>(&node, &topic.name, RECORDER_BUFFER)?;
        topics.push(RecordedTopic {
            topic: topic.name.clone(),
            writer: topic.writer.clone(),
            info: entry.output.info,
            reader,
        });
    }
    let recorder = McapRecorder::create(
        node,
        topics,
        record_dir,
        scenario.run.dt_s,
        scenario.run.n_steps,
        &run_facts(scenario),
        resume,
    )?;
    Ok(Box::new(recorder))
}

/// Builds the CSV recorder the MCAP recorder replaced (one `<topic>.csv` tap per topic in
/// `record_dir`): kept for the benchmark that compares the two (`role_cost`).
pub fn build_csv_recorder<S: Transport + 'static>(
    scenario: &Scenario,
    registry: &Registry,
    config: &Config,
    record_dir: &Path,
) -> Result<Box<dyn Stepper>, AssembleError> {
    create_dir(record_dir)?;
    let node = create_node::<S>(RECORDER, config)?;
    let mut taps = Vec::new();
    for topic in &scenario.topics {
        let entry = entry_of(registry, &scenario.roles[&topic.writer])?;
        let tap = entry
            .output
            .tap::<S>(&node, &topic.name, record_dir, scenario.run.dt_s)?;
        taps.push((topic.name.clone(), tap));
    }
    Ok(Box::new(CsvRecorder::new(node, taps)))
}

/// FNV-1a 64 over the sorted type names of a scenario's topics (the manifest's and the
/// record's `schema_hash`).
#[must_use]
pub fn schema_hash(scenario: &Scenario) -> String {
    let mut names: Vec<&str> = scenario
        .topics
        .iter()
        .map(|t| t.type_name.as_str())
        .collect();
    names.sort_unstable();
    let h = names
        .join("\n")
        .bytes()
        .fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
        });
    format!("{h:016x}")
}

/// The facts of a run that go into its record: those that the scenario and the binary fix
/// (name, step, steps, topics and their types), none that change from one run of it to the
/// next (pids, prefix, wait strategy, mode, paths, wall clock), so the record is the same
/// file whatever process timing, mode or wait strategy ran it.
#[must_use]
pub fn run_facts(scenario: &Scenario) -> crate::record::RecordMeta {
    let topics: Vec<serde_json::Value> = scenario
        .topics
        .iter()
        .map(|t| serde_json::json!({"name": t.name, "writer": t.writer, "type_name": t.type_name}))
        .collect();
    let facts = vec![
        ("scenario".to_string(), scenario.name.clone()),
        (
            "dt_s".to_string(),
            ryu::Buffer::new().format(scenario.run.dt_s).to_string(),
        ),
        ("n_steps".to_string(), scenario.run.n_steps.to_string()),
        ("schema_hash".to_string(), schema_hash(scenario)),
        (
            "topics".to_string(),
            serde_json::Value::Array(topics).to_string(),
        ),
        (
            "time".to_string(),
            "log_time = publish_time = k dt in ns".to_string(),
        ),
    ];
    crate::record::RecordMeta {
        facts,
        scenario: scenario.source.clone(),
    }
}
