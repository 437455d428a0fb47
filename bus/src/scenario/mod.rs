//! Scenario files: `[run]`, `[schedule]` and `[roles.<role>]`, parsed with serde
//! (`deny_unknown_fields`) and validated against the registry before anything starts.
//!
//! ```toml
//! [run]
//! dt_s = 0.01          # step length, s
//! t_end_s = 10.0       # run length, s (steps = floor(t_end / dt))
//! wait = "auto"        # auto (default: chosen at start, `wait::auto`) | spin | block | hybrid | futex
//! pinning = { plant = 0, recorder = 1 }   # role -> CPU
//!
//! [schedule]
//! stages = [["controller"], ["plant"]]    # stage order; the recorder records completed steps
//!
//! [groups]                                # optional: roles sharing one process
//! loop = ["controller", "plant"]
//!
//! [roles.plant]
//! service = "double-integrator"           # registry name
//! reads = ["control"]                     # topics, in the participant's input order
//! writes = "plant-state"
//! params = { mass_kg = 2.0 }              # the participant's own typed parameters
//! ```

pub mod declared;
mod error;
mod graph;
mod groups;

pub use error::ScenarioError;
pub use groups::GroupsOverride;

use crate::app::registry::{Registry, RESERVED_ROLES};
use crate::wait::auto::WaitChoice;
use crate::wait::{WaitStrategy, WaitTuning};
use error::{key_at, line_of, quoting_a_keyless_line};
use graph::find_cycle;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;
use toml::Spanned;

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Run settings.
    pub run: RunSection,
    /// Stage order.
    pub schedule: ScheduleSection,
    /// Roles, by role name.
    pub roles: BTreeMap<String, RoleSection>,
    /// Process groups: the roles of each share one process (`groups.rs`).
    pub groups: Option<BTreeMap<String, Spanned<Vec<Spanned<String>>>>>,
    /// Topics declared in data (`declared.rs`).
    pub topics: Option<BTreeMap<String, declared::TopicSection>>,
}

/// `[run]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// Scenario name (default: the file stem).
    pub name: Option<String>,
    /// Step length dt, s; > 0.
    pub dt_s: Spanned<f64>,
    /// Run length, s; >= dt.
    pub t_end_s: Spanned<f64>,
    /// Wait strategy, or `auto` (the default: [`crate::wait::auto`]).
    pub wait: Option<WaitChoice>,
    /// Hybrid: how long to spin before blocking, us (default 50).
    pub hybrid_spin_us: Option<Spanned<u64>>,
    /// Spin and hybrid: polls spun before every further poll yields the core (default 0;
    /// raise it when every process has its own core).
    pub spin_pure_polls: Option<u32>,
    /// Watchdog: wall-clock deadline of one stage, s (default 5).
    pub stage_timeout_s: Option<Spanned<f64>>,
    /// Wall-clock deadline for every participant to connect, s (default 30).
    pub connect_timeout_s: Option<Spanned<f64>>,
    /// What the run does when a service process dies (default `stop`).
    pub on_crash: Option<OnCrash>,
    /// CPU per role (`scheduler` and `recorder` included).
    #[serde(default)]
    pub pinning: BTreeMap<String, Spanned<usize>>,
}

/// The most steps a run may have (2^40: 35 years at 1 kHz): the step words count far beyond
/// it, a scenario asking for more is a mistake (a `t_end_s` of 1e300, say).
pub const MAX_STEPS: u64 = 1 << 40;
/// The most roles a scenario may have (the step segment has a lane per role and one for the
/// recorder; each role writes one topic, so the topics fit its stamp words too).
pub const MAX_ROLES: usize = 31;
const _: () = assert!(
    MAX_ROLES < crate::transport::segment::LANES
        && MAX_ROLES + 3 <= crate::transport::segment::STAMP_WORDS
);
/// The longest stage or connect deadline, s (11.6 days).
pub const MAX_TIMEOUT_S: f64 = 1.0e6;
/// The longest spin of the hybrid wait, us (1 s).
pub const MAX_HYBRID_SPIN_US: u64 = 1_000_000;

/// `[run] on_crash`: what happens when a service process (not the scheduler or the
/// recorder) dies.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OnCrash {
    /// Hold the step, abort every role, end the run naming the dead role.
    #[default]
    Stop,
    /// Hold the step, start a new process for the role from its last state on the bus
    /// (the mailboxes), re-run the step in flight, go on.
    Restart,
}

