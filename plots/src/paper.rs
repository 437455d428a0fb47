//! The figures of one or several paper-scenario runs, in the spirit of the paper's Figs. 1-10.
//!
//! Every function takes [`RunSeries`]: plain time series read back from a run's record, one
//! per run (a single run, or the allocation cases side by side), so this crate never depends
//! on the models or the bus.

use crate::chart::{stacked, Panel, Series};
use anyhow::Result;
use std::path::{Path, PathBuf};

/// Time histories of one run, SI units except where the name says deg.
#[derive(Debug, Clone, Default)]
pub struct RunSeries {
    /// Legend label of the run (e.g. "allocation 1").
    pub label: String,
    /// Virtual time, s.
    pub t_s: Vec<f64>,
    /// Tanker north and east position in I, m.
    pub tanker_north_m: Vec<f64>,
    /// Tanker east position in I, m.
    pub tanker_east_m: Vec<f64>,
    /// Tanker altitude, m.
    pub tanker_alt_m: Vec<f64>,
    /// Tanker pitch and bank, deg.
    pub tanker_theta_deg: Vec<f64>,
    /// Tanker bank angle, deg.
    pub tanker_phi_deg: Vec<f64>,
    /// Receiver position in B_T (x, y, z), m.
    pub xi_m: [Vec<f64>; 3],
    /// Reference position in B_T, m.
    pub xi_ref_m: [Vec<f64>; 3],
    /// Elevon, pitch flap, clamshell deflections, deg.
    pub effectors_deg: [Vec<f64>; 3],
    /// Thrust-vectoring angles delta_y, delta_z, deg.
    pub tv_deg: [Vec<f64>; 2],
    /// Throttle, 0..1.
    pub throttle: Vec<f64>,
    /// Receiver attitude relative to the tanker (phi, theta, psi), deg.
    pub rel_euler_deg: [Vec<f64>; 3],
    /// Effective wind in B_R (Wx, Wy, Wz), m/s.
    pub wind_mps: [Vec<f64>; 3],
    /// Rotational wind terms (P, Q, R), rad/s.
    pub wind_pqr_radps: [Vec<f64>; 3],
    /// Index range of the tanker turn within the series (for the phase portraits).
    pub turn: std::ops::Range<usize>,
    /// Live changes of the run (time s, label): a labelled vertical line on every
    /// time-series panel.
    pub marks: Vec<(f64, String)>,
}

const W: u32 = 1000;
const H: u32 = 260;

fn lines<'a>(
    runs: &'a [RunSeries],
    pick: impl Fn(&'a RunSeries) -> &'a [f64],
    suffix: &str,
) -> Vec<Series<'a>> {
    runs.iter()
        .map(|r| Series {
            label: format!("{}{suffix}", r.label),
            x: &r.t_s,
            y: pick(r),
            dashed: false,
        })
        .collect()
}

fn panel<'a>(title: &str, y_label: &str, series: Vec<Series<'a>>) -> Panel<'a> {
    Panel {
        title: title.into(),
        x_label: "t (s)".into(),
        y_label: y_label.into(),
        series,
        marks: Vec::new(),
    }
}

/// The marks of every run, for a time-series panel (one run's label prefixes its marks
/// when several runs share the figure).
fn all_marks(runs: &[RunSeries]) -> Vec<(f64, String)> {
    let several = runs.len() > 1;
    runs.iter()
        .flat_map(|r| {
            r.marks.iter().map(move |(t, l)| {
                let label = if several {
                    format!("{}: {l}", r.label)
                } else {
                    l.clone()
                };
                (*t, label)
            })
        })
        .collect()
}

