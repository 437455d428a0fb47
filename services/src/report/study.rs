//! The study behind the README's results (`refuel run --study --out DIR`,
//! `scripts/paper-table.sh`): the runs it makes, and the markdown it writes from their
//! records. Every number in the README's generated blocks comes from here.
//!
//! Runs (each a scenario written into its own run directory, so each can be rerun with
//! `refuel run --scenario DIR/<run>/scenario.toml`):
//! - `paper-t<T>-a<A>`: the paper's nine cases as shipped;
//! - `attr-<config>-a<A>`: tanker case 2 with each controller's law chosen (the attribution
//!   of the old case-2 error), from the configuration before issue 17 (`before`: both laws
//!   on the clamped grid, min-jerk moves, thrust vectoring weighted at 3 deg in case 1, the
//!   span line through the c.g.) changing only the scheduling (`tanker`, `receiver`,
//!   `both`); and `attr-command-a<A>`: this build with the receiver scheduled on the
//!   tanker's commanded yaw rate;
//! - `racetrack-right`, `racetrack-left`, and both flown at tanker case 2's rate (`-t2`);
//! - `shape-min-jerk`, `lines-through-cg`: tanker case 1, allocation 1 with the previous
//!   reference shape, or the previous averaging lines.

use super::measures::{RunMeasures, CONTACT_RADIUS_M, ROLLED_OUT_BANK_DEG};
use super::mirror::MirrorDifference;
use super::summary::{comparison, paper_envelope, span};
use crate::paper::RunReport;
use anyhow::{anyhow, ensure, Context, Result};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// One run of the study.
pub struct StudyRun {
    /// Run directory name (and `[run] name`).
    pub name: String,
    /// Scenario text.
    pub scenario: String,
    /// Files written beside the scenario (name, text), e.g. a receiver data file.
    pub files: Vec<(String, String)>,
}

/// The receiver data file with the thrust-vectoring weights before issue 17 (3 deg in
/// case 1, against one third of the travel, 10 deg, now).
pub const ICE_BEFORE_ISSUE_17: &str = "ice-before-issue-17.toml";

fn ice_before_issue_17() -> Result<String> {
    let now = "case1_input_scale = [10.0, 10.0, 20.0, 10.0, 10.0, 0.1]";
    let text = refuel_receiver::params::ICE_TOML;
    ensure!(
        text.contains(now),
        "data/aircraft/ice.toml no longer holds `{now}`: update the study"
    );
    Ok(text.replacen(
        now,
        "case1_input_scale = [10.0, 10.0, 20.0, 3.0, 3.0, 0.1]",
        1,
    ))
}

/// Sets the value at the dotted `path` of a scenario table (creating tables on the way).
fn set(table: &mut toml::Table, path: &[&str], value: toml::Value) -> Result<()> {
    let (last, head) = path.split_last().ok_or_else(|| anyhow!("empty key path"))?;
    let mut t = table;
    for k in head {
        t = t
            .entry((*k).to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| anyhow!("`{k}` of {path:?} is not a table"))?;
    }
    t.insert((*last).to_string(), value);
    Ok(())
}

fn string(s: &str) -> toml::Value {
    toml::Value::String(s.to_string())
}

/// A variant of `base`: renamed, with `edits` (dotted path, value) applied.
fn variant(base: &str, name: &str, edits: &[(&[&str], toml::Value)]) -> Result<String> {
    let mut t: toml::Table = toml::from_str(base)?;
    set(&mut t, &["run", "name"], string(name))?;
    for (path, v) in edits {
        set(&mut t, path, v.clone())?;
    }
    Ok(format!(
        "# refuel study run `{name}` (written by `refuel run --study`).\n\n{}",
        toml::to_string(&t)?
    ))
}

const TANKER_SCHEDULE: &[&str] = &["roles", "tanker-control", "params", "schedule"];
const RECEIVER_SCHEDULE: &[&str] = &["roles", "receiver-control", "params", "schedule"];
const RECEIVER_AIRCRAFT: &[&str] = &["roles", "receiver-control", "params", "aircraft"];
const RECEIVER_SIGNAL: &[&str] = &["roles", "receiver-control", "params", "schedule_signal"];
const SHAPE: &[&str] = &["roles", "reference", "params", "receiver", "shape"];
const LINES: &[&str] = &["roles", "vortex", "params", "averaging_lines"];
const TANKER_CASE: &[&str] = &["roles", "reference", "params", "tanker_case"];

/// The racetrack runs, (right, left): each left run mirrors its right one; `-t2` flies
/// tanker case 2's turns.
pub const RACETRACK_RUNS: [(&str, &str); 2] = [
    ("racetrack-right", "racetrack-left"),
    ("racetrack-right-t2", "racetrack-left-t2"),
];

/// The attribution configurations: (name, tanker law, receiver law); all but `command`
/// on the settings before issue 17 otherwise.
pub const ATTRIBUTION: [(&str, &str); 6] = [
    ("before", "before issue 17: both laws on the clamped 2 x 2 grid"),
    ("tanker", "tanker scheduled over the envelope, receiver as before"),
    ("receiver", "receiver scheduled over the envelope, tanker as before"),
    ("both", "both scheduled over the envelope"),
    ("now", "this build (both over the envelope, filtered-step moves, thrust vectoring one third of its travel, swept span line)"),
    ("command", "this build, the receiver scheduled on the tanker's commanded yaw rate"),
];

