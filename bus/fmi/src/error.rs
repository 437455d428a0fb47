//! The one error type of loading and running an FMU.

use std::path::PathBuf;

/// What went wrong with an FMU; every message names the FMU file.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// The `.fmu` file does not exist.
    #[error("FMU {}: no such file", fmu.display())]
    NotFound { fmu: PathBuf },
    /// The file could not be read.
    #[error("FMU {}: cannot read the file: {source}", fmu.display())]
    Io {
        fmu: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not a zip archive.
    #[error("FMU {}: not a zip archive (an FMU is a zip file): {reason}", fmu.display())]
    NotAZip { fmu: PathBuf, reason: String },
    /// The zip archive is damaged or could not be unpacked.
    #[error("FMU {}: corrupt zip archive: {reason}", fmu.display())]
    Corrupt { fmu: PathBuf, reason: String },
    /// The archive has no `modelDescription.xml` at its root.
    #[error("FMU {}: the archive has no modelDescription.xml at its root", fmu.display())]
    NoModelDescription { fmu: PathBuf },
    /// `modelDescription.xml` is not well-formed or lacks a required attribute.
    #[error("FMU {}: bad modelDescription.xml: {reason}", fmu.display())]
    BadModelDescription { fmu: PathBuf, reason: String },
    /// The FMU supports model exchange only (no `<CoSimulation>` element).
    #[error("FMU {}: not a co-simulation FMU: modelDescription.xml has no <CoSimulation> element{}", fmu.display(), if *model_exchange { " (it is a model-exchange-only FMU)" } else { "" })]
    NotCoSimulation { fmu: PathBuf, model_exchange: bool },
    /// The `fmiVersion` attribute is neither 2.0.x nor 3.0.x.
    #[error("FMU {}: unsupported FMI version \"{found}\" (supported: 2.0 and 3.0)", fmu.display())]
    UnsupportedVersion { fmu: PathBuf, found: String },
    /// The binary for this platform is not in the archive.
    #[error("FMU {}: no binary for this platform: expected {expected} in the archive; it has binaries for: {}", fmu.display(), if platforms.is_empty() { "none".to_string() } else { platforms.join(", ") })]
    NoBinary {
        fmu: PathBuf,
        expected: String,
        platforms: Vec<String>,
    },
    /// `dlopen` of the binary failed.
    #[error("FMU {}: cannot load {binary}: {reason}", fmu.display())]
    Load {
        fmu: PathBuf,
        binary: String,
        reason: String,
    },
    /// The binary does not export a required FMI function.
    #[error("FMU {}: the binary does not export {name}", fmu.display())]
    MissingFunction { fmu: PathBuf, name: String },
    /// No variable of that name (or of a supported type).
    #[error("FMU {}: no variable \"{name}\"; inputs, outputs and parameters are: {}", fmu.display(), known.join(", "))]
    UnknownVariable {
        fmu: PathBuf,
        name: String,
        known: Vec<String>,
    },
    /// The variable has a type this crate does not handle (FMI 3.0 Float32, String, ...).
    #[error("FMU {}: variable \"{name}\" is of type {type_name}, which lockstep-fmi does not support (supported: Float64, Int32, Int64, UInt64, Boolean)", fmu.display())]
    UnsupportedType {
        fmu: PathBuf,
        name: String,
        type_name: String,
    },
    /// The value's kind does not fit the variable's type.
    #[error("FMU {}: variable \"{name}\" is {expected}, got {got}", fmu.display())]
    TypeMismatch {
        fmu: PathBuf,
        name: String,
        expected: String,
        got: String,
    },
    /// The value is outside the variable's declared (or its type's) range.
    #[error("FMU {}: value {value} for variable \"{name}\" is out of range [{}, {}]", fmu.display(), fmt_limit(*min), fmt_limit(*max))]
    OutOfRange {
        fmu: PathBuf,
        name: String,
        value: String,
        min: Option<f64>,
        max: Option<f64>,
    },
    /// The variable's causality or variability does not allow setting it.
    #[error("FMU {}: variable \"{name}\" (causality {causality}, variability {variability}) cannot be set; only non-constant parameters and inputs can", fmu.display())]
    NotSettable {
        fmu: PathBuf,
        name: String,
        causality: String,
        variability: String,
    },
    /// An FMI call returned a status other than OK or Warning.
    #[error("FMU {}: {call}{} returned {status}{}", fmu.display(), fmt_time(*t, *h), fmt_log(log))]
    Status {
        fmu: PathBuf,
        call: &'static str,
        status: String,
        t: Option<f64>,
        h: Option<f64>,
        log: Vec<String>,
    },
    /// FMI 3.0 `fmi3DoStep` asked to terminate the simulation (`terminateSimulation`).
    #[error("FMU {}: {call}{} requested terminateSimulation{}", fmu.display(), fmt_time(Some(*t), Some(*h)), fmt_log(log))]
    Terminated {
        fmu: PathBuf,
        call: &'static str,
        t: f64,
        h: f64,
        log: Vec<String>,
    },
    /// The FMU does not declare `canSerializeFMUstate` (FMI 2.0) / `canSerializeFMUState` (3.0).
    #[error("FMU {}: the FMU cannot serialize its state (canGetAndSetFMUstate/canSerializeFMUstate not declared)", fmu.display())]
    StateNotSupported { fmu: PathBuf },
    /// The instance is unusable after an earlier fmi2Fatal/fmi3Fatal (or error).
    #[error("FMU {}: {call}: the instance is unusable after an earlier {status}", fmu.display())]
    Unusable {
        fmu: PathBuf,
        call: &'static str,
        status: String,
    },
    /// `fmi2Instantiate`/`fmi3InstantiateCoSimulation` returned NULL.
    #[error("FMU {}: {call} returned NULL{}", fmu.display(), fmt_log(log))]
    Instantiate {
        fmu: PathBuf,
        call: &'static str,
        log: Vec<String>,
    },
    /// `initialize` was called a second time.
    #[error("FMU {}: initialize: the instance is already initialised", fmu.display())]
    AlreadyInitialized { fmu: PathBuf },
    /// The value and value-reference slices differ in length.
    #[error("FMU {}: {call}: {vrs} value references but {values} values", fmu.display())]
    LengthMismatch {
        fmu: PathBuf,
        call: &'static str,
        vrs: usize,
        values: usize,
    },
}

fn fmt_limit(limit: Option<f64>) -> String {
    limit.map_or_else(|| "unbounded".to_string(), |v| v.to_string())
}

fn fmt_time(t: Option<f64>, h: Option<f64>) -> String {
    match (t, h) {
        (Some(t), Some(h)) => format!(" at t={t} with h={h}"),
        (Some(t), None) => format!(" at t={t}"),
        _ => String::new(),
    }
}

fn fmt_log(log: &[String]) -> String {
    if log.is_empty() {
        "; the FMU logged nothing".to_string()
    } else {
        format!("; the FMU's last log lines: {}", log.join(" | "))
    }
}
