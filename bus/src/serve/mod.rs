//! The participant process: its main ([`process`]), the loop that serves one role ([`step_loop`]: hello, init,
//! steps in dataflow order, stop), and the statistics it keeps for `top` ([`stats`]).

pub mod process;
pub mod stats;
pub mod step_loop;
