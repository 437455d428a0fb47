//! The FMU participant: its variables bound to topic fields, stepped on bytes
//! ([`RawParticipant`]), its serialised state kept for a takeover.

use crate::base::topic::generate::TopicInfo;
use crate::base::topic::{Field, FieldKind};
use crate::step::participant::{BuildContext, BuildError, StepError};
use crate::step::raw::{RawParticipant, RawStepper, RawTypes};
use crate::step::stepper::{RolePorts, Stepper, StepperError};
use crate::transport::input_log::InputLog;
use crate::transport::mailbox::RawMailbox;
use iceoryx2::config::Config;
use iceoryx2::prelude::SemanticString;
use lockstep_fmi::{Fmu, ModelDescription, Scalar, VarType, Variable};

use super::FmuSpec;

/// One FMU variable at one place of a sample.
#[derive(Debug, Clone, Copy)]
struct Slot {
    /// Read topic index (inputs; 0 for the output).
    sample: usize,
    offset: usize,
    kind: FieldKind,
    vr: u32,
    var_type: VarType,
}

struct Bound {
    outputs: Vec<Slot>,
    inputs: Vec<Slot>,
}

fn refuse(ctx: &BuildContext, line: usize, key: &str, message: String) -> BuildError {
    BuildError::At {
        line,
        key: format!("roles.{}.{key}", ctx.role),
        message,
    }
}

fn fits(kind: FieldKind, t: VarType) -> bool {
    matches!(
        (kind, t),
        (FieldKind::F64, VarType::Float64)
            | (FieldKind::I64, VarType::Int32 | VarType::Int64)
            | (FieldKind::U64, VarType::UInt64)
            | (FieldKind::Bool, VarType::Boolean)
    )
}

fn kind_name(kind: FieldKind) -> String {
    let mut s = String::new();
    kind.write_spelling(&mut s);
    s
}

fn fields(info: &TopicInfo) -> impl Iterator<Item = &Field> {
    info.fields.iter().skip(1)
}

/// Binds the FMU's variables (its description `md`) to the fields of the topics `reads`
/// (tables `types.inputs`) and `writes` (`types.output`), and fits the role's parameters to
/// their variables' types and ranges: the start values to set, by name.
fn bind(
    spec: &FmuSpec,
    md: &ModelDescription,
    types: RawTypes<'_>,
    ctx: &BuildContext,
    reads: &[String],
    writes: &str,
) -> Result<(Bound, Vec<(String, Scalar)>), BuildError> {
    let names = |vars: &mut dyn Iterator<Item = &Variable>| {
        vars.map(|v| v.name.as_str()).collect::<Vec<_>>().join(", ")
    };
    for (var, topic, field) in &spec.map {
        if md.variable(var).is_none() {
            return Err(refuse(
                ctx,
                spec.map_line,
                "map",
                format!(
                    "`{var}` (mapped to `{topic}.{field}`) is no variable of {}; its variables: {}",
                    spec.written,
                    names(&mut md.variables.iter())
                ),
            ));
        }
    }
    let mapped = |topic: &str, field: &str| {
        spec.map
            .iter()
            .find(|(_, t, f)| t == topic && f == field)
            .map(|(v, _, _)| v.as_str())
    };
    let slot = |sample: usize, f: &Field, v: &Variable, line: usize, key: &str| {
        if fits(f.kind, v.var_type) {
            Ok(Slot {
                sample,
                offset: f.offset,
                kind: f.kind,
                vr: v.value_reference,
                var_type: v.var_type,
            })
        } else {
            Err(refuse(ctx, line, key, format!(
                "field `{}` is {}, FMU variable `{}` is {}: they do not fit (f64: Float64, i64: Int32 or Int64, u64: UInt64, bool: Boolean)",
                f.name,
                kind_name(f.kind),
                v.name,
                v.var_type.fmi_name(md.fmi_version)
            )))
        }
    };
    let mut outputs = Vec::new();
    for f in fields(types.output) {
        let var = mapped(writes, f.name).unwrap_or(f.name);
        let Some(v) = md.variable(var) else {
            return Err(refuse(ctx, spec.line, "writes", format!(
                "field `{writes}.{}` has no FMU variable `{var}` in {}; its outputs: {} (name one with map = {{ <variable> = \"{writes}.{}\" }})",
                f.name,
                spec.written,
                names(&mut md.outputs()),
                f.name
            )));
        };
        outputs.push(slot(0, f, v, spec.line, "writes")?);
    }
    let mut inputs = Vec::new();
    let mut starts = Vec::new();
    for v in md.inputs() {
        let source = spec.map.iter().find(|(m, _, _)| m == &v.name);
        let found = reads.iter().enumerate().find_map(|(i, topic)| {
            let info = &types.inputs[i];
            fields(info)
                .find(|f| match source {
                    Some((_, t, field)) => t == topic && f.name == field,
                    None => f.name == v.name && mapped(topic, f.name).is_none(),
                })
                .map(|f| (i, f))
        });
        let Some((i, f)) = found else {
            let offered: Vec<String> = reads
                .iter()
                .zip(types.inputs)
                .flat_map(|(t, info)| fields(info).map(move |f| format!("{t}.{}", f.name)))
                .collect();
            let wanted = source.map_or_else(
                || format!("a field `{}`", v.name),
                |(_, t, f)| format!("`{t}.{f}`"),
            );
            return Err(refuse(ctx, spec.map_line, "reads", format!(
                "FMU input `{}` of {} is fed by {wanted}, which no read topic has; the read fields: [{}]",
                v.name,
                spec.written,
                offered.join(", ")
            )));
        };
        inputs.push(slot(i, f, v, spec.map_line, "reads")?);
    }
    for (key, value) in &ctx.params {
        let scalar = match value {
            toml::Value::Float(x) => Scalar::F64(*x),
            toml::Value::Integer(n) => Scalar::I64(*n),
            toml::Value::Boolean(b) => Scalar::Bool(*b),
            other => {
                return Err(BuildError::Param {
                    file: ctx.scenario_path.clone(),
                    line: None,
                    role: ctx.role.clone(),
                    key: key.clone(),
                    message: format!("= {other} is not a number or a boolean"),
                })
            }
        };
        // An integer written for a Float64 parameter is that number.
        let scalar = match (scalar, md.variable(key).map(|v| v.var_type)) {
            (Scalar::I64(n), Some(VarType::Float64)) => Scalar::F64(n as f64),
            (s, _) => s,
        };
        let fitted = md
            .check_start(&spec.path, key, scalar)
            .map_err(|e| BuildError::Param {
                file: ctx.scenario_path.clone(),
                line: None,
                role: ctx.role.clone(),
                key: key.clone(),
                message: e.to_string(),
            })?;
        starts.push((key.clone(), fitted));
    }
    Ok((Bound { outputs, inputs }, starts))
}

