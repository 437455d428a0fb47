//! `modelDescription.xml`: the parts a co-simulation master needs.

use std::collections::HashMap;
use std::fmt;
use std::path::Path;

use crate::FmuError;

/// The FMI standard version of an FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0.x.
    V2,
    /// FMI 3.0.x.
    V3,
}

/// A variable's data type, as far as this crate handles it.
///
/// FMI 2.0 `Real` is [`VarType::Float64`], `Integer` is [`VarType::Int32`], `Boolean` is
/// [`VarType::Boolean`]; FMI 3.0 types map by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Float64,
    Int32,
    Int64,
    UInt64,
    Boolean,
}

impl VarType {
    /// The name of the type in the FMU's own FMI version (`Real` for FMI 2.0 Float64, ...).
    pub fn fmi_name(self, version: FmiVersion) -> &'static str {
        match (self, version) {
            (VarType::Float64, FmiVersion::V2) => "Real",
            (VarType::Int32, FmiVersion::V2) => "Integer",
            (VarType::Float64, FmiVersion::V3) => "Float64",
            (VarType::Int32, FmiVersion::V3) => "Int32",
            (VarType::Int64, _) => "Int64",
            (VarType::UInt64, _) => "UInt64",
            (VarType::Boolean, _) => "Boolean",
        }
    }
}

/// A variable's `causality` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
    StructuralParameter,
}

impl fmt::Display for Causality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
            Causality::StructuralParameter => "structuralParameter",
        })
    }
}

/// A variable's `variability` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl fmt::Display for Variability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        })
    }
}

/// One scalar value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scalar {
    F64(f64),
    I64(i64),
    U64(u64),
    Bool(bool),
}

impl Scalar {
    /// The kind of value, for error messages: `Float64 1.5`, `Int64 -3`, ...
    pub fn describe(&self) -> String {
        match self {
            Scalar::F64(v) => format!("Float64 {v}"),
            Scalar::I64(v) => format!("Int64 {v}"),
            Scalar::U64(v) => format!("UInt64 {v}"),
            Scalar::Bool(v) => format!("Boolean {v}"),
        }
    }
}

impl fmt::Display for Scalar {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Scalar::F64(v) => write!(f, "{v}"),
            Scalar::I64(v) => write!(f, "{v}"),
            Scalar::U64(v) => write!(f, "{v}"),
            Scalar::Bool(v) => write!(f, "{v}"),
        }
    }
}

/// One scalar model variable of a supported type.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub var_type: VarType,
    /// The `start` attribute, if declared.
    pub start: Option<Scalar>,
    /// The `min` attribute (of the variable, else of its declared type).
    pub min: Option<f64>,
    /// The `max` attribute (of the variable, else of its declared type).
    pub max: Option<f64>,
    pub description: String,
    /// The `unit` attribute (of the variable, else of its declared type); empty if none.
    pub unit: String,
}

/// A variable this crate does not handle: its type (FMI 3.0 Float32, String, Binary,
/// Enumeration, Clock, ...) or an array variable (FMI 3.0 `<Dimension>`).
#[derive(Debug, Clone, PartialEq)]
pub struct UnsupportedVariable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    /// The element name (`Float32`, `String`, ...), with `[]` for an array.
    pub type_name: String,
}

/// The parts of `modelDescription.xml` that a co-simulation master needs.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: FmiVersion,
    pub model_name: String,
    /// The `<CoSimulation>` element's `modelIdentifier` (the binary's file name).
    pub model_identifier: String,
    /// `guid` (FMI 2.0) or `instantiationToken` (FMI 3.0).
    pub instantiation_token: String,
    /// `canGetAndSetFMUstate` (2.0) / `canGetAndSetFMUState` (3.0) of `<CoSimulation>`.
    pub can_get_and_set_state: bool,
    /// `canSerializeFMUstate` (2.0) / `canSerializeFMUState` (3.0) of `<CoSimulation>`.
    pub can_serialize_state: bool,
    /// `<DefaultExperiment stepSize>`.
    pub default_step: Option<f64>,
    /// The scalar variables of supported types, in document order.
    pub variables: Vec<Variable>,
    /// The variables of unsupported types, in document order.
    pub unsupported: Vec<UnsupportedVariable>,
}

