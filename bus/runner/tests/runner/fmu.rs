//! FMU roles run by the `lockstep` binary on declared topics, against FMPy (PyPI `fmpy`)
//! driving the same FMU files with the same communication points and the inputs the bus
//! recorded: the test FMUs of `bus/fmi/tests/c/` (VanDerPol, Dahlquist, BouncingBall, Stair,
//! Feedthrough; FMI 2.0 and 3.0, built by its `build.sh`), bit for bit. Then the bus's
//! contracts on an FMU role (a SIGKILL and a swap restore its serialised state; the record is
//! unchanged) and the errors of bad FMUs, named by file, line and key or by role and step.

use crate::support::{
    assert_restarted_once, kill_role, manifest, record, repo, run, start_paced, stderr, swap,
    wait_for_step, Scratch,
};
use lockstep_fmi::{Fmu, VarType};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The test FMUs, built once: `<dir>/2.0/<Model>.fmu`, `<dir>/3.0/<Model>.fmu`.
fn fmus() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("runner-test-fmus");
        let o = Command::new("bash")
            .arg(repo().join("bus/fmi/tests/c/build.sh"))
            .arg(&out)
            .output()
            .expect("bash");
        assert!(
            o.status.success(),
            "build.sh: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        out
    })
}

fn python() -> PathBuf {
    let p = repo().join(".venv/bin/python");
    assert!(
        p.exists(),
        "{} is missing: run scripts/setup.sh (it installs fmpy)",
        p.display()
    );
    p
}