/// Every run of the study, in order.
pub fn runs() -> Result<Vec<StudyRun>> {
    let mut out = Vec::new();
    for t in 1..=3u8 {
        for a in 1..=3u8 {
            let name = crate::paper::scenario_name(t, a);
            out.push(StudyRun {
                scenario: crate::paper::scenario_text(t, a)?.to_string(),
                name,
                files: Vec::new(),
            });
        }
    }
    let grid = || string("paper-grid");
    let env = || string("envelope");
    for a in 1..=3u8 {
        let base = crate::paper::scenario_text(2, a)?;
        let before: Vec<(&[&str], toml::Value)> = vec![
            (RECEIVER_AIRCRAFT, string(ICE_BEFORE_ISSUE_17)),
            (SHAPE, string("min-jerk")),
            (LINES, string("through-cg")),
        ];
        for (config, tanker, receiver) in [
            ("before", grid(), grid()),
            ("tanker", env(), grid()),
            ("receiver", grid(), env()),
            ("both", env(), env()),
        ] {
            let name = format!("attr-{config}-a{a}");
            let mut edits = before.clone();
            edits.push((TANKER_SCHEDULE, tanker));
            edits.push((RECEIVER_SCHEDULE, receiver));
            out.push(StudyRun {
                scenario: variant(base, &name, &edits)?,
                name,
                files: vec![(ICE_BEFORE_ISSUE_17.to_string(), ice_before_issue_17()?)],
            });
        }
        let name = format!("attr-command-a{a}");
        out.push(StudyRun {
            scenario: variant(base, &name, &[(RECEIVER_SIGNAL, string("tanker-command"))])?,
            name,
            files: Vec::new(),
        });
    }
    for (name, text) in crate::paper::RACETRACKS {
        out.push(StudyRun {
            name: name.to_string(),
            scenario: text.to_string(),
            files: Vec::new(),
        });
    }
    for (name, text) in crate::paper::RACETRACKS {
        let name = format!("{name}-t2");
        out.push(StudyRun {
            scenario: variant(text, &name, &[(TANKER_CASE, toml::Value::Integer(2))])?,
            name,
            files: Vec::new(),
        });
    }
    let t1a1 = crate::paper::scenario_text(1, 1)?;
    out.push(StudyRun {
        name: "shape-min-jerk".into(),
        scenario: variant(t1a1, "shape-min-jerk", &[(SHAPE, string("min-jerk"))])?,
        files: Vec::new(),
    });
    out.push(StudyRun {
        name: "lines-through-cg".into(),
        scenario: variant(t1a1, "lines-through-cg", &[(LINES, string("through-cg"))])?,
        files: Vec::new(),
    });
    Ok(out)
}

/// What the study found: its runs' reports, the racetracks' mirror comparison, the
/// tanker flown alone, and the wake at and around contact.
pub struct Study {
    /// Run name -> report.
    pub runs: BTreeMap<String, RunReport>,
    /// Each left racetrack against the mirror image of its right one ([`RACETRACK_RUNS`]).
    pub mirror: Vec<MirrorDifference>,
    /// The three tanker cases flown alone (`refuel design tanker --figures`).
    pub tanker_turns: Vec<TankerTurnNumbers>,
    /// The wake at contact and along the lateral sweep (`refuel wake`).
    pub wake: WakeNumbers,
}

impl Study {
    fn m(&self, name: &str) -> Result<&RunMeasures> {
        self.runs
            .get(name)
            .map(|r| &r.measures)
            .with_context(|| format!("the study has no run `{name}`"))
    }

    fn paper(&self, t: u8, a: u8) -> Result<&RunMeasures> {
        self.m(&crate::paper::scenario_name(t, a))
    }
}

/// One tanker case flown alone: what `refuel design tanker --figures` reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TankerTurnNumbers {
    /// Tanker case number.
    pub case: u8,
    /// Heading change over the run, deg.
    pub heading_change_deg: f64,
    /// Altitude change from the command (min, max), m.
    pub altitude_m: (f64, f64),
    /// Largest |bank|, deg.
    pub max_bank_deg: f64,
}

/// The wake at one point for a receiver there at zero relative attitude: induced
/// velocity in B_T (m/s), effective W in B_R (m/s), (P_w, Q_w, R_w) (rad/s).
pub type WakeAt = ([f64; 3], [f64; 3], [f64; 3]);

/// The wake numbers of `models/wake/README.md`, for the swept span line of the ICE.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WakeNumbers {
    /// Induced w at contact, m/s.
    pub contact_w_mps: f64,
    /// Effective W at contact, m/s.
    pub contact_wind_mps: [f64; 3],
    /// Q_w at contact, rad/s.
    pub contact_qw_radps: f64,
    /// |y| / b where the point downwash changes sign along the sweep.
    pub point_sign_change_b: f64,
    /// Peak point upwash (m/s) and where (|y| / b).
    pub point_upwash: (f64, f64),
    /// |y| / b where the averaged W_z changes sign.
    pub mean_sign_change_b: f64,
    /// Peak averaged upwash (m/s) and where.
    pub mean_upwash: (f64, f64),
    /// Peak sidewash W_y (m/s) and where.
    pub sidewash: (f64, f64),
    /// Peak |P_w| (rad/s, signed) and where.
    pub pw: (f64, f64),
}

