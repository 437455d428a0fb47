//! What a newcomer meets first: an `exec` role in an application that names no C ABI
//! library is refused before anything starts, naming the role and `App::cdylib`; the
//! `schema` verb prints the application's samples for C and Python with the scenario's topic
//! names.

use crate::support::harness::{fixture_scenario, run, scratch, stderr, write_scenario};
use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_lockstep-fixture");

#[test]
fn an_exec_role_without_a_c_abi_library_is_refused_naming_the_role_and_app_cdylib() {
    let dir = scratch("no-cdylib");
    let text = fixture_scenario();
    let with_exec = text.replacen(
        "service = \"pd-controller\"",
        "service = \"pd-controller\"\nexec = [\"python3\", \"controller.py\"]",
        1,
    );
    assert_ne!(with_exec, text, "the fixture's controller role was found");
    let s = write_scenario(&dir, "s", &with_exec);
    let out = dir.join("out");
    let o = run(EXE, &s, &out, &["--t-end", "0.1"]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("role `controller` is served by `exec`"),
        "{err}"
    );
    assert!(err.contains("App::cdylib"), "{err}");
    assert!(
        !out.join("logs/scheduler.log").exists(),
        "nothing was started"
    );
}

#[test]
fn the_schema_verb_prints_the_samples_with_the_scenarios_topic_names() {
    let dir = scratch("schema-verb");
    let s = write_scenario(&dir, "s", &fixture_scenario());
    let python = Command::new(EXE)
        .args(["schema", "python", "--scenario"])
        .arg(&s)
        .output()
        .unwrap();
    assert!(python.status.success(), "{}", stderr(&python));
    let text = String::from_utf8(python.stdout).unwrap();
    assert!(
        text.contains("class FixControl(ctypes.Structure)"),
        "{text}"
    );
    assert!(text.contains("\"fix/control\": FixControl"), "{text}");
    let header = dir.join("fixture.h");
    let c = Command::new(EXE)
        .args(["schema", "c", "--out"])
        .arg(&header)
        .output()
        .unwrap();
    assert!(c.status.success(), "{}", stderr(&c));
    let h = std::fs::read_to_string(&header).unwrap();
    assert!(
        h.contains("typedef struct") && h.contains("FixPlantState"),
        "{h}"
    );
    // A C compiler accepts it.
    let probe = dir.join("probe.c");
    std::fs::write(
        &probe,
        "#include \"fixture.h\"\nint main(void) { return 0; }\n",
    )
    .unwrap();
    let cc = Command::new("cc")
        .arg("-std=c11")
        .arg("-fsyntax-only")
        .arg("-I")
        .arg(&*dir)
        .arg(&probe)
        .output()
        .unwrap();
    assert!(
        cc.status.success(),
        "{}",
        String::from_utf8_lossy(&cc.stderr)
    );
}
