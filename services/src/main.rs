//! The `refuel` command line.
fn main() -> std::process::ExitCode {
    refuel::cli::main_with(&refuel::product_registry())
}