impl WakeNumbers {
    /// Evaluates the wake (`at(point_bt_m)`, tanker span `b_m`) at contact and along
    /// y = 0 .. 1.2 b at the contact distance and height, every 0.001 b.
    pub fn new(b_m: f64, at: impl Fn([f64; 3]) -> WakeAt) -> Self {
        let c = [-25.33, 0.0, 6.46];
        let (induced, w, pqr) = at(c);
        let ys: Vec<f64> = (0..=1200).map(|i| f64::from(i) * 1e-3 * b_m).collect();
        let rows: Vec<WakeAt> = ys.iter().map(|&y| at([c[0], y, c[2]])).collect();
        let sign_change = |f: &dyn Fn(usize) -> f64| {
            (1..rows.len())
                .find(|&i| f(i - 1) > 0.0 && f(i) <= 0.0)
                .map_or(f64::NAN, |i| ys[i] / b_m)
        };
        // Most negative (upwash) when `min`, else the largest magnitude.
        let extreme = |f: &dyn Fn(usize) -> f64, min: bool| {
            let key = |i: usize| if min { -f(i) } else { f(i).abs() };
            let i = (0..rows.len())
                .max_by(|&i, &j| key(i).total_cmp(&key(j)))
                .unwrap_or(0);
            (f(i), ys[i] / b_m)
        };
        Self {
            contact_w_mps: induced[2],
            contact_wind_mps: w,
            contact_qw_radps: pqr[1],
            point_sign_change_b: sign_change(&|i| rows[i].0[2]),
            point_upwash: extreme(&|i| rows[i].0[2], true),
            mean_sign_change_b: sign_change(&|i| rows[i].1[2]),
            mean_upwash: extreme(&|i| rows[i].1[2], true),
            sidewash: extreme(&|i| rows[i].1[1], false),
            pw: extreme(&|i| rows[i].2[0], false),
        }
    }
}

fn f1(x: f64) -> String {
    format!("{x:.1}")
}

fn f2(x: f64) -> String {
    format!("{x:.2}")
}

fn list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [a] => a.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// The blocks of the README (name -> markdown) and of `models/wake/README.md`.
pub fn blocks(s: &Study) -> Result<BTreeMap<&'static str, String>> {
    let mut b = BTreeMap::new();
    b.insert("timeline", timeline(s)?);
    b.insert("results", results(s)?);
    b.insert("tanker-turns", tanker_turns(s));
    b.insert("wake", wake(&s.wake));
    Ok(b)
}

fn turn1(m: &RunMeasures) -> Result<&super::measures::TurnMeasures> {
    m.turns.first().context("a paper run without a turn")
}

fn timeline(s: &Study) -> Result<String> {
    let m1 = s.paper(1, 1)?;
    let (t1, t2, t3) = (turn1(m1)?, turn1(s.paper(2, 1)?)?, turn1(s.paper(3, 1)?)?);
    let rolled = |t: &super::measures::TurnMeasures| {
        t.rolled_out_s.map_or("not before the fly-away".into(), f1)
    };
    Ok(format!(
        "The run lasts {} s (it does not stop at the end of the U-turn): the turn command steps on at {} s and switches off after 180 deg, at {} s in tanker cases 1 and 3 (1.7 deg/s) and {} s in case 2 (2.2 deg/s); the tanker has rolled out (bank under {ROLLED_OUT_BANK_DEG} deg) at {} s, {} s and {} s in cases 1, 2 and 3, and the receiver flies away from {} s.",
        f1(m1.t_end_s),
        f1(t1.step_s.0),
        f1(t1.step_s.1),
        f1(t2.step_s.1),
        rolled(t1),
        rolled(t2),
        rolled(t3),
        m1.flyaway_s.map_or("after the run's end".into(), f1),
    ))
}

fn tanker_turns(s: &Study) -> String {
    let parts: Vec<String> = s
        .tanker_turns
        .iter()
        .map(|t| {
            format!(
                "case {}: heading change {:.2} deg, altitude {:+.2}..{:+.2} m, bank {:.1} deg",
                t.case, t.heading_change_deg, t.altitude_m.0, t.altitude_m.1, t.max_bank_deg
            )
        })
        .collect();
    format!(
        "`refuel design tanker --figures DIR` also flies the three tanker turn cases alone and draws the paper's Figs. 1-2 ({}).",
        parts.join("; ")
    )
}

