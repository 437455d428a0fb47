//! Tanker parameters, deserialised from `data/aircraft/kc135r.toml`.
//!
//! Every number in the data file carries its source and S/C/E tag beside it. Inside, SI
//! units and radians; the file speaks degrees where the paper does (surface limits,
//! thrust inclination), and the conversion is a method here.

use refuel_models::data_file::{self, Location};
use serde::Deserialize;
use std::path::Path;

/// The repository's KC-135R data file, embedded at compile time.
pub const KC135R_TOML: &str = include_str!("../../../data/aircraft/kc135r.toml");

/// Reference geometry.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Wing reference area S, m^2.
    pub wing_area_m2: f64,
    /// Wing span b, m.
    pub span_m: f64,
    /// Mean aerodynamic chord c, m.
    pub mean_chord_m: f64,
    /// Arm from the c.g. to the horizontal-tail aerodynamic centre, m (tail vortex position).
    pub tail_arm_m: f64,
}

/// Mass and inertia (body axes; the x-z plane is the plane of symmetry).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassProps {
    /// Mass m_T, kg.
    pub mass_kg: f64,
    /// Roll inertia Ixx, kg m^2.
    pub ixx_kgm2: f64,
    /// Pitch inertia Iyy, kg m^2.
    pub iyy_kgm2: f64,
    /// Yaw inertia Izz, kg m^2.
    pub izz_kgm2: f64,
    /// Product of inertia Ixz, kg m^2 (the inertia matrix holds -Ixz off the diagonal).
    pub ixz_kgm2: f64,
}

/// Engine: first order in throttle with constant maximum thrust (paper Sec. II).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Engine {
    /// Total static sea-level thrust, N.
    pub static_thrust_n: f64,
    /// Usable fraction of static thrust at the refuelling condition, 1.
    pub altitude_thrust_fraction: f64,
    /// Engine time constant, s.
    pub time_constant_s: f64,
    /// Thrust inclination delta_T above body x, deg (Eq. 2's P_T).
    pub inclination_deg: f64,
    /// Thrust-line offset Delta_z_T below the c.g. (body z), m; gives pitching moment T Delta_z_T cos(delta_T).
    pub moment_arm_z_m: f64,
}

/// Constant nondimensional stability and control derivatives, per radian.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Aero {
    /// CL0.
    pub c_lift_0: f64,
    /// CL_alpha.
    pub c_lift_alpha: f64,
    /// CL_alpha_dot (with alpha_dot c / 2V).
    pub c_lift_alpha_dot: f64,
    /// CL_q (with q c / 2V).
    pub c_lift_q: f64,
    /// CL_delta_e.
    pub c_lift_de: f64,
    /// CD0.
    pub c_drag_0: f64,
    /// Oswald efficiency e of the induced drag CL^2 / (pi e AR).
    pub oswald_e: f64,
    /// Cm0.
    pub c_pitch_0: f64,
    /// Cm_alpha.
    pub c_pitch_alpha: f64,
    /// Cm_alpha_dot (with alpha_dot c / 2V).
    pub c_pitch_alpha_dot: f64,
    /// Cm_q (with q c / 2V).
    pub c_pitch_q: f64,
    /// Cm_delta_e.
    pub c_pitch_de: f64,
    /// CY_beta.
    pub c_side_beta: f64,
    /// CY_delta_r.
    pub c_side_dr: f64,
    /// Cl_beta (rolling moment).
    pub c_roll_beta: f64,
    /// Cl_p (with p b / 2V).
    pub c_roll_p: f64,
    /// Cl_r (with r b / 2V).
    pub c_roll_r: f64,
    /// Cl_delta_a.
    pub c_roll_da: f64,
    /// Cl_delta_r.
    pub c_roll_dr: f64,
    /// Cn_beta (yawing moment).
    pub c_yaw_beta: f64,
    /// Cn_p (with p b / 2V).
    pub c_yaw_p: f64,
    /// Cn_r (with r b / 2V).
    pub c_yaw_r: f64,
    /// Cn_delta_a.
    pub c_yaw_da: f64,
    /// Cn_delta_r.
    pub c_yaw_dr: f64,
}

