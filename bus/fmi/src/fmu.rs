//! One unpacked FMU and one co-simulation instance of it.

use std::collections::VecDeque;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::fs::File;
use std::io::Read;
use std::mem::ManuallyDrop;
use std::path::{Path, PathBuf};
use std::ptr;
use std::sync::Mutex;

use libloading::Library;

use crate::description::{ModelDescription, ParseError};
use crate::ffi::{self, Fmi2, Fmi2CallbackFunctions, Fmi3, Handle, Status};
use crate::{FmiVersion, FmuError, Scalar, VarType, Variable};

/// How many of the FMU's log messages are kept (the newest); errors carry them.
const LOG_LINES: usize = 16;

/// The logger callbacks' environment: the FMU's newest log messages.
struct LogSink {
    lines: Mutex<VecDeque<String>>,
}

impl LogSink {
    fn snapshot(&self) -> Vec<String> {
        let lines = self.lines.lock().unwrap_or_else(|p| p.into_inner());
        lines.iter().cloned().collect()
    }
}

/// The logger sink, with the signature of `fmi3LogMessageCallback`; FMI 2.0's variadic
/// `fmi2CallbackLogger` reaches it through `src/fmi2_logger.c`.
///
/// # Safety
/// `env` is the `LogSink` this crate passed as instance environment; the strings are NUL
/// terminated or NULL.
#[no_mangle]
unsafe extern "C" fn lockstep_fmi_log_sink(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let sink = unsafe { &*(env as *const LogSink) };
    let status = match status {
        0 => "OK",
        1 => "Warning",
        2 => "Discard",
        3 => "Error",
        4 => "Fatal",
        _ => "Pending",
    };
    let line = format!("{status} [{}] {}", text(category), text(message));
    let mut lines = sink.lines.lock().unwrap_or_else(|p| p.into_inner());
    if lines.len() == LOG_LINES {
        lines.pop_front();
    }
    lines.push_back(line);
}

enum Api {
    V2(Fmi2),
    V3(Fmi3),
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initialized,
    /// After an Error or Fatal status: no more calls but `fmi2FreeInstance`/`fmi3FreeInstance`
    /// (Error) or none at all (Fatal).
    Failed(Status),
}

/// One unpacked FMU and one co-simulation instance of it.
///
/// Dropping it calls `fmi2Terminate`/`fmi3Terminate` (if initialised and not failed), then
/// `fmi2FreeInstance`/`fmi3FreeInstance` (unless a call returned Fatal), unloads the binary
/// and removes the temporary directory.
pub struct Fmu {
    path: PathBuf,
    md: ModelDescription,
    api: Api,
    instance: Handle,
    phase: Phase,
    log: Box<LogSink>,
    _callbacks: Option<Box<Fmi2CallbackFunctions>>,
    _strings: Vec<CString>,
    lib: ManuallyDrop<Library>,
    dir: ManuallyDrop<tempfile::TempDir>,
}

// SAFETY: the instance is only used through `&mut self`, one call at a time; FMI does not tie
// an instance to the thread that created it, and the log sink is behind a mutex.
unsafe impl Send for Fmu {}

/// The platform folder under `binaries/` for this build's target.
fn platform_dir(version: FmiVersion) -> &'static str {
    match (version, std::env::consts::ARCH) {
        (FmiVersion::V2, "x86_64") => "linux64",
        (FmiVersion::V2, "x86") => "linux32",
        (FmiVersion::V2, _) => "unsupported-for-fmi2",
        (FmiVersion::V3, "x86_64") => "x86_64-linux",
        (FmiVersion::V3, "aarch64") => "aarch64-linux",
        (FmiVersion::V3, _) => "unknown-linux",
    }
}

/// `file://` URI of `path`, percent-encoding what is not unreserved (FMI 2.0
/// `fmuResourceLocation`).
fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for &b in path.as_os_str().as_encoded_bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

/// An opened `.fmu` whose description parsed and whose archive lists the binary for this
/// platform; nothing extracted, nothing of the FMU's code run.
struct Archive {
    md: ModelDescription,
    zip: zip::ZipArchive<File>,
    /// `binaries/<platform>/<modelIdentifier>.so`.
    binary: String,
}

