//! The autopilot design dump behind `refuel design tanker [--json]`.
//!
//! JSON: `{"points":[{"V":..,"psi_dot":..,"trim":{..},"A":[[..]],"B":[[..]],"Q":[[..]],"R":[[..]],"K":[[..]]}]}`
//! with one point per grid node, ordered (V, psi_dot) = (180, 0), (180, 1.7), (200, 0),
//! (200, 1.7). V in m/s, psi_dot in rad/s; A (13 x 13), B (13 x 4) are the augmented
//! matrices the gains were designed on, rows and columns in the order of
//! [`crate::linearise::DESIGN_STATE_NAMES`] then the integrals of the errors in
//! [`crate::linearise::OUTPUT_NAMES`]; inputs in [`crate::linearise::INPUT_NAMES`] order;
//! K (4 x 13) is the full gain with u = -K x. SI units, radians.

use crate::autopilot::{AutopilotDesign, DesignPoint};
use crate::linearise::{DESIGN_STATE_NAMES, INPUT_NAMES, OUTPUT_NAMES};
use serde::Serialize;
use std::fmt::Write as _;

/// The trim of one design point (SI units, radians).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrimReport {
    /// Airspeed, m/s.
    pub airspeed_mps: f64,
    /// Altitude, m.
    pub altitude_m: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate_radps: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Sideslip, rad.
    pub beta_rad: f64,
    /// Roll rate, rad/s.
    pub p_radps: f64,
    /// Pitch rate, rad/s.
    pub q_radps: f64,
    /// Yaw rate (body), rad/s.
    pub r_radps: f64,
    /// Bank, rad.
    pub phi_rad: f64,
    /// Pitch, rad.
    pub theta_rad: f64,
    /// Thrust, N.
    pub thrust_n: f64,
    /// Aileron, rad.
    pub aileron_rad: f64,
    /// Elevator, rad.
    pub elevator_rad: f64,
    /// Rudder, rad.
    pub rudder_rad: f64,
    /// Throttle, 1.
    pub throttle: f64,
    /// Scaled trim residual (infinity norm).
    pub residual: f64,
}

/// One design point of the report.
pub type ReportPoint = refuel_models::control::report::ReportPoint<TrimReport>;

/// The whole design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignReport {
    /// One entry per grid point.
    pub points: Vec<ReportPoint>,
}

fn point(p: &DesignPoint) -> ReportPoint {
    let t = &p.trim;
    let s = &t.state;
    ReportPoint::new(
        t.condition.airspeed_mps,
        t.condition.yaw_rate_radps,
        TrimReport {
            airspeed_mps: s.airspeed_mps(),
            altitude_m: s.altitude_m(),
            yaw_rate_radps: t.condition.yaw_rate_radps,
            alpha_rad: s.alpha_rad(),
            beta_rad: s.beta_rad(),
            p_radps: s.omega_bt_radps().x,
            q_radps: s.omega_bt_radps().y,
            r_radps: s.omega_bt_radps().z,
            phi_rad: s.phi_rad(),
            theta_rad: s.theta_rad(),
            thrust_n: s.thrust_n(),
            aileron_rad: t.input.aileron_rad,
            elevator_rad: t.input.elevator_rad,
            rudder_rad: t.input.rudder_rad,
            throttle: t.input.throttle,
            residual: t.residual,
        },
        &p.lqi,
    )
}

impl DesignReport {
    /// The report of a design.
    #[must_use]
    pub fn new(design: &AutopilotDesign) -> Self {
        Self {
            points: design.points.iter().flatten().map(point).collect(),
        }
    }

