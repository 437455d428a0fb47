//! The `lockstep` binary on `examples/declared` (a Python plant and controller on topics
//! declared in the scenario, no Rust written): the record is the same bytes whatever the
//! wait strategy, a SIGKILLed plant (a leading role: its state is in the mailbox) is
//! restarted without a bit lost, and bad declarations are named by file, line and key.

use crate::support::{
    assert_restarted_once, kill_role, manifest, record, run, start_paced, stderr, wait_for_step,
    Scratch, EXE,
};
use std::path::{Path, PathBuf};
use std::process::Command;

fn example() -> PathBuf {
    crate::support::repo().join("examples/declared")
}

/// The example's scenario with `[run]` lines added and its scripts named by absolute path.
fn scenario(dir: &Path, name: &str, run_extra: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(example().join("scenario.toml")).unwrap();
    let mut text = text.replace(
        "t_end_s = 20.0       # 2 000 steps",
        &format!("t_end_s = 20.0\n{run_extra}"),
    );
    for script in ["plant.py", "controller.py"] {
        text = text.replace(
            &format!("\"{script}\""),
            &format!("{:?}", example().join(script).display().to_string()),
        );
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, edit(text)).unwrap();
    path
}

fn assert_same_record(a: &Path, b: &Path) {
    let (x, y) = (record(a), record(b));
    assert_eq!(
        x.keys().collect::<Vec<_>>(),
        ["control.csv", "run.mcap", "vdp.csv"],
        "the record's files"
    );
    assert_eq!(x.keys().collect::<Vec<_>>(), y.keys().collect::<Vec<_>>());
    for (name, bytes) in &x {
        assert!(*bytes == y[name], "record/{name} differs");
    }
}

#[test]
fn the_declared_example_records_the_same_bytes_under_every_wait_and_its_oscillator_settles() {
    let dir = Scratch::new("waits");
    let s = scenario(&dir.0, "waits", "", |t| t);
    let mut outs = Vec::new();
    for wait in ["spin", "futex", "block"] {
        let out = dir.0.join(wait);
        let o = run(&s, &out, &["--wait", wait]);
        assert!(o.status.success(), "--wait {wait}: {}", stderr(&o));
        outs.push(out);
    }
    assert_same_record(&outs[0], &outs[1]);
    assert_same_record(&outs[0], &outs[2]);
    let csv = String::from_utf8(record(&outs[0])["vdp.csv"].clone()).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("step,t,x0,x1,settled"),
        "the declared columns"
    );
    assert_eq!(
        lines.next(),
        Some("0,0.0,2.0,0.0,0"),
        "the plant's initial state, stamped 0"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2000, "steps 1..=2000");
    // The damped oscillator: settled (a declared bool) at the end, not at the start.
    assert_eq!(rows.last().unwrap()[4], "1", "{:?}", rows.last());
    let first_settled = rows.iter().position(|r| r[4] == "1").unwrap();
    assert!(first_settled > 100, "settles late: row {first_settled}");
}