impl std::str::FromStr for OnCrash {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "stop" => Ok(Self::Stop),
            "restart" => Ok(Self::Restart),
            _ => Err(format!(
                "`{s}` is not a crash policy; choose stop or restart"
            )),
        }
    }
}

impl OnCrash {
    /// The scenario spelling.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Stop => "stop",
            Self::Restart => "restart",
        }
    }
}

/// `[schedule]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleSection {
    /// Roles per stage, in stage order.
    pub stages: Spanned<Vec<Vec<Spanned<String>>>>,
}

/// `[roles.<role>]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoleSection {
    /// Registry name of the service bound to the role; absent for a role on declared
    /// topics served by its `exec` command only.
    pub service: Option<Spanned<String>>,
    /// Without `service`: whether the role publishes next-step states (a plant, stamped
    /// k + 1 at step k). Default false.
    pub leads: Option<Spanned<bool>>,
    /// Topics read, in the participant's input order (absent: none).
    pub reads: Option<Spanned<Vec<String>>>,
    /// Topic written.
    pub writes: Spanned<String>,
    /// A command that serves the role instead of the service's Rust implementation: a
    /// participant in another language on the C ABI (`["python3", "controller.py"]`),
    /// started in the directory of the run's scenario file.
    pub exec: Option<Spanned<Vec<String>>>,
    /// The participant's own parameters.
    pub params: Option<Spanned<toml::Table>>,
    /// An FMI co-simulation FMU that serves the role (`fmu.rs`), relative to the scenario.
    pub fmu: Option<Spanned<String>>,
    /// An FMU role's variables that differ from their fields' names: variable = "topic.field".
    pub map: Option<Spanned<BTreeMap<String, String>>>,
}

/// Run settings after validation.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// Step length, s.
    pub dt_s: f64,
    /// Number of steps; the run covers k = 0 .. n_steps-1 (the final state is stamped n_steps).
    pub n_steps: u64,
    /// Wait strategy.
    pub wait: WaitStrategy,
    /// Who chose it: `--wait`, the scenario, or the default's reason.
    pub wait_origin: String,
    /// Spin tuning.
    pub tuning: WaitTuning,
    /// Stage deadline.
    pub stage_timeout: Duration,
    /// Connect deadline.
    pub connect_timeout: Duration,
    /// Crash policy.
    pub on_crash: OnCrash,
    /// CPU per role.
    pub pinning: BTreeMap<String, usize>,
    /// The CPU of each process the default wait chose to spread (the launcher pins them by
    /// pid; empty unless `wait` is `auto`, the run spins on an idle machine and `pinning` is
    /// empty).
    pub auto_pinning: BTreeMap<String, usize>,
}

/// One role after validation.
#[derive(Debug, Clone, PartialEq)]
pub struct Role {
    /// Service name.
    pub service: String,
    /// Stage index.
    pub stage: usize,
    /// Topics read.
    pub reads: Vec<String>,
    /// Topic written.
    pub writes: String,
    /// True if the service publishes next-step states (a plant: stamped k + 1 at step k).
    pub leads: bool,
    /// The command of a foreign participant serving the role (see [`RoleSection::exec`]).
    pub exec: Option<Vec<String>>,
    /// Parameters.
    pub params: toml::Table,
    /// 1-based line of the parameters in the scenario file (the `params = { ... }` line or
    /// the `[roles.<role>.params]` header; the role's `service` line when it has none), for
    /// errors about them.
    pub params_line: usize,
    /// The service of a role without `service` (on declared topics), made from the scenario.
    pub declared: Option<crate::app::registry::ServiceEntry>,
}

impl Role {
    /// The role's service: its declared one, or the registry's entry of its `service`.
    #[must_use]
    pub fn entry<'a>(
        &'a self,
        registry: &'a Registry,
    ) -> Option<&'a crate::app::registry::ServiceEntry> {
        self.declared
            .as_ref()
            .or_else(|| registry.get(&self.service))
    }
}

/// The service name shown for a role on declared topics served by its `exec` command.
pub const DECLARED_SERVICE: &str = "exec";

