//! Gain scheduling on (airspeed, yaw rate): the two laws a controller can run.
//!
//! - [`LqiSchedule::Envelope`] ([`super::envelope_lqi`], the default): trims at the
//!   commanded condition from a dense table, gains from the paper's four design points
//!   over |yaw rate|, left turns by mirror symmetry; valid over [`super::envelope`].
//! - [`LqiSchedule::PaperGrid`] ([`ScheduledLqi`]): trims *and* gains bilinear on the
//!   2 x 2 grid V in {180, 200} m/s x psi_dot in {0, 1.7} deg/s, with the scheduling
//!   variables clamped to the grid. This was refuel's law before issue 17: at 2.2 deg/s
//!   it regulates toward the 1.7 deg/s trim, and a left turn (psi_dot < 0) clamps to
//!   straight flight. It is kept, selectable per scenario (`schedule = "paper-grid"`),
//!   only so that the attribution of the old case-2 error can be rerun.
//!
//! Everything here is allocation-free for the step loop.

use super::envelope_lqi::EnvelopeLqi;
use super::grid::{LqiPoint, ScheduledLqi};

/// Which scheduled law a controller runs (scenario key `schedule`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ScheduleMode {
    /// Trims at the commanded condition, gains over |yaw rate|, mirrored left turns.
    #[default]
    Envelope,
    /// The 2 x 2 grid, trims and gains clamped to it (the law before issue 17).
    PaperGrid,
}

/// A scheduled LQI law of either kind (module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum LqiSchedule<const NX: usize, const NU: usize, const NY: usize> {
    /// Trims over the envelope, mirrored gains (the default).
    Envelope(EnvelopeLqi<NX, NU, NY>),
    /// The clamped 2 x 2 grid.
    PaperGrid(ScheduledLqi<NX, NU, NY>),
}

impl<const NX: usize, const NU: usize, const NY: usize> LqiSchedule<NX, NU, NY> {
    /// The law at (v, psi_dot), psi_dot signed. Allocation-free.
    #[must_use]
    pub fn blend(&self, v_mps: f64, psi_dot_radps: f64) -> LqiPoint<NX, NU, NY> {
        match self {
            Self::Envelope(l) => l.blend(v_mps, psi_dot_radps),
            Self::PaperGrid(l) => l.blend(v_mps, psi_dot_radps),
        }
    }

    /// Which kind.
    #[must_use]
    pub fn mode(&self) -> ScheduleMode {
        match self {
            Self::Envelope(_) => ScheduleMode::Envelope,
            Self::PaperGrid(_) => ScheduleMode::PaperGrid,
        }
    }
}