impl ModelDescription {
    /// The supported variable named `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The variables of causality `input`.
    pub fn inputs(&self) -> impl Iterator<Item = &Variable> {
        self.variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
    }

    /// The variables of causality `output`.
    pub fn outputs(&self) -> impl Iterator<Item = &Variable> {
        self.variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
    }

    /// The variables of causality `parameter`.
    pub fn parameters(&self) -> impl Iterator<Item = &Variable> {
        self.variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
    }

    /// Checks, without the FMU's code, what [`crate::Fmu::set_start`] checks before it calls
    /// the FMU: the variable `name` exists and has a supported type, its causality
    /// (parameter, structuralParameter or input) and variability (not constant) allow
    /// setting it, and `value` fits its type and min/max. Returns `value` in the type's kind
    /// (as `set_start` passes it on); the errors are `set_start`'s, naming `fmu` (the `.fmu`
    /// file this description came from).
    pub fn check_start(&self, fmu: &Path, name: &str, value: Scalar) -> Result<Scalar, FmuError> {
        self.start_value(fmu, name, value).map(|(_, value)| value)
    }

    /// [`ModelDescription::check_start`], also returning the variable.
    pub(crate) fn start_value(
        &self,
        fmu: &Path,
        name: &str,
        value: Scalar,
    ) -> Result<(&Variable, Scalar), FmuError> {
        let var = self.lookup(fmu, name)?;
        let settable = matches!(
            var.causality,
            Causality::Parameter | Causality::StructuralParameter | Causality::Input
        ) && var.variability != Variability::Constant;
        if !settable {
            return Err(FmuError::NotSettable {
                fmu: fmu.to_path_buf(),
                name: var.name.clone(),
                causality: var.causality.to_string(),
                variability: var.variability.to_string(),
            });
        }
        let value = self.fit(fmu, var, value)?;
        Ok((var, value))
    }

    /// The error for a variable `name` that does not exist, listing the inputs, outputs and
    /// parameters.
    fn unknown(&self, fmu: &Path, name: &str) -> FmuError {
        FmuError::UnknownVariable {
            fmu: fmu.to_path_buf(),
            name: name.to_string(),
            known: self
                .variables
                .iter()
                .filter(|v| {
                    matches!(
                        v.causality,
                        Causality::Input
                            | Causality::Output
                            | Causality::Parameter
                            | Causality::StructuralParameter
                    )
                })
                .map(|v| v.name.clone())
                .collect(),
        }
    }

    /// The supported variable `name`, or the error for an unknown or unsupported one.
    pub(crate) fn lookup(&self, fmu: &Path, name: &str) -> Result<&Variable, FmuError> {
        if let Some(v) = self.variable(name) {
            return Ok(v);
        }
        if let Some(u) = self.unsupported.iter().find(|u| u.name == name) {
            return Err(FmuError::UnsupportedType {
                fmu: fmu.to_path_buf(),
                name: name.to_string(),
                type_name: u.type_name.clone(),
            });
        }
        Err(self.unknown(fmu, name))
    }