/// One topic after validation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicBinding {
    /// Topic (iceoryx2 service) name.
    pub name: String,
    /// Role writing it.
    pub writer: String,
    /// Type name.
    pub type_name: String,
}

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// File it came from.
    pub path: PathBuf,
    /// File text (copied into the run directory).
    pub source: String,
    /// Name.
    pub name: String,
    /// Run settings.
    pub run: RunSettings,
    /// Roles per stage.
    pub stages: Vec<Vec<String>>,
    /// Roles by name.
    pub roles: BTreeMap<String, Role>,
    /// Topics, in role order.
    pub topics: Vec<TopicBinding>,
    /// The tables of the topics declared in `[topics]`, by topic name.
    pub declared_topics: BTreeMap<String, crate::base::topic::generate::TopicInfo>,
    /// Process groups: each group's roles in stage order (`[groups]`, or `run --groups`).
    pub groups: BTreeMap<String, Vec<String>>,
    /// Who chose the groups: `--groups`, the scenario's `[groups]`, or `auto`'s reason
    /// (empty without groups).
    pub groups_origin: String,
}

/// Command-line overrides applied before validation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// `--t-end`, s.
    pub t_end_s: Option<f64>,
    /// `--wait`.
    pub wait: Option<WaitStrategy>,
    /// `--pace` given (the default wait sleeps between steps).
    pub paced: bool,
    /// `--on-crash`.
    pub on_crash: Option<OnCrash>,
    /// `--groups`: replaces the scenario's `[groups]`.
    pub groups: Option<GroupsOverride>,
}

impl Scenario {
    /// Reads, parses and validates a scenario file.
    pub fn load(
        path: &Path,
        registry: &Registry,
        overrides: Overrides,
    ) -> Result<Self, ScenarioError> {
        let bytes = std::fs::read(path).map_err(|e| ScenarioError {
            file: path.to_path_buf(),
            line: None,
            key: "-".into(),
            message: format!("cannot read the file: {e}"),
        })?;
        let source = String::from_utf8(bytes).map_err(|e| {
            // Locate the first bad byte in the valid text before it.
            let at = e.utf8_error().valid_up_to();
            let valid = String::from_utf8_lossy(&e.as_bytes()[..at]).into_owned();
            let key = key_at(&valid, at, None);
            let message = format!("the file is not valid UTF-8 (byte {at})");
            ScenarioError {
                file: path.to_path_buf(),
                line: Some(line_of(&valid, at)),
                message: quoting_a_keyless_line(&key, &valid, at, message),
                key,
            }
        })?;
        Self::parse(path, &source, registry, overrides)
    }

    /// Parses and validates scenario text (`path` is used in messages).
    ///
    /// # Panics
    /// If a type of `registry` has a stale layout hash ([`Registry::assert_layouts`]).
    pub fn parse(
        path: &Path,
        source: &str,
        registry: &Registry,
        overrides: Overrides,
    ) -> Result<Self, ScenarioError> {
        registry.assert_layouts();
        let err =
            |span: Option<std::ops::Range<usize>>, key: &str, message: String| ScenarioError {
                file: path.to_path_buf(),
                line: span.map(|s| line_of(source, s.start)),
                key: key.to_string(),
                message,
            };
        let file: ScenarioFile = toml::from_str(source).map_err(|e| {
            let at = e.span().map_or(0, |s| s.start);
            let message = e.message().trim().to_string();
            // A missing or unknown field is named by the message; the span is its table's.
            let field = ["unknown field `", "missing field `", "duplicate field `"]
                .iter()
                .find_map(|p| message.strip_prefix(p))
                .and_then(|m| m.split('`').next());
            let key = key_at(source, at, field);
            let message = quoting_a_keyless_line(&key, source, at, message);
            err(e.span(), &key, message)
        })?;

        // [run]
        let dt_s = *file.run.dt_s.get_ref();
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(err(
                Some(file.run.dt_s.span()),
                "run.dt_s",
                format!("dt must be a finite number > 0 s, got {dt_s}"),
            ));
        }
        let (t_end_s, t_end_span, t_end_key) = match overrides.t_end_s {
            Some(t) => (t, None, "--t-end"),
            None => (
                *file.run.t_end_s.get_ref(),
                Some(file.run.t_end_s.span()),
                "run.t_end_s",
            ),
        };
        if !(t_end_s.is_finite() && t_end_s >= dt_s) {
            return Err(err(
                t_end_span,
                t_end_key,
                format!("t_end must be finite and >= dt = {dt_s} s, got {t_end_s}"),
            ));
        }
        let steps = (t_end_s / dt_s + 1e-9).floor();
        if steps > MAX_STEPS as f64 {
            return Err(err(
                t_end_span.or(Some(file.run.dt_s.span())),
                t_end_key,
                format!(
                    "t_end / dt = {steps:e} steps; a run has at most {MAX_STEPS} (2^40) steps: shorten t_end or lengthen dt"
                ),
            ));
        }
        let n_steps = steps as u64;
        let secs = |v: Option<&Spanned<f64>>,
                    default: f64,
                    key: &str|
         -> Result<Duration, ScenarioError> {
            let s = v.map_or(default, |v| *v.get_ref());
            if s.is_finite() && s > 0.0 && s <= MAX_TIMEOUT_S {
                Ok(Duration::from_secs_f64(s))
            } else {
                Err(err(
                    v.map(Spanned::span),
                    key,
                    format!(
                        "{} is out of range: allowed > 0 ..= {MAX_TIMEOUT_S} s",
                        shown(s)
                    ),
                ))
            }
        };
        let stage_timeout = secs(
            file.run.stage_timeout_s.as_ref(),
            5.0,
            "run.stage_timeout_s",
        )?;
        let connect_timeout = secs(
            file.run.connect_timeout_s.as_ref(),
            30.0,
            "run.connect_timeout_s",
        )?;
        let hybrid_spin_us = file
            .run
            .hybrid_spin_us
            .as_ref()
            .map_or(50, |v| *v.get_ref());
        if hybrid_spin_us > MAX_HYBRID_SPIN_US {
            return Err(err(
                file.run.hybrid_spin_us.as_ref().map(Spanned::span),
                "run.hybrid_spin_us",
                format!("{hybrid_spin_us} is out of range: allowed 0 ..= {MAX_HYBRID_SPIN_US} us"),
            ));
        }

