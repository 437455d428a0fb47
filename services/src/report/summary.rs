//! `summary.md`: the run's measures beside the paper's reference values.

use super::changes::RoleChange;
use super::measures::{
    RunMeasures, Span, TurnMeasures, CONTACT_KEPT_RADIUS_M, CONTACT_RADIUS_M, EFFECTORS,
    ROLLED_OUT_BANK_DEG, STEADY_BANK_WINDOW_S,
};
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

/// `min .. max` with signs, two decimals.
#[must_use]
pub fn span(s: &Span) -> String {
    format!("{:+.2} .. {:+.2}", s.min, s.max)
}

fn turn_rows(s: &mut String, tanker_case: u8, turns: &[TurnMeasures]) {
    let _ = writeln!(
        s,
        "| turn | window (s) | rolled out (s) | x - x_ref (m) | y - y_ref (m) | z - z_ref (m) | phi (deg) | theta (deg) | psi (deg) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for (i, tm) in turns.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} ({:+.1} deg/s) | {:.1} .. {:.1} | {} | {} | {} | {} | {} | {} | {} |",
            i + 1,
            tm.rate_dps,
            tm.window_s.0,
            tm.window_s.1,
            tm.rolled_out_s
                .map_or("not before the window ends".into(), |t| format!("{t:.1}")),
            span(&tm.dev_m[0]),
            span(&tm.dev_m[1]),
            span(&tm.dev_m[2]),
            span(&tm.att_dev_deg[0]),
            span(&tm.att_dev_deg[1]),
            span(&tm.att_dev_deg[2]),
        );
    }
    if let Some(p) = paper_envelope(tanker_case) {
        let _ = writeln!(
            s,
            "| paper (tanker case {tanker_case}) | | | {:+.1} .. {:+.1} | {:+.1} .. {:+.1} | not given | | | |",
            p[0], p[1], p[2], p[3]
        );
    }
}

/// The markdown summary of one run; `changes`: its live swaps, shadows, promotions and
/// restarts (a table of them, and the configuration live over each measure's window).
#[must_use]
pub fn one_run(title: &str, tanker_case: u8, m: &RunMeasures, changes: &[RoleChange]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# {title}\n");
    let _ = writeln!(
        s,
        "Tanker case {tanker_case}, {}, dt = {} s, {:.0} s.\n",
        m.config.describe(),
        m.dt_s,
        m.t_end_s
    );
    s.push_str(&super::changes::section(changes));
    let _ = writeln!(s, "## Approach\n");
    match m.t_contact_s {
        Some(t) => {
            let _ = writeln!(
                s,
                "- Contact (within {CONTACT_RADIUS_M} m of the contact point) reached at {t:.1} s."
            );
        }
        None => {
            let _ = writeln!(s, "- Contact NOT reached.");
        }
    }
    let _ = writeln!(
        s,
        "- Largest tracking error before the turn: {:.2} m; largest z - z_ref {:+.2} m at {:.1} s.",
        m.approach_max_err_m, m.approach_z_extreme.1, m.approach_z_extreme.0
    );
    for (name, ms) in ["lateral", "forward"].iter().zip(&m.move_starts) {
        let _ = writeln!(
            s,
            "- z - z_ref in the {:.1} s after the {name} move starts ({:.0} s): {} m (paper Fig. 3: a spike as each move starts).",
            ms.window_s,
            ms.t_s,
            span(&ms.z_dev_m)
        );
    }
    let (b, a) = m.throttle_before_after;
    let _ = writeln!(s, "- Throttle {b:.3} before the lateral move, {a:.3} at contact: {} (paper Fig. 6: rises in the downwash).", if a > b { "rises" } else { "does NOT rise" });
    let (wmin, wmax) = m.wz_extremes_mps;
    let (tmin, tmax) = m.wz_extremes_t_s;
    let _ = writeln!(s, "- Wake W_z: strongest upwash {wmin:+.2} m/s at {tmin:.1} s, then downwash up to {wmax:+.2} m/s at {tmax:.1} s (paper Fig. 8: upwash, then downwash as the receiver crosses in).");
    let (tp, pw, yb) = m.pw_peak;
    let _ = writeln!(
        s,
        "- Rolling gradient: largest |P_w| {pw:+.3} rad/s at {tp:.1} s, |y| = {yb:.2} b (paper: near 0.45 b)."
    );
    let (wz, pw_c, qw) = m.contact_wind;
    let _ = writeln!(s, "- At contact: W_z {wz:+.2} m/s, P_w {pw_c:+.4} rad/s, Q_w {qw:+.4} rad/s (MODEL-DATA.md expects about +5 m/s and -0.05 rad/s).\n");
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
    if m.config.changed() {
        let _ = writeln!(
            s,
            "\nOver the run: {} (the largest deflections and dwells above span every configuration).",
            m.config.within(0..usize::MAX).join(", ")
        );
    }
    let _ = writeln!(s, "\nLargest thrust-vectoring command {:.3} deg; spread of the pitch-flap and clamshell commands {:.3} / {:.3} deg.\n", m.max_tv_cmd_deg, m.held_cmd_spread_deg[0], m.held_cmd_spread_deg[1]);
    let _ = writeln!(s, "## Stationkeeping during the tanker's turns\n");
    if m.turns.is_empty() {
        let _ = writeln!(s, "The run ends before the tanker turns.");
        return s;
    }
    let _ = writeln!(s, "Each window runs from the turn step's switch-on until the tanker has rolled out (|bank| < {ROLLED_OUT_BANK_DEG} deg) after it switches off, or until the fly-away starts. Attitude: the relative Euler angles' change from their value at the step-on.\n");
    turn_rows(&mut s, tanker_case, &m.turns);
    let _ = writeln!(s);
    if m.config.changed() {
        for (i, tm) in m.turns.iter().enumerate() {
            let _ = writeln!(
                s,
                "- Turn {}: the receiver controller live over the window: {}.",
                i + 1,
                m.config.within(tm.steps.clone()).join(", then ")
            );
        }
    }
    for (i, tm) in m.turns.iter().enumerate() {
        let _ = writeln!(
            s,
            "- Turn {}: tanker bank {} deg over the last {STEADY_BANK_WINDOW_S} s of the step (coordinated turn atan(V psi_dot / g) = {:+.2} deg), largest {:.1} deg; altitude {} m.",
            i + 1,
            span(&tm.steady_bank_deg),
            tm.coordinated_bank_deg,
            tm.max_bank_deg,
            span(&tm.tanker_alt_dev_m)
        );
    }
    if let Some(c) = &m.contact {
        let _ = writeln!(
            s,
            "- Contact {} from {:.1} s to {:.1} s: largest distance to the contact point {:.2} m (kept: within {CONTACT_KEPT_RADIUS_M} m); x {} m, y {} m, z {} m.",
            if c.kept() { "kept" } else { "NOT kept" },
            c.window_s.0,
            c.window_s.1,
            c.max_dist_m,
            span(&c.dev_m[0]),
            span(&c.dev_m[1]),
            span(&c.dev_m[2])
        );
    }
    if let Some(f) = m.flyaway_s {
        let _ = writeln!(s, "- Fly-away from {f:.1} s.");
    }
    s
}