    /// Checks that `value` fits `var`'s type and range; returns it in the type's kind.
    pub(crate) fn fit(
        &self,
        fmu: &Path,
        var: &Variable,
        value: Scalar,
    ) -> Result<Scalar, FmuError> {
        let type_name = var.var_type.fmi_name(self.fmi_version);
        let mismatch = || FmuError::TypeMismatch {
            fmu: fmu.to_path_buf(),
            name: var.name.clone(),
            expected: type_name.to_string(),
            got: value.describe(),
        };
        let out_of_range = |min: Option<f64>, max: Option<f64>| FmuError::OutOfRange {
            fmu: fmu.to_path_buf(),
            name: var.name.clone(),
            value: value.to_string(),
            min,
            max,
        };
        // The type's own range first (integers), then the declared min/max.
        let (fitted, as_f64) = match (var.var_type, value) {
            (VarType::Float64, Scalar::F64(v)) => (Scalar::F64(v), v),
            (VarType::Boolean, Scalar::Bool(b)) => return Ok(Scalar::Bool(b)),
            (VarType::Int32, Scalar::I64(v)) if i32::try_from(v).is_ok() => {
                (Scalar::I64(v), v as f64)
            }
            (VarType::Int32, Scalar::U64(v)) if i32::try_from(v).is_ok() => {
                (Scalar::I64(v as i64), v as f64)
            }
            (VarType::Int32, Scalar::I64(_) | Scalar::U64(_)) => {
                return Err(out_of_range(Some(i32::MIN as f64), Some(i32::MAX as f64)))
            }
            (VarType::Int64, Scalar::I64(v)) => (Scalar::I64(v), v as f64),
            (VarType::Int64, Scalar::U64(v)) if i64::try_from(v).is_ok() => {
                (Scalar::I64(v as i64), v as f64)
            }
            (VarType::Int64, Scalar::U64(_)) => {
                return Err(out_of_range(Some(i64::MIN as f64), Some(i64::MAX as f64)))
            }
            (VarType::UInt64, Scalar::U64(v)) => (Scalar::U64(v), v as f64),
            (VarType::UInt64, Scalar::I64(v)) if v >= 0 => (Scalar::U64(v as u64), v as f64),
            (VarType::UInt64, Scalar::I64(_)) => {
                return Err(out_of_range(Some(0.0), Some(u64::MAX as f64)))
            }
            _ => return Err(mismatch()),
        };
        let below = var.min.is_some_and(|m| as_f64 < m);
        let above = var.max.is_some_and(|m| as_f64 > m);
        if below || above || as_f64.is_nan() && (var.min.is_some() || var.max.is_some()) {
            return Err(out_of_range(var.min, var.max));
        }
        Ok(fitted)
    }

