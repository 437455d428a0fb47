//! KC-135R tanker: 6-DOF plant (Eqs. 1-4), trim, gain-scheduled LQR+integral autopilot, racetrack commands.
#![warn(missing_docs)]
