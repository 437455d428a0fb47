//! The comparison of issue 13 (`refuel run --beyond`): the LQR + integral controller of this
//! build, with the tanker-motion feedforward, with fuel transfer in contact, and with both,
//! in the paper's three tanker cases and three allocation cases. Read off the runs' records,
//! never typed.

use super::columns::Columns;
use super::summary::span;
use super::RunMeasures;
use anyhow::{ensure, Result};
use std::fmt::Write as _;
use std::path::Path;

/// One compared variant of the paper's scenarios.
#[derive(Debug, Clone, Copy)]
pub struct Variant {
    /// Its name in the table and the run directory.
    pub name: &'static str,
    /// The receiver controller's `feedforward` value.
    pub feedforward: &'static str,
    /// Fuel transfer in contact (`crate::paper::with_fuel_transfer`).
    pub fuel_transfer: bool,
}

/// The variants compared; the first is the baseline of the ratios.
pub const VARIANTS: [Variant; 4] = [
    Variant {
        name: "LQR+I",
        feedforward: "none",
        fuel_transfer: false,
    },
    Variant {
        name: "feedforward",
        feedforward: "tanker-motion",
        fuel_transfer: false,
    },
    Variant {
        name: "fuel transfer",
        feedforward: "none",
        fuel_transfer: true,
    },
    Variant {
        name: "both",
        feedforward: "tanker-motion",
        fuel_transfer: true,
    },
];

/// The fuel a run's record shows moved from the tanker to the receiver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuelMoved {
    /// Receiver mass gained by the end, kg (`mass_kg` of `receiver-state`).
    pub taken_kg: f64,
    /// Largest |tanker loss - receiver gain| / gain over the steps (0 where both are 0).
    pub conservation_rel_err: f64,
    /// Time the receiver spent connected, s.
    pub connected_s: f64,
}

impl FuelMoved {
    /// Reads `receiver-state` and `tanker-state` of the record in `record_dir`.
    pub fn read(record_dir: &Path) -> Result<Self> {
        let rs = Columns::read(record_dir, "receiver-state")?;
        let ts = Columns::read(record_dir, "tanker-state")?;
        Self::of(&rs, &ts)
    }

    /// From the two plant topics (row k of each stamped k).
    pub fn of(rs: &Columns, ts: &Columns) -> Result<Self> {
        let (mr, mt) = (rs.col("mass_kg")?, ts.col("mass_kg")?);
        ensure!(
            rs.col("t")? == ts.col("t")? && !mr.is_empty(),
            "receiver-state and tanker-state have other steps"
        );
        let mut err = 0.0_f64;
        for (r, t) in mr.iter().zip(mt) {
            let (gain, loss) = (r - mr[0], mt[0] - t);
            if gain != loss {
                err = err.max((loss - gain).abs() / gain.abs().max(loss.abs()));
            }
        }
        let t = rs.col("t")?;
        let dt = if t.len() > 1 { t[1] - t[0] } else { 0.0 };
        let connected = rs
            .col("boom_connected")?
            .iter()
            .filter(|&&c| c != 0.0)
            .count();
        Ok(Self {
            taken_kg: mr[mr.len() - 1] - mr[0],
            conservation_rel_err: err,
            connected_s: connected as f64 * dt,
        })
    }
}

/// One compared run.
pub struct Row<'a> {
    /// Tanker case.
    pub tanker_case: u8,
    /// Variant name (see [`VARIANTS`]).
    pub variant: &'a str,
    /// The run's measures.
    pub measures: &'a RunMeasures,
    /// The fuel its record shows moved.
    pub fuel: FuelMoved,
    /// The LQR+I run of the same cases (for the ratios).
    pub baseline: &'a RunMeasures,
}

/// The markdown table: turn envelopes (position and attitude), their largest |value| as a
/// fraction of LQR+I's, effector peaks, the longest limit dwell, the fuel taken and the
/// largest relative mass-conservation error.
#[must_use]
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| tanker case | allocation | controller | x - x_ref (m) | y - y_ref (m) | z - z_ref (m) | max abs x, y, z / LQR+I | phi (deg) | theta (deg) | psi (deg) | peak elevon, pitch flap, clamshell, delta_y, delta_z (deg) | longest limit dwell (s) | fuel taken (kg) | mass conservation error |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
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
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.1} | {:.1e} |",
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
            r.fuel.taken_kg,
            r.fuel.conservation_rel_err,
        );
    }
    s
}
