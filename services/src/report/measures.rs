//! The paper's measures of one run, computed from its record.
//!
//! Windows are read off the record, not assumed: a turn's window runs from the step-on
//! of its yaw-rate command until the tanker has rolled out after the step-off (|bank|
//! under [`ROLLED_OUT_BANK_DEG`]), and ends earlier if the fly-away starts or the run
//! ends first (then the turn is marked as not rolled out).

use super::columns::PaperRecord;
use anyhow::Result;
use refuel_models::G0;
use refuel_receiver::actuators::Actuators;
use refuel_receiver::params::ReceiverParams;
use refuel_receiver::reference::ReferenceParams;
use std::path::Path;

/// The fewest steps the measures are made from (a rate needs two, a window three).
pub const MIN_STEPS: usize = 3;
/// Distance to the contact point under which the receiver counts as having reached it, m.
pub const CONTACT_RADIUS_M: f64 = 0.5;
/// Distance to the contact point within which the receiver counts as keeping contact
/// after reaching it, m. E: the paper's largest stationkeeping deviation, in its sharpest
/// turn, is 1.3 m (Sec. VI, tanker case 2); 1.5 m is that with a small margin, stricter
/// than a boom's telescoping and angular travel.
pub const CONTACT_KEPT_RADIUS_M: f64 = 1.5;
/// Bank under which the tanker counts as rolled out after a turn, deg.
pub const ROLLED_OUT_BANK_DEG: f64 = 1.0;
/// How long after a reference move starts its z transient is looked at, as a fraction of
/// the move's duration: 1/6, the time constant T of the filtered-step shape, where its
/// acceleration (Delta/T^2 at the start) has decayed through zero; later the lateral move
/// is into the wake crossing.
pub const MOVE_START_WINDOW_OVER_DURATION: f64 =
    1.0 / refuel_receiver::reference::FILTERED_STEP_DURATION_OVER_TAU;
/// How long before a turn's step switches off its steady bank is sampled, s.
pub const STEADY_BANK_WINDOW_S: f64 = 5.0;
/// Effector names, in the order of the records' deflection columns.
pub const EFFECTORS: [&str; 5] = ["elevon", "pitch flap", "clamshell", "delta_y", "delta_z"];

/// A closed interval of values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl Span {
    fn of(values: impl Iterator<Item = f64>) -> Self {
        values.fold(
            Self {
                min: f64::INFINITY,
                max: f64::NEG_INFINITY,
            },
            |s, v| Self {
                min: s.min.min(v),
                max: s.max.max(v),
            },
        )
    }
    /// Width max - min.
    #[must_use]
    pub fn width(&self) -> f64 {
        self.max - self.min
    }
    /// Largest magnitude.
    #[must_use]
    pub fn abs_max(&self) -> f64 {
        self.min.abs().max(self.max.abs())
    }
    /// True if `self` lies within `[lo, hi]`.
    #[must_use]
    pub fn within(&self, lo: f64, hi: f64) -> bool {
        self.min >= lo && self.max <= hi
    }
}

/// One tanker U-turn.
#[derive(Debug, Clone)]
pub struct TurnMeasures {
    /// Step-on and step-off times of the yaw-rate command, s.
    pub step_s: (f64, f64),
    /// The window [step on, roll-out or its cut-off], s.
    pub window_s: (f64, f64),
    /// Step-index range of the window.
    pub steps: std::ops::Range<usize>,
    /// When |bank| first fell under [`ROLLED_OUT_BANK_DEG`] after the step-off (None:
    /// not before the fly-away or the run's end).
    pub rolled_out_s: Option<f64>,
    /// Position deviation x - x_ref, y - y_ref, z - z_ref in the window, m.
    pub dev_m: [Span; 3],
    /// When each deviation had its minimum and its maximum, s.
    pub dev_t_s: [(f64, f64); 3],
    /// Largest |tanker roll rate p_T| in the window, deg/s.
    pub max_roll_rate_dps: f64,
    /// Relative attitude (phi, theta, psi) change from its value at the step-on, deg.
    pub att_dev_deg: [Span; 3],
    /// Largest |xi - xi_ref| in the window, m.
    pub max_dist_m: f64,
    /// The step's rate, deg/s (signed: negative is a left turn).
    pub rate_dps: f64,
    /// Tanker bank over the last [`STEADY_BANK_WINDOW_S`] before the step-off, deg.
    pub steady_bank_deg: Span,
    /// atan(V psi_dot / g) at the step's rate and the tanker's airspeed there, deg.
    pub coordinated_bank_deg: f64,
    /// Largest |tanker bank| in the window, deg.
    pub max_bank_deg: f64,
    /// Tanker altitude change from the step-on, m.
    pub tanker_alt_dev_m: Span,
}