#[test]
fn a_killed_python_plant_on_declared_topics_is_restarted_and_the_record_is_unchanged() {
    let dir = Scratch::new("crash");
    let s = scenario(&dir.0, "crash", "on_crash = \"restart\"", |t| t);
    let plain = dir.0.join("plain");
    let o = run(&s, &plain, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.0.join("crashed");
    let child = start_paced(&s, &out);
    wait_for_step(&out, 400);
    let pid = kill_role(&out, "plant");
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_restarted_once(&out, "plant", pid, 400);
    assert_same_record(&out, &plain);
}

/// The error of a run of the example edited by `edit` (it fails before any process starts),
/// and the 1-based line of `marker` in the scenario run.
fn refused(name: &str, marker: &str, edit: impl Fn(String) -> String) -> (String, String) {
    let dir = Scratch::new(name);
    let s = scenario(&dir.0, name, "", edit);
    let o = run(&s, &dir.0.join("out"), &[]);
    assert!(!o.status.success(), "{name}: the run was refused");
    let text = stderr(&o);
    let source = std::fs::read_to_string(&s).unwrap();
    let line = source
        .lines()
        .position(|l| l.contains(marker))
        .expect("the marker")
        + 1;
    let at = format!("{}:{line}: ", s.display());
    assert!(
        text.contains(&at),
        "{name}: names the file and line ({at}): {text}"
    );
    (text, at)
}

#[test]
fn bad_declarations_are_named_by_file_line_and_key() {
    let cases: [(&str, &str, &str, &str, &str); 5] = [
        ("kind", "kind = \"bool\"", "kind = \"f32\"", "kind = \"f32\"",
         "key `topics.vdp.fields[2].kind`: kind `f32` is not one of f64 (the default), i64, u64, u32, bool, [f64; N]"),
        ("name", "name = \"x1\"", "name = \"x0\"", "Velocity",
         "key `topics.vdp.fields[1].name`: field `x0` is declared twice"),
        ("undeclared", "[topics.control]", "[topics.ctrl]", "writes = \"control\"",
         "key `roles.controller.writes`: role `controller` has no `service`: the topic it writes, `control`, must be declared in [topics.control]"),
        ("no-exec", "exec = [\"python3\", \"/", "# exec = [\"python3\", \"/", "writes = \"vdp\"",
         "key `roles.plant`: a role needs a `service` (a registered one), or an `exec` command or an `fmu` that serves it on declared topics"),
        ("type", "[topics.control]", "[topics.control]\ntype = \"control\"", "type = \"control\"",
         "key `topics.control.type`: type `control` is not `<namespace>::<Name>/v<N>`"),
    ];
    for (name, from, to, marker, want) in cases {
        let (text, at) = refused(name, marker, |t| t.replacen(from, to, 1));
        assert!(text.contains(&format!("{at}{want}")), "{name}: {text}");
    }
}

#[test]
fn the_schema_verb_generates_the_declared_topics_for_c_and_python() {
    let dir = Scratch::new("schema");
    let s = scenario(&dir.0, "schema", "", |t| t);
    for (lang, file) in [("c", "declared.h"), ("python", "declared_schema.py")] {
        let o = Command::new(EXE)
            .args(["schema", lang, "--scenario"])
            .arg(&s)
            .arg("--out")
            .arg(dir.0.join(file))
            .output()
            .unwrap();
        assert!(o.status.success(), "schema {lang}: {}", stderr(&o));
    }
    let header = std::fs::read_to_string(dir.0.join("declared.h")).unwrap();
    assert!(
        header.contains("typedef struct Vdp {") && header.contains("bool settled;"),
        "{header}"
    );
    // The C compiler takes the header (its layout asserts included).
    let c = dir.0.join("use.c");
    std::fs::write(&c, "#include \"declared.h\"\nint main(void) { Vdp v = {0}; Control c = {0}; return (int)(v.step + (v.settled ? 1 : 0) + (unsigned long long)c.u); }\n").unwrap();
    let o = Command::new("cc")
        .arg("-std=c11")
        .arg("-Wall")
        .arg("-Werror")
        .arg("-c")
        .arg(&c)
        .arg("-o")
        .arg(dir.0.join("use.o"))
        .current_dir(&dir.0)
        .output()
        .unwrap();
    assert!(o.status.success(), "cc: {}", stderr(&o));
    // Python runs the module's own layout asserts, and its type names are the run's.
    let out = dir.0.join("run");
    let o = run(&s, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let manifest = manifest(&out).to_string();
    let o = Command::new("python3")
        .arg("-c")
        .arg("import declared_schema as s; print(s.Vdp.type_name()); print(s.Control.type_name())")
        .current_dir(&dir.0)
        .output()
        .unwrap();
    assert!(o.status.success(), "python: {}", stderr(&o));
    for name in String::from_utf8(o.stdout).unwrap().lines() {
        assert!(
            name.starts_with("declared::") && manifest.contains(name),
            "{name} in the run's manifest"
        );
    }
}

#[test]
fn the_record_and_live_tools_read_declared_topics() {
    let dir = Scratch::new("tools");
    let s = scenario(&dir.0, "tools", "", |t| t);
    let out = dir.0.join("run");
    let child = start_paced(&s, &out);
    wait_for_step(&out, 100);
    // `topic echo` reads the live declared topic through its raw subscriber.
    let o = Command::new(EXE)
        .args(["topic", "echo", "vdp", "-n", "2", "--run"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "topic echo: {}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    for line in ["x0 = ", "x1 = ", "settled = "] {
        assert!(text.contains(line), "echo shows `{line}`: {text}");
    }
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    // `export csv` from run.mcap (the ros2msg schemas, a bool among them) gives the CSVs the
    // run wrote, byte for byte.
    let again = dir.0.join("exported");
    let o = Command::new(EXE)
        .args(["export", "csv", "--run"])
        .arg(&out)
        .arg("--out")
        .arg(&again)
        .output()
        .unwrap();
    assert!(o.status.success(), "export: {}", stderr(&o));
    let written = record(&out);
    for topic in ["vdp.csv", "control.csv"] {
        let exported = std::fs::read(again.join(topic)).unwrap();
        assert!(
            exported == written[topic],
            "{topic}: the export is the run's CSV"
        );
    }
}
