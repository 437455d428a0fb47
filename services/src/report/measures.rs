//! The paper's measures of one run, computed from its record.

use super::columns::PaperRecord;
use anyhow::Result;
use refuel_receiver::actuators::Actuators;
use refuel_receiver::params::ReceiverParams;
use std::path::Path;

/// Distance to the contact point under which the receiver counts as in contact, m.
pub const CONTACT_RADIUS_M: f64 = 0.5;
/// Time after the turn step switches off that still counts as "during the turn", s
/// (the command filter's lag: the bank is back below 1 deg about 45 s after the step ends).
pub const TURN_TAIL_S: f64 = 50.0;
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
}

/// The measures of one run (SI units unless the name says deg).
#[derive(Debug, Clone)]
pub struct RunMeasures {
    /// Step length, s.
    pub dt_s: f64,
    /// Allocation case of the receiver controller.
    pub allocation: u32,
    /// First time within [`CONTACT_RADIUS_M`] of the contact point, s.
    pub t_contact_s: Option<f64>,
    /// The turn window [turn on, turn off + tail], s (None: no turn in the run).
    pub turn_s: Option<(f64, f64)>,
    /// Step-index range of the turn window.
    pub turn_steps: std::ops::Range<usize>,
    /// Position deviation x - x_ref, y - y_ref, z - z_ref during the turn, m.
    pub turn_dev_m: [Span; 3],
    /// Relative attitude (phi, theta, psi) change from its value at the turn start, deg.
    pub turn_att_dev_deg: [Span; 3],
    /// Largest |xi - xi_ref| before the turn, m.
    pub approach_max_err_m: f64,
    /// Largest |deflection| of each effector over the run, deg.
    pub max_deflection_deg: [f64; 5],
    /// Longest time each effector stayed on a position or rate limit, s.
    pub limit_dwell_s: [f64; 5],
    /// Largest |thrust-vectoring command| (both angles), deg.
    pub max_tv_cmd_deg: f64,
    /// Pitch flap and clamshell commands: their spread over the run (0 when held), deg.
    pub held_cmd_spread_deg: [f64; 2],
    /// Throttle just before the lateral move and at contact.
    pub throttle_before_after: (f64, f64),
    /// Most negative W_z (upwash) and largest W_z (downwash) during the approach, m/s.
    pub wz_extremes_mps: (f64, f64),
    /// Times of those extremes, s.
    pub wz_extremes_t_s: (f64, f64),
    /// W_z and Q_w at contact (just before the turn), m/s and rad/s.
    pub contact_wz_qw: (f64, f64),
    /// Tanker altitude excursion during the turn, m.
    pub tanker_alt_dev_m: Span,
    /// Largest tanker bank, deg.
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

impl RunMeasures {
    /// Measures of the run whose record is in `record_dir`; `receiver` gives the actuator
    /// limits, `contact_bt_m` the contact point of the run's reference.
    pub fn from_record(
        record_dir: &Path,
        receiver: &ReceiverParams,
        contact_bt_m: [f64; 3],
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
            n > 2,
            "the record in {} has {n} steps: too short to measure",
            record_dir.display()
        );
        let t = rf.col("t")?;
        let dt_s = t[1] - t[0];
        let xi: Vec<&[f64]> = (0..3)
            .map(|i| rs.col(&format!("xi_bt_m_{i}")))
            .collect::<Result<_>>()?;
        let xr: Vec<&[f64]> = (0..3)
            .map(|i| rf.col(&format!("xi_ref_bt_m_{i}")))
            .collect::<Result<_>>()?;
        let step = rf.col("yaw_rate_step_radps")?;
        let turn_on = (0..n).find(|&k| step[k] != 0.0);
        let contact_pt = contact_bt_m;
        let t_contact_s = (0..n)
            .find(|&k| {
                norm3(
                    xi[0][k] - contact_pt[0],
                    xi[1][k] - contact_pt[1],
                    xi[2][k] - contact_pt[2],
                ) < CONTACT_RADIUS_M
            })
            .map(|k| t[k]);
        let (turn_s, turn_steps) = match turn_on {
            Some(k0) => {
                let k_off = (k0..n).find(|&k| step[k] == 0.0).unwrap_or(n);
                let tail = (TURN_TAIL_S / dt_s).round() as usize;
                // The turn window ends early if the reference leaves the contact point (fly-away).
                let moved = (k0..n)
                    .find(|&k| (0..3).any(|i| xr[i][k] != contact_pt[i]))
                    .unwrap_or(n);
                let k1 = (k_off + tail).min(moved).min(n);
                (Some((t[k0], t[k1 - 1])), k0..k1)
            }
            None => (None, n..n),
        };
        let dev = |i: usize| Span::of(turn_steps.clone().map(|k| xi[i][k] - xr[i][k]));
        let att: Vec<&[f64]> = (0..3)
            .map(|i| rs.col(&format!("euler_br_bt_rad_{i}")))
            .collect::<Result<_>>()?;
        let k0 = turn_steps.start.min(n - 1);
        let att_dev = |i: usize| {
            Span::of(
                turn_steps
                    .clone()
                    .map(|k| (att[i][k] - att[i][k0]).to_degrees()),
            )
        };
        let approach_end = turn_on.unwrap_or(n);
        let approach_max_err_m = (0..approach_end)
            .map(|k| {
                norm3(
                    xi[0][k] - xr[0][k],
                    xi[1][k] - xr[1][k],
                    xi[2][k] - xr[2][k],
                )
            })
            .fold(0.0, f64::max);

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
        let lateral_on = (0..n).find(|&k| xr[1][k] != xr[1][0]).unwrap_or(0);
        let before = thr[lateral_on.saturating_sub(1)];
        let at_contact = thr[approach_end.saturating_sub(1)];
        let wz = wk.col("w_br_mps_2")?;
        let qw = wk.col("pqr_w_radps_1")?;
        let kmin = (0..approach_end)
            .min_by(|&a, &b| wz[a].total_cmp(&wz[b]))
            .unwrap_or(0);
        let kmax = (0..approach_end)
            .max_by(|&a, &b| wz[a].total_cmp(&wz[b]))
            .unwrap_or(0);
        let alt: Vec<f64> = ts.map("pos_i_m_2", n, |d| -d)?;
        let tanker_alt_dev_m = Span::of(turn_steps.clone().map(|k| alt[k] - alt[k0]));
        let tanker_max_bank_deg = ts.col("euler_bt_i_rad_0")?[..n]
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()))
            .to_degrees();
        let alloc = rc.col("allocation")?;
        let turn_dev_m = [dev(0), dev(1), dev(2)];
        let turn_att_dev_deg = [att_dev(0), att_dev(1), att_dev(2)];
        Ok(Self {
            dt_s,
            allocation: alloc[0] as u32,
            t_contact_s,
            turn_s,
            turn_steps,
            turn_dev_m,
            turn_att_dev_deg,
            approach_max_err_m,
            max_deflection_deg,
            limit_dwell_s,
            max_tv_cmd_deg,
            held_cmd_spread_deg,
            throttle_before_after: (before, at_contact),
            wz_extremes_mps: (wz[kmin], wz[kmax]),
            wz_extremes_t_s: (t[kmin], t[kmax]),
            contact_wz_qw: (
                wz[approach_end.saturating_sub(1)],
                qw[approach_end.saturating_sub(1)],
            ),
            tanker_alt_dev_m,
            tanker_max_bank_deg,
        })
    }

    /// True if no effector stayed on a limit for more than `s` seconds.
    #[must_use]
    pub fn limits_ok(&self, s: f64) -> bool {
        self.limit_dwell_s.iter().all(|&d| d <= s)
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
    }
}
