//! Every test FMU of ours (tests/c/models.c), FMI 2.0 and 3.0, driven by lockstep-fmi and by
//! FMPy through the same calls at the same communication points: the outputs must agree bit
//! for bit.

use std::fmt::Write as _;
use std::process::Command;

use lockstep_fmi::{Fmu, Scalar, VarType, Variable};

use crate::support::{python, repo, scratch, test_fmu, MODELS};

struct Case {
    model: &'static str,
    version: &'static str,
    h: f64,
    n: usize,
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for version in ["2.0", "3.0"] {
        for model in MODELS {
            let (h, n) = match model {
                "VanDerPol" => (0.01, 2000),
                "BouncingBall" => (0.01, 300),
                "Dahlquist" => (0.1, 100),
                // 44, not 50: Stair's counter reaches 10 at t = 9 and it then ends the
                // simulation (FMI 2.0 fmi2Discard, FMI 3.0 terminateSimulation; bad.rs tests that).
                "Stair" => (0.2, 44),
                "Feedthrough" => (0.1, 20),
                _ => unreachable!(),
            };
            out.push(Case {
                model,
                version,
                h,
                n,
            });
        }
    }
    out
}

/// Start values set before initialisation (Feedthrough's parameters; the others keep theirs).
fn starts(model: &str) -> Vec<(&'static str, Scalar)> {
    match model {
        "Feedthrough" => vec![
            ("Float64_fixed_parameter", Scalar::F64(0.25)),
            ("Float64_tunable_parameter", Scalar::F64(-3.5)),
        ],
        _ => vec![],
    }
}

/// The deterministic value of input `j` before step `k`.
fn input_value(var_type: VarType, k: usize, j: usize) -> Scalar {
    let (k64, j64) = (k as i64, j as i64);
    match var_type {
        VarType::Float64 => Scalar::F64(((k as f64) * 0.37 + j as f64) / 7.0 - 1.25),
        VarType::Int32 => Scalar::I64((k64 * 7 + j64) % 13 - 6),
        VarType::Int64 => Scalar::I64(k64 * 1_000_000_007 - 5 - j64),
        VarType::UInt64 => Scalar::U64((1u64 << 63) + 3 * k as u64 + j as u64),
        VarType::Boolean => Scalar::Bool((k + j).is_multiple_of(3)),
    }
}

fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Float64 => "Float64",
        VarType::Int32 => "Int32",
        VarType::Int64 => "Int64",
        VarType::UInt64 => "UInt64",
        VarType::Boolean => "Boolean",
    }
}

/// Float64 as its bit pattern in 16 hex digits, integers in decimal, Boolean as 0/1.
fn encode(v: Scalar) -> String {
    match v {
        Scalar::F64(x) => format!("{:016x}", x.to_bits()),
        Scalar::I64(x) => x.to_string(),
        Scalar::U64(x) => x.to_string(),
        Scalar::Bool(b) => u8::from(b).to_string(),
    }
}

fn decode(t: VarType, s: &str) -> f64 {
    match t {
        VarType::Float64 => f64::from_bits(u64::from_str_radix(s, 16).unwrap()),
        _ => s.parse::<f64>().unwrap(),
    }
}

struct Run {
    outputs: Vec<Variable>,
    records: Vec<Vec<String>>,
    json: String,
}