    /// Parses `modelDescription.xml`. Errors are reasons for [`crate::FmuError`].
    pub(crate) fn parse(xml: &str) -> Result<ModelDescription, ParseError> {
        let doc = roxmltree::Document::parse(xml).map_err(|e| ParseError::Xml(e.to_string()))?;
        let root = doc.root_element();
        let at = |node: roxmltree::Node| {
            let pos = doc.text_pos_at(node.range().start);
            format!("line {}", pos.row)
        };
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(ParseError::Xml(format!(
                "the root element is <{}>, not <fmiModelDescription>",
                root.tag_name().name()
            )));
        }
        let version_str = root.attribute("fmiVersion").ok_or_else(|| {
            ParseError::Xml(format!(
                "{}: <fmiModelDescription> has no fmiVersion attribute",
                at(root)
            ))
        })?;
        let fmi_version = if version_str == "2.0" || version_str.starts_with("2.0.") {
            FmiVersion::V2
        } else if version_str == "3.0" || version_str.starts_with("3.0.") {
            FmiVersion::V3
        } else {
            return Err(ParseError::Version(version_str.to_string()));
        };
        let child = |name: &str| root.children().find(|n| n.has_tag_name(name));
        let Some(cs) = child("CoSimulation") else {
            return Err(ParseError::NotCoSimulation {
                model_exchange: child("ModelExchange").is_some(),
            });
        };
        let req = |node: roxmltree::Node, attr: &str| -> Result<String, ParseError> {
            node.attribute(attr).map(str::to_string).ok_or_else(|| {
                ParseError::Xml(format!(
                    "{}: <{}> has no {attr} attribute",
                    at(node),
                    node.tag_name().name()
                ))
            })
        };
        let flag = |node: roxmltree::Node, attr: &str| {
            matches!(node.attribute(attr), Some("true") | Some("1"))
        };
        let (token_attr, get_set_attr, serialize_attr) = match fmi_version {
            FmiVersion::V2 => ("guid", "canGetAndSetFMUstate", "canSerializeFMUstate"),
            FmiVersion::V3 => (
                "instantiationToken",
                "canGetAndSetFMUState",
                "canSerializeFMUState",
            ),
        };
        let default_step = match child("DefaultExperiment")
            .and_then(|n| n.attribute("stepSize").map(|s| (n, s)))
        {
            Some((n, s)) => Some(parse_f64(s).ok_or_else(|| {
                ParseError::Xml(format!("{}: stepSize=\"{s}\" is not a number", at(n)))
            })?),
            None => None,
        };
        let types = type_definitions(fmi_version, child("TypeDefinitions"));
        let mut variables = Vec::new();
        let mut unsupported = Vec::new();
        if let Some(vars) = child("ModelVariables") {
            for node in vars.children().filter(|n| n.is_element()) {
                let parsed = match fmi_version {
                    FmiVersion::V2 => parse_var2(node, &types),
                    FmiVersion::V3 => parse_var3(node, &types),
                }
                .map_err(|reason| ParseError::Xml(format!("{}: {reason}", at(node))))?;
                match parsed {
                    Parsed::Var(v) => variables.push(v),
                    Parsed::Unsupported(u) => unsupported.push(u),
                    Parsed::Skip => {}
                }
            }
        }
        Ok(ModelDescription {
            fmi_version,
            model_name: req(root, "modelName")?,
            model_identifier: req(cs, "modelIdentifier")?,
            instantiation_token: req(root, token_attr)?,
            can_get_and_set_state: flag(cs, get_set_attr),
            can_serialize_state: flag(cs, serialize_attr),
            default_step,
            variables,
            unsupported,
        })
    }
}

/// Why `modelDescription.xml` was refused.
#[derive(Debug)]
pub(crate) enum ParseError {
    Xml(String),
    Version(String),
    NotCoSimulation { model_exchange: bool },
}

/// A declared type's unit, min and max.
#[derive(Default, Clone)]
struct TypeDef {
    unit: Option<String>,
    min: Option<f64>,
    max: Option<f64>,
}

fn type_definitions(
    version: FmiVersion,
    defs: Option<roxmltree::Node>,
) -> HashMap<String, TypeDef> {
    let mut out = HashMap::new();
    let Some(defs) = defs else { return out };
    for node in defs.children().filter(|n| n.is_element()) {
        let Some(name) = node.attribute("name") else {
            continue;
        };
        // FMI 2.0: <SimpleType name><Real unit min max/></SimpleType>; 3.0: <Float64Type name unit min max/>.
        let attrs = match version {
            FmiVersion::V2 => match node.children().find(|n| n.is_element()) {
                Some(n) => n,
                None => continue,
            },
            FmiVersion::V3 => node,
        };
        out.insert(
            name.to_string(),
            TypeDef {
                unit: attrs.attribute("unit").map(str::to_string),
                min: attrs.attribute("min").and_then(parse_f64),
                max: attrs.attribute("max").and_then(parse_f64),
            },
        );
    }
    out
}

enum Parsed {
    Var(Variable),
    Unsupported(UnsupportedVariable),
    Skip,
}

fn parse_f64(s: &str) -> Option<f64> {
    let s = s.trim();
    match s {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        _ => s.parse().ok(),
    }
}

fn parse_causality(s: Option<&str>) -> Result<Causality, String> {
    Ok(match s.unwrap_or("local") {
        "parameter" => Causality::Parameter,
        "calculatedParameter" => Causality::CalculatedParameter,
        "input" => Causality::Input,
        "output" => Causality::Output,
        "local" => Causality::Local,
        "independent" => Causality::Independent,
        "structuralParameter" => Causality::StructuralParameter,
        other => return Err(format!("unknown causality \"{other}\"")),
    })
}

