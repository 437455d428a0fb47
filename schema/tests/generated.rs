//! `schema/generated/` is current: it equals what the generators produce from the field tables.

use refuel_schema::generate::{c_header, product_services, product_topics, python_module};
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
        &c_header(&product_topics(), &product_services()),
    );
}

#[test]
fn python_module_is_current() {
    check(
        "refuel_schema.py",
        &python_module(&product_topics(), &product_services()),
    );
}
