//! What a service author needs, in one `use lockstep::prelude::*;`: the [`topic!`] macro,
//! the [`Participant`] trait with its [`BuildContext`] and errors, the [`Registry`] that
//! names services, and the [`App`] that runs them.

pub use crate::app::registry::Registry;
pub use crate::app::App;
pub use crate::base::topic::Topic;
pub use crate::cli::NoVerbs;
pub use crate::step::participant::{BuildContext, BuildError, Participant, StepError};
pub use crate::topic;