fn parse_variability(s: Option<&str>, var_type: Option<VarType>) -> Result<Variability, String> {
    Ok(match s {
        Some("constant") => Variability::Constant,
        Some("fixed") => Variability::Fixed,
        Some("tunable") => Variability::Tunable,
        Some("discrete") => Variability::Discrete,
        Some("continuous") => Variability::Continuous,
        Some(other) => return Err(format!("unknown variability \"{other}\"")),
        // The default: continuous for floating-point variables, discrete for the others.
        None if var_type == Some(VarType::Float64) => Variability::Continuous,
        None => Variability::Discrete,
    })
}

fn parse_start(var_type: VarType, s: &str) -> Result<Scalar, String> {
    let bad = || format!("start=\"{s}\" is not a valid {var_type:?}");
    Ok(match var_type {
        VarType::Float64 => Scalar::F64(parse_f64(s).ok_or_else(bad)?),
        VarType::Int32 | VarType::Int64 => Scalar::I64(s.trim().parse().map_err(|_| bad())?),
        VarType::UInt64 => Scalar::U64(s.trim().parse().map_err(|_| bad())?),
        VarType::Boolean => Scalar::Bool(match s.trim() {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(bad()),
        }),
    })
}

/// Builds a [`Variable`] from the element carrying the type attributes (`attrs`).
fn build_var(
    var: roxmltree::Node,
    attrs: roxmltree::Node,
    var_type: VarType,
    types: &HashMap<String, TypeDef>,
) -> Result<Variable, String> {
    let name = var
        .attribute("name")
        .ok_or("a variable has no name")?
        .to_string();
    let vr = var
        .attribute("valueReference")
        .ok_or_else(|| format!("variable \"{name}\" has no valueReference"))?;
    let value_reference = vr
        .trim()
        .parse()
        .map_err(|_| format!("variable \"{name}\": valueReference=\"{vr}\" is not a u32"))?;
    let declared = attrs
        .attribute("declaredType")
        .and_then(|t| types.get(t))
        .cloned()
        .unwrap_or_default();
    let limit = |attr: &str, inherited: Option<f64>| -> Result<Option<f64>, String> {
        match attrs.attribute(attr) {
            Some(s) => parse_f64(s)
                .map(Some)
                .ok_or_else(|| format!("variable \"{name}\": {attr}=\"{s}\" is not a number")),
            None => Ok(inherited),
        }
    };
    Ok(Variable {
        value_reference,
        causality: parse_causality(var.attribute("causality"))
            .map_err(|e| format!("variable \"{name}\": {e}"))?,
        variability: parse_variability(var.attribute("variability"), Some(var_type))
            .map_err(|e| format!("variable \"{name}\": {e}"))?,
        var_type,
        start: attrs
            .attribute("start")
            .map(|s| parse_start(var_type, s))
            .transpose()
            .map_err(|e| format!("variable \"{name}\": {e}"))?,
        min: limit("min", declared.min)?,
        max: limit("max", declared.max)?,
        description: var.attribute("description").unwrap_or_default().to_string(),
        unit: attrs
            .attribute("unit")
            .map(str::to_string)
            .or(declared.unit)
            .unwrap_or_default(),
        name,
    })
}

fn unsupported(var: roxmltree::Node, type_name: String) -> Result<Parsed, String> {
    let name = var
        .attribute("name")
        .ok_or("a variable has no name")?
        .to_string();
    Ok(Parsed::Unsupported(UnsupportedVariable {
        value_reference: var
            .attribute("valueReference")
            .and_then(|s| s.trim().parse().ok())
            .unwrap_or(u32::MAX),
        causality: parse_causality(var.attribute("causality"))
            .map_err(|e| format!("variable \"{name}\": {e}"))?,
        name,
        type_name,
    }))
}