impl Archive {
    /// The checks of [`read_description`] (and the start of [`Fmu::load`]).
    fn open(path: &Path) -> Result<Archive, FmuError> {
        let fmu = path.to_path_buf();
        if !path.exists() {
            return Err(FmuError::NotFound { fmu });
        }
        let io = |source| FmuError::Io {
            fmu: fmu.clone(),
            source,
        };
        let mut file = File::open(path).map_err(io)?;
        let mut magic = [0u8; 4];
        let n = file.read(&mut magic).map_err(io)?;
        if n < 4 || &magic[..2] != b"PK" {
            return Err(FmuError::NotAZip {
                fmu,
                reason: format!(
                    "it does not start with the zip signature \"PK\" (its first bytes, hex: {})",
                    magic[..n]
                        .iter()
                        .map(|b| format!("{b:02x}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                ),
            });
        }
        let file = File::open(path).map_err(io)?;
        let corrupt = |e: zip::result::ZipError| FmuError::Corrupt {
            fmu: fmu.clone(),
            reason: e.to_string(),
        };
        let mut archive = zip::ZipArchive::new(file).map_err(corrupt)?;
        let xml = {
            let mut entry = match archive.by_name("modelDescription.xml") {
                Ok(e) => e,
                Err(zip::result::ZipError::FileNotFound) => {
                    return Err(FmuError::NoModelDescription { fmu })
                }
                Err(e) => return Err(corrupt(e)),
            };
            let mut xml = String::new();
            entry
                .read_to_string(&mut xml)
                .map_err(|e| FmuError::Corrupt {
                    fmu: fmu.clone(),
                    reason: format!("modelDescription.xml: {e}"),
                })?;
            xml
        };
        let md = ModelDescription::parse(&xml).map_err(|e| match e {
            ParseError::Xml(reason) => FmuError::BadModelDescription {
                fmu: fmu.clone(),
                reason,
            },
            ParseError::Version(found) => FmuError::UnsupportedVersion {
                fmu: fmu.clone(),
                found,
            },
            ParseError::NotCoSimulation { model_exchange } => FmuError::NotCoSimulation {
                fmu: fmu.clone(),
                model_exchange,
            },
        })?;
        let platform = platform_dir(md.fmi_version);
        let binary = format!("binaries/{platform}/{}.so", md.model_identifier);
        if archive.index_for_name(&binary).is_none() {
            // The folders under binaries/, as unpacking the archive would make them.
            let mut platforms: Vec<String> = archive
                .file_names()
                .filter_map(Result::ok)
                .filter_map(|name| {
                    let (dir, _) = name.strip_prefix("binaries/")?.split_once('/')?;
                    (!dir.is_empty()).then(|| dir.to_string())
                })
                .collect();
            platforms.sort();
            platforms.dedup();
            return Err(FmuError::NoBinary {
                fmu,
                expected: binary,
                platforms,
            });
        }
        Ok(Archive {
            md,
            zip: archive,
            binary,
        })
    }
}

/// Reads `path`'s (a .fmu zip) `modelDescription.xml` and checks the FMU as far as
/// [`Fmu::load`] can without running any of its code: the file is a zip archive with a
/// `modelDescription.xml` that parses, is FMI 2.0 or 3.0 and co-simulation, and the archive
/// lists `binaries/<platform>/<modelIdentifier>.so` for this platform. Nothing is unpacked,
/// loaded or instantiated; the errors are `load`'s.
pub fn read_description(path: &Path) -> Result<ModelDescription, FmuError> {
    Archive::open(path).map(|a| a.md)
}

impl Fmu {
    /// Unpacks `path` (a .fmu zip) into a fresh temporary directory (removed on drop), parses
    /// `modelDescription.xml`, loads `binaries/<platform>/<modelIdentifier>.so` (FMI 2.0
    /// `linux64`, FMI 3.0 `x86_64-linux`), resolves the functions and instantiates one
    /// co-simulation instance (`fmi2Instantiate` with `fmi2CoSimulation` /
    /// `fmi3InstantiateCoSimulation` with eventModeUsed and earlyReturnAllowed false;
    /// visible and loggingOn false) whose logger keeps the FMU's last messages for errors.
    /// Its checks up to the binary's presence are [`read_description`]'s, before unpacking.
    pub fn load(path: &Path, instance_name: &str) -> Result<Fmu, FmuError> {
        let Archive {
            md,
            zip: mut archive,
            binary: rel,
        } = Archive::open(path)?;
        let fmu = path.to_path_buf();
        let io = |source| FmuError::Io {
            fmu: fmu.clone(),
            source,
        };
        let dir = tempfile::Builder::new()
            .prefix("lockstep-fmi-")
            .tempdir()
            .map_err(io)?;
        archive.extract(dir.path()).map_err(|e| FmuError::Corrupt {
            fmu: fmu.clone(),
            reason: e.to_string(),
        })?;
        let binary = dir.path().join(&rel);
        // SAFETY: loading an FMU binary runs its initialisers; that is what an FMU is for.
        let lib = unsafe { Library::new(&binary) }.map_err(|e| FmuError::Load {
            fmu: fmu.clone(),
            binary: rel.clone(),
            reason: e.to_string(),
        })?;
        let with_state = md.can_get_and_set_state && md.can_serialize_state;
        let missing = |name: &str| FmuError::MissingFunction {
            fmu: fmu.clone(),
            name: name.to_string(),
        };
        // SAFETY: the declared types follow the FMI standard of the FMU's version.
        let api = unsafe {
            match md.fmi_version {
                FmiVersion::V2 => Api::V2(Fmi2::resolve(&lib, with_state).map_err(missing)?),
                FmiVersion::V3 => Api::V3(Fmi3::resolve(&lib, with_state).map_err(missing)?),
            }
        };

        let cstr = |s: &str, what: &str| {
            CString::new(s).map_err(|_| FmuError::BadModelDescription {
                fmu: fmu.clone(),
                reason: format!("{what} contains a NUL byte"),
            })
        };
        let resources = dir.path().join("resources");
        let name_c = cstr(instance_name, "the instance name")?;
        let token_c = cstr(&md.instantiation_token, "the instantiation token")?;
        let log = Box::new(LogSink {
            lines: Mutex::new(VecDeque::new()),
        });
        let env = &*log as *const LogSink as Handle;
        let mut callbacks = None;
        let (instance, call, resource_c) = match &api {
            Api::V2(f) => {
                let resource_c = cstr(&file_uri(&resources), "the resource location")?;
                let cb = Box::new(Fmi2CallbackFunctions {
                    logger: ffi::lockstep_fmi2_logger,
                    allocate_memory: ffi::calloc,
                    free_memory: ffi::free,
                    step_finished: None,
                    component_environment: env,
                });
                // SAFETY: fmi2Instantiate with valid strings and callbacks kept alive in `self`.
                let inst = unsafe {
                    (f.instantiate)(
                        name_c.as_ptr(),
                        ffi::FMI2_COSIMULATION,
                        token_c.as_ptr(),
                        resource_c.as_ptr(),
                        &*cb,
                        0,
                        0,
                    )
                };
                callbacks = Some(cb);
                (inst, "fmi2Instantiate", resource_c)
            }
            Api::V3(f) => {
                let mut r = resources.into_os_string().into_string().unwrap_or_default();
                r.push('/');
                let resource_c = cstr(&r, "the resource path")?;
                // SAFETY: fmi3InstantiateCoSimulation with valid strings; `env` lives in `self`.
                let inst = unsafe {
                    (f.instantiate_co_simulation)(
                        name_c.as_ptr(),
                        token_c.as_ptr(),
                        resource_c.as_ptr(),
                        false,
                        false,
                        false,
                        false,
                        ptr::null(),
                        0,
                        env,
                        Some(lockstep_fmi_log_sink),
                        None,
                    )
                };
                (inst, "fmi3InstantiateCoSimulation", resource_c)
            }
        };
        if instance.is_null() {
            let log = log.snapshot();
            drop(lib);
            return Err(FmuError::Instantiate { fmu, call, log });
        }
        Ok(Fmu {
            path: fmu,
            md,
            api,
            instance,
            phase: Phase::Instantiated,
            log,
            _callbacks: callbacks,
            _strings: vec![name_c, token_c, resource_c],
            lib: ManuallyDrop::new(lib),
            dir: ManuallyDrop::new(dir),
        })
    }

    /// The parsed `modelDescription.xml`.
    pub fn description(&self) -> &ModelDescription {
        &self.md
    }

    /// The `.fmu` file this was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The FMU's newest log messages (at most 16), oldest first.
    pub fn log_lines(&self) -> Vec<String> {
        self.log.snapshot()
    }

    fn version(&self) -> FmiVersion {
        self.md.fmi_version
    }

    /// Refuses calls after an Error or Fatal status.
    fn usable(&self, call: &'static str) -> Result<(), FmuError> {
        match self.phase {
            Phase::Failed(s) => Err(FmuError::Unusable {
                fmu: self.path.clone(),
                call,
                status: ffi::status_name(self.version(), s),
            }),
            _ => Ok(()),
        }
    }

    /// OK and Warning pass; any other status is an error (Error and Fatal end the instance).
    fn check(
        &mut self,
        call: &'static str,
        status: Status,
        t: Option<f64>,
        h: Option<f64>,
    ) -> Result<(), FmuError> {
        if status == ffi::OK || status == ffi::WARNING {
            return Ok(());
        }
        if status >= 3 {
            self.phase = Phase::Failed(status);
        }
        Err(FmuError::Status {
            fmu: self.path.clone(),
            call,
            status: ffi::status_name(self.version(), status),
            t,
            h,
            log: self.log.snapshot(),
        })
    }

    /// Sets a variable's start value before initialisation (parameters/inputs); checks the
    /// variable exists, the scalar's kind fits its type (an F64 for a Float64; integers take
    /// I64/U64 in range; bool), its min/max, and that its causality (parameter,
    /// structuralParameter or input) and variability (not constant) allow setting.
    pub fn set_start(&mut self, name: &str, value: Scalar) -> Result<(), FmuError> {
        let (var, value) = self.md.start_value(&self.path, name, value)?;
        let var = var.clone();
        self.set_var(&var, value)
    }

    /// Sets the variable `name` (at any time the FMU allows) after the same type and range
    /// checks as [`Fmu::set_start`], without the causality check.
    pub fn set(&mut self, name: &str, value: Scalar) -> Result<(), FmuError> {
        let var = self.md.lookup(&self.path, name)?.clone();
        let value = self.md.fit(&self.path, &var, value)?;
        self.set_var(&var, value)
    }

    /// Reads the variable `name` as a [`Scalar`] of its type's kind (Int32 as I64).
    pub fn get(&mut self, name: &str) -> Result<Scalar, FmuError> {
        let var = self.md.lookup(&self.path, name)?.clone();
        self.get_var(&var)
    }

    /// Reads `var` (from [`Fmu::description`]) as a [`Scalar`] of its type's kind.
    pub fn get_var(&mut self, var: &Variable) -> Result<Scalar, FmuError> {
        let vr = [var.value_reference];
        Ok(match var.var_type {
            VarType::Float64 => {
                let mut v = [0.0];
                self.get_f64(&vr, &mut v)?;
                Scalar::F64(v[0])
            }
            VarType::Int32 => {
                let mut v = [0];
                self.get_i32(&vr, &mut v)?;
                Scalar::I64(v[0].into())
            }
            VarType::Int64 => {
                let mut v = [0];
                self.get_i64(&vr, &mut v)?;
                Scalar::I64(v[0])
            }
            VarType::UInt64 => {
                let mut v = [0];
                self.get_u64(&vr, &mut v)?;
                Scalar::U64(v[0])
            }
            VarType::Boolean => {
                let mut v = [false];
                self.get_bool(&vr, &mut v)?;
                Scalar::Bool(v[0])
            }
        })
    }

    fn set_var(&mut self, var: &Variable, value: Scalar) -> Result<(), FmuError> {
        let vr = [var.value_reference];
        match (var.var_type, value) {
            (VarType::Float64, Scalar::F64(v)) => self.set_f64(&vr, &[v]),
            (VarType::Int32, Scalar::I64(v)) => self.set_i32(&vr, &[v as i32]),
            (VarType::Int64, Scalar::I64(v)) => self.set_i64(&vr, &[v]),
            (VarType::UInt64, Scalar::U64(v)) => self.set_u64(&vr, &[v]),
            (VarType::Boolean, Scalar::Bool(v)) => self.set_bool(&vr, &[v]),
            _ => unreachable!("fit() returns the type's kind"),
        }
    }

    /// Enters and exits initialisation mode: FMI 2.0 `fmi2SetupExperiment` (no tolerance,
    /// `t0`, `t_stop` if given), `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`;
    /// FMI 3.0 `fmi3EnterInitializationMode` (same arguments), `fmi3ExitInitializationMode`.
    pub fn initialize(&mut self, t0: f64, t_stop: Option<f64>) -> Result<(), FmuError> {
        self.usable("initialize")?;
        if self.phase == Phase::Initialized {
            return Err(FmuError::AlreadyInitialized {
                fmu: self.path.clone(),
            });
        }
        let c = self.instance;
        let (stop_defined, stop) = (t_stop.is_some(), t_stop.unwrap_or(0.0));
        match &self.api {
            Api::V2(f) => {
                let (setup, enter, exit) = (
                    f.setup_experiment,
                    f.enter_initialization_mode,
                    f.exit_initialization_mode,
                );
                // SAFETY: a live instance; FMI 2.0 calling sequence.
                let s = unsafe { setup(c, 0, 0.0, t0, stop_defined.into(), stop) };
                self.check("fmi2SetupExperiment", s, Some(t0), None)?;
                let s = unsafe { enter(c) };
                self.phase = Phase::Initialized;
                self.check("fmi2EnterInitializationMode", s, Some(t0), None)?;
                let s = unsafe { exit(c) };
                self.check("fmi2ExitInitializationMode", s, Some(t0), None)
            }
            Api::V3(f) => {
                let (enter, exit) = (f.enter_initialization_mode, f.exit_initialization_mode);
                // SAFETY: a live instance; FMI 3.0 calling sequence.
                let s = unsafe { enter(c, false, 0.0, t0, stop_defined, stop) };
                self.phase = Phase::Initialized;
                self.check("fmi3EnterInitializationMode", s, Some(t0), None)?;
                let s = unsafe { exit(c) };
                self.check("fmi3ExitInitializationMode", s, Some(t0), None)
            }
        }
    }

    fn lengths(&self, call: &'static str, vrs: usize, values: usize) -> Result<(), FmuError> {
        self.usable(call)?;
        if vrs != values {
            return Err(FmuError::LengthMismatch {
                fmu: self.path.clone(),
                call,
                vrs,
                values,
            });
        }
        Ok(())
    }

    /// Sets Float64 (FMI 2.0 Real) variables: `fmi2SetReal` / `fmi3SetFloat64`.
    pub fn set_f64(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        self.lengths("set_f64", vrs.len(), values.len())?;
        let (c, n) = (self.instance, vrs.len());
        // SAFETY: a live instance; slices of `n` elements.
        let (call, s) = match &self.api {
            Api::V2(f) => ("fmi2SetReal", unsafe {
                (f.set_real)(c, vrs.as_ptr(), n, values.as_ptr())
            }),
            Api::V3(f) => ("fmi3SetFloat64", unsafe {
                (f.set_float64)(c, vrs.as_ptr(), n, values.as_ptr(), n)
            }),
        };
        self.check(call, s, None, None)
    }

    /// Reads Float64 (FMI 2.0 Real) variables: `fmi2GetReal` / `fmi3GetFloat64`.
    pub fn get_f64(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmuError> {
        self.lengths("get_f64", vrs.len(), out.len())?;
        let (c, n) = (self.instance, vrs.len());
        // SAFETY: a live instance; slices of `n` elements.
        let (call, s) = match &self.api {
            Api::V2(f) => ("fmi2GetReal", unsafe {
                (f.get_real)(c, vrs.as_ptr(), n, out.as_mut_ptr())
            }),
            Api::V3(f) => ("fmi3GetFloat64", unsafe {
                (f.get_float64)(c, vrs.as_ptr(), n, out.as_mut_ptr(), n)
            }),
        };
        self.check(call, s, None, None)
    }

    /// Sets Int32 (FMI 2.0 Integer) variables: `fmi2SetInteger` / `fmi3SetInt32`.
    pub fn set_i32(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmuError> {
        self.lengths("set_i32", vrs.len(), values.len())?;
        let (c, n) = (self.instance, vrs.len());
        // SAFETY: a live instance; slices of `n` elements; fmi2Integer is C int (i32).
        let (call, s) = match &self.api {
            Api::V2(f) => ("fmi2SetInteger", unsafe {
                (f.set_integer)(c, vrs.as_ptr(), n, values.as_ptr())
            }),
            Api::V3(f) => ("fmi3SetInt32", unsafe {
                (f.set_int32)(c, vrs.as_ptr(), n, values.as_ptr(), n)
            }),
        };
        self.check(call, s, None, None)
    }

    /// Reads Int32 (FMI 2.0 Integer) variables: `fmi2GetInteger` / `fmi3GetInt32`.
    pub fn get_i32(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmuError> {
        self.lengths("get_i32", vrs.len(), out.len())?;
        let (c, n) = (self.instance, vrs.len());
        // SAFETY: a live instance; slices of `n` elements.
        let (call, s) = match &self.api {
            Api::V2(f) => ("fmi2GetInteger", unsafe {
                (f.get_integer)(c, vrs.as_ptr(), n, out.as_mut_ptr())
            }),
            Api::V3(f) => ("fmi3GetInt32", unsafe {
                (f.get_int32)(c, vrs.as_ptr(), n, out.as_mut_ptr(), n)
            }),
        };
        self.check(call, s, None, None)
    }

    /// Sets Int64 variables: `fmi3SetInt64`; on FMI 2.0, Integer variables through
    /// `fmi2SetInteger`, each value checked to fit an int32.
    pub fn set_i64(&mut self, vrs: &[u32], values: &[i64]) -> Result<(), FmuError> {
        self.lengths("set_i64", vrs.len(), values.len())?;
        let (c, n) = (self.instance, vrs.len());
        match &self.api {
            Api::V2(_) => {
                let mut narrow = Vec::with_capacity(n);
                for (&vr, &v) in vrs.iter().zip(values) {
                    let Ok(x) = i32::try_from(v) else {
                        return Err(FmuError::OutOfRange {
                            fmu: self.path.clone(),
                            name: self.name_of(vr, VarType::Int32),
                            value: v.to_string(),
                            min: Some(i32::MIN as f64),
                            max: Some(i32::MAX as f64),
                        });
                    };
                    narrow.push(x);
                }
                self.set_i32(vrs, &narrow)
            }
            Api::V3(f) => {
                // SAFETY: a live instance; slices of `n` elements.
                let s = unsafe { (f.set_int64)(c, vrs.as_ptr(), n, values.as_ptr(), n) };
                self.check("fmi3SetInt64", s, None, None)
            }
        }
    }

    /// Reads Int64 variables: `fmi3GetInt64`; on FMI 2.0, Integer variables through
    /// `fmi2GetInteger`, widened.
    pub fn get_i64(&mut self, vrs: &[u32], out: &mut [i64]) -> Result<(), FmuError> {
        self.lengths("get_i64", vrs.len(), out.len())?;
        let (c, n) = (self.instance, vrs.len());
        match &self.api {
            Api::V2(_) => {
                let mut narrow = vec![0i32; n];
                self.get_i32(vrs, &mut narrow)?;
                for (o, v) in out.iter_mut().zip(narrow) {
                    *o = v.into();
                }
                Ok(())
            }
            Api::V3(f) => {
                // SAFETY: a live instance; slices of `n` elements.
                let s = unsafe { (f.get_int64)(c, vrs.as_ptr(), n, out.as_mut_ptr(), n) };
                self.check("fmi3GetInt64", s, None, None)
            }
        }
    }

    fn no_uint64(&self, vrs: &[u32]) -> FmuError {
        FmuError::UnsupportedType {
            fmu: self.path.clone(),
            name: format!("value references {vrs:?}"),
            type_name: "UInt64 (FMI 2.0 has no UInt64)".to_string(),
        }
    }

    /// Sets UInt64 variables: `fmi3SetUInt64` (FMI 3.0 only).
    pub fn set_u64(&mut self, vrs: &[u32], values: &[u64]) -> Result<(), FmuError> {
        self.lengths("set_u64", vrs.len(), values.len())?;
        let (c, n) = (self.instance, vrs.len());
        match &self.api {
            Api::V2(_) => Err(self.no_uint64(vrs)),
            Api::V3(f) => {
                // SAFETY: a live instance; slices of `n` elements.
                let s = unsafe { (f.set_uint64)(c, vrs.as_ptr(), n, values.as_ptr(), n) };
                self.check("fmi3SetUInt64", s, None, None)
            }
        }
    }

    /// Reads UInt64 variables: `fmi3GetUInt64` (FMI 3.0 only).
    pub fn get_u64(&mut self, vrs: &[u32], out: &mut [u64]) -> Result<(), FmuError> {
        self.lengths("get_u64", vrs.len(), out.len())?;
        let (c, n) = (self.instance, vrs.len());
        match &self.api {
            Api::V2(_) => Err(self.no_uint64(vrs)),
            Api::V3(f) => {
                // SAFETY: a live instance; slices of `n` elements.
                let s = unsafe { (f.get_uint64)(c, vrs.as_ptr(), n, out.as_mut_ptr(), n) };
                self.check("fmi3GetUInt64", s, None, None)
            }
        }
    }

    /// Sets Boolean variables: `fmi2SetBoolean` (as C int) / `fmi3SetBoolean`.
    pub fn set_bool(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        self.lengths("set_bool", vrs.len(), values.len())?;
        let (c, n) = (self.instance, vrs.len());
        let (call, s) = match &self.api {
            Api::V2(f) => {
                let ints: Vec<c_int> = values.iter().map(|&b| b.into()).collect();
                // SAFETY: a live instance; slices of `n` elements.
                ("fmi2SetBoolean", unsafe {
                    (f.set_boolean)(c, vrs.as_ptr(), n, ints.as_ptr())
                })
            }
            // SAFETY: a live instance; slices of `n` elements; Rust bool is C bool.
            Api::V3(f) => ("fmi3SetBoolean", unsafe {
                (f.set_boolean)(c, vrs.as_ptr(), n, values.as_ptr(), n)
            }),
        };
        self.check(call, s, None, None)
    }

    /// Reads Boolean variables: `fmi2GetBoolean` / `fmi3GetBoolean` (any non-zero is true).
    pub fn get_bool(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), FmuError> {
        self.lengths("get_bool", vrs.len(), out.len())?;
        let (c, n) = (self.instance, vrs.len());
        let (call, s) = match &self.api {
            Api::V2(f) => {
                let mut ints = vec![0 as c_int; n];
                // SAFETY: a live instance; slices of `n` elements.
                let s = unsafe { (f.get_boolean)(c, vrs.as_ptr(), n, ints.as_mut_ptr()) };
                for (o, v) in out.iter_mut().zip(ints) {
                    *o = v != 0;
                }
                ("fmi2GetBoolean", s)
            }
            Api::V3(f) => {
                let mut bytes = vec![0u8; n];
                // SAFETY: a live instance; slices of `n` elements.
                let s = unsafe { (f.get_boolean)(c, vrs.as_ptr(), n, bytes.as_mut_ptr(), n) };
                for (o, v) in out.iter_mut().zip(bytes) {
                    *o = v != 0;
                }
                ("fmi3GetBoolean", s)
            }
        };
        self.check(call, s, None, None)
    }

    fn name_of(&self, vr: u32, var_type: VarType) -> String {
        self.md
            .variables
            .iter()
            .find(|v| v.value_reference == vr && v.var_type == var_type)
            .map_or_else(|| format!("value reference {vr}"), |v| v.name.clone())
    }

    /// One communication step [t, t+h]: FMI 2.0 `fmi2DoStep(t, h,
    /// noSetFMUStatePriorToCurrentPoint=true)`; FMI 3.0 `fmi3DoStep(t, h, true, ...)`.
    /// Discard, Error and Fatal (and FMI 3.0 terminateSimulation) are errors naming the
    /// status, t, h and the FMU's last log lines.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuError> {
        self.usable("do_step")?;
        let c = self.instance;
        match &self.api {
            Api::V2(f) => {
                // SAFETY: a live instance.
                let s = unsafe { (f.do_step)(c, t, h, 1) };
                self.check("fmi2DoStep", s, Some(t), Some(h))
            }
            Api::V3(f) => {
                let (mut event, mut terminate, mut early, mut last) = (false, false, false, t);
                // SAFETY: a live instance; the out-pointers are valid.
                let s = unsafe {
                    (f.do_step)(
                        c,
                        t,
                        h,
                        true,
                        &mut event,
                        &mut terminate,
                        &mut early,
                        &mut last,
                    )
                };
                self.check("fmi3DoStep", s, Some(t), Some(h))?;
                if terminate {
                    return Err(FmuError::Terminated {
                        fmu: self.path.clone(),
                        call: "fmi3DoStep",
                        t,
                        h,
                        log: self.log.snapshot(),
                    });
                }
                Ok(())
            }
        }
    }

    fn state_fns(&self) -> Result<(), FmuError> {
        let has = match &self.api {
            Api::V2(f) => f.state.is_some(),
            Api::V3(f) => f.state.is_some(),
        };
        if has {
            Ok(())
        } else {
            Err(FmuError::StateNotSupported {
                fmu: self.path.clone(),
            })
        }
    }

    /// The serialised FMU state (needs canGetAndSetFMUstate and canSerializeFMUstate):
    /// `fmi2GetFMUstate`, `fmi2SerializedFMUstateSize`, `fmi2SerializeFMUstate`,
    /// `fmi2FreeFMUstate` (FMI 3.0: the `fmi3...FMUState` equivalents).
    pub fn serialize_state(&mut self) -> Result<Vec<u8>, FmuError> {
        let mut buf = Vec::new();
        self.serialize_state_into(&mut buf)?;
        Ok(buf)
    }

    /// As [`Fmu::serialize_state`], appending the bytes to `buf` (whose capacity is reused:
    /// allocation-free once it has grown to the state's size).
    pub fn serialize_state_into(&mut self, buf: &mut Vec<u8>) -> Result<(), FmuError> {
        self.usable("serialize_state")?;
        self.state_fns()?;
        let c = self.instance;
        let mut state: Handle = ptr::null_mut();
        let mut size = 0usize;
        let v2 = matches!(self.api, Api::V2(_));
        let name = |n2: &'static str, n3: &'static str| if v2 { n2 } else { n3 };
        // SAFETY: a live instance; the state functions were resolved; buffers are sized.
        unsafe {
            let (get, size_fn, free) = match &self.api {
                Api::V2(f) => {
                    let st = f.state.as_ref().expect("checked");
                    (st.get, st.size, st.free)
                }
                Api::V3(f) => {
                    let st = f.state.as_ref().expect("checked");
                    (st.get, st.size, st.free)
                }
            };
            let s = get(c, &mut state);
            self.check(name("fmi2GetFMUstate", "fmi3GetFMUState"), s, None, None)?;
            let result = (|| {
                let s = size_fn(c, state, &mut size);
                self.check(
                    name("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"),
                    s,
                    None,
                    None,
                )?;
                let start = buf.len();
                buf.resize(start + size, 0);
                let at = buf[start..].as_mut_ptr();
                let s = match &self.api {
                    Api::V2(f) => {
                        (f.state.as_ref().expect("checked").serialize)(c, state, at.cast(), size)
                    }
                    Api::V3(f) => {
                        (f.state.as_ref().expect("checked").serialize)(c, state, at, size)
                    }
                };
                self.check(
                    name("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
                    s,
                    None,
                    None,
                )?;
                Ok(())
            })();
            if !matches!(self.phase, Phase::Failed(ffi::FATAL)) {
                let s = free(c, &mut state);
                if result.is_ok() {
                    self.check(name("fmi2FreeFMUstate", "fmi3FreeFMUState"), s, None, None)?;
                }
            }
            result
        }
    }

    /// Restores a state from [`Fmu::serialize_state`]'s bytes: `fmi2DeSerializeFMUstate`,
    /// `fmi2SetFMUstate`, `fmi2FreeFMUstate` (FMI 3.0: `fmi3DeserializeFMUState`, ...).
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), FmuError> {
        self.usable("deserialize_state")?;
        self.state_fns()?;
        let c = self.instance;
        let mut state: Handle = ptr::null_mut();
        let v2 = matches!(self.api, Api::V2(_));
        let name = |n2: &'static str, n3: &'static str| if v2 { n2 } else { n3 };
        // SAFETY: a live instance; the state functions were resolved.
        unsafe {
            let (set, free) = match &self.api {
                Api::V2(f) => {
                    let st = f.state.as_ref().expect("checked");
                    (st.set, st.free)
                }
                Api::V3(f) => {
                    let st = f.state.as_ref().expect("checked");
                    (st.set, st.free)
                }
            };
            let s = match &self.api {
                Api::V2(f) => (f.state.as_ref().expect("checked").deserialize)(
                    c,
                    bytes.as_ptr().cast(),
                    bytes.len(),
                    &mut state,
                ),
                Api::V3(f) => (f.state.as_ref().expect("checked").deserialize)(
                    c,
                    bytes.as_ptr(),
                    bytes.len(),
                    &mut state,
                ),
            };
            self.check(
                name("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
                s,
                None,
                None,
            )?;
            let s = set(c, state);
            let result = self.check(name("fmi2SetFMUstate", "fmi3SetFMUState"), s, None, None);
            if result.is_ok() {
                self.phase = Phase::Initialized;
            }
            if !matches!(self.phase, Phase::Failed(ffi::FATAL)) {
                let s = free(c, &mut state);
                if result.is_ok() {
                    self.check(name("fmi2FreeFMUstate", "fmi3FreeFMUState"), s, None, None)?;
                }
            }
            result
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        let c = self.instance;
        // SAFETY: the instance is live; after Fatal no FMI function may be called.
        unsafe {
            match &self.api {
                Api::V2(f) => {
                    if self.phase == Phase::Initialized {
                        (f.terminate)(c);
                    }
                    if !matches!(self.phase, Phase::Failed(ffi::FATAL)) {
                        (f.free_instance)(c);
                    }
                }
                Api::V3(f) => {
                    if self.phase == Phase::Initialized {
                        (f.terminate)(c);
                    }
                    if !matches!(self.phase, Phase::Failed(ffi::FATAL)) {
                        (f.free_instance)(c);
                    }
                }
            }
            ManuallyDrop::drop(&mut self.lib);
            ManuallyDrop::drop(&mut self.dir);
        }
    }
}

/// `Fmu` moves between threads (the bus runs each participant on its own).
const _: () = {
    const fn assert_send<T: Send>() {}
    assert_send::<Fmu>();
};
