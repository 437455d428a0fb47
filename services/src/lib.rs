//! refuel services: the bus runtime, the participant loop, the services and the launcher.
#![warn(missing_docs)]