/// Control-surface saturation limits, deg (symmetric).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Aileron limit, deg.
    pub aileron_deg: f64,
    /// Elevator limit, deg.
    pub elevator_deg: f64,
    /// Rudder limit, deg.
    pub rudder_deg: f64,
}

/// The fuel the tanker gives away through its boom (issue 13, beyond the paper).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fuel {
    /// Largest boom offload rate, kg/s (a receiver's requested rate must not exceed it).
    pub boom_max_rate_kgps: f64,
    /// Centroid of the tanks the offload is drawn from, body axes from the c.g., m.
    pub tank_centroid_m: [f64; 3],
    /// Half the lateral distance between the two tanks, m.
    pub tank_half_span_m: f64,
}

impl Fuel {
    /// The tanks as the mass model takes them.
    #[must_use]
    pub fn tanks(&self) -> refuel_models::mass::FuelTanks {
        refuel_models::mass::FuelTanks {
            tank_centroid_m: self.tank_centroid_m,
            tank_half_span_m: self.tank_half_span_m,
        }
    }
}

/// All tanker parameters.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TankerParams {
    /// Reference geometry.
    pub geometry: Geometry,
    /// Mass and inertia.
    pub mass: MassProps,
    /// Engine.
    pub engine: Engine,
    /// Aerodynamic derivatives.
    pub aero: Aero,
    /// Surface limits.
    pub limits: Limits,
    /// The boom and the tanks the offload comes from.
    pub fuel: Fuel,
}

/// Why a parameter file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    /// The file could not be read (or is not UTF-8: then `origin` carries the line and key
    /// of the first bad byte).
    #[error("cannot read tanker parameter file {origin}: {source}")]
    Io {
        /// The file.
        origin: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The TOML did not parse into [`TankerParams`] (unknown or missing key, wrong type).
    #[error("tanker parameter file {origin}{at}: {}", source.message())]
    Parse {
        /// The file.
        origin: String,
        /// Line and dotted key of the error.
        at: Location,
        /// The TOML error.
        source: Box<toml::de::Error>,
    },
    /// A value is outside its physical range.
    #[error("tanker parameter file {origin}: {key} = {value} is outside {limits}")]
    Range {
        /// The file, `file:line` once the key is located in it.
        origin: String,
        /// Dotted key, e.g. `mass.mass_kg`.
        key: &'static str,
        /// The offending value.
        value: f64,
        /// The allowed range, in words.
        limits: &'static str,
    },
    /// A number is not finite (`nan`, `inf`): no parameter may be.
    #[error("tanker parameter file {origin}: {key} = {value} is not finite")]
    NotFinite {
        /// The file and line.
        origin: String,
        /// Dotted key (`aero.c_yaw_da`, `design.speeds[1]`).
        key: String,
        /// The value.
        value: f64,
    },
}

impl ParamsError {
    /// A range error's file gains the key's line in `text`.
    fn located(self, text: &str) -> Self {
        match self {
            Self::Range {
                origin,
                key,
                value,
                limits,
            } => Self::Range {
                origin: data_file::at_key(&origin, text, key),
                key,
                value,
                limits,
            },
            other => other,
        }
    }
}

impl TankerParams {
    /// The repository's KC-135R parameters ([`KC135R_TOML`]).
    ///
    /// # Panics
    /// Never for the committed file (a test checks it parses).
    #[must_use]
    pub fn kc135r() -> Self {
        Self::from_toml_str(KC135R_TOML, "data/aircraft/kc135r.toml")
            .expect("the committed KC-135R data file is valid")
    }