fn wake(w: &WakeNumbers) -> String {
    // Zero by symmetry: print it as 0, not as a signed rounding residue.
    let tidy = |v: f64| if v.abs() < 5e-3 { 0.0 } else { v };
    let [wx, wy, wz] = w.contact_wind_mps.map(tidy);
    format!(
        "At contact (-25.33, 0, 6.46) m, on the ICE's swept span line (`data/aircraft/ice.toml` `[geometry]`): induced w = {:.2} m/s, W = ({wx:.2}, {wy:.2}, {wz:.2}) m/s, Qw = {:.3} rad/s. Lateral sweep at contact height: the point downwash changes sign at {:.2} b and peaks as upwash at {:.2} m/s near {:.2} b; the averaged Wz changes sign at {:.2} b and peaks at {:.2} m/s near {:.2} b; peak sidewash Wy {:.1} m/s near {:.2} b and rolling term Pw {:.2} rad/s near {:.2} b (MODEL-DATA.md expects about 0.45 b, -2 m/s near 0.6 b).",
        w.contact_w_mps,
        w.contact_qw_radps,
        w.point_sign_change_b,
        w.point_upwash.0,
        w.point_upwash.1,
        w.mean_sign_change_b,
        w.mean_upwash.0,
        w.mean_upwash.1,
        w.sidewash.0,
        w.sidewash.1,
        w.pw.0,
        w.pw.1,
    )
}

fn within_paper(tm: &super::measures::TurnMeasures, tanker_case: u8, factor: f64) -> bool {
    paper_envelope(tanker_case).is_some_and(|p| {
        tm.dev_m[0].within(factor * p[0], factor * p[1])
            && tm.dev_m[1].within(factor * p[2], factor * p[3])
    })
}