/// The transient in z when a reference move starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveStart {
    /// When the move starts, s.
    pub t_s: f64,
    /// How long after it is looked at, s ([`MOVE_START_WINDOW_OVER_DURATION`]).
    pub window_s: f64,
    /// z - z_ref over [start, start + window], m.
    pub z_dev_m: Span,
}

/// Contact kept from reaching it until the fly-away (or the run's end).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactKept {
    /// The span, s.
    pub window_s: (f64, f64),
    /// Largest distance to the contact point in it, m.
    pub max_dist_m: f64,
    /// Deviation from the contact point in it, m.
    pub dev_m: [Span; 3],
}

impl ContactKept {
    /// True if the receiver stayed within [`CONTACT_KEPT_RADIUS_M`].
    #[must_use]
    pub fn kept(&self) -> bool {
        self.max_dist_m <= CONTACT_KEPT_RADIUS_M
    }
}

/// The measures of one run (SI units unless the name says deg).
#[derive(Debug, Clone)]
pub struct RunMeasures {
    /// Step length, s.
    pub dt_s: f64,
    /// Run length, s.
    pub t_end_s: f64,
    /// Allocation case of the receiver controller.
    pub allocation: u32,
    /// First time within [`CONTACT_RADIUS_M`] of the contact point, s.
    pub t_contact_s: Option<f64>,
    /// The fly-away start of the reference, s (None: after the run's end).
    pub flyaway_s: Option<f64>,
    /// The tanker's U-turns, in order.
    pub turns: Vec<TurnMeasures>,
    /// Contact kept from reaching it to the fly-away.
    pub contact: Option<ContactKept>,
    /// Largest |xi - xi_ref| before the first turn, m.
    pub approach_max_err_m: f64,
    /// Largest |z - z_ref| before the first turn and when, (s, m).
    pub approach_z_extreme: (f64, f64),
    /// The z transients at the starts of the lateral and forward moves.
    pub move_starts: [MoveStart; 2],
    /// Largest |deflection| of each effector over the run, deg.
    pub max_deflection_deg: [f64; 5],
    /// Longest time each effector stayed on a position or rate limit, s.
    pub limit_dwell_s: [f64; 5],
    /// Largest |thrust-vectoring command| (both angles), deg.
    pub max_tv_cmd_deg: f64,
    /// Pitch flap and clamshell commands: their spread over the run, deg.
    pub held_cmd_spread_deg: [f64; 2],
    /// Throttle just before the lateral move and at contact.
    pub throttle_before_after: (f64, f64),
    /// Most negative W_z (upwash) and largest W_z (downwash) during the approach, m/s.
    pub wz_extremes_mps: (f64, f64),
    /// Times of those extremes, s.
    pub wz_extremes_t_s: (f64, f64),
    /// Largest |P_w| during the approach: (time s, P_w rad/s, |y| / tanker span there).
    pub pw_peak: (f64, f64, f64),
    /// W_z, P_w and Q_w at contact (just before the first turn), m/s and rad/s.
    pub contact_wind: (f64, f64, f64),
    /// Largest tanker bank over the run, deg.
    pub tanker_max_bank_deg: f64,
}

