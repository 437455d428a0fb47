//! Samples between processes, in the order a sample travels: the shared words of the step
//! protocol ([`words`] in a run's [`segment`]), the iceoryx2 ports that carry the samples
//! ([`ports`], with [`abandoned`] services removed), the last sample of each topic kept for a
//! takeover ([`mailbox`]), the scheduler's control samples ([`control`]), and the numbers
//! the protocol's parts agree on ([`protocol`]).

pub mod abandoned;
pub mod control;
pub mod input_log;
pub mod mailbox;
pub mod ports;
pub mod protocol;
pub mod segment;
pub mod words;