#[allow(clippy::too_many_lines)]
fn results(s: &Study) -> Result<String> {
    let mut o = String::new();
    let nine: Vec<(u8, &RunMeasures)> = (1..=3u8)
        .flat_map(|t| (1..=3u8).map(move |a| (t, a)))
        .map(|(t, a)| Ok((t, s.paper(t, a)?)))
        .collect::<Result<_>>()?;
    let _ = writeln!(o, "`refuel run --study --in-process --out DIR` (`scripts/paper-table.sh` runs it and rewrites this section), the paper's nine cases: deviation from the reference during the tanker's U-turn, from the turn step's switch-on until the tanker has rolled out (bank under {ROLLED_OUT_BANK_DEG} deg), and the change of the receiver's attitude relative to the tanker over the same window:\n");
    let _ = writeln!(o, "{}", comparison(&nine));
    let contacts: Vec<f64> = nine.iter().filter_map(|(_, m)| m.t_contact_s).collect();
    let (c_lo, c_hi) = contacts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &c| {
            (a.min(c), b.max(c))
        });
    let reach = if contacts.len() == nine.len() {
        format!(
            "All nine reach contact (within {CONTACT_RADIUS_M} m) at {}-{} s",
            f1(c_lo),
            f1(c_hi)
        )
    } else {
        format!(
            "{} of the nine reach contact (within {CONTACT_RADIUS_M} m)",
            contacts.len()
        )
    };
    let (dwell, dwell_at) = nine
        .iter()
        .map(|(t, m)| {
            (
                m.longest_dwell_s(),
                format!("tanker case {t}, allocation {}", m.allocation),
            )
        })
        .fold(
            (0.0f64, String::new()),
            |acc, x| if x.0 > acc.0 { x } else { acc },
        );
    let _ = writeln!(
        o,
        "{reach}, and no effector sits on a position or rate limit for more than {} s{}. What the runs show, against the paper's Sec. VI:",
        f2(dwell),
        if dwell > 0.0 { format!(" ({dwell_at})") } else { String::new() }
    );
    let m11 = s.paper(1, 1)?;
    let (thr_b, thr_a) = m11.throttle_before_after;
    let _ = writeln!(
        o,
        "- the throttle {} as the receiver moves behind the tanker ({thr_b:.3} -> {thr_a:.3} in tanker case 1, allocation 1; the paper: the downwash tilts the lift back);",
        if thr_a > thr_b { "rises" } else { "does not rise" }
    );
    let (wz_min, _) = m11.wz_extremes_mps;
    let (t_wz_min, _) = m11.wz_extremes_t_s;
    let (tp, pw, yb) = m11.pw_peak;
    let (wz_c, _, qw_c) = m11.contact_wind;
    let _ = writeln!(
        o,
        "- the receiver meets upwash (W_z down to {wz_min:.2} m/s at {} s) and then downwash ({wz_c:+.2} m/s at contact) as it crosses in, with the rolling gradient P_w peaking ({pw:+.2} rad/s at {} s) at |y| = {yb:.2} b (the paper: near 0.45 b) and a pitching gradient Q_w = {qw_c:+.3} rad/s at contact (Fig. 8);",
        f1(t_wz_min),
        f1(tp)
    );
    // Thrust vectoring per allocation.
    let tv = |a: u32| {
        nine.iter()
            .filter(|(_, m)| m.allocation == a)
            .map(|(_, m)| m.max_tv_cmd_deg)
            .fold(0.0f64, f64::max)
    };
    let _ = writeln!(
        o,
        "- thrust vectoring: allocation 2 commands {} in every tanker case; allocation 1 up to {} deg, beside the surfaces; allocation 3 up to {} deg, as the pitch and yaw effector (the paper: \"small in case 1\", \"used mostly in case 3\");",
        if tv(2) == 0.0 { "none (exactly 0)".to_string() } else { format!("up to {} deg", f2(tv(2))) },
        f2(tv(1)),
        f2(tv(3))
    );
    // z: allocation 3 widest?
    let mut z3_worst = Vec::new();
    let mut z_width = Vec::new();
    for t in 1..=3u8 {
        let w: Vec<f64> = (1..=3u8)
            .map(|a| Ok(turn1(s.paper(t, a)?)?.dev_m[2].width()))
            .collect::<Result<_>>()?;
        if w[2] >= w[0] && w[2] >= w[1] {
            z3_worst.push(t);
        }
        z_width.push(format!("{}/{}/{} m", f2(w[0]), f2(w[1]), f2(w[2])));
    }
    let z3 = match z3_worst.len() {
        3 => "in every tanker case".to_string(),
        0 => "in no tanker case".to_string(),
        _ => format!(
            "in tanker case{} {} only",
            if z3_worst.len() > 1 { "s" } else { "" },
            list(&z3_worst.iter().map(u8::to_string).collect::<Vec<_>>())
        ),
    };
    let _ = writeln!(
        o,
        "- allocation 3 (pitch flap and clamshell held) has the widest z envelope {z3} (z widths of allocations 1/2/3: {}; the paper: case 3 worst in z);",
        list(
            &z_width
                .iter()
                .enumerate()
                .map(|(i, w)| format!("tanker case {}: {w}", i + 1))
                .collect::<Vec<_>>()
        )
    );
    // Which tanker case gives the largest deviations.
    let largest = |axis: usize| -> Result<(u8, f64)> {
        let mut best = (0u8, 0.0f64);
        for (t, m) in &nine {
            let v = turn1(m)?.dev_m[axis].abs_max();
            if v > best.1 {
                best = (*t, v);
            }
        }
        Ok(best)
    };
    let (ty, vy) = largest(1)?;
    let (tx, vx) = largest(0)?;
    let roll = |t: u8| -> Result<f64> {
        (1..=3u8).try_fold(0.0f64, |acc, a| {
            Ok(acc.max(turn1(s.paper(t, a)?)?.max_roll_rate_dps))
        })
    };
    let verdict = if ty == 2 && tx == 2 {
        "the paper's sharpest turn, its case 2, gives the largest deviations here too".to_string()
    } else {
        format!(
            "the paper names its case 2, the sharpest turn, as giving the largest deviations; here the tanker rolls in at up to {} deg/s in case 3 (command filter 1/(10s+1)^2), {} deg/s in case 2 and {} deg/s in case 1 (1/((10s+1)^3 (s+1)))",
            f2(roll(3)?),
            f2(roll(2)?),
            f2(roll(1)?)
        )
    };
    let _ = writeln!(
        o,
        "- the largest |y| deviation is in tanker case {ty} ({} m), the largest |x| in tanker case {tx} ({} m): {verdict};",
        f2(vy),
        f2(vx),
    );
    // Against the paper's envelopes.
    for t in [1u8, 2] {
        let p = paper_envelope(t).context("paper envelope")?;
        let inside: Vec<String> = (1..=3u8)
            .filter(|&a| {
                s.paper(t, a)
                    .and_then(turn1)
                    .is_ok_and(|tm| within_paper(tm, t, 1.0))
            })
            .map(|a| a.to_string())
            .collect();
        let inside_125: Vec<String> = (1..=3u8)
            .filter(|&a| {
                s.paper(t, a)
                    .and_then(turn1)
                    .is_ok_and(|tm| within_paper(tm, t, 1.25))
            })
            .map(|a| a.to_string())
            .collect();
        let _ = writeln!(
            o,
            "- tanker case {t} against the paper's envelope (x {:+.1}..{:+.1} m, y {:+.1}..{:+.1} m): allocations inside it: {}; inside 1.25 x it: {};",
            p[0],
            p[1],
            p[2],
            p[3],
            if inside.is_empty() { "none".into() } else { list(&inside) },
            if inside_125.is_empty() { "none".into() } else { list(&inside_125) },
        );
    }
    let y3: Vec<String> = (1..=3u8)
        .map(|a| Ok(span(&turn1(s.paper(3, a)?)?.dev_m[1])))
        .collect::<Result<_>>()?;
    let in3 = (1..=3u8)
        .filter(|&a| {
            s.paper(3, a)
                .and_then(turn1)
                .is_ok_and(|tm| within_paper(tm, 1, 1.0))
        })
        .count();
    let _ = writeln!(
        o,
        "- the paper gives no envelope for its tanker case 3; against its case-1 envelope, {} of our three allocations stay inside (y {}).",
        in3,
        list(&y3)
    );
    let _ = writeln!(o);
    attribution(s, &mut o)?;
    racetracks(s, &mut o)?;
    shape(s, &mut o)?;
    lines(s, &mut o)?;
    Ok(o)
}

