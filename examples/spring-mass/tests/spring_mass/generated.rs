//! `generated/` holds the example's samples for C and Python, as the bus's generators make
//! them from the field tables (regenerate with `LOCKSTEP_BLESS=1 cargo test -p spring-mass
//! --test generated`).

use lockstep::base::topic::generate::{c_header, python_module, TopicInfo};
use spring_mass::{Force, MassState};
use std::path::PathBuf;

fn topics() -> Vec<TopicInfo> {
    vec![TopicInfo::of::<MassState>(), TopicInfo::of::<Force>()]
}

const SERVICES: [(&str, &str); 2] = [("mass-state", "MassState"), ("force", "Force")];

fn check(file: &str, expected: &str) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("generated")
        .join(file);
    if std::env::var_os("LOCKSTEP_BLESS").is_some() {
        std::fs::write(&path, expected).unwrap();
    }
    assert!(
        std::fs::read_to_string(&path).unwrap_or_default() == expected,
        "{} is stale; regenerate with `LOCKSTEP_BLESS=1 cargo test -p spring-mass --test generated`",
        path.display()
    );
}

#[test]
fn generated_c_header_and_python_module_are_current() {
    check(
        "spring_mass.h",
        &c_header("spring-mass", &topics(), &SERVICES),
    );
    check(
        "spring_mass_schema.py",
        &python_module("spring-mass", &topics(), &SERVICES),
    );
}