/// A CSV of the record: header, then rows of fields as text.
fn csv(out: &Path, topic: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(out.join("record").join(format!("{topic}.csv"))).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

/// One model of the comparison: its FMU, step, steps, output variables (variable, field,
/// kind) and inputs (variable, field, kind, a Python expression in k: the source's value of
/// step k). A variable whose name no record field may have is bound with `map`.
struct Case {
    model: &'static str,
    version: &'static str,
    dt: &'static str,
    t_end: &'static str,
    outputs: Vec<(&'static str, &'static str, &'static str)>,
    inputs: Vec<(&'static str, &'static str, &'static str, &'static str)>,
}

fn cases() -> Vec<Case> {
    let mut v = Vec::new();
    for version in ["2.0", "3.0"] {
        v.push(Case {
            model: "VanDerPol",
            version,
            dt: "0.01",
            t_end: "20.0",
            outputs: vec![("x0", "x0", "f64"), ("x1", "x1", "f64")],
            inputs: vec![("u", "u", "f64", "0.5 if k % 300 < 150 else -0.25")],
        });
        v.push(Case {
            model: "Dahlquist",
            version,
            dt: "0.1",
            t_end: "10.0",
            outputs: vec![("x", "x", "f64")],
            inputs: vec![],
        });
        v.push(Case {
            model: "BouncingBall",
            version,
            dt: "0.01",
            t_end: "3.0",
            outputs: vec![("h", "h", "f64"), ("v", "v", "f64")],
            inputs: vec![],
        });
        v.push(Case {
            model: "Stair",
            version,
            dt: "0.2",
            t_end: "8.0",
            outputs: vec![("counter", "counter", "i64")],
            inputs: vec![],
        });
        let int = if version == "2.0" { "Integer" } else { "Int32" };
        let (int_in, int_out): (&'static str, &'static str) = if int == "Integer" {
            ("Integer_input", "Integer_output")
        } else {
            ("Int32_input", "Int32_output")
        };
        let mut inputs = vec![
            ("Float64_continuous_input", "f64", "f64", "k * 0.25 - 1.0"),
            (int_in, "int", "i64", "3 * k - 7"),
            ("Boolean_input", "flag", "bool", "k % 3 == 0"),
        ];
        let mut outputs = vec![
            ("Float64_continuous_output", "f64", "f64"),
            (int_out, "int", "i64"),
            ("Boolean_output", "flag", "bool"),
        ];
        if version == "3.0" {
            inputs.push(("Int64_input", "big", "i64", "k * 10**12 - 5"));
            inputs.push(("UInt64_input", "unsigned", "u64", "k * 2**40 + 1"));
            outputs.push(("Int64_output", "big", "i64"));
            outputs.push(("UInt64_output", "unsigned", "u64"));
        }
        v.push(Case {
            model: "Feedthrough",
            version,
            dt: "0.1",
            t_end: "2.0",
            outputs,
            inputs,
        });
    }
    v
}

fn fields_toml(fields: &[(&str, &str)]) -> String {
    let f: Vec<String> = fields
        .iter()
        .map(|(n, k)| format!("{{ name = \"{n}\", kind = \"{k}\" }}"))
        .collect();
    format!("[{}]", f.join(", "))
}

/// The scenario of a case in `dir`: the FMU as a plant writing `out`, fed by a Python source
/// (`source.py`, stamped k: the inputs of step k) if it has inputs.
fn case_scenario(dir: &Path, c: &Case) -> PathBuf {
    let fmu = fmus().join(c.version).join(format!("{}.fmu", c.model));
    let out_fields: Vec<(&str, &str)> = c.outputs.iter().map(|(_, f, k)| (*f, *k)).collect();
    let mut map: Vec<String> = c
        .outputs
        .iter()
        .filter(|(v, f, _)| v != f)
        .map(|(v, f, _)| format!("{v} = \"out.{f}\""))
        .collect();
    map.extend(
        c.inputs
            .iter()
            .filter(|(v, f, _, _)| v != f)
            .map(|(v, f, _, _)| format!("{v} = \"in.{f}\"")),
    );
    let map = if map.is_empty() {
        String::new()
    } else {
        format!("map = {{ {} }}\n", map.join(", "))
    };
    let mut s = format!(
        "[run]\ndt_s = {}\nt_end_s = {}\n\n[topics.out]\nfields = {}\n\n[roles.plant]\nfmu = {:?}\nwrites = \"out\"\n{map}",
        c.dt, c.t_end, fields_toml(&out_fields), fmu.display().to_string()
    );
    if c.inputs.is_empty() {
        s = s.replace(
            "[topics.out]",
            "[schedule]\nstages = [[\"plant\"]]\n\n[topics.out]",
        );
    } else {
        let fields: Vec<(&str, &str)> = c.inputs.iter().map(|(_, f, k, _)| (*f, *k)).collect();
        let exprs: Vec<String> = c
            .inputs
            .iter()
            .map(|(_, f, _, e)| format!("{f} = \"{e}\""))
            .collect();
        std::fs::write(dir.join("source.py"), SOURCE).unwrap();
        s = s.replace(
            "[topics.out]",
            "[schedule]\nstages = [[\"source\"], [\"plant\"]]\n\n[topics.out]",
        );
        s.push_str(&format!(
            "reads = [\"in\"]\n\n[topics.in]\nfields = {}\n\n[roles.source]\nexec = [\"python3\", \"source.py\"]\nwrites = \"in\"\nparams = {{ {} }}\n",
            fields_toml(&fields),
            exprs.join(", ")
        ));
    }
    let path = dir.join(format!("{}-{}.toml", c.model, c.version));
    std::fs::write(&path, s).unwrap();
    path
}

/// A Python participant with no inputs: each output field is its parameter's expression in k.
const SOURCE: &str = r#"import sys
import lockstep

class Source:
    def __init__(self, params):
        self.exprs = {name: compile(e, name, "eval") for name, e in params.items()}
    def step(self, k, inputs, out):
        for name, e in self.exprs.items():
            setattr(out, name, eval(e, {}, {"k": k}))
    def restore(self, last):
        pass

sys.exit(lockstep.serve(Source(lockstep.context()["params"])))
"#;

fn fmi_type(t: VarType) -> &'static str {
    match t {
        VarType::Float64 => "Float64",
        VarType::Int32 => "Int32",
        VarType::Int64 => "Int64",
        VarType::UInt64 => "UInt64",
        VarType::Boolean => "Boolean",
    }
}

/// A CSV value as fmpy_drive.py encodes it for a variable of type `t`.
fn encode(t: VarType, text: &str) -> String {
    match t {
        VarType::Float64 => format!("{:016x}", text.parse::<f64>().unwrap().to_bits()),
        VarType::Boolean => text.to_string(),
        _ => text.parse::<i128>().unwrap().to_string(),
    }
}

#[test]
fn every_test_fmu_on_the_bus_gives_fmpys_outputs_bit_for_bit() {
    let dir = Scratch::new("compare");
    let mut configs = Vec::new();
    let mut bus = Vec::new();
    for c in cases() {
        let s = case_scenario(&dir.0, &c);
        let out = dir.0.join(format!("{}-{}", c.model, c.version));
        let o = run(&s, &out, &[]);
        assert!(
            o.status.success(),
            "{} {}: {}",
            c.model,
            c.version,
            stderr(&o)
        );
        let fmu_path = fmus().join(c.version).join(format!("{}.fmu", c.model));
        let md = Fmu::load(&fmu_path, "describe")
            .unwrap()
            .description()
            .clone();
        let var = |n: &str| {
            md.variable(n)
                .unwrap_or_else(|| panic!("{n} in {}", c.model))
                .clone()
        };
        let (_, rows) = csv(&out, "out");
        let n = rows.len() - 1;
        let input_values: Vec<Vec<String>> = if c.inputs.is_empty() {
            vec![vec![]; n]
        } else {
            let (header, inrows) = csv(&out, "in");
            assert_eq!(inrows.len(), n, "one input sample a step");
            inrows
                .iter()
                .map(|r| {
                    c.inputs
                        .iter()
                        .map(|(name, field, _, _)| {
                            let at = header.iter().position(|h| h == field).unwrap();
                            encode(var(name).var_type, &r[at])
                        })
                        .collect()
                })
                .collect()
        };
        let (dt_bits, t0_bits) = (
            format!("{:016x}", c.dt.parse::<f64>().unwrap().to_bits()),
            format!("{:016x}", 0f64.to_bits()),
        );
        configs.push(serde_json::json!({
            "fmu": fmu_path, "t0": t0_bits, "h": dt_bits, "n": n, "starts": [],
            "inputs": c.inputs.iter().map(|(name, _, _, _)| { let v = var(name); serde_json::json!([fmi_type(v.var_type), v.value_reference]) }).collect::<Vec<_>>(),
            "input_values": input_values,
            "outputs": c.outputs.iter().map(|(name, _, _)| { let v = var(name); serde_json::json!([fmi_type(v.var_type), v.value_reference]) }).collect::<Vec<_>>(),
        }));
        let encoded: Vec<String> = rows
            .iter()
            .map(|r| {
                c.outputs
                    .iter()
                    .enumerate()
                    .map(|(i, (name, _, _))| encode(var(name).var_type, &r[2 + i]))
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .collect();
        bus.push((c, encoded));
    }
    let config = dir.0.join("fmpy.json");
    std::fs::write(&config, serde_json::Value::Array(configs).to_string()).unwrap();
    let o = Command::new(python())
        .arg(repo().join("bus/fmi/tests/fmpy_drive.py"))
        .arg(&config)
        .output()
        .unwrap();
    assert!(o.status.success(), "fmpy_drive.py: {}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut fmpy: Vec<Vec<String>> = Vec::new();
    for line in text.lines() {
        if line.starts_with("= ") {
            fmpy.push(Vec::new());
        } else {
            fmpy.last_mut().unwrap().push(line.to_string());
        }
    }
    assert_eq!(fmpy.len(), bus.len());
    println!("| FMU | FMI | steps | outputs | records differing from FMPy |");
    println!("|---|---|---:|---:|---:|");
    for ((c, ours), theirs) in bus.iter().zip(&fmpy) {
        let differ = ours.iter().zip(theirs).filter(|(a, b)| a != b).count();
        println!(
            "| {} | {} | {} | {} | {differ} |",
            c.model,
            c.version,
            ours.len() - 1,
            c.outputs.len()
        );
        assert_eq!(
            ours.len(),
            theirs.len(),
            "{} {}: records",
            c.model,
            c.version
        );
        assert_eq!(
            ours, theirs,
            "{} {}: the bus's outputs are FMPy's, bit for bit",
            c.model, c.version
        );
    }
}

/// The VanDerPol FMU under the Python damping controller of `examples/declared`.
fn vdp_scenario(dir: &Path, version: &str, run_extra: &str) -> PathBuf {
    model_scenario(dir, "VanDerPol", version, run_extra)
}

/// As [`vdp_scenario`] with the FMU `model` (`VanDerPol` or `VanDerPolNoState`).
fn model_scenario(dir: &Path, model: &str, version: &str, run_extra: &str) -> PathBuf {
    let fmu = fmus().join(version).join(format!("{model}.fmu"));
    let controller = repo().join("examples/declared/controller.py");
    let s = format!(
        "[run]\ndt_s = 0.01\nt_end_s = 20.0\n{run_extra}\n[schedule]\nstages = [[\"controller\"], [\"plant\"]]\n\n[topics.vdp]\nfields = [{{ name = \"x0\" }}, {{ name = \"x1\" }}]\n\n[topics.control]\nfields = [{{ name = \"u\" }}]\n\n[roles.plant]\nfmu = {:?}\nreads = [\"control\"]\nwrites = \"vdp\"\nparams = {{ mu = 1.5 }}\n\n[roles.controller]\nexec = [\"python3\", {:?}]\nreads = [\"vdp\"]\nwrites = \"control\"\nparams = {{ gain = 0.5 }}\n",
        fmu.display().to_string(),
        controller.display().to_string()
    );
    let path = dir.join(format!("{model}-{version}.toml"));
    std::fs::write(&path, s).unwrap();
    path
}

#[test]
fn a_killed_and_a_swapped_fmu_role_restore_its_serialised_state_and_the_record_is_unchanged() {
    let dir = Scratch::new("takeover");
    for version in ["2.0", "3.0"] {
        let s = vdp_scenario(&dir.0, version, "on_crash = \"restart\"");
        let plain = dir.0.join(format!("plain-{version}"));
        let o = run(&s, &plain, &["--wait", "futex"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let again = dir.0.join(format!("again-{version}"));
        let o = run(&s, &again, &["--wait", "spin"]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(
            record(&plain),
            record(&again),
            "FMI {version}: two runs, the same bytes"
        );
        let out = dir.0.join(format!("taken-{version}"));
        let child = start_paced(&s, &out);
        wait_for_step(&out, 300);
        let m = manifest(&out);
        let facts = &m["roles"]["plant"]["fmu"];
        assert_eq!(
            (facts["fmi_version"].as_str(), facts["takeover"].as_str()),
            (
                Some(version),
                Some("restores the serialised FMU state of the step, else re-simulates from t0 on the logged inputs")
            ),
            "the manifest says how a takeover restores the FMU: {facts}"
        );
        kill_role(&out, "plant");
        wait_for_step(&out, 1000);
        swap(&out, "plant", &[]);
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let events = lockstep::scheduler::read_events(&out);
        let kinds: Vec<_> = events.iter().map(|e| (e.kind, e.role.as_str())).collect();
        assert_eq!(
            kinds,
            [
                (lockstep::scheduler::EventKind::Restart, "plant"),
                (lockstep::scheduler::EventKind::Swap, "plant")
            ],
            "FMI {version}: {events:?}"
        );
        assert!(
            events[0].step >= 300 && events[1].step >= 1000 && events[1].step < 2000,
            "{events:?}"
        );
        assert_eq!(
            record(&out),
            record(&plain),
            "FMI {version}: the record of the run without them"
        );
    }
}

/// The error of `lockstep run` on `scenario` (the run fails).
fn refused(scenario: &Path, dir: &Path) -> String {
    let o = run(scenario, &dir.join("out"), &[]);
    assert!(!o.status.success(), "refused: {}", scenario.display());
    stderr(&o)
}

fn line_of(path: &Path, marker: &str) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().position(|l| l.contains(marker)).unwrap() + 1
}

#[test]
fn bad_fmu_roles_are_refused_naming_file_line_and_key_or_role_and_step() {
    let dir = Scratch::new("bad");
    let edit = |name: &str, from: &str, to: &str| {
        let s = vdp_scenario(&dir.0, "2.0", "");
        let text = std::fs::read_to_string(&s).unwrap().replacen(from, to, 1);
        let p = dir.0.join(format!("{name}.toml"));
        std::fs::write(&p, text).unwrap();
        p
    };
    let missing = edit("missing", "VanDerPol.fmu", "Nowhere.fmu");
    let e = refused(&missing, &dir.0);
    let at = format!(
        "{}:{}: key `roles.plant.fmu`",
        missing.display(),
        line_of(&missing, "fmu =")
    );
    assert!(
        e.contains(&at) && e.contains("Nowhere.fmu: no such file"),
        "{e}"
    );
    let field = edit("field", "{ name = \"x1\" }", "{ name = \"speed\" }");
    let e = refused(&field, &dir.0);
    assert!(
        e.contains("key `roles.plant.writes`")
            && e.contains("field `vdp.speed` has no FMU variable `speed`")
            && e.contains("its outputs: x0, x1"),
        "{e}"
    );
    let unfed = edit(
        "unfed",
        "fields = [{ name = \"u\" }]",
        "fields = [{ name = \"force\" }]",
    );
    let e = refused(&unfed, &dir.0);
    assert!(
        e.contains("key `roles.plant.reads`")
            && e.contains("FMU input `u` of")
            && e.contains(
                "is fed by a field `u`, which no read topic has; the read fields: [control.force]"
            ),
        "{e}"
    );
    let range = edit("range", "mu = 1.5", "mu = true");
    let e = refused(&range, &dir.0);
    assert!(
        e.contains(&format!(
            "{}:{}: key `roles.plant.params.mu`",
            range.display(),
            line_of(&range, "params =")
        )),
        "{e}"
    );
    assert!(
        e.contains("variable \"mu\" is Real, got Boolean true"),
        "{e}"
    );
    let mapped = edit(
        "mapped",
        "writes = \"vdp\"",
        "writes = \"vdp\"\nmap = { x9 = \"vdp.x1\" }",
    );
    let e = refused(&mapped, &dir.0);
    assert!(
        e.contains(&format!(
            "{}:{}: key `roles.plant.map`",
            mapped.display(),
            line_of(&mapped, "map =")
        )),
        "{e}"
    );
    assert!(
        e.contains("`x9` (mapped to `vdp.x1`) is no variable of"),
        "{e}"
    );
    // Out of range, from the modelDescription: BouncingBall's e in [0.5, 1].
    let bb = fmus().join("3.0/BouncingBall.fmu");
    let s = dir.0.join("bb.toml");
    std::fs::write(&s, format!("[run]\ndt_s = 0.01\nt_end_s = 1.0\n[schedule]\nstages = [[\"plant\"]]\n[topics.ball]\nfields = [{{ name = \"h\" }}]\n[roles.plant]\nfmu = {:?}\nwrites = \"ball\"\nparams = {{ e = 1.5 }}\n", bb.display().to_string())).unwrap();
    let e = refused(&s, &dir.0);
    assert!(
        e.contains("key `roles.plant.params.e`")
            && e.contains("value 1.5 for variable \"e\" is out of range [0.5, 1]"),
        "{e}"
    );
    // doStep fails from t + h > 0.25 (fmi2Error at step 2), and the FMU segfaults: the run stops naming the
    // role and the step; the record up to it is kept.
    let failing = fmus().join("2.0/Failing.fmu");
    for (name, params, want) in [
        (
            "error",
            "fail_at = 0.25, fail_status = 3",
            "fmi2DoStep at t=0.2 with h=0.1 returned fmi2Error",
        ),
        ("crash", "fail_at = 0.25, crash = true", "plant"),
    ] {
        let s = dir.0.join(format!("{name}.toml"));
        std::fs::write(&s, format!("[run]\ndt_s = 0.1\nt_end_s = 1.0\n[schedule]\nstages = [[\"plant\"]]\n[topics.y]\nfields = [{{ name = \"y\" }}]\n[roles.plant]\nfmu = {:?}\nwrites = \"y\"\nparams = {{ {params} }}\n", failing.display().to_string())).unwrap();
        let out = dir.0.join(format!("{name}-out"));
        let o = run(&s, &out, &[]);
        assert!(!o.status.success(), "{name}");
        let e = stderr(&o);
        assert!(e.contains(want) && e.contains("step 2"), "{name}: {e}");
        assert_eq!(
            manifest(&out)["roles"]["plant"]["fmu"]["takeover"],
            "re-simulates from t0 on the logged inputs",
            "{name}: Failing.fmu declares no state: the manifest says so"
        );
        let (_, rows) = csv(&out, "y");
        // The initial output (stamp 0) and step 0's (stamp 1): step 1 was released with
        // step 2's failure pending, so the record ends at the last step every role completed.
        assert_eq!(
            rows.len(),
            2,
            "{name}: the record up to the fault: {rows:?}"
        );
    }
}

#[test]
fn an_fmu_role_swapped_live_for_a_python_participant_records_the_fmus_bytes() {
    let dir = Scratch::new("to-python");
    let s = vdp_scenario(&dir.0, "3.0", "");
    let plain = dir.0.join("plain");
    let o = run(&s, &plain, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.0.join("swapped");
    let child = start_paced(&s, &out);
    wait_for_step(&out, 500);
    // The FMU's arithmetic in Python, taking over from the FMU's last output (x0, x1).
    let script = repo().join("bus/runner/tests/runner/vdp_plant.py");
    let exec = format!("python3 {}", script.display());
    swap(&out, "plant", &["--exec", &exec]);
    // And back to the FMU: a new instance with no state of that step re-simulates from t0
    // on the inputs the role logged (the Python process logged them too).
    wait_for_step(&out, 1200);
    swap(&out, "plant", &["--no-exec"]);
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let events = lockstep::scheduler::read_events(&out);
    let kinds: Vec<_> = events.iter().map(|e| (e.kind, e.role.as_str())).collect();
    assert_eq!(
        kinds,
        [
            (lockstep::scheduler::EventKind::Swap, "plant"),
            (lockstep::scheduler::EventKind::Swap, "plant")
        ],
        "{events:?}"
    );
    assert!(
        (500..1200).contains(&events[0].step) && (1200..2000).contains(&events[1].step),
        "{events:?}"
    );
    let m = manifest(&out);
    assert_eq!(
        m["epochs"][0]["exec"],
        serde_json::json!(["python3", script.display().to_string()]),
        "the Python process served the role from the swap on: {m}"
    );
    assert!(
        m["epochs"][1]["exec"].is_null(),
        "the FMU again from the second swap: {m}"
    );
    assert_eq!(
        record(&out),
        record(&plain),
        "the FMU's record, byte for byte"
    );
}

#[test]
fn a_killed_fmu_that_keeps_no_state_is_re_simulated_from_its_input_log() {
    let dir = Scratch::new("no-state");
    for version in ["2.0", "3.0"] {
        let s = model_scenario(
            &dir.0,
            "VanDerPolNoState",
            version,
            "on_crash = \"restart\"",
        );
        let plain = dir.0.join(format!("plain-{version}"));
        let o = run(&s, &plain, &[]);
        assert!(o.status.success(), "{}", stderr(&o));
        let out = dir.0.join(format!("killed-{version}"));
        let child = start_paced(&s, &out);
        wait_for_step(&out, 700);
        assert_eq!(
            manifest(&out)["roles"]["plant"]["fmu"]["takeover"],
            "re-simulates from t0 on the logged inputs"
        );
        let pid = kill_role(&out, "plant");
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        assert_restarted_once(&out, "plant", pid, 700);
        assert_eq!(
            record(&out),
            record(&plain),
            "FMI {version}: the record without the kill"
        );
    }
}
