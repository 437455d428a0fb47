//! Receiver parameters, read from `data/aircraft/ice.toml`.
//!
//! Every number in the data file carries its source and tag (S/C/E) beside it. Angles are
//! degrees in the file and radians through the accessor methods.
//!
//! The six controls (paper Sec. III):
//! - **elevon**: the single elevon variable is the *antisymmetric* elevon, i.e. the roll
//!   effector (Cl, small adverse Cn). The paper's case 3 narrative says pitch comes from
//!   thrust vectoring when the pitch flap is stuck, so the elevon cannot be a pitch
//!   effector; making it antisymmetric is the only reading consistent with that.
//! - **pitch flap**: symmetric trailing-edge body flap, the pitch effector (Cm, small CL).
//! - **clamshell**: split drag effector replacing the rudder (Cn, some Cl, CD ~ delta^2).
//! - **delta_y, delta_z**: thrust-vector angles to the x-y and x-z planes of B_R.
//! - **throttle**: 0..1 of the constant maximum thrust, through a first-order engine.

use refuel_models::data_file::{self, Location};
use serde::Deserialize;
use std::path::Path;

/// Why parameters could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    /// The file could not be read (or is not UTF-8: then `path` carries the line and key of
    /// the first bad byte).
    #[error("cannot read receiver parameters {path}: {source}")]
    Io {
        /// File path.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The TOML did not parse or did not match the schema.
    #[error("invalid receiver parameters in {path}{at}: {}", source.message())]
    Toml {
        /// File path.
        path: String,
        /// Line and dotted key of the error.
        at: Location,
        /// The parse error.
        source: Box<toml::de::Error>,
    },
    /// A value is outside its physical range.
    #[error("receiver parameter file {path}: {key} = {value} is out of range: {limits}")]
    Range {
        /// File path, `file:line` once the key is located in it.
        path: String,
        /// Dotted key.
        key: &'static str,
        /// Offending value.
        value: f64,
        /// The allowed range, in words.
        limits: &'static str,
    },
    /// A number is not finite (`nan`, `inf`): no parameter may be.
    #[error("receiver parameter file {path}: {key} = {value} is not finite")]
    NotFinite {
        /// File path and line.
        path: String,
        /// Dotted key (`aero.cm_q`, `controller.state_scale[3]`).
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
                path,
                key,
                value,
                limits,
            } => Self::Range {
                path: data_file::at_key(&path, text, key),
                key,
                value,
                limits,
            },
            other => other,
        }
    }
}

/// Mass and inertia.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassParams {
    /// Mass, kg (E).
    pub mass_kg: f64,
    /// Roll inertia, kg m^2 (E).
    pub ixx_kgm2: f64,
    /// Pitch inertia, kg m^2 (E).
    pub iyy_kgm2: f64,
    /// Yaw inertia, kg m^2 (E).
    pub izz_kgm2: f64,
    /// Product of inertia, kg m^2 (E).
    pub ixz_kgm2: f64,
}

/// Reference geometry.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryParams {
    /// Wing reference area S, m^2 (E).
    pub wing_area_m2: f64,
    /// Span b, m (E).
    pub span_m: f64,
    /// Mean aerodynamic chord c, m (E).
    pub chord_m: f64,
    /// Nozzle position on the body x axis from the c.g., m (negative: aft) (E).
    pub nozzle_x_m: f64,
    /// Quarter-chord sweep of the wing, deg (C from an E leading-edge sweep and taper).
    pub wing_sweep_deg: f64,
    /// Wing dihedral, deg (E).
    pub wing_dihedral_deg: f64,
    /// Distance from the c.g. aft to the wing's aerodynamic centre, m (C: the static
    /// margin -Cm_alpha / CL_alpha of the chord).
    pub ac_aft_of_cg_m: f64,
    /// Spanwise station of the mean aerodynamic chord over the semi-span (C from the taper).
    pub mac_station_over_semispan: f64,
}

/// First-order engine with constant maximum thrust (paper Sec. III).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineParams {
    /// Maximum thrust, N (E).
    pub max_thrust_n: f64,
    /// Engine time constant, s (E).
    pub time_constant_s: f64,
}