/// Refuses a bad FMU role before the run starts: the file, its variables' binding to the
/// role's topics and its parameters, from the FMU's description alone (none of the FMU's
/// code runs in the checking process).
pub fn check_fmu(
    spec: &FmuSpec,
    types: RawTypes<'_>,
    ctx: &BuildContext,
    ports: &RolePorts,
) -> Result<(), BuildError> {
    let md = lockstep_fmi::read_description(&spec.path)
        .map_err(|e| refuse(ctx, spec.line, "fmu", e.to_string()))?;
    bind(spec, &md, types, ctx, &ports.reads, &ports.writes).map(|_| ())
}

/// Loads the FMU (its own instance in this process), binds it and sets its start values.
fn load(
    spec: &FmuSpec,
    types: RawTypes<'_>,
    ctx: &BuildContext,
    ports: &RolePorts,
) -> Result<(Fmu, Bound), BuildError> {
    let fmu_err = |e: lockstep_fmi::FmuError| refuse(ctx, spec.line, "fmu", e.to_string());
    let mut fmu = Fmu::load(&spec.path, &ctx.role).map_err(fmu_err)?;
    let md = fmu.description().clone();
    let (bound, starts) = bind(spec, &md, types, ctx, &ports.reads, &ports.writes)?;
    for (key, value) in starts {
        fmu.set_start(&key, value).map_err(|e| BuildError::Param {
            file: ctx.scenario_path.clone(),
            line: None,
            role: ctx.role.clone(),
            key,
            message: e.to_string(),
        })?;
    }
    Ok((fmu, bound))
}