        // [topics]
        let declared_topics = match &file.topics {
            Some(t) => declared::declared_topics(t)
                .map_err(|(span, key, message)| err(span, &key, message))?,
            None => BTreeMap::new(),
        };

        // [roles]
        let mut roles = BTreeMap::new();
        for (name, r) in &file.roles {
            let key = format!("roles.{name}");
            let anchor = r
                .service
                .as_ref()
                .map_or_else(|| r.writes.span(), Spanned::span);
            if RESERVED_ROLES.contains(&name.as_str()) {
                return Err(err(
                    Some(anchor),
                    &key,
                    format!("`{name}` is reserved for the runtime; pick another role name"),
                ));
            }
            let reads = r
                .reads
                .as_ref()
                .map(|v| v.get_ref().clone())
                .unwrap_or_default();
            let reads_span = r
                .reads
                .as_ref()
                .map_or_else(|| anchor.clone(), Spanned::span);
            let exec = r.exec.as_ref().map(|e| e.get_ref().clone());
            if exec
                .as_ref()
                .is_some_and(|e| e.is_empty() || e[0].is_empty())
            {
                return Err(err(
                    r.exec.as_ref().map(Spanned::span),
                    &format!("{key}.exec"),
                    "the command is empty; give the program and its arguments, e.g. [\"python3\", \"controller.py\"]".to_string(),
                ));
            }
            let (service, leads) = match &r.service {
                Some(service) => {
                    let service = service.get_ref();
                    let Some(entry) = registry.get(service) else {
                        return Err(err(
                            Some(anchor),
                            &format!("{key}.service"),
                            format!(
                                "unknown service `{service}`; known services: {}",
                                registry.names().join(", ")
                            ),
                        ));
                    };
                    if let Some(l) = &r.leads {
                        return Err(err(
                            Some(l.span()),
                            &format!("{key}.leads"),
                            format!("service `{service}` says whether it leads; `leads` is for a role without `service`"),
                        ));
                    }
                    if reads.len() != entry.inputs.len() {
                        return Err(err(
                            Some(reads_span),
                            &format!("{key}.reads"),
                            format!(
                                "service `{service}` reads {} topics, the scenario lists {}",
                                entry.inputs.len(),
                                reads.len()
                            ),
                        ));
                    }
                    if exec.is_none() && !entry.native {
                        return Err(err(
                            Some(anchor),
                            &format!("{key}.exec"),
                            format!("service `{service}` has no Rust implementation; give the role an `exec` command that serves it"),
                        ));
                    }
                    (service.clone(), entry.leads)
                }
                None => {
                    if exec.is_none() && r.fmu.is_none() {
                        return Err(err(
                            Some(anchor),
                            &key,
                            "a role needs a `service` (a registered one), or an `exec` command or an `fmu` that serves it on declared topics".to_string(),
                        ));
                    }
                    if !declared_topics.contains_key(r.writes.get_ref()) {
                        return Err(err(
                            Some(r.writes.span()),
                            &format!("{key}.writes"),
                            format!(
                                "role `{name}` has no `service`: the topic it writes, `{}`, must be declared in [topics.{}]",
                                r.writes.get_ref(),
                                r.writes.get_ref()
                            ),
                        ));
                    }
                    if reads.len() > crate::step::participant::MAX_INPUTS {
                        return Err(err(
                            Some(reads_span),
                            &format!("{key}.reads"),
                            format!(
                                "{} topics; a participant reads at most {}",
                                reads.len(),
                                crate::step::participant::MAX_INPUTS
                            ),
                        ));
                    }
                    let leads = r.leads.as_ref().map(|l| *l.get_ref());
                    if r.fmu.is_some() {
                        ("fmu".to_string(), leads.unwrap_or(true))
                    } else {
                        (DECLARED_SERVICE.to_string(), leads.unwrap_or(false))
                    }
                }
            };
            if r.service.is_some() && (r.fmu.is_some() || r.map.is_some()) {
                let at = r
                    .fmu
                    .as_ref()
                    .map_or_else(|| r.map.as_ref().map(Spanned::span), |f| Some(f.span()));
                return Err(err(
                    at,
                    &format!("{key}.fmu"),
                    "a role with a `service` is served by it; drop `fmu` and `map`, or the `service`".to_string(),
                ));
            }
            if r.fmu.is_none() {
                if let Some(m) = &r.map {
                    return Err(err(
                        Some(m.span()),
                        &format!("{key}.map"),
                        "`map` binds an FMU's variables; the role has no `fmu`".to_string(),
                    ));
                }
            }
            roles.insert(
                name.clone(),
                Role {
                    service,
                    stage: usize::MAX,
                    reads,
                    writes: r.writes.get_ref().clone(),
                    leads,
                    exec,
                    params: r
                        .params
                        .as_ref()
                        .map(|p| p.get_ref().clone())
                        .unwrap_or_default(),
                    params_line: line_of(
                        source,
                        r.params.as_ref().map_or(anchor, Spanned::span).start,
                    ),
                    declared: None,
                },
            );
        }

