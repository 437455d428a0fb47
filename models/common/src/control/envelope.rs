//! The flight envelope the scheduled controllers are valid in, and its check.
//!
//! Both autopilots trim at the commanded condition from a table that covers this envelope
//! ([`super::trim_table`]) and schedule their gains over it from the paper's four design
//! points ([`super::envelope_lqi`]). Outside it no trim was computed and no closed loop
//! was checked, so a scenario that commands a condition outside is refused when it loads.
//!
//! - Airspeed 180..220 m/s: the paper's two design speeds (180, 200) and 20 m/s above,
//!   where the tanker and the receiver still trim with every surface and the throttle
//!   inside its limits (trimmed on a 5 m/s grid at design time, any failure is an error).
//! - Yaw rate -3..+3 deg/s: both of the paper's turn rates (1.7, 2.2 deg/s) with margin;
//!   at 220 m/s and 3 deg/s the coordinated bank is 49.6 deg (load factor 1.54).
//! - Altitude 6010..8010 m: every trim is computed at the paper's 7010 m; 1000 m either
//!   side changes the density by about 10 %, which the integrators take up (the trims
//!   are then off by that much, the gains barely change).
//!
//! The closed loops are checked for stability over this envelope (corners and the
//! paper's turn rates, both directions) in the tanker's and the receiver's tests.

/// A rectangular envelope in airspeed, yaw rate and altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// Airspeed range, m/s.
    pub airspeed_mps: [f64; 2],
    /// Largest |yaw rate|, rad/s (left and right turns alike).
    pub max_yaw_rate_radps: f64,
    /// Altitude range, m.
    pub altitude_m: [f64; 2],
}

/// The envelope of refuel's scheduled autopilots (module docs).
pub const ENVELOPE: Envelope = Envelope {
    airspeed_mps: [180.0, 220.0],
    max_yaw_rate_radps: 3.0 * std::f64::consts::PI / 180.0,
    altitude_m: [6010.0, 8010.0],
};

/// A commanded condition outside the envelope: what, the value and the limits, in the
/// units a scenario file uses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{value} {unit} is outside the scheduling envelope of the controllers: allowed {lo} ..= {hi} {unit}")]
pub struct OutsideEnvelope {
    /// The offending value.
    pub value: f64,
    /// Lower limit.
    pub lo: f64,
    /// Upper limit.
    pub hi: f64,
    /// Unit as written in scenario files (`m/s`, `deg/s`, `m`).
    pub unit: &'static str,
}

fn within(value: f64, lo: f64, hi: f64, unit: &'static str) -> Result<(), OutsideEnvelope> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(OutsideEnvelope {
            value,
            lo,
            hi,
            unit,
        })
    }
}

impl Envelope {
    /// Checks an airspeed, m/s.
    pub fn check_airspeed_mps(&self, v: f64) -> Result<(), OutsideEnvelope> {
        within(v, self.airspeed_mps[0], self.airspeed_mps[1], "m/s")
    }

    /// Checks a yaw rate given in deg/s (signed: negative is a left turn).
    pub fn check_yaw_rate_dps(&self, r_dps: f64) -> Result<(), OutsideEnvelope> {
        let m = self.max_yaw_rate_radps.to_degrees();
        within(r_dps, -m, m, "deg/s")
    }

    /// Checks an altitude, m.
    pub fn check_altitude_m(&self, h: f64) -> Result<(), OutsideEnvelope> {
        within(h, self.altitude_m[0], self.altitude_m[1], "m")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_inclusive_and_named() {
        assert!(ENVELOPE.check_airspeed_mps(180.0).is_ok());
        assert!(ENVELOPE.check_airspeed_mps(220.0).is_ok());
        assert!(ENVELOPE.check_yaw_rate_dps(-3.0).is_ok());
        let e = ENVELOPE.check_yaw_rate_dps(3.5).unwrap_err().to_string();
        assert_eq!(
            e,
            "3.5 deg/s is outside the scheduling envelope of the controllers: allowed -3 ..= 3 deg/s"
        );
        let e = ENVELOPE.check_airspeed_mps(230.0).unwrap_err().to_string();
        assert!(e.contains("allowed 180 ..= 220 m/s"), "{e}");
        assert!(ENVELOPE.check_altitude_m(f64::NAN).is_err());
    }
}