/// The stepper of an FMU role.
pub fn build_fmu(
    fmu_spec: &FmuSpec,
    types: RawTypes<'_>,
    ctx: &BuildContext,
    spec: &RolePorts,
    config: &Config,
) -> Result<Box<dyn Stepper>, StepperError> {
    let (mut fmu, bound) = load(fmu_spec, types, ctx, spec)?;
    let step_err = |e: lockstep_fmi::FmuError| {
        StepperError::Build(BuildError::Refused(format!("role `{}`: {e}", ctx.role)))
    };
    fmu.initialize(0.0, None).map_err(step_err)?;
    let prefix = String::from_utf8_lossy(config.global.prefix.as_bytes()).into_owned();
    let md = fmu.description();
    let states = if md.can_get_and_set_state && md.can_serialize_state && !prefix.is_empty() {
        let size = fmu.serialize_state().map_err(step_err)?.len();
        Some(RawMailbox::open(
            &prefix,
            &format!("{}.fmu-state", spec.writes),
            16 + size,
        )?)
    } else {
        None
    };
    let sizes: Vec<usize> = types.inputs.iter().map(|i| i.size).collect();
    let log = if prefix.is_empty() {
        None
    } else {
        Some(InputLog::open(&prefix, &spec.writes, &sizes)?)
    };
    let participant = FmuParticipant {
        fmu,
        bound,
        dt_s: ctx.dt_s,
        leads: types.leads,
        states,
        log,
        logged: sizes.iter().map(|n| vec![0; *n]).collect(),
        scratch: Vec::new(),
        role: ctx.role.clone(),
    };
    Ok(Box::new(RawStepper::new(
        participant,
        &ctx.role,
        spec,
        types,
        config,
    )?))
}

struct FmuParticipant {
    fmu: Fmu,
    bound: Bound,
    dt_s: f64,
    leads: bool,
    /// `[stamp][len][serialised state]` after the step whose output has that stamp.
    states: Option<RawMailbox>,
    /// The role's input log (written by its `RawStepper`), read to re-simulate.
    log: Option<InputLog>,
    logged: Vec<Vec<u8>>,
    scratch: Vec<u8>,
    role: String,
}

fn fmu_err(e: lockstep_fmi::FmuError) -> StepError {
    StepError::Model(e.to_string())
}

impl FmuParticipant {
    fn set_inputs(&mut self, inputs: &[Vec<u8>]) -> Result<(), StepError> {
        for s in &self.bound.inputs {
            let b = &inputs[s.sample][s.offset..];
            let word = || <[u8; 8]>::try_from(&b[..8]).expect("8 bytes");
            let r = match s.var_type {
                VarType::Float64 => self.fmu.set_f64(&[s.vr], &[f64::from_ne_bytes(word())]),
                VarType::Int32 => {
                    let n = i64::from_ne_bytes(word());
                    let n = i32::try_from(n).map_err(|_| {
                        StepError::Model(format!(
                            "input {n} does not fit the FMU's Int32 variable (value reference {})",
                            s.vr
                        ))
                    })?;
                    self.fmu.set_i32(&[s.vr], &[n])
                }
                VarType::Int64 => self.fmu.set_i64(&[s.vr], &[i64::from_ne_bytes(word())]),
                VarType::UInt64 => self.fmu.set_u64(&[s.vr], &[u64::from_ne_bytes(word())]),
                VarType::Boolean => self.fmu.set_bool(&[s.vr], &[b[0] != 0]),
            };
            r.map_err(fmu_err)?;
        }
        Ok(())
    }

    fn get_outputs(&mut self, out: &mut [u8]) -> Result<(), StepError> {
        for s in &self.bound.outputs {
            let at = s.offset;
            match s.var_type {
                VarType::Float64 => {
                    let mut x = [0.0];
                    self.fmu.get_f64(&[s.vr], &mut x).map_err(fmu_err)?;
                    out[at..at + 8].copy_from_slice(&x[0].to_ne_bytes());
                }
                VarType::Int32 => {
                    let mut x = [0i32];
                    self.fmu.get_i32(&[s.vr], &mut x).map_err(fmu_err)?;
                    out[at..at + 8].copy_from_slice(&i64::from(x[0]).to_ne_bytes());
                }
                VarType::Int64 => {
                    let mut x = [0i64];
                    self.fmu.get_i64(&[s.vr], &mut x).map_err(fmu_err)?;
                    out[at..at + 8].copy_from_slice(&x[0].to_ne_bytes());
                }
                VarType::UInt64 => {
                    let mut x = [0u64];
                    self.fmu.get_u64(&[s.vr], &mut x).map_err(fmu_err)?;
                    out[at..at + 8].copy_from_slice(&x[0].to_ne_bytes());
                }
                VarType::Boolean => {
                    let mut x = [false];
                    self.fmu.get_bool(&[s.vr], &mut x).map_err(fmu_err)?;
                    out[at] = u8::from(x[0]);
                }
            }
            debug_assert!(fits(s.kind, s.var_type));
        }
        Ok(())
    }

