//! `summary.md`: the run's measures beside the paper's reference values.

use super::measures::{RunMeasures, EFFECTORS};
use std::fmt::Write as _;

/// The paper's stationkeeping envelopes during the turn (Sec. VI, Figs. 9-10): per tanker
/// case, (x min, x max, y min, y max) in m; `None` where the paper gives no figure.
#[must_use]
pub fn paper_envelope(tanker_case: u8) -> Option<[f64; 4]> {
    match tanker_case {
        1 => Some([-0.6, 0.5, -0.6, 0.8]),
        2 => Some([-0.8, 0.9, -0.9, 1.3]),
        _ => None,
    }
}

fn span(s: &super::measures::Span) -> String {
    format!("{:+.2} .. {:+.2}", s.min, s.max)
}

/// The markdown summary of one run.
#[must_use]
pub fn one_run(title: &str, tanker_case: u8, m: &RunMeasures) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# {title}\n");
    let _ = writeln!(
        s,
        "Tanker case {tanker_case}, allocation case {}, dt = {} s.\n",
        m.allocation, m.dt_s
    );
    let _ = writeln!(s, "## Approach\n");
    match m.t_contact_s {
        Some(t) => {
            let _ = writeln!(
                s,
                "- Contact (within 0.5 m of the contact point) reached at {t:.1} s."
            );
        }
        None => {
            let _ = writeln!(s, "- Contact NOT reached.");
        }
    }
    let _ = writeln!(
        s,
        "- Largest tracking error before the turn: {:.2} m.",
        m.approach_max_err_m
    );
    let (b, a) = m.throttle_before_after;
    let _ = writeln!(s, "- Throttle {b:.3} before the lateral move, {a:.3} at contact: {} (paper Fig. 6: rises in the downwash).", if a > b { "rises" } else { "does NOT rise" });
    let (wmin, wmax) = m.wz_extremes_mps;
    let (tmin, tmax) = m.wz_extremes_t_s;
    let _ = writeln!(s, "- Wake W_z: strongest upwash {wmin:+.2} m/s at {tmin:.1} s, then downwash up to {wmax:+.2} m/s at {tmax:.1} s (paper Fig. 8: upwash, then downwash as the receiver crosses in).");
    let (wz, qw) = m.contact_wz_qw;
    let _ = writeln!(s, "- At contact: W_z {wz:+.2} m/s, Q_w {qw:+.4} rad/s (MODEL-DATA.md expects about +5 m/s and -0.05 rad/s).\n");
    let _ = writeln!(s, "## Effectors\n");
    let _ = writeln!(
        s,
        "| effector | max abs deflection (deg) | longest time on a position or rate limit (s) |"
    );
    let _ = writeln!(s, "|---|---|---|");
    for ((name, defl), dwell) in EFFECTORS
        .iter()
        .zip(m.max_deflection_deg)
        .zip(m.limit_dwell_s)
    {
        let _ = writeln!(s, "| {name} | {defl:.2} | {dwell:.2} |");
    }
    let _ = writeln!(s, "\nLargest thrust-vectoring command {:.3} deg; spread of the pitch-flap and clamshell commands {:.3} / {:.3} deg.\n", m.max_tv_cmd_deg, m.held_cmd_spread_deg[0], m.held_cmd_spread_deg[1]);
    let _ = writeln!(s, "## Stationkeeping during the tanker turn\n");
    match m.turn_s {
        Some((t0, t1)) => {
            let _ = writeln!(s, "Window {t0:.1} .. {t1:.1} s (turn step on, until {} s after it switches off or the fly-away starts).\n", super::measures::TURN_TAIL_S);
            let _ = writeln!(s, "| | x - x_ref (m) | y - y_ref (m) | z - z_ref (m) |");
            let _ = writeln!(s, "|---|---|---|---|");
            let _ = writeln!(
                s,
                "| refuel | {} | {} | {} |",
                span(&m.turn_dev_m[0]),
                span(&m.turn_dev_m[1]),
                span(&m.turn_dev_m[2])
            );
            if let Some(p) = paper_envelope(tanker_case) {
                let _ = writeln!(s, "| paper (tanker case {tanker_case}) | {:+.1} .. {:+.1} | {:+.1} .. {:+.1} | not given |", p[0], p[1], p[2], p[3]);
            }
            let _ = writeln!(
                s,
                "\nRelative attitude change during the turn (deg): phi {}, theta {}, psi {}.",
                span(&m.turn_att_dev_deg[0]),
                span(&m.turn_att_dev_deg[1]),
                span(&m.turn_att_dev_deg[2])
            );
            let _ = writeln!(
                s,
                "Tanker: largest bank {:.1} deg, altitude excursion {} m during the turn.",
                m.tanker_max_bank_deg,
                span(&m.tanker_alt_dev_m)
            );
        }
        None => {
            let _ = writeln!(s, "The run ends before the tanker turns.");
        }
    }
    s
}

/// One row per run of the comparison table of `refuel run --all`.
#[must_use]
pub fn comparison(rows: &[(u8, &RunMeasures)]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "| tanker case | allocation | contact at (s) | x dev (m) | y dev (m) | z dev (m) | paper x / y (m) | max TV cmd (deg) | longest limit dwell (s) | throttle before -> contact |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    for (tc, m) in rows {
        let paper = paper_envelope(*tc).map_or("-".to_string(), |p| {
            format!("{:+.1}..{:+.1} / {:+.1}..{:+.1}", p[0], p[1], p[2], p[3])
        });
        let _ = writeln!(
            s,
            "| {tc} | {} | {} | {} | {} | {} | {paper} | {:.2} | {:.2} | {:.3} -> {:.3} |",
            m.allocation,
            m.t_contact_s
                .map_or("not reached".into(), |t| format!("{t:.1}")),
            span(&m.turn_dev_m[0]),
            span(&m.turn_dev_m[1]),
            span(&m.turn_dev_m[2]),
            m.max_tv_cmd_deg,
            m.limit_dwell_s.iter().fold(0.0f64, |a, &b| a.max(b)),
            m.throttle_before_after.0,
            m.throttle_before_after.1,
        );
    }
    s
}
