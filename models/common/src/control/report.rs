//! The design dump of one scheduling point, shared by `refuel design tanker|receiver`:
//! JSON `{"V":..,"psi_dot":..,"trim":{..},"A":[[..]],"B":[[..]],"Q":[[..]],"R":[[..]],"K":[[..]]}`.

use super::lqi::LqiDesign;
use nalgebra::DMatrix;
use serde::Serialize;

/// One design point: its trim (`T`, the plant's own trim report) and the LQI matrices.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportPoint<T> {
    /// Airspeed of the scheduling point, m/s.
    #[serde(rename = "V")]
    pub v: f64,
    /// Yaw rate of the scheduling point, rad/s.
    pub psi_dot: f64,
    /// The trim.
    pub trim: T,
    /// Augmented state matrix [A 0; C 0] the gains were designed on.
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    /// Augmented input matrix [B; 0].
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
    /// State weight.
    #[serde(rename = "Q")]
    pub q: Vec<Vec<f64>>,
    /// Input weight.
    #[serde(rename = "R")]
    pub r: Vec<Vec<f64>>,
    /// Full gain on the augmented state, du = -K z.
    #[serde(rename = "K")]
    pub k: Vec<Vec<f64>>,
    /// Riccati residual relative to ||Q|| (table only).
    #[serde(skip)]
    pub riccati_relative_residual: f64,
    /// Largest closed-loop eigenvalue real part, 1/s (table only).
    #[serde(skip)]
    pub closed_loop_max_real: f64,
}

/// Rows of a matrix, for JSON.
#[must_use]
pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

impl<T> ReportPoint<T> {
    /// The report of design `lqi` at (v, psi_dot) with trim report `trim`.
    #[must_use]
    pub fn new(v: f64, psi_dot: f64, trim: T, lqi: &LqiDesign) -> Self {
        Self {
            v,
            psi_dot,
            trim,
            a: rows(&lqi.a_aug),
            b: rows(&lqi.b_aug),
            q: rows(&lqi.q),
            r: rows(&lqi.r),
            k: rows(&lqi.k),
            riccati_relative_residual: lqi.riccati_relative_residual,
            closed_loop_max_real: lqi.closed_loop_max_real,
        }
    }
}
