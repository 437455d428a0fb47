//! The comparison of issue 13 (`refuel run --beyond`): the LQR + integral controller of this
//! build against it with the tanker-motion feedforward, in the paper's three tanker cases and
//! three allocation cases. Read off the runs' records, never typed.

use super::summary::span;
use super::RunMeasures;
use std::fmt::Write as _;

/// The variants compared, as (name, `feedforward` scenario value).
pub const VARIANTS: [(&str, &str); 2] = [("LQR+I", "none"), ("feedforward", "tanker-motion")];

/// One compared run.
pub struct Row<'a> {
    /// Tanker case.
    pub tanker_case: u8,
    /// Variant name (see [`VARIANTS`]).
    pub variant: &'a str,
    /// The run's measures.
    pub measures: &'a RunMeasures,
    /// The LQR+I run of the same cases (for the ratios).
    pub baseline: &'a RunMeasures,
}

/// The markdown table: turn envelopes (position and attitude), their largest |value| as a
/// fraction of LQR+I's, effector peaks and the longest limit dwell.
#[must_use]
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| tanker case | allocation | controller | x - x_ref (m) | y - y_ref (m) | z - z_ref (m) | max abs x, y, z / LQR+I | phi (deg) | theta (deg) | psi (deg) | peak elevon, pitch flap, clamshell, delta_y, delta_z (deg) | longest limit dwell (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let m = r.measures;
        let (Some(t), Some(b)) = (m.turns.first(), r.baseline.turns.first()) else {
            continue;
        };
        let ratio: Vec<String> = (0..3)
            .map(|i| format!("{:.2}", t.dev_m[i].abs_max() / b.dev_m[i].abs_max()))
            .collect();
        let peaks: Vec<String> = m
            .max_deflection_deg
            .iter()
            .map(|d| format!("{d:.1}"))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
            r.tanker_case,
            m.allocation,
            r.variant,
            span(&t.dev_m[0]),
            span(&t.dev_m[1]),
            span(&t.dev_m[2]),
            ratio.join(", "),
            span(&t.att_dev_deg[0]),
            span(&t.att_dev_deg[1]),
            span(&t.att_dev_deg[2]),
            peaks.join(", "),
            m.longest_dwell_s(),
        );
    }
    s
}
