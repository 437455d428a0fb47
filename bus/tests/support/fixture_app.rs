//! `lockstep-fixture`: the bus's command line with the test fixtures registered (test-only
//! binary, namespace `refuel-fixture`).
//!
//! With `REFUEL_FIXTURE_REORDERED_ROLE=<role>`, the process serving that role is built with
//! the reordered plant layout, as a participant compiled from another source would be.

use lockstep::cli::{App, NoVerbs};

#[path = "fixtures.rs"]
mod fixtures;

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let reordered = std::env::var("REFUEL_FIXTURE_REORDERED_ROLE")
        .ok()
        .is_some_and(|role| args.windows(2).any(|w| w[0] == "--role" && w[1] == role));
    let registry = if reordered {
        fixtures::registry_with_reordered_plant()
    } else {
        fixtures::registry()
    };
    App::new("refuel-fixture", registry)
        .expect("a valid namespace")
        .about("refuel-fixture: the bus with its test fixtures")
        .main::<NoVerbs>()
}
