//! Tanker wake vortex (paper Sec. IV): wing and tail filament pairs, core profiles, decay,
//! switch-on ramp and the averaging kernel that turns the induced field into the
//! receiver's effective wind W (Eqs. 5-6) and rotational wind terms.
//!
//! - [`params`]: [`WakeParams`] from `data/wake.toml` (every number tagged S/C/E).
//! - [`model`]: [`Wake`], horseshoes from a [`refuel_models::motion::TankerMotion`] and the
//!   evaluation at a receiver (`effective_wind`, `induced_velocity_bt`).
//! - [`kernel`]: the general allocation-free struct-of-arrays Biot-Savart kernel (any filaments).
//! - [`kernel_horseshoe`]: the step-path kernel, specialised to two horseshoes (shared roots,
//!   one division per point and surface).
//! - [`core_profile`]: Burnham-Hallock (default), Lamb-Oseen, Rankine.
//! - [`averaging`]: sample points, weights, [`EffectiveWind`].
//! - [`decay`], [`switch_on`]: age decay and the ramp in time.
//! - [`wind_rate`]: [`WindRate`], W_dot by backward difference.
//! - [`nominal`]: a level-flight tanker motion for stand-alone use.
//!
//! The glam AoS variant of the kernel (it lost the benchmark: see the README) is a test
//! oracle in `tests/common/kernel_glam.rs`.
#![warn(missing_docs)]

pub mod averaging;
pub mod core_profile;
pub mod decay;
pub mod kernel;
pub mod kernel_horseshoe;
pub mod model;
pub mod nominal;
pub mod params;
pub mod switch_on;
pub mod wind_rate;

/// Re-exported (as rapier does) so callers name the same nalgebra version.
pub use nalgebra;

pub use averaging::{EffectiveWind, SamplePoints};
pub use model::Wake;
pub use params::{CoreProfile, WakeParams};
pub use wind_rate::WindRate;
