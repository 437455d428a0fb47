//! `lockstep run --scenario FILE`, `status`, `swap`, the record and live tools: the bus's
//! verbs with no compiled services (roles are `exec` participants on declared topics).
fn main() -> std::process::ExitCode {
    lockstep_runner::app().main::<lockstep::cli::NoVerbs>()
}