        // [schedule]
        let stages_span = file.schedule.stages.span();
        let mut stages = Vec::new();
        for (i, stage) in file.schedule.stages.get_ref().iter().enumerate() {
            if stage.is_empty() {
                return Err(err(
                    Some(stages_span.clone()),
                    "schedule.stages",
                    format!("stage {i} is empty"),
                ));
            }
            let mut names = Vec::new();
            for role in stage {
                let Some(r) = roles.get_mut(role.get_ref()) else {
                    return Err(err(
                        Some(role.span()),
                        "schedule.stages",
                        format!(
                            "stage {i} names role `{}`, which has no [roles.{}] section",
                            role.get_ref(),
                            role.get_ref()
                        ),
                    ));
                };
                if r.stage != usize::MAX {
                    return Err(err(
                        Some(role.span()),
                        "schedule.stages",
                        format!(
                            "role `{}` appears in stage {} and stage {i}",
                            role.get_ref(),
                            r.stage
                        ),
                    ));
                }
                r.stage = i;
                names.push(role.get_ref().clone());
            }
            stages.push(names);
        }
        if let Some((name, _)) = roles.iter().find(|(_, r)| r.stage == usize::MAX) {
            return Err(err(
                Some(stages_span),
                "schedule.stages",
                format!("role `{name}` is in no stage"),
            ));
        }

        if roles.len() > MAX_ROLES {
            let (name, r) = file
                .roles
                .iter()
                .nth(MAX_ROLES)
                .expect("more than MAX_ROLES");
            return Err(err(
                Some(r.service.as_ref().map_or_else(|| r.writes.span(), Spanned::span)),
                &format!("roles.{name}"),
                format!(
                    "{} roles; a run has at most {MAX_ROLES} (one step lane each, the recorder takes another)",
                    roles.len()
                ),
            ));
        }

