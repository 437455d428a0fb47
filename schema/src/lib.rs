//! Bus sample types, service names and layout hashes shared by every refuel process.
#![warn(missing_docs)]
