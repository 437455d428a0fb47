//! The paper's Figs. 1-10 of one or several runs, from their records.

use super::columns::{Columns, PaperRecord};
use super::measures::RunMeasures;
use anyhow::Result;
use refuel_plots::paper::{write_all, RunSeries};
use std::path::{Path, PathBuf};

/// One run to draw: its record, legend label, measures, and the vertical marks of its live
/// changes (time s, label).
#[derive(Debug, Clone)]
pub struct FigureRun {
    /// The record directory.
    pub record: PathBuf,
    /// Legend label.
    pub label: String,
    /// The run's measures.
    pub measures: RunMeasures,
    /// Live changes to mark on the time-series figures.
    pub marks: Vec<(f64, String)>,
}

/// The plotted series of one run.
pub fn series(record_dir: &Path, label: &str, m: &RunMeasures) -> Result<RunSeries> {
    let PaperRecord {
        rs,
        rc,
        rf,
        ts,
        wk,
        n,
    } = PaperRecord::read(record_dir)?;
    let id = |v: f64| v;
    let deg = f64::to_degrees;
    let arr3 = |c: &Columns, name: &str, f: fn(f64) -> f64| -> Result<[Vec<f64>; 3]> {
        Ok([
            c.map(&format!("{name}_0"), n, f)?,
            c.map(&format!("{name}_1"), n, f)?,
            c.map(&format!("{name}_2"), n, f)?,
        ])
    };
    Ok(RunSeries {
        label: label.to_string(),
        t_s: rf.map("t", n, id)?,
        tanker_north_m: ts.map("pos_i_m_0", n, id)?,
        tanker_east_m: ts.map("pos_i_m_1", n, id)?,
        tanker_alt_m: ts.map("pos_i_m_2", n, |d| -d)?,
        tanker_theta_deg: ts.map("euler_bt_i_rad_1", n, deg)?,
        tanker_phi_deg: ts.map("euler_bt_i_rad_0", n, deg)?,
        xi_m: arr3(&rs, "xi_bt_m", id)?,
        xi_ref_m: arr3(&rf, "xi_ref_bt_m", id)?,
        effectors_deg: arr3(&rs, "deflection_rad", deg)?,
        tv_deg: [
            rs.map("deflection_rad_3", n, deg)?,
            rs.map("deflection_rad_4", n, deg)?,
        ],
        throttle: rc.map("throttle_cmd", n, id)?,
        rel_euler_deg: arr3(&rs, "euler_br_bt_rad", deg)?,
        wind_mps: arr3(&wk, "w_br_mps", id)?,
        wind_pqr_radps: arr3(&wk, "pqr_w_radps", id)?,
        turn: m.turns_steps().unwrap_or(0..n),
        marks: Vec::new(),
    })
}

/// Writes the figures of `runs` into `dir`.
pub fn write(runs: &[FigureRun], dir: &Path) -> Result<Vec<PathBuf>> {
    let series: Vec<RunSeries> = runs
        .iter()
        .map(|r| {
            let mut s = series(&r.record, &r.label, &r.measures)?;
            s.marks.clone_from(&r.marks);
            Ok(s)
        })
        .collect::<Result<_>>()?;
    write_all(&series, dir)
}