        // Topics: one writer each; every read has a writer of the same type.
        let mut topics: Vec<TopicBinding> = Vec::new();
        let mut infos = BTreeMap::new();
        for (name, r) in &roles {
            if let Some(t) = topics.iter().find(|t| t.name == r.writes) {
                return Err(err(
                    Some(file.roles[name].writes.span()),
                    &format!("roles.{name}.writes"),
                    format!(
                        "topic `{}` is already written by role `{}`",
                        r.writes, t.writer
                    ),
                ));
            }
            let info = match registry
                .get(&r.service)
                .filter(|_| file.roles[name].service.is_some())
            {
                Some(entry) => entry.output.info,
                None => declared_topics[&r.writes],
            };
            if let Some(d) = declared_topics.get(&r.writes) {
                if d.type_name != info.type_name {
                    return Err(err(
                        Some(file.roles[name].writes.span()),
                        &format!("topics.{}", r.writes),
                        format!(
                            "topic `{}` is declared as {}, but its writer `{name}` (service `{}`) publishes {}: declare the service's fields (and type) or drop the declaration",
                            r.writes, d.type_name, r.service, info.type_name
                        ),
                    ));
                }
            }
            infos.insert(r.writes.clone(), info);
            topics.push(TopicBinding {
                name: r.writes.clone(),
                writer: name.clone(),
                type_name: info.type_name.to_string(),
            });
        }
        for (name, role) in &mut roles {
            let r = &file.roles[name];
            let span = r.reads.as_ref().map(Spanned::span);
            let key = format!("roles.{name}.reads");
            let mut read_infos = Vec::new();
            for topic in &role.reads {
                let Some(t) = topics.iter().find(|t| &t.name == topic) else {
                    return Err(err(
                        span,
                        &key,
                        format!("topic `{topic}` is written by no role"),
                    ));
                };
                read_infos.push(infos[topic]);
                if let Some(entry) = registry.get(&role.service).filter(|_| r.service.is_some()) {
                    let expected = entry.inputs[read_infos.len() - 1];
                    if t.type_name != expected {
                        return Err(err(
                            span,
                            &key,
                            type_mismatch(topic, name, expected, &t.writer, &t.type_name),
                        ));
                    }
                }
            }
            if let Some(fmu) = &r.fmu {
                let spec = fmu_spec(
                    path,
                    source,
                    name,
                    fmu,
                    r.map.as_ref(),
                    &role.reads,
                    &role.writes,
                )
                .map_err(|(span, key, message)| err(span, &key, message))?;
                role.declared = Some(crate::app::registry::ServiceEntry::fmu(
                    spec,
                    infos[&role.writes],
                    read_infos,
                    role.leads,
                ));
            } else if r.service.is_none() {
                role.declared = Some(crate::app::registry::ServiceEntry::declared(
                    DECLARED_SERVICE,
                    infos[&role.writes],
                    read_infos,
                    role.leads,
                    None,
                ));
            }
        }
        if let Some(topic) = declared_topics.keys().find(|t| !infos.contains_key(*t)) {
            let t = &file.topics.as_ref().expect("declared")[topic];
            return Err(err(
                Some(t.fields.span()),
                &format!("topics.{topic}"),
                format!("topic `{topic}` is declared but no role writes it"),
            ));
        }

        // Same-step dependencies (writer publishes stamp k, reader reads it at step k): no
        // cycle, and the writer's stage comes first.
        let leads = |role: &str| roles[role].leads;
        let mut edges: BTreeMap<&str, Vec<(&str, &str)>> = BTreeMap::new();
        for (name, r) in &roles {
            for topic in &r.reads {
                let t = topics
                    .iter()
                    .find(|t| &t.name == topic)
                    .expect("checked above");
                if !leads(&t.writer) {
                    edges
                        .entry(t.writer.as_str())
                        .or_default()
                        .push((name.as_str(), topic.as_str()));
                }
            }
        }
        if let Some(cycle) = find_cycle(
            &roles.keys().map(String::as_str).collect::<Vec<_>>(),
            &edges,
        ) {
            return Err(err(
                Some(file.schedule.stages.span()),
                "schedule.stages",
                format!(
                    "stage cycle: {} read each other's same-step outputs",
                    cycle.join(" -> ")
                ),
            ));
        }
        for (writer, readers) in &edges {
            for (reader, topic) in readers {
                let (ws, rs) = (roles[*writer].stage, roles[*reader].stage);
                if ws >= rs {
                    return Err(err(Some(file.schedule.stages.span()), "schedule.stages", format!(
                        "role `{reader}` (stage {rs}) reads `{topic}`, written in the same step by `{writer}` (stage {ws}); the writer must be in an earlier stage")));
                }
            }
        }

