//! `schema/generated/` is current: it equals what the generators produce from the field tables.

use lockstep::base::topic::generate::{c_header, python_module};
use refuel_schema::products::{product_services, product_topics, NAMESPACE};
use std::path::PathBuf;

fn check(file: &str, expected: &str) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("generated")
        .join(file);
    if std::env::var_os("REFUEL_BLESS").is_some() {
        std::fs::write(&path, expected).expect("write generated file");
    }
    let actual = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        actual == expected,
        "{} is stale; regenerate with `REFUEL_BLESS=1 cargo test -p refuel-schema --test generated`",
        path.display()
    );
}

#[test]
fn c_header_is_current() {
    check(
        "refuel.h",
        &c_header(NAMESPACE, &product_topics(), &product_services()),
    );
}

/// The Python package (`python/refuel/schema.py`) carries the same generated module.
#[test]
fn python_package_schema_is_current() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../python/refuel/schema.py");
    let expected = python_module(NAMESPACE, &product_topics(), &product_services());
    if std::env::var_os("REFUEL_BLESS").is_some() {
        std::fs::write(&path, &expected).expect("write generated file");
    }
    let actual = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        actual == expected,
        "{} is stale; regenerate with `REFUEL_BLESS=1 cargo test -p refuel-schema --test generated`",
        path.display()
    );
}

#[test]
fn python_module_is_current() {
    check(
        "refuel_schema.py",
        &python_module(NAMESPACE, &product_topics(), &product_services()),
    );
}

/// The C header compiles with a C compiler (its `_Static_assert`s check every size and offset).
#[test]
fn c_header_compiles_and_its_layout_asserts_hold() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("generated");
    let o = std::process::Command::new("cc")
        .args(["-std=c11", "-fsyntax-only", "-Wall", "-Werror", "-x", "c"])
        .arg(dir.join("refuel.h"))
        .output()
        .expect("a C compiler `cc` (needed to link Rust anyway)");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The Python module imports (its asserts check every size and offset against ctypes) and
/// names the Rust type names.
#[test]
fn python_module_imports_and_its_layout_asserts_hold() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("generated");
    let o = std::process::Command::new("python3")
        .arg("-c")
        .arg("import refuel_schema as r; print(r.SERVICES['refuel/tick/{role}'].type_name())")
        .current_dir(&dir)
        .output()
        .expect("python3 (the generated module is for Python clients)");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim(),
        <lockstep::transport::control::Tick as lockstep::Topic>::TYPE_NAME
    );
}
