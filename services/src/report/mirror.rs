//! The lateral mirror image of a record: which columns change sign when the whole run is
//! reflected through the tanker's x-z plane (a left turn for a right one, the observation
//! point on the other side), and how far one record is from the mirror of another.

use super::columns::Columns;
use anyhow::{ensure, Result};
use std::path::Path;

/// Columns that change sign in the mirror image (the lateral ones), per topic; every
/// other column of a topic stays as it is.
pub const LATERAL: [(&str, &[&str]); 6] = [
    (
        "receiver-state",
        &[
            "xi_bt_m_1",
            "beta_rad",
            "euler_br_bt_rad_0",
            "euler_br_bt_rad_2",
            "omega_br_bt_radps_0",
            "omega_br_bt_radps_2",
            "deflection_rad_0",
            "deflection_rad_2",
            "deflection_rad_4",
            "prev_tanker_pos_i_m_1",
            "prev_tanker_vel_bt_mps_1",
            "prev_tanker_euler_rad_0",
            "prev_tanker_euler_rad_2",
            "prev_tanker_omega_radps_0",
            "prev_tanker_omega_radps_2",
            "prev_tanker_omega_dot_radps2_0",
            "prev_tanker_omega_dot_radps2_2",
        ],
    ),
    (
        "receiver-control",
        &[
            "deflection_cmd_rad_0",
            "deflection_cmd_rad_2",
            "deflection_cmd_rad_4",
            "error_integral_m_s_1",
            "schedule_yaw_rate_radps",
        ],
    ),
    (
        "reference",
        &[
            "tanker_yaw_rate_cmd_radps",
            "yaw_rate_step_radps",
            "turn_lags_radps_0",
            "turn_lags_radps_1",
            "turn_lags_radps_2",
            "turn_lags_radps_3",
            "xi_ref_bt_m_1",
            "xi_ref_vel_bt_mps_1",
        ],
    ),
    (
        "tanker-control",
        &["aileron_rad", "rudder_rad", "error_integrals_2"],
    ),
    (
        "tanker-state",
        &[
            "beta_rad",
            "omega_bt_radps_0",
            "omega_bt_radps_2",
            "euler_bt_i_rad_0",
            "euler_bt_i_rad_2",
            "pos_i_m_1",
            "vel_bt_mps_1",
            "omega_dot_bt_radps2_0",
            "omega_dot_bt_radps2_2",
        ],
    ),
    (
        "wake",
        &[
            "w_br_mps_1",
            "w_dot_br_mps2_1",
            "pqr_w_radps_0",
            "pqr_w_radps_2",
        ],
    ),
];

/// The largest difference between one record and the mirror image of another.
#[derive(Debug, Clone, PartialEq)]
pub struct MirrorDifference {
    /// max |b - M a| / max(1, max |a|) over every step of the worst column.
    pub relative: f64,
    /// That column, `topic/column`.
    pub column: String,
    /// Number of columns compared.
    pub columns: usize,
    /// Number of steps compared.
    pub steps: usize,
}

/// Compares the record in `b_dir` with the mirror image of the one in `a_dir`, column by
/// column (both must have the same topics, columns and steps).
pub fn mirror_difference(a_dir: &Path, b_dir: &Path) -> Result<MirrorDifference> {
    let mut worst = MirrorDifference {
        relative: 0.0,
        column: String::new(),
        columns: 0,
        steps: 0,
    };
    for (topic, lateral) in LATERAL {
        let (a, b) = (
            Columns::read(&a_dir.join("record"), topic)?,
            Columns::read(&b_dir.join("record"), topic)?,
        );
        ensure!(
            a.names() == b.names() && a.len() == b.len(),
            "{topic}: the two records differ in columns or length"
        );
        worst.steps = a.len();
        for name in a.names() {
            if name == "step" || name == "t" {
                continue;
            }
            let (x, y) = (a.col(name)?, b.col(name)?);
            let s = if lateral.contains(&name) { -1.0 } else { 1.0 };
            let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let e = x
                .iter()
                .zip(y)
                .map(|(xi, yi)| (yi - s * xi).abs())
                .fold(0.0f64, f64::max)
                / scale;
            worst.columns += 1;
            if e > worst.relative || worst.column.is_empty() {
                worst.relative = e;
                worst.column = format!("{topic}/{name}");
            }
        }
    }
    Ok(worst)
}