    /// From the fresh instance at t0: every step before output stamp `stamp` again, on the
    /// inputs the role's log holds (a plant's steps 0..stamp, a controller's 0..=stamp); a
    /// plant's outputs must then be `last`'s bit for bit.
    fn resimulate(&mut self, stamp: u64, last: &[u8]) -> Result<(), StepError> {
        let role = self.role.clone();
        let Some(mut log) = self.log.take() else {
            return Err(StepError::Model(format!(
                "role `{role}`: no serialised FMU state for stamp {stamp} and no input log to re-simulate from"
            )));
        };
        let steps = if self.leads { stamp } else { stamp + 1 };
        let mut logged = std::mem::take(&mut self.logged);
        let mut result = Ok(());
        for j in 0..steps {
            match log.read(j, &mut logged) {
                Ok(true) => {}
                Ok(false) => {
                    result = Err(StepError::Model(format!(
                        "role `{role}`: re-simulating to stamp {stamp}: the input log has no step {j}"
                    )));
                    break;
                }
                Err(e) => {
                    result = Err(StepError::Model(format!(
                        "role `{role}`: reading the input log: {e}"
                    )));
                    break;
                }
            }
            result = self.set_inputs(&logged).and_then(|()| {
                self.fmu
                    .do_step(j as f64 * self.dt_s, self.dt_s)
                    .map_err(fmu_err)
            });
            if result.is_err() {
                break;
            }
        }
        self.logged = logged;
        self.log = Some(log);
        result?;
        if self.leads {
            let mut now = vec![0; last.len()];
            now[..8].copy_from_slice(&last[..8]);
            self.get_outputs(&mut now)?;
            if now != last {
                return Err(StepError::Model(format!(
                    "role `{role}`: re-simulating from t0 to stamp {stamp} does not reproduce the FMU's last output"
                )));
            }
        }
        Ok(())
    }

    /// Keeps the state the FMU has now as the one of output stamp `stamp`.
    fn keep_state(&mut self, stamp: u64) -> Result<(), StepError> {
        let Some(states) = &self.states else {
            return Ok(());
        };
        // `[stamp][len][state]` in the reused scratch buffer (no allocation a step).
        self.scratch.clear();
        self.scratch.extend_from_slice(&stamp.to_ne_bytes());
        self.scratch.extend_from_slice(&[0; 8]);
        self.fmu
            .serialize_state_into(&mut self.scratch)
            .map_err(fmu_err)?;
        let len = self.scratch.len() - 16;
        if self.scratch.len() > states.payload() {
            return Err(StepError::Model(format!(
                "the FMU's serialised state grew to {len} bytes; its mailbox holds {}",
                states.payload() - 16
            )));
        }
        self.scratch[8..16].copy_from_slice(&(len as u64).to_ne_bytes());
        self.scratch.resize(states.payload(), 0);
        states.write(&self.scratch);
        states.mark_sent(stamp);
        Ok(())
    }
}

impl RawParticipant for FmuParticipant {
    fn init(&mut self, out: &mut [u8]) -> Result<(), StepError> {
        self.get_outputs(out)?;
        self.keep_state(0)
    }

    fn step(&mut self, k: u64, inputs: &[Vec<u8>], out: &mut [u8]) -> Result<(), StepError> {
        self.set_inputs(inputs)?;
        let t = k as f64 * self.dt_s;
        if self.leads {
            self.fmu.do_step(t, self.dt_s).map_err(fmu_err)?;
            self.get_outputs(out)?;
            self.keep_state(k + 1)
        } else {
            self.get_outputs(out)?;
            self.fmu.do_step(t, self.dt_s).map_err(fmu_err)?;
            self.keep_state(k)
        }
    }

    fn restore(&mut self, last: &[u8]) -> Result<(), StepError> {
        let stamp = u64::from_ne_bytes(last[..8].try_into().expect("a stamp"));
        if let Some(states) = &self.states {
            let mut buf = vec![0; states.payload()];
            if states.read(stamp, &mut buf).is_some() {
                let len = u64::from_ne_bytes(buf[8..16].try_into().expect("a length")) as usize;
                return self
                    .fmu
                    .deserialize_state(&buf[16..16 + len])
                    .map_err(fmu_err);
            }
        }
        self.resimulate(stamp, last)
    }
}