/// Drives the case with lockstep-fmi; returns its records and the FMPy case's JSON.
fn run_rust(case: &Case) -> Run {
    let path = test_fmu(case.version, case.model);
    let mut fmu = Fmu::load(&path, "lockstep").unwrap();
    let md = fmu.description().clone();
    let outputs: Vec<Variable> = md.outputs().cloned().collect();
    let inputs: Vec<Variable> = md.inputs().cloned().collect();
    let mut json_starts = Vec::new();
    for (name, value) in starts(case.model) {
        fmu.set_start(name, value).unwrap();
        let v = md.variable(name).unwrap();
        json_starts.push(format!(
            "[\"{}\", {}, \"{}\"]",
            type_name(v.var_type),
            v.value_reference,
            encode(value)
        ));
    }
    let t0 = 0.0f64;
    fmu.initialize(t0, None).unwrap();
    let record = |fmu: &mut Fmu| -> Vec<String> {
        outputs
            .iter()
            .map(|v| encode(fmu.get_var(v).unwrap()))
            .collect()
    };
    let mut records = vec![record(&mut fmu)];
    let mut input_rows = Vec::new();
    for k in 0..case.n {
        let row: Vec<Scalar> = inputs
            .iter()
            .enumerate()
            .map(|(j, v)| input_value(v.var_type, k, j))
            .collect();
        for (v, &value) in inputs.iter().zip(&row) {
            fmu.set(&v.name, value).unwrap();
        }
        input_rows.push(format!(
            "[{}]",
            row.iter()
                .map(|&v| format!("\"{}\"", encode(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        let t = t0 + (k as f64) * case.h;
        fmu.do_step(t, case.h).unwrap();
        records.push(record(&mut fmu));
    }
    let vars = |vs: &[Variable]| {
        vs.iter()
            .map(|v| format!("[\"{}\", {}]", type_name(v.var_type), v.value_reference))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let json = format!(
        "{{\"fmu\": \"{}\", \"t0\": \"{}\", \"h\": \"{}\", \"n\": {}, \"starts\": [{}], \"inputs\": [{}], \"input_values\": [{}], \"outputs\": [{}]}}",
        path.display(),
        encode(Scalar::F64(t0)),
        encode(Scalar::F64(case.h)),
        case.n,
        json_starts.join(", "),
        vars(&inputs),
        input_rows.join(", "),
        vars(&outputs),
    );
    Run {
        outputs,
        records,
        json,
    }
}

#[test]
fn test_fmus_match_fmpy_bit_for_bit() {
    let cases = cases();
    let runs: Vec<Run> = cases.iter().map(run_rust).collect();

    let dir = scratch("fmpy");
    let config = dir.join("cases.json");
    std::fs::write(
        &config,
        format!(
            "[{}]",
            runs.iter()
                .map(|r| r.json.as_str())
                .collect::<Vec<_>>()
                .join(",\n")
        ),
    )
    .unwrap();
    let script = repo().join("bus/fmi/tests/fmpy_drive.py");
    let out = Command::new(python())
        .arg(&script)
        .arg(&config)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{} failed ({}):\n{}",
        script.display(),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    let mut fmpy: Vec<Vec<Vec<String>>> = Vec::new();
    for line in stdout.lines() {
        if line.starts_with("= ") {
            fmpy.push(Vec::new());
        } else {
            fmpy.last_mut().expect("a case header first").push(
                line.split(' ')
                    .filter(|s| !s.is_empty())
                    .map(str::to_string)
                    .collect(),
            );
        }
    }
    assert_eq!(fmpy.len(), cases.len(), "FMPy printed {} cases", fmpy.len());

    let mut table = format!(
        "{:<13} {:<4} {:>6} {:>8} {:>8} {:>16} {:>10}\n",
        "model", "FMI", "steps", "outputs", "records", "max |rust-fmpy|", "bits equal"
    );
    let mut failures = Vec::new();
    for ((case, run), theirs) in cases.iter().zip(&runs).zip(&fmpy) {
        assert_eq!(run.records.len(), case.n + 1);
        assert_eq!(
            theirs.len(),
            run.records.len(),
            "{} {}: FMPy recorded {} rows",
            case.model,
            case.version,
            theirs.len()
        );
        // Not a comparison of constants: some output moves over the run.
        assert!(
            run.records.iter().any(|r| r != &run.records[0]),
            "{} {}: no output changed in {} steps",
            case.model,
            case.version,
            case.n
        );
        let mut max_diff = 0.0f64;
        let mut differing = 0usize;
        for (k, (ours, fm)) in run.records.iter().zip(theirs).enumerate() {
            assert_eq!(fm.len(), run.outputs.len());
            for ((v, a), b) in run.outputs.iter().zip(ours).zip(fm) {
                let d = (decode(v.var_type, a) - decode(v.var_type, b)).abs();
                if d > max_diff || d.is_nan() {
                    max_diff = d;
                }
                if a != b {
                    differing += 1;
                    if failures.len() < 10 {
                        failures.push(format!(
                            "{} {} record {k} {}: lockstep-fmi {a}, FMPy {b}",
                            case.model, case.version, v.name
                        ));
                    }
                }
            }
        }
        let _ = writeln!(
            table,
            "{:<13} {:<4} {:>6} {:>8} {:>8} {:>16e} {:>10}",
            case.model,
            case.version,
            case.n,
            run.outputs.len(),
            run.records.len(),
            max_diff,
            if differing == 0 {
                "yes".to_string()
            } else {
                format!("{differing} differ")
            }
        );
    }
    println!("{table}");
    assert!(
        failures.is_empty(),
        "outputs differ from FMPy:\n{}\n{table}",
        failures.join("\n")
    );
}

/// The comparison above covers every supported output type: Feedthrough 3.0's Int64/UInt64
/// outputs among them (the FMI 2.0 Feedthrough has Real, Integer and Boolean ones).
#[test]
fn feedthrough_outputs_cover_every_supported_type() {
    let fmu = Fmu::load(&test_fmu("3.0", "Feedthrough"), "types").unwrap();
    let mut types: Vec<&str> = fmu
        .description()
        .outputs()
        .map(|v| type_name(v.var_type))
        .collect();
    types.sort();
    types.dedup();
    assert_eq!(types, ["Boolean", "Float64", "Int32", "Int64", "UInt64"]);
}

/// Feedthrough passes its inputs through: after each step its Float64, Int32 (FMI 2.0
/// Integer) and Boolean outputs are the inputs set before it (so the comparison above saw real input traffic).
#[test]
fn feedthrough_passes_inputs_through() {
    for version in ["2.0", "3.0"] {
        let mut fmu = Fmu::load(&test_fmu(version, "Feedthrough"), "through").unwrap();
        // FMI 2.0 calls the type Integer, FMI 3.0 Int32.
        let int = if version == "2.0" { "Integer" } else { "Int32" };
        let (int_in, int_out) = (format!("{int}_input"), format!("{int}_output"));
        fmu.initialize(0.0, None).unwrap();
        for k in 0..5 {
            let x = input_value(VarType::Float64, k, 0);
            let i = input_value(VarType::Int32, k, 1);
            let b = input_value(VarType::Boolean, k, 2);
            fmu.set("Float64_continuous_input", x).unwrap();
            fmu.set(&int_in, i).unwrap();
            fmu.set("Boolean_input", b).unwrap();
            fmu.do_step(k as f64 * 0.1, 0.1).unwrap();
            assert_eq!(
                fmu.get("Float64_continuous_output").unwrap(),
                x,
                "{version} step {k}"
            );
            assert_eq!(fmu.get(&int_out).unwrap(), i, "{version} step {k}");
            assert_eq!(fmu.get("Boolean_output").unwrap(), b, "{version} step {k}");
        }
    }
}