        let on_crash = overrides.on_crash.or(file.run.on_crash).unwrap_or_default();
        let groups = Self::groups(&file, &stages, &roles, &overrides)
            .map_err(|(span, key, message)| err(span, &key, message))?;
        let groups_origin = match (&overrides.groups, groups.is_empty()) {
            (_, true) => String::new(),
            (Some(GroupsOverride::Auto), false) => format!(
                "--groups auto: {} usable CPUs, the stage order split into {} runs of consecutive roles",
                crate::wait::auto::usable_cpus(),
                groups.len()
            ),
            (Some(_), false) => "--groups".to_string(),
            (None, false) => format!("{} [groups]", path.display()),
        };

        let cpus = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
        for (role, cpu) in &file.run.pinning {
            let (span, cpu) = (Some(cpu.span()), *cpu.get_ref());
            if cpu >= cpus {
                return Err(err(
                    span.clone(),
                    &format!("run.pinning.{role}"),
                    format!(
                        "CPU {cpu} does not exist; this machine has CPUs 0..={}",
                        cpus - 1
                    ),
                ));
            }
            if !roles.contains_key(role)
                && !groups.contains_key(role)
                && !RESERVED_ROLES.contains(&role.as_str())
            {
                return Err(err(
                    span,
                    &format!("run.pinning.{role}"),
                    format!("pinning names `{role}`, which is not a role or a group"),
                ));
            }
            if let Some((group, _)) = groups.iter().find(|(_, m)| m.contains(role)) {
                return Err(err(
                    span,
                    &format!("run.pinning.{role}"),
                    format!("role `{role}` runs in group `{group}`'s process: pin the group"),
                ));
            }
        }
        let mut auto_pinning = BTreeMap::new();
        let (wait, wait_origin) = match (overrides.wait, file.run.wait) {
            (Some(w), _) => (w, "--wait".to_string()),
            (None, Some(WaitChoice::Fixed(w))) => (w, format!("{} [run] wait", path.display())),
            (None, Some(WaitChoice::Auto) | None) => {
                let grouped: usize = groups.values().map(Vec::len).sum();
                let processes = roles.len() - grouped + groups.len() + RESERVED_ROLES.len();
                let a = crate::wait::auto::choose(
                    crate::wait::auto::usable_cpus(),
                    processes,
                    overrides.paced,
                    crate::wait::auto::other_runnable(),
                );
                if a.spread && file.run.pinning.is_empty() {
                    let mut order = vec![crate::app::registry::SCHEDULER];
                    for role in stages.iter().flatten() {
                        let process = process_of(&groups, role);
                        if !order.contains(&process) {
                            order.push(process);
                        }
                    }
                    order.push(crate::app::registry::RECORDER);
                    auto_pinning = crate::wait::auto::alternate_cpus(
                        &order,
                        &crate::wait::auto::allowed_cpus(),
                    );
                }
                (a.strategy, a.reason)
            }
        };
        let name = file.run.name.clone().unwrap_or_else(|| {
            path.file_stem().map_or_else(
                || "scenario".to_string(),
                |s| s.to_string_lossy().into_owned(),
            )
        });
        Ok(Self {
            path: path.to_path_buf(),
            source: source.to_string(),
            name,
            run: RunSettings {
                dt_s,
                n_steps,
                wait,
                wait_origin,
                tuning: WaitTuning {
                    hybrid_spin: Duration::from_micros(hybrid_spin_us),
                    pure_spin_polls: file.run.spin_pure_polls.unwrap_or(0),
                },
                stage_timeout,
                connect_timeout,
                on_crash,
                pinning: file
                    .run
                    .pinning
                    .iter()
                    .map(|(role, cpu)| (role.clone(), *cpu.get_ref()))
                    .collect(),
                auto_pinning,
            },
            stages,
            roles,
            topics,
            declared_topics,
            groups,
            groups_origin,
        })
    }

    /// The groups of the run: `--groups` if given, else the file's `[groups]`, validated
    /// against the roles (see `groups.rs`).
    fn groups(
        file: &ScenarioFile,
        stages: &[Vec<String>],
        roles: &BTreeMap<String, Role>,
        overrides: &Overrides,
    ) -> Result<BTreeMap<String, Vec<String>>, groups::GroupError> {
        let order: Vec<&String> = stages.iter().flatten().collect();
        let facts = order
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let facts = groups::RoleFacts {
                    order: i,
                    foreign: roles[*r].exec.is_some(),
                };
                ((*r).clone(), facts)
            })
            .collect();
        let entries = match &overrides.groups {
            Some(GroupsOverride::None) => return Ok(BTreeMap::new()),
            Some(GroupsOverride::Auto) => groups::auto(
                &order
                    .iter()
                    .map(|r| ((*r).clone(), roles[*r].exec.is_some()))
                    .collect::<Vec<_>>(),
                crate::wait::auto::usable_cpus(),
            ),
            Some(GroupsOverride::Set(set)) => set
                .iter()
                .map(|(name, members)| groups::GroupEntry {
                    name: name.clone(),
                    span: None,
                    roles: members.iter().map(|r| (r.clone(), None)).collect(),
                })
                .collect(),
            None => file
                .groups
                .iter()
                .flatten()
                .map(|(name, members)| groups::GroupEntry {
                    name: name.clone(),
                    span: Some(members.span()),
                    roles: members
                        .get_ref()
                        .iter()
                        .map(|r| (r.get_ref().clone(), Some(r.span())))
                        .collect(),
                })
                .collect(),
        };
        let key = |name: &str| match overrides.groups {
            Some(_) => "--groups".to_string(),
            None => format!("groups.{name}"),
        };
        groups::validate(&entries, &facts, key)
    }

    /// The run's groups as a `--groups` value (`none` without any).
    #[must_use]
    pub fn groups_override(&self) -> GroupsOverride {
        if self.groups.is_empty() {
            return GroupsOverride::None;
        }
        GroupsOverride::Set(
            self.groups
                .iter()
                .map(|(n, m)| (n.clone(), m.clone()))
                .collect(),
        )
    }

    /// The process that serves `role`: its group's name, or the role's own.
    #[must_use]
    pub fn process_of<'a>(&'a self, role: &'a str) -> &'a str {
        process_of(&self.groups, role)
    }

    /// The processes of the run's roles in stage order (a group at its first role), each with
    /// the roles it serves.
    #[must_use]
    pub fn processes(&self) -> Vec<(&str, Vec<&str>)> {
        let mut out: Vec<(&str, Vec<&str>)> = Vec::new();
        for role in self.stages.iter().flatten() {
            let process = self.process_of(role);
            match out.iter_mut().find(|(p, _)| *p == process) {
                Some((_, roles)) => roles.push(role),
                None => out.push((process, vec![role])),
            }
        }
        out
    }
}

