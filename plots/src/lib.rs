//! PNG figures of refuel runs and designs (plotters).
#![warn(missing_docs)]