/// Constant nondimensional stability and control derivatives (paper Sec. III: constant
/// derivatives). Forces in wind axes, moments in body axes about the c.g.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroParams {
    /// Lift coefficient at zero alpha and deflections, 1 (E).
    pub cl0: f64,
    /// Lift slope, per rad (E).
    pub cl_alpha: f64,
    /// Lift due to pitch rate, per unit q c / 2V (E).
    pub cl_q: f64,
    /// Lift due to pitch flap, per rad (E).
    pub cl_pitch_flap: f64,
    /// Zero-lift drag coefficient, 1 (E).
    pub cd0: f64,
    /// Induced drag factor K in CD = CD0 + K CL^2, 1 (C from e and AR).
    pub k_induced: f64,
    /// Clamshell drag, per rad^2: CD += cd_clamshell2 delta_c^2 (E).
    pub cd_clamshell2: f64,
    /// Side force due to sideslip, per rad (E).
    pub cy_beta: f64,
    /// Rolling moment due to sideslip, per rad (E).
    pub cl_beta: f64,
    /// Roll damping, per unit p b / 2V (E).
    pub cl_p: f64,
    /// Rolling moment due to yaw rate, per unit r b / 2V (E).
    pub cl_r: f64,
    /// Rolling moment due to the antisymmetric elevon, per rad (E).
    pub cl_elevon: f64,
    /// Rolling moment due to the clamshell, per rad (E).
    pub cl_clamshell: f64,
    /// Pitching moment at zero alpha and deflections, 1 (E).
    pub cm0: f64,
    /// Pitch stiffness, per rad (E).
    pub cm_alpha: f64,
    /// Pitch damping, per unit q c / 2V (E).
    pub cm_q: f64,
    /// Pitching moment due to pitch flap, per rad (E).
    pub cm_pitch_flap: f64,
    /// Directional stability, per rad (E).
    pub cn_beta: f64,
    /// Yawing moment due to roll rate, per unit p b / 2V (E).
    pub cn_p: f64,
    /// Yaw damping, per unit r b / 2V (E).
    pub cn_r: f64,
    /// Yawing moment due to the antisymmetric elevon, per rad (E).
    pub cn_elevon: f64,
    /// Yawing moment due to the clamshell, per rad (E).
    pub cn_clamshell: f64,
}

/// Actuator limits (paper Sec. III, S) and the servo model (E). Degrees in the file.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorParams {
    /// Time constant of every surface and nozzle servo, s (E).
    pub servo_time_constant_s: f64,
    /// Elevon position limit, deg (S).
    pub elevon_limit_deg: f64,
    /// Pitch-flap position limit, deg (S).
    pub pitch_flap_limit_deg: f64,
    /// Clamshell position limit, deg (S).
    pub clamshell_limit_deg: f64,
    /// Rate limit of the three surfaces, deg/s (S).
    pub surface_rate_limit_dps: f64,
    /// Thrust-vectoring angle limit, both angles, deg (S).
    pub vectoring_limit_deg: f64,
    /// Thrust-vectoring rate limit, deg/s (S).
    pub vectoring_rate_limit_dps: f64,
}

/// LQR weights in Bryson form (weight = 1 / scale^2) and the scheduling filter.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerParams {
    /// Largest acceptable excursion of each plant state: x, y, z (m), V (m/s), beta,
    /// alpha, phi, theta, psi (deg), p, q, r (deg/s), thrust (N).
    pub state_scale: [f64; 13],
    /// Largest acceptable x, y, z error integrals, m s.
    pub integral_scale: [f64; 3],
    /// Input scales for case 1: elevon, pitch flap, clamshell, delta_y, delta_z (deg), throttle (-).
    pub case1_input_scale: [f64; 6],
    /// Input scales for case 2 (thrust-vectoring entries unused).
    pub case2_input_scale: [f64; 6],
    /// Input scales for case 3 (pitch-flap and clamshell entries unused).
    pub case3_input_scale: [f64; 6],
    /// Time constant of the yaw-rate scheduling filter 1/(tau s + 1), s (paper: 10).
    pub schedule_filter_tau_s: f64,
}