fn attribution(s: &Study, o: &mut String) -> Result<()> {
    let _ = writeln!(o, "**Tanker case 2: where the y error of the old law came from.** Before issue 17 both autopilots clamped their trims and gains to the paper's 2 x 2 grid (V 180..200 m/s, yaw rate 0..1.7 deg/s), so at 2.2 deg/s the tanker regulated toward its 1.7 deg/s trim. Each controller's law is chosen per scenario (`schedule = \"paper-grid\" | \"envelope\"`); the rows `before` to `both` keep every other setting as it was before issue 17 (min-jerk reference moves, thrust vectoring weighted at 3 deg in allocation 1, the span line through the receiver's c.g.), so they isolate the scheduling:\n");
    let _ = writeln!(o, "| configuration | allocation | x dev (m) | y dev (m) | z dev (m) | phi dev (deg) | psi dev (deg) |");
    let _ = writeln!(o, "|---|---|---|---|---|---|---|");
    let run_of = |config: &str, a: u8| {
        if config == "now" {
            crate::paper::scenario_name(2, a)
        } else {
            format!("attr-{config}-a{a}")
        }
    };
    for (config, what) in ATTRIBUTION {
        for a in 1..=3u8 {
            let tm = turn1(s.m(&run_of(config, a))?)?;
            let _ = writeln!(
                o,
                "| `{config}`: {what} | {a} | {} | {} | {} | {} | {} |",
                span(&tm.dev_m[0]),
                span(&tm.dev_m[1]),
                span(&tm.dev_m[2]),
                span(&tm.att_dev_deg[0]),
                span(&tm.att_dev_deg[2]),
            );
        }
    }
    let t = |config: &str| -> Result<&super::measures::TurnMeasures> {
        turn1(s.m(&run_of(config, 1))?)
    };
    let (b, tk, rc, bo) = (t("before")?, t("tanker")?, t("receiver")?, t("both")?);
    let yb = b.dev_m[1].min;
    let share = |v: f64| 100.0 * (yb - v) / (yb - bo.dev_m[1].min);
    let t_min = b.dev_t_s[1].0;
    let when = if t_min >= b.step_s.1 && b.rolled_out_s.is_some_and(|r| t_min <= r) {
        format!(
            "{} s after the turn step switched off, while the tanker rolled out",
            f1(t_min - b.step_s.1)
        )
    } else {
        format!(
            "the turn step on from {} s to {} s",
            f1(b.step_s.0),
            f1(b.step_s.1)
        )
    };
    let _ = writeln!(
        o,
        "\nIn allocation 1 the old law's y minimum, {} m at {} s ({when}), becomes {} m with the tanker alone scheduled over the envelope ({:.0} % of the change both make), {} m with the receiver alone ({:.0} %), and {} m with both: the tanker's law accounts for the error. In the steady turn the old tanker banked {} deg against the coordinated {:+.2} deg (it regulated toward its 1.7 deg/s trim), and its largest roll rate in the turn was {} deg/s; scheduled over the envelope it banks {} deg and rolls at up to {} deg/s.",
        f2(yb),
        f1(t_min),
        f2(tk.dev_m[1].min),
        share(tk.dev_m[1].min),
        f2(rc.dev_m[1].min),
        share(rc.dev_m[1].min),
        f2(bo.dev_m[1].min),
        span(&b.steady_bank_deg),
        b.coordinated_bank_deg,
        f2(b.max_roll_rate_dps),
        span(&bo.steady_bank_deg),
        f2(bo.max_roll_rate_dps),
    );
    let (now, cmd) = (t("now")?, t("command")?);
    let _ = writeln!(
        o,
        "Scheduling the receiver's trims over the envelope moves its z envelope from {} m (`before`) to {} m (`receiver`): the paper's scheduling signal, the turn step through 1/(10s+1), runs ahead of the tanker's own command (the step through the case's third- or fourth-order filter) at the turn's entry and exit, and the receiver's trim now follows it all the way to 2.2 deg/s. Scheduled on the tanker's commanded yaw rate instead (`command`, not the paper's), z stays within {} m against {} m in this build; the default keeps the paper's signal.\n",
        span(&b.dev_m[2]),
        span(&rc.dev_m[2]),
        span(&cmd.dev_m[2]),
        span(&now.dev_m[2]),
    );
    Ok(())
}

