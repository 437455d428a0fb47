//! One role's step, whatever runs it: the [`participant::Participant`] a service author
//! writes, the [`stepper::Stepper`] seam that the process loop and the in-process mode both
//! drive ([`stepper::ParticipantStepper`] for a participant, [`foreign`] for one written in
//! C or Python, [`recorder`] for the recorder, [`shadow`] for a shadow beside a role).

pub mod foreign;
pub mod participant;
pub mod raw;
pub mod recorder;
pub mod shadow;
pub mod stepper;