/// Design conditions: where the controller is trimmed and linearised.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignParams {
    /// Altitude of the design points, m (S).
    pub altitude_m: f64,
    /// Contact position in B_T, m (S).
    pub contact_bt_m: [f64; 3],
    /// The two scheduling airspeeds, m/s, ascending (S).
    pub speeds_mps: [f64; 2],
    /// The two scheduling yaw rates, deg/s, ascending (S).
    pub yaw_rates_dps: [f64; 2],
    /// Tanker mass for its angle of attack, kg (E).
    pub tanker_mass_kg: f64,
    /// Tanker wing area, m^2 (S).
    pub tanker_wing_area_m2: f64,
    /// Tanker zero-alpha lift coefficient (E).
    pub tanker_cl0: f64,
    /// Tanker lift slope, per rad (E).
    pub tanker_cl_alpha: f64,
}

/// Fuel taken on in contact (issue 13, beyond the paper): the defaults of a run's
/// `fuel_transfer`, and where the fuel goes.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FuelParams {
    /// Rate the receiver takes fuel at while connected, kg/s (C).
    pub transfer_rate_kgps: f64,
    /// Fuel taken per contact, kg (E).
    pub transfer_total_kg: f64,
    /// The boom connects once the receiver is this close to the contact point, m (E).
    pub connect_radius_m: f64,
    /// It disconnects if the receiver gets farther than this, m (E).
    pub disconnect_radius_m: f64,
    /// Centroid of the receiving tanks, body axes from the c.g., m (E).
    pub tank_centroid_m: [f64; 3],
    /// Half the lateral distance between the two tanks, m (E).
    pub tank_half_span_m: f64,
}

impl FuelParams {
    /// The tanks as the mass model takes them.
    #[must_use]
    pub fn tanks(&self) -> refuel_models::mass::FuelTanks {
        refuel_models::mass::FuelTanks {
            tank_centroid_m: self.tank_centroid_m,
            tank_half_span_m: self.tank_half_span_m,
        }
    }
}

/// All receiver parameters.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReceiverParams {
    /// Mass and inertia.
    pub mass: MassParams,
    /// Reference geometry.
    pub geometry: GeometryParams,
    /// Engine.
    pub engine: EngineParams,
    /// Aerodynamic derivatives.
    pub aero: AeroParams,
    /// Actuators.
    pub actuators: ActuatorParams,
    /// Controller weights.
    pub controller: ControllerParams,
    /// Design conditions.
    pub design: DesignParams,
    /// Fuel transfer.
    pub fuel: FuelParams,
}

/// The shipped data file's text.
pub const ICE_TOML: &str = include_str!("../../../data/aircraft/ice.toml");

/// Path of the shipped data file, resolved from this crate's manifest directory.
#[must_use]
pub fn default_data_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/aircraft/ice.toml")
}

impl ReceiverParams {
    /// Parse and check parameters from TOML text; `path` names the source in errors.
    pub fn from_toml_str(text: &str, path: &str) -> Result<Self, ParamsError> {
        let p: Self = toml::from_str(text).map_err(|source| ParamsError::Toml {
            path: path.to_owned(),
            at: data_file::locate_error(text, &source),
            source: Box::new(source),
        })?;
        p.validate(path).map_err(|e| e.located(text))?;
        if let Ok(Some(f)) = data_file::first_non_finite(text) {
            return Err(ParamsError::NotFinite {
                path: format!("{path}:{}", f.line),
                key: f.key,
                value: f.value,
            });
        }
        Ok(p)
    }

