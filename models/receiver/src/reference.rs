//! The receiver's reference trajectory in B_T (paper Secs. V-VI): observation, lateral
//! move, forward move to contact, stationkeeping, fly-away.
//!
//! The paper does not state the shape of its moves. Two are offered ([`Shape`]):
//! - `filtered-step` (the default): each move is a step through 1/(T s + 1)^2, the kind of
//!   low-order filter the paper shapes its turn commands with, T = duration / 6 (the
//!   response is 98.3 % complete at the move's duration; T = 10 s for the paper's 60 s
//!   lateral move, the paper's filter time constant). Its velocity starts at zero but its
//!   acceleration jumps to Delta / T^2 when a move starts, so the receiver is asked for a
//!   sudden sideways or forward force there: this gives the paper's Fig. 3 its "two
//!   spikes in the z plot ... when the lateral and forward maneuvers start". The moves
//!   add up (the filter is linear), so a move's tail overlaps the next one's start.
//! - `min-jerk`: each move is a quintic minimum-jerk blend s(u) = 10u^3 - 15u^4 + 6u^5,
//!   u = (t - t0)/T, whose velocity and acceleration vanish at both ends, so the
//!   trajectory is C2 everywhere and a move starts without any jump; it ends exactly at
//!   the stated duration.

use nalgebra::Vector3;
use serde::Deserialize;

/// The shape of each reference move (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shape {
    /// A step through 1/(T s + 1)^2, T = duration / 6.
    #[default]
    FilteredStep,
    /// A quintic minimum-jerk blend over the duration.
    MinJerk,
}

/// Ratio of a filtered-step move's duration to its time constant T.
pub const FILTERED_STEP_DURATION_OVER_TAU: f64 = 6.0;

/// Times and points of the reference (scenario-editable; defaults are the paper's).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReferenceParams {
    /// Observation position in B_T, m (paper: (-40.56, 60.96, 6.46)).
    pub observation_bt_m: [f64; 3],
    /// Contact position in B_T, m (paper: (-25.33, 0, 6.46)).
    pub contact_bt_m: [f64; 3],
    /// Start of the lateral move to directly behind the tanker, s (paper: about 50).
    pub lateral_start_s: f64,
    /// Duration of the lateral move, s (paper: about 60).
    pub lateral_duration_s: f64,
    /// Start of the forward move to contact, s (paper: 125).
    pub forward_start_s: f64,
    /// Duration of the forward move, s (paper: about 50).
    pub forward_duration_s: f64,
    /// Start of the fly-away, s (not in the paper's runs: default after the U-turn).
    pub flyaway_start_s: f64,
    /// Duration of the fly-away, s.
    pub flyaway_duration_s: f64,
    /// Fly-away end point in B_T, m (default: back out to the pre-contact point
    /// directly behind the tanker at the observation distance, (-40.56, 0, 6.46)).
    pub flyaway_bt_m: [f64; 3],
    /// Shape of every move (default `filtered-step`).
    pub shape: Shape,
}

impl Default for ReferenceParams {
    fn default() -> Self {
        Self {
            observation_bt_m: [-40.56, 60.96, 6.46],
            contact_bt_m: [-25.33, 0.0, 6.46],
            lateral_start_s: 50.0,
            lateral_duration_s: 60.0,
            forward_start_s: 125.0,
            forward_duration_s: 50.0,
            flyaway_start_s: 600.0,
            flyaway_duration_s: 50.0,
            flyaway_bt_m: [-40.56, 0.0, 6.46],
            shape: Shape::default(),
        }
    }
}

/// Reference position, velocity and acceleration in B_T.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePoint {
    /// Position, m.
    pub pos_bt_m: Vector3<f64>,
    /// Velocity, m/s.
    pub vel_bt_mps: Vector3<f64>,
    /// Acceleration, m/s^2.
    pub acc_bt_mps2: Vector3<f64>,
}

/// Why reference parameters are invalid.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ReferenceError {
    /// Durations must be positive and the moves must not overlap.
    #[error("reference moves must have positive durations and follow each other: lateral [{0}, {1}] s, forward [{2}, {3}] s, fly-away from {4} s")]
    Schedule(f64, f64, f64, f64, f64),
}

/// The reference trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Its parameters.
    pub params: ReferenceParams,
    /// The moves: (start s, duration s, from, to).
    legs: [(f64, f64, Vector3<f64>, Vector3<f64>); 3],
}

/// Step response of 1/(T s + 1)^2 at `tau` = (t - t0) / T and its first two derivatives
/// in tau: 1 - (1 + tau) e^-tau, tau e^-tau, (1 - tau) e^-tau (zero before the step).
fn filtered_step(tau: f64) -> (f64, f64, f64) {
    if tau <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let e = (-tau).exp();
    (1.0 - (1.0 + tau) * e, tau * e, (1.0 - tau) * e)
}