fn norm3(a: f64, b: f64, c: f64) -> f64 {
    (a * a + b * b + c * c).sqrt()
}

/// Longest run of consecutive `true`, in samples.
fn longest_run(flags: impl Iterator<Item = bool>) -> usize {
    let (mut best, mut cur) = (0, 0);
    for f in flags {
        cur = if f { cur + 1 } else { 0 };
        best = best.max(cur);
    }
    best
}

/// KC-135R span, m, for the lateral position of the wake's rolling peak (data/wake.toml).
fn tanker_span_m() -> f64 {
    refuel_wake::WakeParams::project_default().wing.span_m
}

impl RunMeasures {
    /// Measures of the run whose record is in `record_dir`; `receiver` gives the actuator
    /// limits, `reference` the run's reference (contact point and move times).
    pub fn from_record(
        record_dir: &Path,
        receiver: &ReceiverParams,
        reference: &ReferenceParams,
    ) -> Result<Self> {
        let PaperRecord {
            rs,
            rc,
            rf,
            ts,
            wk,
            n,
        } = PaperRecord::read(record_dir)?;
        anyhow::ensure!(
            n >= MIN_STEPS,
            "the record in {} has {n} steps: too short to measure",
            record_dir.display()
        );
        let t = rf.col("t")?;
        let dt_s = t[1] - t[0];
        let step_of = |s: f64| ((s / dt_s).round().max(0.0) as usize).min(n);
        let xi: Vec<&[f64]> = (0..3)
            .map(|i| rs.col(&format!("xi_bt_m_{i}")))
            .collect::<Result<_>>()?;
        let xr: Vec<&[f64]> = (0..3)
            .map(|i| rf.col(&format!("xi_ref_bt_m_{i}")))
            .collect::<Result<_>>()?;
        let att: Vec<&[f64]> = (0..3)
            .map(|i| rs.col(&format!("euler_br_bt_rad_{i}")))
            .collect::<Result<_>>()?;
        let dist = |k: usize| {
            norm3(
                xi[0][k] - xr[0][k],
                xi[1][k] - xr[1][k],
                xi[2][k] - xr[2][k],
            )
        };
        let step = rf.col("yaw_rate_step_radps")?;
        let bank = ts.col("euler_bt_i_rad_0")?;
        let roll_rate = ts.col("omega_bt_radps_0")?;
        let airspeed = ts.col("airspeed_mps")?;
        let alt: Vec<f64> = ts.map("pos_i_m_2", n, |d| -d)?;
        let contact_pt = reference.contact_bt_m;
        let to_contact = |k: usize| {
            norm3(
                xi[0][k] - contact_pt[0],
                xi[1][k] - contact_pt[1],
                xi[2][k] - contact_pt[2],
            )
        };
        let k_contact = (0..n).find(|&k| to_contact(k) < CONTACT_RADIUS_M);
        let flyaway_s = (reference.flyaway_start_s < t[n - 1]).then_some(reference.flyaway_start_s);
        let k_fly = flyaway_s.map_or(n, step_of);

        // The turns: every stretch where the step is on.
        let mut turns = Vec::new();
        let mut k = 0;
        while let Some(k_on) = (k..n).find(|&j| step[j] != 0.0) {
            let k_off = (k_on..n).find(|&j| step[j] == 0.0).unwrap_or(n);
            let k_roll = (k_off..n).find(|&j| bank[j].abs().to_degrees() < ROLLED_OUT_BANK_DEG);
            let k_end = k_roll.map_or(n, |j| j + 1).min(k_fly).min(n).max(k_on + 1);
            let w = k_on..k_end;
            let span = |f: &dyn Fn(usize) -> f64| Span::of(w.clone().map(f));
            let dev = |i: usize| span(&|j| xi[i][j] - xr[i][j]);
            let dev_t = |i: usize| {
                let d = |j: &usize| xi[i][*j] - xr[i][*j];
                let lo = w
                    .clone()
                    .min_by(|a, b| d(a).total_cmp(&d(b)))
                    .unwrap_or(k_on);
                let hi = w
                    .clone()
                    .max_by(|a, b| d(a).total_cmp(&d(b)))
                    .unwrap_or(k_on);
                (t[lo], t[hi])
            };
            let att_dev = |i: usize| span(&|j| (att[i][j] - att[i][k_on]).to_degrees());
            let k_steady = k_off
                .saturating_sub(step_of(STEADY_BANK_WINDOW_S))
                .max(k_on);
            let rate = step[k_on];
            let v_steady = airspeed[k_off.saturating_sub(1)];
            turns.push(TurnMeasures {
                step_s: (t[k_on], t[k_off.min(n - 1)]),
                window_s: (t[k_on], t[k_end - 1]),
                steps: w.clone(),
                rolled_out_s: k_roll.filter(|&j| j < k_end).map(|j| t[j]),
                dev_m: [dev(0), dev(1), dev(2)],
                dev_t_s: [dev_t(0), dev_t(1), dev_t(2)],
                max_roll_rate_dps: w
                    .clone()
                    .map(|j| roll_rate[j].abs().to_degrees())
                    .fold(0.0, f64::max),
                att_dev_deg: [att_dev(0), att_dev(1), att_dev(2)],
                max_dist_m: w.clone().map(dist).fold(0.0, f64::max),
                rate_dps: rate.to_degrees(),
                steady_bank_deg: Span::of((k_steady..k_off).map(|j| bank[j].to_degrees())),
                coordinated_bank_deg: (v_steady * rate / G0).atan().to_degrees(),
                max_bank_deg: w
                    .clone()
                    .map(|j| bank[j].abs().to_degrees())
                    .fold(0.0, f64::max),
                tanker_alt_dev_m: span(&|j| alt[j] - alt[k_on]),
            });
            k = k_off.max(k_on + 1);
        }
        let approach_end = turns.first().map_or(n, |tm| tm.steps.start).min(k_fly);
        let contact = k_contact.map(|k0| {
            let k1 = k_fly.max(k0 + 1).min(n);
            ContactKept {
                window_s: (t[k0], t[k1 - 1]),
                max_dist_m: (k0..k1).map(to_contact).fold(0.0, f64::max),
                dev_m: [0, 1, 2].map(|i| Span::of((k0..k1).map(|j| xi[i][j] - contact_pt[i]))),
            }
        });
        let approach_max_err_m = (0..approach_end).map(dist).fold(0.0, f64::max);
        let zdev = |j: usize| xi[2][j] - xr[2][j];
        let kz = (0..approach_end)
            .max_by(|&a, &b| zdev(a).abs().total_cmp(&zdev(b).abs()))
            .unwrap_or(0);
        let move_start = |s: f64, duration: f64| {
            let window_s = duration * MOVE_START_WINDOW_OVER_DURATION;
            let k0 = step_of(s).min(n - 1);
            let k1 = step_of(s + window_s).max(k0 + 1).min(n);
            MoveStart {
                t_s: s,
                window_s,
                z_dev_m: Span::of((k0..k1).map(zdev)),
            }
        };

        let act = Actuators::new(receiver);
        let mut max_deflection_deg = [0.0; 5];
        let mut limit_dwell_s = [0.0; 5];
        for i in 0..5 {
            let d = rs.col(&format!("deflection_rad_{i}"))?;
            max_deflection_deg[i] = d[..n]
                .iter()
                .fold(0.0f64, |a, v| a.max(v.abs()))
                .to_degrees();
            let (lim, rate) = (act.limit_rad[i], act.rate_limit_radps[i]);
            let on = (0..n - 1).map(|k| {
                d[k].abs() >= lim * (1.0 - 1e-9)
                    || ((d[k + 1] - d[k]) / dt_s).abs() >= rate * (1.0 - 1e-6)
            });
            limit_dwell_s[i] = longest_run(on) as f64 * dt_s;
        }
        let cmd: Vec<&[f64]> = (0..5)
            .map(|i| rc.col(&format!("deflection_cmd_rad_{i}")))
            .collect::<Result<_>>()?;
        let max_tv_cmd_deg = (3..5)
            .flat_map(|i| cmd[i][..n].iter())
            .fold(0.0f64, |a, v| a.max(v.abs()))
            .to_degrees();
        let held_cmd_spread_deg =
            [1, 2].map(|i| Span::of(cmd[i][..n].iter().copied()).width().to_degrees());
        let thr = rc.col("throttle_cmd")?;
        let lateral_on = step_of(reference.lateral_start_s).min(n - 1);
        let before = thr[lateral_on.saturating_sub(1)];
        let at_contact = thr[approach_end.saturating_sub(1)];
        let wz = wk.col("w_br_mps_2")?;
        let pw = wk.col("pqr_w_radps_0")?;
        let qw = wk.col("pqr_w_radps_1")?;
        let kmin = (0..approach_end)
            .min_by(|&a, &b| wz[a].total_cmp(&wz[b]))
            .unwrap_or(0);
        let kmax = (0..approach_end)
            .max_by(|&a, &b| wz[a].total_cmp(&wz[b]))
            .unwrap_or(0);
        let kp = (0..approach_end)
            .max_by(|&a, &b| pw[a].abs().total_cmp(&pw[b].abs()))
            .unwrap_or(0);
        let kc = approach_end.saturating_sub(1);
        let alloc = rc.col("allocation")?;
        Ok(Self {
            dt_s,
            t_end_s: t[n - 1] + dt_s,
            allocation: alloc[0] as u32,
            t_contact_s: k_contact.map(|k| t[k]),
            flyaway_s,
            turns,
            contact,
            approach_max_err_m,
            approach_z_extreme: (t[kz], zdev(kz)),
            move_starts: [
                move_start(reference.lateral_start_s, reference.lateral_duration_s),
                move_start(reference.forward_start_s, reference.forward_duration_s),
            ],
            max_deflection_deg,
            limit_dwell_s,
            max_tv_cmd_deg,
            held_cmd_spread_deg,
            throttle_before_after: (before, at_contact),
            wz_extremes_mps: (wz[kmin], wz[kmax]),
            wz_extremes_t_s: (t[kmin], t[kmax]),
            pw_peak: (t[kp], pw[kp], xi[1][kp].abs() / tanker_span_m()),
            contact_wind: (wz[kc], pw[kc], qw[kc]),
            tanker_max_bank_deg: bank[..n]
                .iter()
                .fold(0.0f64, |a, v| a.max(v.abs()))
                .to_degrees(),
        })
    }

