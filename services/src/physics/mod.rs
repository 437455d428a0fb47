//! The physics services of the paper's simulation: each a thin [`Participant`] adaptor
//! around one model object, registered under the names the scenarios use.
//!
//! | service | role (default) | reads | writes |
//! |---|---|---|---|
//! | `paper-reference` | `reference` | - | `reference` |
//! | `tanker-autopilot` | `tanker-control` | `tanker-state`, `reference` | `tanker-control` |
//! | `tanker-plant` | `tanker-plant` | `tanker-control` | `tanker-state` (x_{k+1}) |
//! | `receiver-lqi` | `receiver-control` | `receiver-state`, `reference` | `receiver-control` |
//! | `receiver-plant` | `receiver-plant` | `receiver-control`, `tanker-state`, `wake` | `receiver-state` (x_{k+1}) |
//! | `wake-vortex` | `vortex` | `tanker-state`, `receiver-state` | `wake` |
//!
//! The reference generator is its own service (not part of a controller) so that the
//! controllers are stateless apart from their integrators: a swapped-in controller needs
//! only its own last sample, and both controllers see the same commands.
//!
//! [`Participant`]: lockstep::Participant

pub mod bumpless;
pub mod convert;
pub mod receiver;
pub mod reference;
pub mod tanker;
pub mod vortex;

use lockstep::Registry;
use lockstep::{BuildContext, BuildError};

/// Registers every physics service.
pub fn register(r: &mut Registry) {
    r.register::<reference::PaperReference>("paper-reference")
        .register::<tanker::TankerAutopilotService>("tanker-autopilot")
        .register::<tanker::TankerPlantService>("tanker-plant")
        .register::<receiver::ReceiverControlService>("receiver-lqi")
        .register::<receiver::ReceiverPlantService>("receiver-plant")
        .register::<vortex::WakeVortexService>("wake-vortex");
}

/// A file path from the role's parameters, resolved relative to the scenario file.
#[must_use]
pub fn resolve(ctx: &BuildContext, path: &str) -> std::path::PathBuf {
    let p = std::path::Path::new(path);
    if p.is_absolute() {
        return p.to_path_buf();
    }
    ctx.scenario_path
        .parent()
        .unwrap_or_else(|| std::path::Path::new("."))
        .join(p)
}

/// A build error naming the role's parameter table.
pub fn build_error(ctx: &BuildContext, what: impl std::fmt::Display) -> BuildError {
    BuildError(format!(
        "{}: [roles.{}.params]: {what}",
        ctx.scenario_path.display(),
        ctx.role
    ))
}

/// Checks `lo <= value <= hi`, naming the key and its limits.
pub fn check_range(
    ctx: &BuildContext,
    key: &str,
    value: f64,
    lo: f64,
    hi: f64,
) -> Result<(), BuildError> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(build_error(
            ctx,
            format!("`{key}` = {value} is out of range: allowed {lo} ..= {hi}"),
        ))
    }
}