/// The header of [`comparison`]'s table.
pub const COMPARISON_HEADER: &str = "| tanker case | allocation | x dev (m) | y dev (m) | z dev (m) | paper x / y (m) | phi dev (deg) | theta dev (deg) | psi dev (deg) | max TV cmd (deg) | longest limit dwell (s) |\n|---|---|---|---|---|---|---|---|---|---|---|";

/// One table row per run and turn (`rows`: tanker case, measures); deviations in the
/// turn windows (see `summary.md`).
#[must_use]
pub fn comparison(rows: &[(u8, &RunMeasures)]) -> String {
    let mut s = String::from(COMPARISON_HEADER);
    s.push('\n');
    for (tc, m) in rows {
        let paper = paper_envelope(*tc).map_or("-".to_string(), |p| {
            format!("{:+.1}..{:+.1} / {:+.1}..{:+.1}", p[0], p[1], p[2], p[3])
        });
        let many = m.turns.len() > 1;
        for (i, tm) in m.turns.iter().enumerate() {
            let turn = if many {
                format!(" (turn {})", i + 1)
            } else {
                String::new()
            };
            let _ = writeln!(
                s,
                "| {tc}{turn} | {} | {} | {} | {} | {paper} | {} | {} | {} | {:.2} | {:.2} |",
                m.allocation,
                span(&tm.dev_m[0]),
                span(&tm.dev_m[1]),
                span(&tm.dev_m[2]),
                span(&tm.att_dev_deg[0]),
                span(&tm.att_dev_deg[1]),
                span(&tm.att_dev_deg[2]),
                m.max_tv_cmd_deg,
                m.longest_dwell_s(),
            );
        }
    }
    s
}

/// Appends the `## Figures` list (the files in `figures/`, each with what it shows) to the
/// summary at `path`.
pub fn append_figures(
    path: &std::path::Path,
    figures: &[std::path::PathBuf],
) -> anyhow::Result<()> {
    use anyhow::Context as _;
    let mut s = String::from("\n## Figures\n\n");
    for f in figures {
        let name = f
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let what = if name == super::geometry::FILE {
            ": the formation in 3-D through the turn (the tanker's track with the formation magnified; the receiver relative to the tanker, both aircraft to scale); the record's scene channels show the same live in Foxglove and Rerun (README)"
        } else {
            ""
        };
        let _ = writeln!(s, "- [`figures/{name}`](figures/{name}){what}");
    }
    let mut text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    text.push_str(&s);
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}
