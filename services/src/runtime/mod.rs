//! The bus runtime: iceoryx2 plumbing, the participant trait, steppers, the record,
//! the registry and the wait strategies.

pub mod assemble;
pub mod bus;
pub mod control;
pub mod dataflow;
pub mod futex;
pub mod in_process;
pub mod mailbox;
pub mod participant;
pub mod progress;
pub mod record;
pub mod registry;
pub mod scheduler;
pub mod service_loop;
pub mod shadow;
pub mod stepper;
pub mod supervisor;
pub mod wait;
