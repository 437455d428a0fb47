//! ICE tailless receiver: relative-motion 6-DOF (Eqs. 5-8), actuators, gain-scheduled LQR+integral in three allocation cases.
#![warn(missing_docs)]
