//! The tanker's turn figures: the paper's Fig. 1 (x-y track of the three cases and the
//! altitude during the turn) and Fig. 2 (pitch and bank during the turns).
//!
//! Input is plain series ([`TurnSeries`]), already at the plotting edge's units
//! (m, deg, s), so this module does not depend on the tanker crate.

use crate::chart::{stacked, Panel, Series};
use anyhow::{ensure, Result};
use std::path::{Path, PathBuf};

/// One tanker case's run, at plotting units.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TurnSeries {
    /// Legend label, e.g. "case 1: 1.7 deg/s, 1/((10s+1)^3 (s+1))".
    pub label: String,
    /// Time, s.
    pub t_s: Vec<f64>,
    /// North, m.
    pub north_m: Vec<f64>,
    /// East, m.
    pub east_m: Vec<f64>,
    /// Altitude, m.
    pub altitude_m: Vec<f64>,
    /// Pitch, deg.
    pub theta_deg: Vec<f64>,
    /// Bank, deg.
    pub phi_deg: Vec<f64>,
    /// Start of the turn window shown in the altitude panel (e.g. the step-on time), s.
    pub turn_start_s: f64,
    /// End of that window, s.
    pub turn_end_s: f64,
}

impl TurnSeries {
    fn check(&self) -> Result<()> {
        let n = self.t_s.len();
        for (name, v) in [
            ("north_m", &self.north_m),
            ("east_m", &self.east_m),
            ("altitude_m", &self.altitude_m),
            ("theta_deg", &self.theta_deg),
            ("phi_deg", &self.phi_deg),
        ] {
            ensure!(
                v.len() == n,
                "turn series '{}': {name} has {} samples but t_s has {n}",
                self.label,
                v.len()
            );
        }
        ensure!(
            n > 1,
            "turn series '{}' has fewer than two samples",
            self.label
        );
        Ok(())
    }

    /// Index range of the samples inside [turn_start_s, turn_end_s].
    fn turn_window(&self) -> std::ops::Range<usize> {
        let a = self.t_s.partition_point(|&t| t < self.turn_start_s);
        let b = self.t_s.partition_point(|&t| t <= self.turn_end_s);
        a..b.max(a)
    }
}

/// Write `fig01_tanker_track_altitude.png` and `fig02_tanker_pitch_bank.png` into
/// `out_dir`; returns their paths.
pub fn turn_figures(cases: &[TurnSeries], out_dir: &Path) -> Result<Vec<PathBuf>> {
    ensure!(!cases.is_empty(), "no tanker turn series to plot");
    for c in cases {
        c.check()?;
    }
    std::fs::create_dir_all(out_dir)?;
    let track = Panel {
        title: "x-y track (north vs east)".into(),
        x_label: "east (m)".into(),
        y_label: "north (m)".into(),
        series: cases
            .iter()
            .map(|c| Series {
                label: c.label.clone(),
                x: &c.east_m,
                y: &c.north_m,
                dashed: false,
            })
            .collect(),
        marks: Vec::new(),
    };
    let altitude = Panel {
        title: "altitude during the turn".into(),
        x_label: "t (s)".into(),
        y_label: "h (m)".into(),
        series: cases
            .iter()
            .map(|c| {
                let w = c.turn_window();
                Series {
                    label: c.label.clone(),
                    x: &c.t_s[w.clone()],
                    y: &c.altitude_m[w],
                    dashed: false,
                }
            })
            .collect(),
        marks: Vec::new(),
    };
    let time_panel = |title: &str, y_label: &str, pick: fn(&TurnSeries) -> &[f64]| Panel {
        title: title.into(),
        x_label: "t (s)".into(),
        y_label: y_label.into(),
        series: cases
            .iter()
            .map(|c| Series {
                label: c.label.clone(),
                x: &c.t_s,
                y: pick(c),
                dashed: false,
            })
            .collect(),
        marks: Vec::new(),
    };
    let fig1 = out_dir.join("fig01_tanker_track_altitude.png");
    stacked(
        &fig1,
        "Fig. 1: tanker track and altitude during the turn",
        &[track, altitude],
        900,
        420,
    )?;
    let fig2 = out_dir.join("fig02_tanker_pitch_bank.png");
    stacked(
        &fig2,
        "Fig. 2: tanker pitch and bank during the turns",
        &[
            time_panel("pitch", "theta (deg)", |c| &c.theta_deg),
            time_panel("bank", "phi (deg)", |c| &c.phi_deg),
        ],
        900,
        360,
    )?;
    Ok(vec![fig1, fig2])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(n: usize) -> TurnSeries {
        let t: Vec<f64> = (0..n).map(|i| i as f64).collect();
        TurnSeries {
            label: "c".into(),
            north_m: t.iter().map(|x| 200.0 * x).collect(),
            east_m: t.iter().map(|x| x * x).collect(),
            altitude_m: vec![7010.0; n],
            theta_deg: vec![3.0; n],
            phi_deg: t.iter().map(|x| x.sin()).collect(),
            t_s: t,
            turn_start_s: 2.0,
            turn_end_s: 5.0,
        }
    }

    #[test]
    fn writes_both_figures_as_png() {
        let dir = std::env::temp_dir().join(format!("refuel-tanker-plots-{}", std::process::id()));
        let paths = turn_figures(&[series(10), series(12)], &dir).unwrap();
        assert_eq!(paths.len(), 2);
        for p in &paths {
            assert_eq!(&std::fs::read(p).unwrap()[1..4], b"PNG");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn turn_window_selects_the_turn_and_mismatched_lengths_are_errors() {
        assert_eq!(series(10).turn_window(), 2..6);
        let mut bad = series(10);
        bad.phi_deg.pop();
        let err = turn_figures(&[bad], Path::new("/nonexistent")).unwrap_err();
        assert_eq!(
            err.to_string(),
            "turn series 'c': phi_deg has 9 samples but t_s has 10"
        );
    }
}