/// A phase portrait: component `b` against component `a` of `values` (per run), with
/// axis labels `names`.
fn phase_panel<'a>(
    runs: &'a [RunSeries],
    values: &'a [[Vec<f64>; 3]],
    names: &[String],
    a: usize,
    b: usize,
) -> Panel<'a> {
    Panel {
        title: format!("{} vs {}", names[b], names[a]),
        x_label: names[a].clone(),
        y_label: names[b].clone(),
        series: runs
            .iter()
            .zip(values.iter())
            .map(|(r, d)| Series {
                label: r.label.clone(),
                x: &d[a],
                y: &d[b],
                dashed: false,
            })
            .collect(),
        marks: Vec::new(),
    }
}

/// Write every figure into `dir`; returns the paths written. Panels over time carry the
/// runs' marks (their live changes); the track and the phase portraits do not.
pub fn write_all(runs: &[RunSeries], dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let marks = all_marks(runs);
    let mut out = Vec::new();
    let mut emit = |name: &str, title: &str, mut panels: Vec<Panel<'_>>| -> Result<()> {
        let p = dir.join(name);
        for panel in &mut panels {
            if panel.x_label == "t (s)" {
                panel.marks.clone_from(&marks);
            }
        }
        stacked(&p, title, &panels, W, H)?;
        out.push(p);
        Ok(())
    };

    let track: Vec<Series<'_>> = runs
        .iter()
        .map(|r| Series {
            label: r.label.clone(),
            x: &r.tanker_east_m,
            y: &r.tanker_north_m,
            dashed: false,
        })
        .collect();
    let turn_t: Vec<Series<'_>> = runs
        .iter()
        .map(|r| Series {
            label: r.label.clone(),
            x: &r.t_s[r.turn.clone()],
            y: &r.tanker_alt_m[r.turn.clone()],
            dashed: false,
        })
        .collect();
    emit(
        "fig01_tanker_track_altitude.png",
        "Fig. 1: tanker track and altitude during the turn",
        vec![
            Panel {
                title: "x-y track".into(),
                x_label: "east (m)".into(),
                y_label: "north (m)".into(),
                series: track,
                marks: Vec::new(),
            },
            panel("altitude during the turn", "h (m)", turn_t),
        ],
    )?;
    emit(
        "fig02_tanker_pitch_bank.png",
        "Fig. 2: tanker pitch and bank",
        vec![
            panel(
                "pitch",
                "theta_T (deg)",
                lines(runs, |r| &r.tanker_theta_deg, ""),
            ),
            panel(
                "bank",
                "phi_T (deg)",
                lines(runs, |r| &r.tanker_phi_deg, ""),
            ),
        ],
    )?;
    let axis = ["x", "y", "z"];
    let fig3: Vec<Panel<'_>> = (0..3)
        .map(|i| {
            let mut s = lines(runs, move |r| &r.xi_m[i], "");
            s.push(Series {
                label: "command".into(),
                x: &runs[0].t_s,
                y: &runs[0].xi_ref_m[i],
                dashed: true,
            });
            panel(
                &format!("{} in B_T", axis[i]),
                &format!("{} (m)", axis[i]),
                s,
            )
        })
        .collect();
    emit(
        "fig03_position.png",
        "Fig. 3: commanded and actual position of the receiver in B_T",
        fig3,
    )?;
    let names = ["elevon", "pitch flap", "clamshell"];
    emit(
        "fig04_effectors.png",
        "Fig. 4: control effector deflections",
        (0..3)
            .map(|i| {
                panel(
                    names[i],
                    "deg",
                    lines(runs, move |r| &r.effectors_deg[i], ""),
                )
            })
            .collect(),
    )?;
    let tv = ["delta_y (to the x-y plane)", "delta_z (to the x-z plane)"];
    emit(
        "fig05_thrust_vectoring.png",
        "Fig. 5: thrust-vectoring angles",
        (0..2)
            .map(|i| panel(tv[i], "deg", lines(runs, move |r| &r.tv_deg[i], "")))
            .collect(),
    )?;
    emit(
        "fig06_throttle.png",
        "Fig. 6: throttle",
        vec![panel(
            "throttle",
            "xi (-)",
            lines(runs, |r| &r.throttle, ""),
        )],
    )?;
    let eul = ["phi (bank)", "theta (pitch)", "psi (yaw)"];
    emit(
        "fig07_relative_orientation.png",
        "Fig. 7: orientation of the receiver relative to the tanker",
        (0..3)
            .map(|i| panel(eul[i], "deg", lines(runs, move |r| &r.rel_euler_deg[i], "")))
            .collect(),
    )?;
    let wn = ["Wx", "Wy", "Wz"];
    let gn = ["P_w (rolling)", "Q_w (pitching)", "R_w (yawing)"];
    let mut fig8: Vec<Panel<'_>> = (0..3)
        .map(|i| panel(wn[i], "m/s", lines(runs, move |r| &r.wind_mps[i], "")))
        .collect();
    fig8.extend((0..3).map(|i| {
        panel(
            gn[i],
            "rad/s",
            lines(runs, move |r| &r.wind_pqr_radps[i], ""),
        )
    }));
    emit(
        "fig08_wind.png",
        "Fig. 8: effective wind and gradients on the receiver",
        fig8,
    )?;

    let dev = |r: &RunSeries, i: usize| -> Vec<f64> {
        r.turn
            .clone()
            .map(|k| r.xi_m[i][k] - r.xi_ref_m[i][k])
            .collect()
    };
    let devs: Vec<[Vec<f64>; 3]> = runs
        .iter()
        .map(|r| [dev(r, 0), dev(r, 1), dev(r, 2)])
        .collect();
    let names: Vec<String> = axis.iter().map(|a| format!("d{a} (m)")).collect();
    let phase = |a: usize, b: usize| phase_panel(runs, &devs, &names, a, b);
    emit(
        "fig09_position_deviation.png",
        "Fig. 9: position deviation during the tanker turn",
        vec![phase(1, 0), phase(1, 2)],
    )?;
    let odev: Vec<[Vec<f64>; 3]> = runs
        .iter()
        .map(|r| std::array::from_fn(|i| r.turn.clone().map(|k| r.rel_euler_deg[i][k]).collect()))
        .collect();
    let onames: Vec<String> = eul.iter().map(|e| format!("{e} (deg)")).collect();
    let ophase = |a: usize, b: usize| phase_panel(runs, &odev, &onames, a, b);
    emit(
        "fig10_orientation_deviation.png",
        "Fig. 10: relative orientation during the tanker turn",
        vec![ophase(0, 1), ophase(0, 2)],
    )?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_all_makes_ten_pngs() {
        let n = 50;
        let t: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let s = |k: f64| -> Vec<f64> { t.iter().map(|x| (x * k).sin()).collect() };
        let run = RunSeries {
            label: "case".into(),
            t_s: t.clone(),
            tanker_north_m: s(0.1),
            tanker_east_m: s(0.2),
            tanker_alt_m: s(0.3),
            tanker_theta_deg: s(0.4),
            tanker_phi_deg: s(0.5),
            xi_m: [s(0.1), s(0.2), s(0.3)],
            xi_ref_m: [s(0.11), s(0.21), s(0.31)],
            effectors_deg: [s(0.1), s(0.2), s(0.3)],
            tv_deg: [s(0.1), s(0.2)],
            throttle: s(0.05),
            rel_euler_deg: [s(0.1), s(0.2), s(0.3)],
            wind_mps: [s(0.1), s(0.2), s(0.3)],
            wind_pqr_radps: [s(0.1), s(0.2), s(0.3)],
            turn: 10..40,
            marks: vec![(20.0, "receiver-control swap: allocation 1 -> 3".into())],
        };
        let dir = std::env::temp_dir().join(format!("refuel-paper-figs-{}", std::process::id()));
        let paths = write_all(
            &[
                run.clone(),
                RunSeries {
                    label: "other".into(),
                    ..run
                },
            ],
            &dir,
        )
        .unwrap();
        assert_eq!(paths.len(), 10);
        for p in &paths {
            assert_eq!(&std::fs::read(p).unwrap()[1..4], b"PNG", "{}", p.display());
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
