//! The `refuel` command line.
fn main() -> std::process::ExitCode {
    refuel::cli::app().main::<refuel::cli::Command>()
}
