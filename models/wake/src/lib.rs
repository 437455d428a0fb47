//! Tanker wake vortex: wing and tail filament pairs, core profiles, decay, averaging kernel.
#![warn(missing_docs)]