fn racetracks(s: &Study, o: &mut String) -> Result<()> {
    let _ = writeln!(o, "**Racetracks** (`scenarios/racetrack-right.toml`, `racetrack-left.toml`: two U-turns the same way with tanker case 1's command, allocation 1; `-t2`: the same with tanker case 2's, 2.2 deg/s):\n");
    let _ = writeln!(o, "| racetrack | turn | x dev (m) | y dev (m) | z dev (m) | phi / theta / psi dev (deg) | steady bank (deg) | atan(V psi_dot / g) (deg) | rolled out (s) |");
    let _ = writeln!(o, "|---|---|---|---|---|---|---|---|---|");
    let mut contact = Vec::new();
    for name in RACETRACK_RUNS.iter().flat_map(|(r, l)| [*r, *l]) {
        let m = s.m(name)?;
        for (i, tm) in m.turns.iter().enumerate() {
            let _ = writeln!(
                o,
                "| {name} | {} ({:+.1} deg/s) | {} | {} | {} | {} / {} / {} | {} | {:+.2} | {} |",
                i + 1,
                tm.rate_dps,
                span(&tm.dev_m[0]),
                span(&tm.dev_m[1]),
                span(&tm.dev_m[2]),
                span(&tm.att_dev_deg[0]),
                span(&tm.att_dev_deg[1]),
                span(&tm.att_dev_deg[2]),
                span(&tm.steady_bank_deg),
                tm.coordinated_bank_deg,
                tm.rolled_out_s.map_or("no".into(), f1),
            );
        }
        let c = m.contact.context("racetrack without contact")?;
        contact.push(format!(
            "{name}: {} from {} s to {} s, at most {} m from the contact point, longest limit dwell {} s.",
            if c.kept() { "contact kept" } else { "contact NOT kept" },
            f1(c.window_s.0),
            f1(c.window_s.1),
            f2(c.max_dist_m),
            f2(m.longest_dwell_s())
        ));
    }
    let mirrors: Vec<String> = RACETRACK_RUNS
        .iter()
        .zip(&s.mirror)
        .map(|((r, l), d)| {
            format!(
                "{l} is the mirror image of {r} to {:.1e} (worst: `{}`)",
                d.relative, d.column
            )
        })
        .collect();
    let d0 = s.mirror.first().context("no mirror comparison")?;
    let _ = writeln!(
        o,
        "\n{} Mirror images (lateral columns negated, the rest equal; difference relative to each column's largest value, over {} columns and {} steps): {}; the wake's sums run in the other order in the mirror image.\n",
        contact.join(" "),
        d0.columns,
        d0.steps,
        list(&mirrors),
    );
    Ok(())
}

fn move_row(o: &mut String, label: &str, m: &RunMeasures) -> Result<()> {
    let tm = turn1(m)?;
    let (tz, z) = m.approach_z_extreme;
    let _ = writeln!(
        o,
        "| {label} | {} | {} | {} | {z:+.2} at {} s | {} |",
        m.t_contact_s.map_or("not reached".into(), f1),
        span(&m.move_starts[0].z_dev_m),
        span(&m.move_starts[1].z_dev_m),
        f1(tz),
        span(&tm.dev_m[2]),
    );
    Ok(())
}

fn shape(s: &Study, o: &mut String) -> Result<()> {
    let (fs, mj) = (s.paper(1, 1)?, s.m("shape-min-jerk")?);
    let _ = writeln!(o, "**Reference shape** (tanker case 1, allocation 1; `shape` in the reference's `receiver` table). z - z_ref (m) in the first {} s of the lateral move and the first {} s of the forward move (a sixth of each move: the filtered step's time constant, after which its start-up acceleration has passed; later the lateral move is into the wake):\n", f1(fs.move_starts[0].window_s), f1(fs.move_starts[1].window_s));
    let _ = writeln!(o, "| shape | contact at (s) | after the lateral start | after the forward start | largest z - z_ref before the turn | z dev in the turn (m) |");
    let _ = writeln!(o, "|---|---|---|---|---|---|");
    move_row(o, "`filtered-step` (default)", fs)?;
    move_row(o, "`min-jerk`", mj)?;
    let w = |m: &RunMeasures, i: usize| m.move_starts[i].z_dev_m.abs_max();
    let spikes = (0..2).all(|i| w(fs, i) > 2.0 * w(mj, i));
    let peak = |m: &RunMeasures, i: usize| {
        let z = m.move_starts[i].z_dev_m;
        let v = if z.max.abs() >= z.min.abs() {
            z.max
        } else {
            z.min
        };
        format!(
            "{v:+.2} m ({})",
            if v > 0.0 { "down: altitude lost" } else { "up" }
        )
    };
    let verdict = if spikes {
        format!(
            "With `filtered-step` the acceleration jump at each move's start shows in z, {} at the lateral start and {} at the forward start, where the minimum-jerk moves start smoothly ({} and {}): the timing of the paper's Fig. 3 (\"two spikes in the z plot ... when the lateral and forward maneuvers start\"), whose spikes are both altitude losses, so `filtered-step` is the default.",
            peak(fs, 0),
            peak(fs, 1),
            peak(mj, 0),
            peak(mj, 1)
        )
    } else {
        "The z transients at the move starts do not separate the two shapes (the filtered step's are not twice the minimum-jerk ones at both starts).".to_string()
    };
    let _ = writeln!(
        o,
        "\n{verdict} In both shapes the largest z excursion of the approach comes later, as the receiver crosses the wake during the lateral move.\n"
    );
    Ok(())
}