/// The group of `role` in `groups`, or the role itself.
fn process_of<'a>(groups: &'a BTreeMap<String, Vec<String>>, role: &'a str) -> &'a str {
    groups
        .iter()
        .find(|(_, members)| members.iter().any(|m| m == role))
        .map_or(role, |(name, _)| name.as_str())
}

/// A value for a message: in exponent form when plain digits would be long (1e300 is 301
/// digits written out).
fn shown(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// An FMU role's binding: its file resolved against the scenario's directory, its `map`
/// entries split into topic and field (the topic one the role reads or writes).
fn fmu_spec(
    path: &Path,
    source: &str,
    role: &str,
    fmu: &Spanned<String>,
    map: Option<&Spanned<BTreeMap<String, String>>>,
    reads: &[String],
    writes: &str,
) -> Result<crate::fmu::FmuSpec, declared::Refusal> {
    let line = line_of(source, fmu.span().start);
    let mut entries = Vec::new();
    if let Some(m) = map {
        for (var, target) in m.get_ref() {
            let split = target
                .split_once('.')
                .filter(|(t, f)| (reads.iter().any(|r| r == t) || *t == writes) && !f.is_empty());
            let Some((topic, field)) = split else {
                return Err((
                    Some(m.span()),
                    format!("roles.{role}.map.{var}"),
                    format!(
                        "`{target}` is not `<topic>.<field>` of a topic the role reads ({}) or writes ({writes})",
                        reads.join(", ")
                    ),
                ));
            };
            entries.push((var.clone(), topic.to_string(), field.to_string()));
        }
    }
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    Ok(crate::fmu::FmuSpec {
        path: dir.join(fmu.get_ref()),
        written: fmu.get_ref().clone(),
        map: entries,
        line,
        map_line: map.map_or(line, |m| line_of(source, m.span().start)),
    })
}

fn type_mismatch(topic: &str, reader: &str, expected: &str, writer: &str, actual: &str) -> String {
    use crate::base::topic::split_type_name;
    match (split_type_name(expected), split_type_name(actual)) {
        (Some(a), Some(b)) if a.base == b.base => format!(
            "topic `{topic}`: type {} has layout hash {} in reader `{reader}` but {} in writer `{writer}`",
            a.base, a.hash_hex, b.hash_hex
        ),
        _ => format!("topic `{topic}`: reader `{reader}` expects {expected}, writer `{writer}` publishes {actual}"),
    }
}