/// Minimum-jerk blend and its first two derivatives in u.
fn min_jerk(u: f64) -> (f64, f64, f64) {
    let u = u.clamp(0.0, 1.0);
    let (u2, u3) = (u * u, u * u * u);
    (
        u3 * (10.0 - 15.0 * u + 6.0 * u2),
        30.0 * u2 * (1.0 - 2.0 * u + u2),
        60.0 * u * (1.0 - 3.0 * u + 2.0 * u2),
    )
}

impl Reference {
    /// Build and check the schedule.
    pub fn new(p: ReferenceParams) -> Result<Self, ReferenceError> {
        let lat_end = p.lateral_start_s + p.lateral_duration_s;
        let fwd_end = p.forward_start_s + p.forward_duration_s;
        let ok = p.lateral_start_s >= 0.0
            && p.lateral_duration_s > 0.0
            && p.forward_duration_s > 0.0
            && p.flyaway_duration_s > 0.0
            && p.forward_start_s >= lat_end
            && p.flyaway_start_s >= fwd_end;
        if !ok {
            return Err(ReferenceError::Schedule(
                p.lateral_start_s,
                lat_end,
                p.forward_start_s,
                fwd_end,
                p.flyaway_start_s,
            ));
        }
        let obs = Vector3::from(p.observation_bt_m);
        let contact = Vector3::from(p.contact_bt_m);
        // Lateral: to directly behind the tanker at the observation distance.
        let behind = Vector3::new(obs.x, contact.y, contact.z);
        Ok(Self {
            params: p,
            legs: [
                (p.lateral_start_s, p.lateral_duration_s, obs, behind),
                (p.forward_start_s, p.forward_duration_s, behind, contact),
                (
                    p.flyaway_start_s,
                    p.flyaway_duration_s,
                    contact,
                    Vector3::from(p.flyaway_bt_m),
                ),
            ],
        })
    }

    /// The paper's reference.
    #[must_use]
    pub fn paper() -> Self {
        Self::new(ReferenceParams::default()).expect("the paper's schedule is valid")
    }

    /// Position, velocity and acceleration at time `t_s`.
    #[must_use]
    pub fn at(&self, t_s: f64) -> ReferencePoint {
        match self.params.shape {
            Shape::MinJerk => self.min_jerk_at(t_s),
            Shape::FilteredStep => self.filtered_step_at(t_s),
        }
    }

    /// The filtered-step trajectory: the start point plus every move's filtered step.
    fn filtered_step_at(&self, t_s: f64) -> ReferencePoint {
        let mut p = ReferencePoint {
            pos_bt_m: self.legs[0].2,
            vel_bt_mps: Vector3::zeros(),
            acc_bt_mps2: Vector3::zeros(),
        };
        for &(t0, dur, from, to) in &self.legs {
            let tau_s = dur / FILTERED_STEP_DURATION_OVER_TAU;
            let (s, sd, sdd) = filtered_step((t_s - t0) / tau_s);
            let d = to - from;
            p.pos_bt_m += d * s;
            p.vel_bt_mps += d * (sd / tau_s);
            p.acc_bt_mps2 += d * (sdd / (tau_s * tau_s));
        }
        p
    }