    /// Load from a file.
    pub fn from_file(path: &Path) -> Result<Self, ParamsError> {
        let shown = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| ParamsError::Io {
            path: shown.clone(),
            source,
        })?;
        let text = data_file::utf8_text(bytes).map_err(|(at, source)| ParamsError::Io {
            path: format!("{shown}{at}"),
            source,
        })?;
        Self::from_toml_str(&text, &shown)
    }

    /// The shipped `data/aircraft/ice.toml`, embedded at compile time (so the binary
    /// needs no source tree at run time).
    pub fn load_default() -> Result<Self, ParamsError> {
        Self::from_toml_str(ICE_TOML, "data/aircraft/ice.toml")
    }

    fn validate(&self, path: &str) -> Result<(), ParamsError> {
        let positive: [(&'static str, f64); 17] = [
            ("fuel.transfer_rate_kgps", self.fuel.transfer_rate_kgps),
            ("fuel.transfer_total_kg", self.fuel.transfer_total_kg),
            ("fuel.connect_radius_m", self.fuel.connect_radius_m),
            ("mass.mass_kg", self.mass.mass_kg),
            ("mass.ixx_kgm2", self.mass.ixx_kgm2),
            ("mass.iyy_kgm2", self.mass.iyy_kgm2),
            ("mass.izz_kgm2", self.mass.izz_kgm2),
            ("geometry.wing_area_m2", self.geometry.wing_area_m2),
            ("geometry.span_m", self.geometry.span_m),
            ("geometry.chord_m", self.geometry.chord_m),
            ("engine.max_thrust_n", self.engine.max_thrust_n),
            ("engine.time_constant_s", self.engine.time_constant_s),
            (
                "actuators.servo_time_constant_s",
                self.actuators.servo_time_constant_s,
            ),
            (
                "actuators.surface_rate_limit_dps",
                self.actuators.surface_rate_limit_dps,
            ),
            (
                "actuators.vectoring_rate_limit_dps",
                self.actuators.vectoring_rate_limit_dps,
            ),
            (
                "controller.schedule_filter_tau_s",
                self.controller.schedule_filter_tau_s,
            ),
            ("aero.cl_alpha", self.aero.cl_alpha),
        ];
        for (key, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(ParamsError::Range {
                    path: path.to_owned(),
                    key,
                    value,
                    limits: "must be finite and > 0",
                });
            }
        }
        let angles: [(&'static str, f64); 4] = [
            (
                "actuators.elevon_limit_deg",
                self.actuators.elevon_limit_deg,
            ),
            (
                "actuators.pitch_flap_limit_deg",
                self.actuators.pitch_flap_limit_deg,
            ),
            (
                "actuators.clamshell_limit_deg",
                self.actuators.clamshell_limit_deg,
            ),
            (
                "actuators.vectoring_limit_deg",
                self.actuators.vectoring_limit_deg,
            ),
        ];
        for (key, value) in angles {
            if !(value > 0.0 && value <= 90.0) {
                return Err(ParamsError::Range {
                    path: path.to_owned(),
                    key,
                    value,
                    limits: "must be in (0, 90] deg",
                });
            }
        }
        let g = &self.geometry;
        let wing: [(&'static str, f64, f64, f64); 4] = [
            ("geometry.wing_sweep_deg", g.wing_sweep_deg, -75.0, 75.0),
            (
                "geometry.wing_dihedral_deg",
                g.wing_dihedral_deg,
                -45.0,
                45.0,
            ),
            (
                "geometry.ac_aft_of_cg_m",
                g.ac_aft_of_cg_m,
                -g.chord_m,
                g.chord_m,
            ),
            (
                "geometry.mac_station_over_semispan",
                g.mac_station_over_semispan,
                0.0,
                1.0,
            ),
        ];
        for (key, value, lo, hi) in wing {
            if !(value.is_finite() && (lo..=hi).contains(&value)) {
                return Err(ParamsError::Range {
                    path: path.to_owned(),
                    key,
                    value,
                    limits: "sweep in -75..75 deg, dihedral in -45..45 deg, a.c. within one chord of the c.g., MAC station in 0..1",
                });
            }
        }
        let d = &self.design;
        if !(d.speeds_mps[0] > 0.0 && d.speeds_mps[1] > d.speeds_mps[0]) {
            return Err(ParamsError::Range {
                path: path.to_owned(),
                key: "design.speeds_mps",
                value: d.speeds_mps[1],
                limits: "needs 0 < speeds_mps[0] < speeds_mps[1]",
            });
        }
        if d.yaw_rates_dps[1].partial_cmp(&d.yaw_rates_dps[0]) != Some(std::cmp::Ordering::Greater)
        {
            return Err(ParamsError::Range {
                path: path.to_owned(),
                key: "design.yaw_rates_dps",
                value: d.yaw_rates_dps[1],
                limits: "needs yaw_rates_dps[0] < yaw_rates_dps[1]",
            });
        }
        let f = &self.fuel;
        if !(f.disconnect_radius_m > f.connect_radius_m
            && (0.0..=self.geometry.span_m / 2.0).contains(&f.tank_half_span_m)
            && f.tank_centroid_m
                .iter()
                .all(|c| c.abs() <= self.geometry.chord_m))
        {
            return Err(ParamsError::Range {
                path: path.to_owned(),
                key: "fuel.disconnect_radius_m",
                value: f.disconnect_radius_m,
                limits: "needs disconnect_radius_m > connect_radius_m, tank_half_span_m in [0, span / 2], tank_centroid_m within one chord of the c.g.",
            });
        }
        let i = &self.mass;
        if i.ixz_kgm2 * i.ixz_kgm2 >= i.ixx_kgm2 * i.izz_kgm2 {
            return Err(ParamsError::Range {
                path: path.to_owned(),
                key: "mass.ixz_kgm2",
                value: i.ixz_kgm2,
                limits: "needs ixz^2 < ixx izz (positive-definite inertia)",
            });
        }
        let c = &self.controller;
        let scales: [(&'static str, &[f64]); 5] = [
            ("controller.state_scale", &c.state_scale),
            ("controller.integral_scale", &c.integral_scale),
            ("controller.case1_input_scale", &c.case1_input_scale),
            ("controller.case2_input_scale", &c.case2_input_scale),
            ("controller.case3_input_scale", &c.case3_input_scale),
        ];
        for (key, values) in scales {
            if let Some(&s) = values.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
                return Err(ParamsError::Range {
                    path: path.to_owned(),
                    key,
                    value: s,
                    limits: "every Bryson scale must be finite and > 0",
                });
            }
        }
        Ok(())
    }

    /// Inertia matrix I_R in B_R, kg m^2 (Eq. 8).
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

    /// Aspect ratio b^2 / S.
    #[must_use]
    pub fn aspect_ratio(&self) -> f64 {
        self.geometry.span_m * self.geometry.span_m / self.geometry.wing_area_m2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_file_loads_and_is_plausible() {
        let p = ReceiverParams::load_default().unwrap();
        assert!((p.aspect_ratio() - 1.73).abs() < 0.01);
        // MODEL-DATA.md: K = 1/(pi e AR), e = 0.9, is about 0.20.
        let k = 1.0 / (std::f64::consts::PI * 0.9 * p.aspect_ratio());
        assert!((k - p.aero.k_induced).abs() < 0.01, "{k}");
    }

    /// The a.c. offset in the data file is the one the pitch derivatives imply: the
    /// static margin -Cm_alpha / CL_alpha times the chord (to the file's 1 mm).
    #[test]
    fn ac_offset_matches_the_static_margin_of_the_derivatives() {
        let p = ReceiverParams::load_default().unwrap();
        let sm = -p.aero.cm_alpha / p.aero.cl_alpha * p.geometry.chord_m;
        assert!((p.geometry.ac_aft_of_cg_m - sm).abs() < 1e-3, "{sm}");
    }

    #[test]
    fn unknown_key_is_rejected_with_its_name() {
        let text = std::fs::read_to_string(default_data_path()).unwrap();
        let bad = text.replace("[engine]", "[engine]\nafterburner = true");
        let err = ReceiverParams::from_toml_str(&bad, "ice.toml").unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("ice.toml") && msg.contains("afterburner"),
            "{msg}"
        );
    }

    #[test]
    fn out_of_range_value_names_file_key_and_limits() {
        let text = std::fs::read_to_string(default_data_path()).unwrap();
        let bad = text.replace("mass_kg = 14855.0", "mass_kg = -1.0");
        let msg = ReceiverParams::from_toml_str(&bad, "x.toml")
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("x.toml") && msg.contains("mass.mass_kg") && msg.contains("> 0"),
            "{msg}"
        );
    }
}