    /// Read and check a parameter file.
    pub fn from_file(path: &Path) -> Result<Self, ParamsError> {
        let origin = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| ParamsError::Io {
            origin: origin.clone(),
            source,
        })?;
        let text = data_file::utf8_text(bytes).map_err(|(at, source)| ParamsError::Io {
            origin: format!("{origin}{at}"),
            source,
        })?;
        Self::from_toml_str(&text, &origin)
    }

    /// Parse and check TOML text; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ParamsError> {
        let p: Self = toml::from_str(text).map_err(|e| ParamsError::Parse {
            origin: origin.to_owned(),
            at: data_file::locate_error(text, &e),
            source: Box::new(e),
        })?;
        p.check(origin).map_err(|e| e.located(text))?;
        if let Ok(Some(f)) = data_file::first_non_finite(text) {
            return Err(ParamsError::NotFinite {
                origin: format!("{origin}:{}", f.line),
                key: f.key,
                value: f.value,
            });
        }
        Ok(p)
    }

    fn check(&self, origin: &str) -> Result<(), ParamsError> {
        let pos = |v: f64| v > 0.0 && v.is_finite();
        let in_range = |v: f64, lo: f64, hi: f64| v > lo && v <= hi;
        let (g, m, e, a, l) = (
            &self.geometry,
            &self.mass,
            &self.engine,
            &self.aero,
            &self.limits,
        );
        let positive = "(0, inf)";
        let f = &self.fuel;
        let checks: [(&'static str, f64, bool, &'static str); 18] = [
            (
                "fuel.boom_max_rate_kgps",
                f.boom_max_rate_kgps,
                pos(f.boom_max_rate_kgps),
                positive,
            ),
            (
                "fuel.tank_half_span_m",
                f.tank_half_span_m,
                f.tank_half_span_m >= 0.0 && f.tank_half_span_m <= g.span_m / 2.0,
                "[0, span / 2]",
            ),
            (
                "geometry.wing_area_m2",
                g.wing_area_m2,
                pos(g.wing_area_m2),
                positive,
            ),
            ("geometry.span_m", g.span_m, pos(g.span_m), positive),
            (
                "geometry.mean_chord_m",
                g.mean_chord_m,
                pos(g.mean_chord_m),
                positive,
            ),
            (
                "geometry.tail_arm_m",
                g.tail_arm_m,
                pos(g.tail_arm_m),
                positive,
            ),
            ("mass.mass_kg", m.mass_kg, pos(m.mass_kg), positive),
            ("mass.ixx_kgm2", m.ixx_kgm2, pos(m.ixx_kgm2), positive),
            ("mass.iyy_kgm2", m.iyy_kgm2, pos(m.iyy_kgm2), positive),
            ("mass.izz_kgm2", m.izz_kgm2, pos(m.izz_kgm2), positive),
            (
                "engine.static_thrust_n",
                e.static_thrust_n,
                pos(e.static_thrust_n),
                positive,
            ),
            (
                "engine.altitude_thrust_fraction",
                e.altitude_thrust_fraction,
                in_range(e.altitude_thrust_fraction, 0.0, 1.0),
                "(0, 1]",
            ),
            (
                "engine.time_constant_s",
                e.time_constant_s,
                pos(e.time_constant_s),
                positive,
            ),
            (
                "engine.inclination_deg",
                e.inclination_deg,
                e.inclination_deg.abs() <= 30.0,
                "[-30, 30] deg",
            ),
            (
                "aero.oswald_e",
                a.oswald_e,
                in_range(a.oswald_e, 0.0, 1.0),
                "(0, 1]",
            ),
            (
                "limits.aileron_deg",
                l.aileron_deg,
                in_range(l.aileron_deg, 0.0, 90.0),
                "(0, 90] deg",
            ),
            (
                "limits.elevator_deg",
                l.elevator_deg,
                in_range(l.elevator_deg, 0.0, 90.0),
                "(0, 90] deg",
            ),
            (
                "limits.rudder_deg",
                l.rudder_deg,
                in_range(l.rudder_deg, 0.0, 90.0),
                "(0, 90] deg",
            ),
        ];
        for (key, value, ok, limits) in checks {
            if !ok {
                return Err(ParamsError::Range {
                    origin: origin.to_owned(),
                    key,
                    value,
                    limits,
                });
            }
        }
        // Ixz^2 < Ixx Izz keeps the inertia matrix positive definite.
        if self.mass.ixz_kgm2.powi(2) >= self.mass.ixx_kgm2 * self.mass.izz_kgm2 {
            return Err(ParamsError::Range {
                origin: origin.to_owned(),
                key: "mass.ixz_kgm2",
                value: self.mass.ixz_kgm2,
                limits: "(-sqrt(Ixx Izz), sqrt(Ixx Izz))",
            });
        }
        Ok(())
    }

    /// Aspect ratio b^2 / S.
    #[must_use]
    pub fn aspect_ratio(&self) -> f64 {
        self.geometry.span_m.powi(2) / self.geometry.wing_area_m2
    }

    /// Induced-drag factor K = 1 / (pi e AR).
    #[must_use]
    pub fn induced_drag_factor(&self) -> f64 {
        1.0 / (std::f64::consts::PI * self.aero.oswald_e * self.aspect_ratio())
    }

    /// Maximum thrust at the refuelling condition T_max, N.
    #[must_use]
    pub fn max_thrust_n(&self) -> f64 {
        self.engine.static_thrust_n * self.engine.altitude_thrust_fraction
    }

    /// Thrust inclination delta_T, rad.
    #[must_use]
    pub fn thrust_inclination_rad(&self) -> f64 {
        self.engine.inclination_deg.to_radians()
    }

    /// Surface limits (aileron, elevator, rudder), rad.
    #[must_use]
    pub fn surface_limits_rad(&self) -> [f64; 3] {
        [
            self.limits.aileron_deg.to_radians(),
            self.limits.elevator_deg.to_radians(),
            self.limits.rudder_deg.to_radians(),
        ]
    }

    /// Inverse inertia matrix I_T^-1, 1/(kg m^2).
    ///
    /// # Panics
    /// Never after [`Self::from_toml_str`]: it checks Ixz^2 < Ixx Izz (positive definite).
    #[must_use]
    pub fn inertia_inverse(&self) -> nalgebra::Matrix3<f64> {
        self.inertia()
            .try_inverse()
            .expect("inertia checked positive definite")
    }

    /// Inertia matrix I_T in B_T, kg m^2.
    #[must_use]
    pub fn inertia(&self) -> nalgebra::Matrix3<f64> {
        let m = &self.mass;
        nalgebra::Matrix3::new(
            m.ixx_kgm2,
            0.0,
            -m.ixz_kgm2,
            0.0,
            m.iyy_kgm2,
            0.0,
            -m.ixz_kgm2,
            0.0,
            m.izz_kgm2,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn committed_file_parses_and_gives_model_data_values() {
        let p = TankerParams::kc135r();
        assert!((p.aspect_ratio() - 7.04).abs() < 0.01);
        assert!((p.max_thrust_n() - 173_250.0).abs() < 1.0);
        assert_eq!(p.surface_limits_rad()[1], 20f64.to_radians());
    }

    #[test]
    fn unknown_key_is_rejected_with_its_name() {
        let text = KC135R_TOML.replace("[limits]", "[limits]\nflap_deg = 3.0");
        let err = TankerParams::from_toml_str(&text, "x.toml").unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("x.toml") && msg.contains("flap_deg"), "{msg}");
    }

    #[test]
    fn out_of_range_value_names_file_key_and_limits() {
        let text = KC135R_TOML.replace("mass_kg = 120000.0", "mass_kg = -5.0");
        let err = TankerParams::from_toml_str(&text, "bad.toml").unwrap_err();
        let line = 1 + text.lines().position(|l| l.starts_with("mass_kg")).unwrap();
        assert_eq!(
            err.to_string(),
            format!("tanker parameter file bad.toml:{line}: mass.mass_kg = -5 is outside (0, inf)")
        );
    }
}