    /// True if no effector stayed on a limit for more than `s` seconds.
    #[must_use]
    pub fn limits_ok(&self, s: f64) -> bool {
        self.limit_dwell_s.iter().all(|&d| d <= s)
    }

    /// Longest limit dwell of any effector, s.
    #[must_use]
    pub fn longest_dwell_s(&self) -> f64 {
        self.limit_dwell_s.iter().fold(0.0f64, |a, &b| a.max(b))
    }

    /// The step range from the first turn's step-on to the last turn's window end (the
    /// phase portraits), or None without a turn.
    #[must_use]
    pub fn turns_steps(&self) -> Option<std::ops::Range<usize>> {
        Some(self.turns.first()?.steps.start..self.turns.last()?.steps.end)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn longest_run_counts_consecutive_flags() {
        assert_eq!(
            longest_run([true, true, false, true, true, true, false].into_iter()),
            3
        );
        assert_eq!(longest_run(std::iter::empty()), 0);
    }

    #[test]
    fn span_of_values() {
        let s = Span::of([1.0, -3.0, 2.0].into_iter());
        assert_eq!(
            (s.min, s.max, s.width(), s.abs_max()),
            (-3.0, 2.0, 5.0, 3.0)
        );
        assert!(s.within(-3.0, 2.0) && !s.within(-2.9, 2.0));
    }
}
