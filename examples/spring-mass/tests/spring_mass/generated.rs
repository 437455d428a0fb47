//! The example's samples for C (`generated/spring_mass.h`) and Python
//! (`python/spring_mass_schema.py`, beside the controller that imports it) are what the
//! application's `schema` verb prints for its scenario: regenerate with
//! `spring-mass schema c --scenario examples/spring-mass/scenario.toml --out
//! examples/spring-mass/generated/spring_mass.h` (and `python ... --out
//! examples/spring-mass/python/spring_mass_schema.py`), or `LOCKSTEP_BLESS=1` with this test.

use std::path::{Path, PathBuf};
use std::process::Command;

fn here() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `spring-mass schema <language> --scenario scenario.toml`, as text.
fn schema(language: &str) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_spring-mass"))
        .args(["schema", language, "--scenario"])
        .arg(here().join("scenario.toml"))
        .output()
        .expect("spawn spring-mass schema");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).expect("UTF-8")
}

fn check(path: &Path, expected: &str, language: &str) {
    if std::env::var_os("LOCKSTEP_BLESS").is_some() {
        std::fs::write(path, expected).unwrap();
    }
    assert!(
        std::fs::read_to_string(path).unwrap_or_default() == expected,
        "{} is stale; regenerate with `spring-mass schema {language} --scenario examples/spring-mass/scenario.toml --out {}`",
        path.display(),
        path.display()
    );
}

#[test]
fn the_checked_in_c_header_and_python_module_are_what_the_schema_verb_prints() {
    let header = schema("c");
    assert!(
        header.contains("SPRING_MASS_MASSSTATE_TYPE_NAME") || header.contains("MassState"),
        "{header}"
    );
    check(&here().join("generated/spring_mass.h"), &header, "c");
    let module = schema("python");
    assert!(module.contains("class Force(ctypes.Structure)"), "{module}");
    assert!(
        module.contains("\"force\": Force"),
        "the scenario's topic names map to types: {module}"
    );
    check(
        &here().join("python/spring_mass_schema.py"),
        &module,
        "python",
    );
}