/// FMI 2.0: `<ScalarVariable name valueReference causality variability><Real start/></ScalarVariable>`.
fn parse_var2(node: roxmltree::Node, types: &HashMap<String, TypeDef>) -> Result<Parsed, String> {
    if !node.has_tag_name("ScalarVariable") {
        return Ok(Parsed::Skip);
    }
    let Some(type_node) = node.children().find(|n| n.is_element()) else {
        return Err(format!(
            "variable \"{}\" has no type element",
            node.attribute("name").unwrap_or("?")
        ));
    };
    let var_type = match type_node.tag_name().name() {
        "Real" => VarType::Float64,
        "Integer" => VarType::Int32,
        "Boolean" => VarType::Boolean,
        other => return unsupported(node, other.to_string()),
    };
    build_var(node, type_node, var_type, types).map(Parsed::Var)
}

/// FMI 3.0: `<Float64 name valueReference causality variability start/>` and the other types.
fn parse_var3(node: roxmltree::Node, types: &HashMap<String, TypeDef>) -> Result<Parsed, String> {
    let tag = node.tag_name().name();
    let var_type = match tag {
        "Float64" => Some(VarType::Float64),
        "Int32" => Some(VarType::Int32),
        "Int64" => Some(VarType::Int64),
        "UInt64" => Some(VarType::UInt64),
        "Boolean" => Some(VarType::Boolean),
        _ => None,
    };
    let is_array = node.children().any(|n| n.has_tag_name("Dimension"));
    match var_type {
        Some(t) if !is_array => build_var(node, node, t, types).map(Parsed::Var),
        _ => unsupported(
            node,
            if is_array {
                format!("{tag}[]")
            } else {
                tag.to_string()
            },
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Our own test FMUs' modelDescription.xml files (tests/c, beside models.c).
    const BB2: &str = include_str!("../tests/c/BouncingBall/FMI2.xml");
    const BB3: &str = include_str!("../tests/c/BouncingBall/FMI3.xml");
    const FT3: &str = include_str!("../tests/c/Feedthrough/FMI3.xml");

    #[test]
    fn bouncing_ball_in_both_versions() {
        for (xml, version) in [(BB2, FmiVersion::V2), (BB3, FmiVersion::V3)] {
            let md = ModelDescription::parse(xml).unwrap();
            assert_eq!(md.fmi_version, version);
            assert_eq!(md.model_name, "BouncingBall");
            assert_eq!(md.model_identifier, "BouncingBall");
            assert_eq!(
                md.instantiation_token,
                "{8B32CD14-56D4-4959-99E5-26EA7012CA7E}"
            );
            assert!(md.can_get_and_set_state && md.can_serialize_state);
            assert_eq!(md.default_step, Some(0.01));
            let names: Vec<&str> = md.variables.iter().map(|v| v.name.as_str()).collect();
            assert_eq!(
                names,
                ["time", "h", "der(h)", "v", "der(v)", "g", "e", "v_min"]
            );
            let h = md.variable("h").unwrap();
            assert_eq!(
                (h.value_reference, h.causality, h.variability),
                (1, Causality::Output, Variability::Continuous)
            );
            assert_eq!((h.start, h.unit.as_str()), (Some(Scalar::F64(1.0)), "m")); // unit from declaredType
            let e = md.variable("e").unwrap();
            assert_eq!(
                (e.min, e.max, e.variability),
                (Some(0.5), Some(1.0), Variability::Tunable)
            );
            let v_min = md.variable("v_min").unwrap();
            assert_eq!(
                (v_min.causality, v_min.variability),
                (Causality::Local, Variability::Constant)
            );
            assert_eq!(
                md.outputs().map(|v| v.name.as_str()).collect::<Vec<_>>(),
                ["h", "v"]
            );
            assert_eq!(
                md.parameters().map(|v| v.name.as_str()).collect::<Vec<_>>(),
                ["g", "e"]
            );
            assert_eq!(md.inputs().count(), 0);
        }
    }

    #[test]
    fn fmi3_types_and_defaults() {
        let md = ModelDescription::parse(FT3).unwrap();
        let u = md.variable("UInt64_input").unwrap();
        assert_eq!(
            (u.var_type, u.start, u.variability),
            (VarType::UInt64, Some(Scalar::U64(0)), Variability::Discrete)
        );
        let b = md.variable("Boolean_input").unwrap();
        assert_eq!(
            (b.var_type, b.start),
            (VarType::Boolean, Some(Scalar::Bool(false)))
        );
        let unsupported: Vec<(&str, &str)> = md
            .unsupported
            .iter()
            .map(|u| (u.name.as_str(), u.type_name.as_str()))
            .collect();
        assert_eq!(
            unsupported,
            [
                ("Float32_continuous_input", "Float32"),
                ("String_input", "String")
            ]
        );
    }

    /// The other FMI 3.0 types and array variables are set aside by name, the supported
    /// ones kept, with defaults from their declared types.
    #[test]
    fn fmi3_unsupported_types_and_arrays() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Types" instantiationToken="{t}">
  <CoSimulation modelIdentifier="Types"/>
  <TypeDefinitions>
    <Float64Type name="Angle" unit="rad" min="-4" max="4"/>
    <EnumerationType name="Mode"><Item name="a" value="1"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Int8 name="i8" valueReference="1" causality="input" start="0"/>
    <UInt32 name="u32" valueReference="2" causality="input" start="0"/>
    <Binary name="bin" valueReference="3" causality="input"><Start value="00"/></Binary>
    <Enumeration name="mode" valueReference="4" causality="input" declaredType="Mode" start="1"/>
    <Float64 name="arr" valueReference="5" causality="input" start="0 0"><Dimension start="2"/></Float64>
    <Float64 name="angle" valueReference="6" causality="input" declaredType="Angle" start="0.5" max="3"/>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;
        let md = ModelDescription::parse(xml).unwrap();
        let unsupported: Vec<(&str, &str)> = md
            .unsupported
            .iter()
            .map(|u| (u.name.as_str(), u.type_name.as_str()))
            .collect();
        assert_eq!(
            unsupported,
            [
                ("i8", "Int8"),
                ("u32", "UInt32"),
                ("bin", "Binary"),
                ("mode", "Enumeration"),
                ("arr", "Float64[]")
            ]
        );
        let angle = md.variable("angle").unwrap();
        assert_eq!(
            (
                angle.var_type,
                angle.variability,
                angle.unit.as_str(),
                angle.min,
                angle.max
            ),
            (
                VarType::Float64,
                Variability::Continuous,
                "rad",
                Some(-4.0),
                Some(3.0)
            )
        );
        assert_eq!(md.variables.len(), 1);
    }

    #[test]
    fn refusals() {
        assert!(matches!(
            ModelDescription::parse(&BB2.replace("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"")),
            Err(ParseError::Version(v)) if v == "1.0"
        ));
        // Our test FMUs are co-simulation only: turning the element into <ModelExchange>
        // makes a model-exchange-only description, removing it one with neither.
        let me_only = BB3.replace("<CoSimulation", "<ModelExchange");
        assert!(matches!(
            ModelDescription::parse(&me_only),
            Err(ParseError::NotCoSimulation {
                model_exchange: true
            })
        ));
        let neither = BB2.replace("<CoSimulation", "<Ignored");
        assert!(matches!(
            ModelDescription::parse(&neither),
            Err(ParseError::NotCoSimulation {
                model_exchange: false
            })
        ));
        assert!(matches!(
            ModelDescription::parse("<fmiModelDescription"),
            Err(ParseError::Xml(_))
        ));
    }
}
