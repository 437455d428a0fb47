//! Shared helpers of the refuel benchmark binaries.
