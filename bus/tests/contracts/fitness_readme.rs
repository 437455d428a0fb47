//! `bus/README.md` shows the first-service example as it is in `examples/`, and the crate's
//! manifest depends on no application crate.

use std::path::Path;

fn read(rel: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).unwrap()
}

#[test]
fn the_readme_shows_the_first_service_and_its_scenario_verbatim() {
    let readme = read("README.md");
    let code = read("examples/falling_ball.rs");
    assert!(
        readme.contains(&format!("```rust\n{code}```")),
        "README.md does not show examples/falling_ball.rs as it is"
    );
    let scenario = read("examples/falling_ball.toml");
    let body: String = scenario
        .lines()
        .skip_while(|l| l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(
        readme.contains(&format!("```toml\n{body}```")),
        "scenario differs"
    );
}

#[test]
fn the_bus_depends_on_no_application_crate() {
    let manifest: toml::Table = toml::from_str(&read("Cargo.toml")).unwrap();
    let deps = manifest["dependencies"].as_table().unwrap();
    assert!(deps.contains_key("iceoryx2"), "{deps:?}");
    for name in deps.keys() {
        assert!(
            !(name.starts_with("refuel")
                || ["nalgebra", "plotters", "glam"].contains(&name.as_str())),
            "lockstep depends on {name}"
        );
    }
}
