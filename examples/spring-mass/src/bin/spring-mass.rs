//! `spring-mass run --scenario FILE`, `status`, `swap`: the bus's verbs with the example's services.
fn main() -> std::process::ExitCode {
    spring_mass::app().main::<lockstep::cli::NoVerbs>()
}