fn lines(s: &Study, o: &mut String) -> Result<()> {
    let (sw, cg) = (s.paper(1, 1)?, s.m("lines-through-cg")?);
    let _ = writeln!(o, "**Averaging geometry** (tanker case 1, allocation 1): the receiver's span line on its swept quarter-chord line through the wing's aerodynamic centre (`data/aircraft/ice.toml` `[geometry]`, the default) against a straight line through its c.g. (`averaging_lines = \"through-cg\"`):\n");
    let _ = writeln!(o, "| span line | W_z at contact (m/s) | P_w at contact (rad/s) | Q_w at contact (rad/s) | largest P_w in the approach (rad/s, at |y| / b) | y dev in the turn (m) | z dev in the turn (m) |");
    let _ = writeln!(o, "|---|---|---|---|---|---|---|");
    for (label, m) in [("swept, through the a.c.", sw), ("through the c.g.", cg)] {
        let (wz, pw, qw) = m.contact_wind;
        let tm = turn1(m)?;
        let _ = writeln!(
            o,
            "| {label} | {wz:+.3} | {pw:+.5} | {qw:+.4} | {:+.3} at {:.2} | {} | {} |",
            m.pw_peak.1,
            m.pw_peak.2,
            span(&tm.dev_m[1]),
            span(&tm.dev_m[2]),
        );
    }
    let d = |f: &dyn Fn(&RunMeasures) -> f64| f(sw) - f(cg);
    let _ = writeln!(
        o,
        "\nAt contact the sweep moves the span line's points aft (their mean sits behind the c.g.), which changes W_z by {:+.3} m/s; P_w stays at the symmetric value (zero to rounding), and Q_w, the slope along the fuselage line, changes by {:+.5} rad/s (the receiver's attitude and position at contact differ slightly between the runs). Off the centreline the swept line samples the rolling gradient further aft: the largest |P_w| during the crossing changes by {:+.3} rad/s.",
        d(&|m: &RunMeasures| m.contact_wind.0),
        d(&|m: &RunMeasures| m.contact_wind.2),
        d(&|m: &RunMeasures| m.pw_peak.1.abs()),
    );
    Ok(())
}

/// Replaces every `<!-- paper-table:begin NAME -->` ... `<!-- paper-table:end NAME -->`
/// block of `text` whose NAME is in `blocks` with the block's text; errors on an
/// unterminated block or a block with no text.
pub fn splice(text: &str, blocks: &BTreeMap<&str, String>) -> Result<String> {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find("<!-- paper-table:begin ") {
        let (head, tail) = rest.split_at(i);
        out.push_str(head);
        let open_end = tail
            .find("-->")
            .context("unterminated paper-table marker")?
            + 3;
        let open = &tail[..open_end];
        let name = open
            .trim_start_matches("<!-- paper-table:begin ")
            .trim_end_matches("-->")
            .trim();
        let close = format!("<!-- paper-table:end {name} -->");
        let j = tail
            .find(&close)
            .with_context(|| format!("no `{close}` after `{open}`"))?;
        let body = blocks
            .get(name)
            .with_context(|| format!("the study writes no block `{name}`"))?;
        out.push_str(open);
        out.push('\n');
        out.push_str(body.trim_end());
        out.push('\n');
        out.push_str(&close);
        rest = &tail[j + close.len()..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splice_replaces_named_blocks_and_keeps_the_rest() {
        let text = "a\n<!-- paper-table:begin x -->\nold\n<!-- paper-table:end x -->\nb <!-- paper-table:begin y -->z<!-- paper-table:end y --> c\n";
        let blocks: BTreeMap<&str, String> =
            [("x", "new x\n".to_string()), ("y", "new y".to_string())].into();
        let out = splice(text, &blocks).unwrap();
        assert_eq!(
            out,
            "a\n<!-- paper-table:begin x -->\nnew x\n<!-- paper-table:end x -->\nb <!-- paper-table:begin y -->\nnew y\n<!-- paper-table:end y --> c\n"
        );
        assert_eq!(splice(&out, &blocks).unwrap(), out, "idempotent");
        let missing: BTreeMap<&str, String> = [("x", String::new())].into();
        assert!(splice(text, &missing)
            .unwrap_err()
            .to_string()
            .contains("`y`"));
        assert!(splice("<!-- paper-table:begin x -->", &blocks).is_err());
    }

    /// The study's variants parse as scenarios of the expected shape: every run has a
    /// unique name, the attribution runs set both laws and the data file they read.
    #[test]
    fn study_runs_are_unique_and_set_what_they_vary() {
        let runs = runs().unwrap();
        let mut names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), runs.len());
        assert_eq!(runs.len(), 9 + 15 + 4 + 2);
        let r = runs.iter().find(|r| r.name == "attr-tanker-a3").unwrap();
        let t: toml::Table = toml::from_str(&r.scenario).unwrap();
        let roles = &t["roles"];
        assert_eq!(
            roles["tanker-control"]["params"]["schedule"].as_str(),
            Some("envelope")
        );
        assert_eq!(
            roles["receiver-control"]["params"]["schedule"].as_str(),
            Some("paper-grid")
        );
        assert_eq!(
            roles["receiver-control"]["params"]["allocation"].as_integer(),
            Some(3)
        );
        assert_eq!(
            roles["reference"]["params"]["tanker_case"].as_integer(),
            Some(2)
        );
        assert_eq!(
            roles["reference"]["params"]["receiver"]["shape"].as_str(),
            Some("min-jerk")
        );
        assert_eq!(r.files[0].0, ICE_BEFORE_ISSUE_17);
        let old =
            refuel_receiver::params::ReceiverParams::from_toml_str(&r.files[0].1, "x").unwrap();
        assert_eq!(old.controller.case1_input_scale[3], 3.0);
    }
}