    /// Compact JSON.
    ///
    /// # Panics
    /// Never: every field is a finite number or a string-free structure.
    #[must_use]
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("the report serialises")
    }

    /// A readable text table: per point the trim (degrees at this edge), the
    /// design's quality figures and the gain K with named rows and columns.
    #[must_use]
    pub fn table(&self) -> String {
        let mut out = String::new();
        let cols: Vec<String> = DESIGN_STATE_NAMES
            .iter()
            .map(|s| (*s).to_owned())
            .chain(OUTPUT_NAMES.iter().map(|s| format!("int_{s}")))
            .collect();
        for p in &self.points {
            let t = &p.trim;
            let _ = writeln!(
                out,
                "== V = {:.1} m/s, psi_dot = {:.2} deg/s, h = {:.0} m ==",
                p.v,
                p.psi_dot.to_degrees(),
                t.altitude_m
            );
            let _ = writeln!(
                out,
                "trim: alpha {:.3} deg, beta {:.3} deg, phi {:.3} deg, theta {:.3} deg, p/q/r {:.4}/{:.4}/{:.4} deg/s",
                t.alpha_rad.to_degrees(),
                t.beta_rad.to_degrees(),
                t.phi_rad.to_degrees(),
                t.theta_rad.to_degrees(),
                t.p_radps.to_degrees(),
                t.q_radps.to_degrees(),
                t.r_radps.to_degrees()
            );
            let _ = writeln!(
                out,
                "      thrust {:.1} kN, throttle {:.4}, aileron {:.3} deg, elevator {:.3} deg, rudder {:.3} deg, residual {:.1e}",
                t.thrust_n / 1e3,
                t.throttle,
                t.aileron_rad.to_degrees(),
                t.elevator_rad.to_degrees(),
                t.rudder_rad.to_degrees(),
                t.residual
            );
            let _ = writeln!(
                out,
                "LQI: Riccati residual / ||Q|| {:.1e}, slowest closed-loop eigenvalue real part {:.4} 1/s",
                p.riccati_relative_residual, p.closed_loop_max_real
            );
            let _ = write!(out, "K (u = -K x) {:>9}", "");
            for c in &cols {
                let _ = write!(out, "{c:>12}");
            }
            let _ = writeln!(out);
            for (name, row) in INPUT_NAMES.iter().zip(&p.k) {
                let _ = write!(out, "  {name:<20}");
                for v in row {
                    let _ = write!(out, "{v:>12.3e}");
                }
                let _ = writeln!(out);
            }
            let _ = writeln!(out);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::autopilot::NZ;
    use crate::params::TankerParams;
    use nalgebra::DMatrix;
    use serde_json::Value;

    fn matrix(v: &Value, rows: usize, cols: usize) -> DMatrix<f64> {
        let r = v.as_array().unwrap();
        assert_eq!(r.len(), rows);
        DMatrix::from_fn(rows, cols, |i, j| {
            let row = r[i].as_array().unwrap();
            assert_eq!(row.len(), cols);
            row[j].as_f64().unwrap()
        })
    }

    /// The JSON has exactly the documented shape, and its own A, B, K close a stable loop
    /// with u = -K x.
    #[test]
    fn json_has_the_documented_shape_and_a_stable_loop() {
        let p = TankerParams::kc135r();
        let d = AutopilotDesign::paper(&p).unwrap();
        let json: Value = serde_json::from_str(&DesignReport::new(&d).to_json()).unwrap();
        let obj = json.as_object().unwrap();
        assert_eq!(obj.keys().collect::<Vec<_>>(), ["points"]);
        let pts = obj["points"].as_array().unwrap();
        assert_eq!(pts.len(), 4);
        let expect: [(f64, f64); 4] = [(180.0, 0.0), (180.0, 1.7), (200.0, 0.0), (200.0, 1.7)];
        for (pt, (v, r)) in pts.iter().zip(expect) {
            let mut keys: Vec<_> = pt.as_object().unwrap().keys().cloned().collect();
            keys.sort();
            assert_eq!(keys, ["A", "B", "K", "Q", "R", "V", "psi_dot", "trim"]);
            assert_eq!(pt["V"].as_f64().unwrap(), v);
            assert!((pt["psi_dot"].as_f64().unwrap() - r.to_radians()).abs() < 1e-15);
            let a = matrix(&pt["A"], NZ, NZ);
            let b = matrix(&pt["B"], NZ, 4);
            let k = matrix(&pt["K"], 4, NZ);
            matrix(&pt["Q"], NZ, NZ);
            matrix(&pt["R"], 4, 4);
            let max_re = (&a - &b * &k)
                .complex_eigenvalues()
                .iter()
                .map(|e| e.re)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(max_re < 0.0, "{max_re}");
            assert!(pt["trim"]["residual"].as_f64().unwrap() < 1e-8);
        }
    }

    #[test]
    fn table_names_every_point_input_and_state() {
        let p = TankerParams::kc135r();
        let t = DesignReport::new(&AutopilotDesign::paper(&p).unwrap()).table();
        assert_eq!(t.matches("== V = ").count(), 4);
        assert!(t.contains("V = 200.0 m/s, psi_dot = 1.70 deg/s"));
        for name in INPUT_NAMES.iter().chain(&["int_psi_dot", "theta"]) {
            assert!(t.contains(name), "{name}");
        }
    }
}