    /// The minimum-jerk trajectory: the active move's blend.
    fn min_jerk_at(&self, t_s: f64) -> ReferencePoint {
        // The active leg is the last one that has started (or the first, before any).
        let leg = self
            .legs
            .iter()
            .rev()
            .find(|l| t_s >= l.0)
            .unwrap_or(&self.legs[0]);
        let (t0, dur, from, to) = *leg;
        let (s, sd, sdd) = min_jerk((t_s - t0) / dur);
        let d = to - from;
        let moving = t_s > t0 && t_s < t0 + dur;
        let (sd, sdd) = if moving { (sd, sdd) } else { (0.0, 0.0) };
        ReferencePoint {
            pos_bt_m: from + d * s,
            vel_bt_mps: d * (sd / dur),
            acc_bt_mps2: d * (sdd / (dur * dur)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn min_jerk() -> Reference {
        Reference::new(ReferenceParams {
            shape: Shape::MinJerk,
            ..ReferenceParams::default()
        })
        .unwrap()
    }

    #[test]
    fn paper_waypoints_are_met() {
        let r = min_jerk();
        assert_eq!(r.at(0.0).pos_bt_m, Vector3::new(-40.56, 60.96, 6.46));
        assert_eq!(r.at(49.0).pos_bt_m, Vector3::new(-40.56, 60.96, 6.46));
        assert_eq!(r.at(115.0).pos_bt_m, Vector3::new(-40.56, 0.0, 6.46));
        assert_eq!(r.at(200.0).pos_bt_m, Vector3::new(-25.33, 0.0, 6.46));
        assert_eq!(r.at(700.0).pos_bt_m, Vector3::new(-40.56, 0.0, 6.46));
    }

    /// C2: position, velocity and acceleration continuous across every blend boundary,
    /// and velocity/acceleration the derivatives of position.
    #[test]
    fn trajectory_is_c2_and_consistent() {
        let r = min_jerk();
        let h = 1e-6;
        for t in [50.0, 110.0, 125.0, 175.0, 600.0, 650.0] {
            let (a, b) = (r.at(t - h), r.at(t + h));
            assert!((a.pos_bt_m - b.pos_bt_m).norm() < 1e-9);
            assert!((a.vel_bt_mps - b.vel_bt_mps).norm() < 1e-6);
            assert!((a.acc_bt_mps2 - b.acc_bt_mps2).norm() < 1e-4);
        }
        for t in [60.0, 80.0, 140.0, 160.0, 620.0] {
            let h = 1e-4;
            let (a, m, b) = (r.at(t - h), r.at(t), r.at(t + h));
            let v_fd = (b.pos_bt_m - a.pos_bt_m) / (2.0 * h);
            let a_fd = (b.vel_bt_mps - a.vel_bt_mps) / (2.0 * h);
            assert!((v_fd - m.vel_bt_mps).norm() < 1e-7, "{t}");
            assert!((a_fd - m.acc_bt_mps2).norm() < 1e-7, "{t}");
        }
    }

    /// Scenario files give only what they change; unknown keys are rejected by name.
    #[test]
    fn scenario_toml_overrides_defaults_and_rejects_typos() {
        let p: ReferenceParams = toml::from_str("flyaway_start_s = 400.0").unwrap();
        assert_eq!(p.flyaway_start_s, 400.0);
        assert_eq!(p.contact_bt_m, ReferenceParams::default().contact_bt_m);
        let e = toml::from_str::<ReferenceParams>("fly_away_start_s = 400.0")
            .unwrap_err()
            .to_string();
        assert!(e.contains("fly_away_start_s"), "{e}");
    }

    #[test]
    fn overlapping_moves_are_rejected() {
        let p = ReferenceParams {
            forward_start_s: 100.0,
            ..ReferenceParams::default()
        };
        let e = Reference::new(p).unwrap_err().to_string();
        assert!(e.contains("lateral [50, 110]"), "{e}");
    }

    /// The filtered step: at rest exactly at the observation point before the first move,
    /// velocity continuous and acceleration jumping to Delta / T^2 where a move starts
    /// (the paper's z spikes), velocity and acceleration the derivatives of position, and
    /// 98.3 % of each move done at its stated duration.
    #[test]
    fn filtered_step_starts_with_an_acceleration_jump_and_settles() {
        let r = Reference::paper();
        assert_eq!(r.params.shape, Shape::FilteredStep);
        let obs = Vector3::from(r.params.observation_bt_m);
        assert_eq!(r.at(50.0).pos_bt_m, obs);
        let h = 1e-6;
        let (a, b) = (r.at(50.0 - h), r.at(50.0 + h));
        assert!((a.vel_bt_mps - b.vel_bt_mps).norm() < 1e-6);
        let tau = 60.0 / FILTERED_STEP_DURATION_OVER_TAU;
        let jump = (b.acc_bt_mps2 - a.acc_bt_mps2).y;
        assert!((jump - (0.0 - 60.96) / (tau * tau)).abs() < 1e-4, "{jump}");
        for t in [60.0, 80.0, 140.0, 160.0] {
            let h = 1e-4;
            let (a, m, b) = (r.at(t - h), r.at(t), r.at(t + h));
            assert!(((b.pos_bt_m - a.pos_bt_m) / (2.0 * h) - m.vel_bt_mps).norm() < 1e-7);
            assert!(((b.vel_bt_mps - a.vel_bt_mps) / (2.0 * h) - m.acc_bt_mps2).norm() < 1e-7);
        }
        let done = (r.at(110.0).pos_bt_m.y - obs.y) / (0.0 - obs.y);
        assert!(
            (done - (1.0 - 7.0 * (-6.0f64).exp())).abs() < 1e-12,
            "{done}"
        );
        let contact = Vector3::from(r.params.contact_bt_m);
        assert!((r.at(600.0).pos_bt_m - contact).norm() < 1e-9);
    }
}
