//! Wake parameters: tanker lifting-surface geometry, core profile, decay, switch-on ramp,
//! the receiver's averaging lines and the nominal tanker, read from TOML (`data/wake.toml`).
//!
//! Every number carries its source and S/C/E tag in the data file (see `shared/MODEL-DATA.md`).

use refuel_models::data_file::{self, Location};
use serde::Deserialize;
use std::path::Path;

/// The project's default wake data file, embedded at build time.
pub const DEFAULT_WAKE_TOML: &str = include_str!("../../../data/wake.toml");

/// Error reading or checking wake parameters: names the file, the key and the limit.
#[derive(Debug, thiserror::Error)]
pub enum WakeParamsError {
    /// The file could not be read (or is not UTF-8: then `file` carries the line and key of
    /// the first bad byte).
    #[error("cannot read wake parameters from {file}: {source}")]
    Io {
        /// File name.
        file: String,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The TOML does not parse into [`WakeParams`] (unknown or missing key, wrong type).
    #[error("wake parameters in {file}{at} do not parse: {}", source.message())]
    Parse {
        /// File name.
        file: String,
        /// Line and dotted key of the error.
        at: Location,
        /// Underlying error.
        source: Box<toml::de::Error>,
    },
    /// A value is outside its physical limits (or not finite).
    #[error("wake parameters in {file}: key `{key}` = {value} is out of range: {limit}")]
    OutOfRange {
        /// File name, `file:line` once the key is located in it.
        file: String,
        /// Dotted key, e.g. `wing.span_m`.
        key: String,
        /// Value found.
        value: f64,
        /// The limit, as a sentence.
        limit: &'static str,
    },
}

/// One lifting surface (wing or horizontal tail) of the tanker and the horseshoe it sheds.
///
/// The bound vortex lies on the swept quarter-chord line, which passes through the
/// aerodynamic centre at the mean-aerodynamic-chord station; the trailing filaments
/// leave its ends at +-b0/2, b0 = pi b / 4 (elliptic loading).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiftingSurface {
    /// Geometric span b, m.
    pub span_m: f64,
    /// Quarter-chord sweep, deg (positive: tips aft).
    pub sweep_deg: f64,
    /// Dihedral, deg (positive: tips up, i.e. towards -z in B_T).
    pub dihedral_deg: f64,
    /// Distance from the tanker c.g. aft to the surface's aerodynamic centre, m.
    pub ac_aft_of_cg_m: f64,
    /// Distance from the tanker c.g. down to the surface's root quarter chord, m.
    pub ac_below_cg_m: f64,
    /// Spanwise station of the mean aerodynamic chord as a fraction of the semi-span.
    pub mac_station_over_semispan: f64,
    /// Initial vortex core radius as a fraction of the span.
    pub core_radius_over_span: f64,
}

impl LiftingSurface {
    /// Vortex span b0 = pi b / 4 (elliptic loading), m.
    #[must_use]
    pub fn vortex_span_m(&self) -> f64 {
        std::f64::consts::FRAC_PI_4 * self.span_m
    }

    /// Initial core radius rc0, m.
    #[must_use]
    pub fn core_radius_m(&self) -> f64 {
        self.core_radius_over_span * self.span_m
    }

    /// Apex of the swept quarter-chord line (on the centreline) in B_T, m.
    ///
    /// The line passes through the aerodynamic centre at the MAC station y_mac, so the
    /// apex sits y_mac tan(sweep) ahead of the a.c.
    #[must_use]
    pub fn apex_bt_m(&self) -> [f64; 3] {
        let y_mac = self.mac_station_over_semispan * 0.5 * self.span_m;
        [
            -self.ac_aft_of_cg_m + y_mac * self.sweep_deg.to_radians().tan(),
            0.0,
            self.ac_below_cg_m,
        ]
    }

    /// Starboard tip of the horseshoe (y = +b0/2) in B_T, m; the port tip mirrors y.
    #[must_use]
    pub fn starboard_tip_bt_m(&self) -> [f64; 3] {
        let apex = self.apex_bt_m();
        let half = 0.5 * self.vortex_span_m();
        [
            apex[0] - half * self.sweep_deg.to_radians().tan(),
            half,
            apex[2] - half * self.dihedral_deg.to_radians().tan(),
        ]
    }
}

/// Tangential velocity profile of the vortex core.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CoreProfile {
    /// Burnham-Hallock: V = Gamma/(2 pi r) r^2/(r^2 + rc^2) (the default).
    BurnhamHallock,
    /// Lamb-Oseen: V = Gamma/(2 pi r) (1 - exp(-1.25643 r^2/rc^2)).
    LambOseen,
    /// Rankine: solid-body rotation inside rc, potential vortex outside.
    Rankine,
}

/// Core-profile selection.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoreParams {
    /// The profile used for every filament.
    pub profile: CoreProfile,
}

/// Vortex decay with age tau = (distance behind the tips) / V_T.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecayParams {
    /// Circulation decay time constant in units of t0 = b0/w0 (Gamma = Gamma0 exp(-tau/(k t0))).
    pub circulation_time_over_t0: f64,
    /// Effective eddy viscosity of the core growth rc^2 = rc0^2 + 4 nu tau, m^2/s.
    pub eddy_viscosity_m2ps: f64,
}

/// Switch-on of the wake at a scenario time with a smooth ramp to full strength.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwitchParams {
    /// Time at which the wake starts to ramp in, s (paper: 10 s).
    pub on_time_s: f64,
    /// Duration of the ramp from zero to full strength, s.
    pub ramp_duration_s: f64,
}

/// Where the receiver's span line lies (paper Sec. IV: "the wing's sweep angle and
/// dihedral angle and the relative distance between the center of mass of the aircraft and
/// the aerodynamic center of the wing"). All zero: the span line passes straight through the
/// c.g. along y. Values for the ICE: `data/aircraft/ice.toml` `[geometry]`, set by the
/// services from there.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WingLine {
    /// Quarter-chord sweep, deg (positive: tips aft).
    pub sweep_deg: f64,
    /// Dihedral, deg (positive: tips up, i.e. towards -z in B_R).
    pub dihedral_deg: f64,
    /// Distance from the c.g. aft to the wing's aerodynamic centre, m.
    pub ac_aft_of_cg_m: f64,
    /// Spanwise station of the mean aerodynamic chord as a fraction of the semi-span (where
    /// the quarter-chord line passes through the aerodynamic centre).
    pub mac_station_over_semispan: f64,
}

impl WingLine {
    /// The point of the span line at spanwise station `y_m`, in B_R about the c.g.: on
    /// the swept quarter-chord line through the aerodynamic centre at the MAC station,
    /// raised by the dihedral, `(x_apex - |y| tan(sweep), y, -|y| tan(dihedral))` with
    /// `x_apex = -ac_aft + y_mac tan(sweep)` (the tanker's horseshoes are placed alike).
    #[must_use]
    pub fn point_m(&self, y_m: f64, span_m: f64) -> [f64; 3] {
        let ts = self.sweep_deg.to_radians().tan();
        let y_mac = self.mac_station_over_semispan * 0.5 * span_m;
        let x_apex = -self.ac_aft_of_cg_m + y_mac * ts;
        [
            x_apex - y_m.abs() * ts,
            y_m,
            -y_m.abs() * self.dihedral_deg.to_radians().tan(),
        ]
    }
}

/// The receiver's averaging lines in B_R: wing span (along y, placed by [`WingLine`]),
/// fuselage (along x through the c.g.) and fin (along -z, at `fin_arm_m` aft of the c.g.).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReceiverLines {
    /// Wing span, m.
    pub span_m: f64,
    /// Number of sample points along the span (>= 2).
    pub span_points: usize,
    /// Fuselage length, m.
    pub fuselage_length_m: f64,
    /// Number of sample points along the fuselage (>= 2).
    pub fuselage_points: usize,
    /// Distance from the c.g. aft to the fin line, m.
    pub fin_arm_m: f64,
    /// Fin height above the c.g., m.
    pub fin_height_m: f64,
    /// Number of sample points along the fin (0 for a tailless receiver).
    pub fin_points: usize,
    /// Sweep, dihedral and a.c. offset of the span line (default: through the c.g.).
    #[serde(default)]
    pub wing: WingLine,
}

impl ReceiverLines {
    /// Total number of sample points.
    #[must_use]
    pub fn total_points(&self) -> usize {
        self.span_points + self.fuselage_points + self.fin_points
    }
}

/// A nominal straight-and-level tanker, used where no tanker trim is available (`refuel wake`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalTanker {
    /// Mass, kg.
    pub mass_kg: f64,
    /// True airspeed, m/s.
    pub airspeed_mps: f64,
    /// Altitude, m.
    pub altitude_m: f64,
    /// Wing reference area, m^2.
    pub wing_area_m2: f64,
    /// Lift coefficient at zero angle of attack.
    pub cl0: f64,
    /// Lift-curve slope, 1/rad.
    pub cla_per_rad: f64,
    /// Horizontal-tail load as a fraction of the weight (negative: download).
    pub tail_load_fraction: f64,
}

/// All wake parameters.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WakeParams {
    /// Tanker wing.
    pub wing: LiftingSurface,
    /// Tanker horizontal tail.
    pub tail: LiftingSurface,
    /// Core profile.
    pub core: CoreParams,
    /// Decay with age.
    pub decay: DecayParams,
    /// Switch-on ramp.
    pub switch: SwitchParams,
    /// Receiver averaging lines.
    pub receiver: ReceiverLines,
    /// Nominal tanker for stand-alone use.
    pub nominal_tanker: NominalTanker,
}

/// The most sample points one receiver line may have.
pub const MAX_LINE_POINTS: usize = 10_000;

/// True for a finite value above zero (false for NaN).
fn positive(v: f64) -> bool {
    v > 0.0 && v.is_finite()
}

impl WakeParams {
    /// The project's default parameters (`data/wake.toml`, embedded).
    ///
    /// # Panics
    /// Never for the shipped file (a test parses it).
    #[must_use]
    pub fn project_default() -> Self {
        Self::from_toml_str(DEFAULT_WAKE_TOML, "data/wake.toml")
            .expect("the embedded data/wake.toml is valid")
    }

    /// Parses and checks parameters from TOML text; `file` names the source in errors.
    ///
    /// # Errors
    /// [`WakeParamsError::Parse`] for bad TOML or keys, [`WakeParamsError::OutOfRange`] for limits.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, WakeParamsError> {
        let p: Self = toml::from_str(text).map_err(|e| WakeParamsError::Parse {
            file: file.to_owned(),
            at: data_file::locate_error(text, &e),
            source: Box::new(e),
        })?;
        let located = |e| match e {
            WakeParamsError::OutOfRange {
                file,
                key,
                value,
                limit,
            } => WakeParamsError::OutOfRange {
                file: data_file::at_key(&file, text, &key),
                key,
                value,
                limit,
            },
            other => other,
        };
        p.check(file).map_err(located)?;
        if let Ok(Some(f)) = data_file::first_non_finite(text) {
            return Err(WakeParamsError::OutOfRange {
                file: format!("{file}:{}", f.line),
                key: f.key,
                value: f.value,
                limit: "must be finite",
            });
        }
        Ok(p)
    }

    /// Reads, parses and checks a TOML file.
    ///
    /// # Errors
    /// As [`Self::from_toml_str`], plus [`WakeParamsError::Io`].
    pub fn from_file(path: &Path) -> Result<Self, WakeParamsError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| WakeParamsError::Io {
            file: file.clone(),
            source,
        })?;
        let text = data_file::utf8_text(bytes).map_err(|(at, source)| WakeParamsError::Io {
            file: format!("{file}{at}"),
            source,
        })?;
        Self::from_toml_str(&text, &file)
    }

    fn check(&self, file: &str) -> Result<(), WakeParamsError> {
        let err = |key: &str, value: f64, limit: &'static str| {
            Err(WakeParamsError::OutOfRange {
                file: file.to_owned(),
                key: key.to_owned(),
                value,
                limit,
            })
        };
        for (name, s) in [("wing", &self.wing), ("tail", &self.tail)] {
            let k = |f: &str| format!("{name}.{f}");
            if !positive(s.span_m) {
                return err(&k("span_m"), s.span_m, "must be positive and finite");
            }
            if !(-80.0..80.0).contains(&s.sweep_deg) {
                return err(&k("sweep_deg"), s.sweep_deg, "must lie in (-80, 80) deg");
            }
            if !(-45.0..45.0).contains(&s.dihedral_deg) {
                return err(
                    &k("dihedral_deg"),
                    s.dihedral_deg,
                    "must lie in (-45, 45) deg",
                );
            }
            if !(0.0..=1.0).contains(&s.mac_station_over_semispan) {
                return err(
                    &k("mac_station_over_semispan"),
                    s.mac_station_over_semispan,
                    "must lie in [0, 1]",
                );
            }
            if !(positive(s.core_radius_over_span) && s.core_radius_over_span < 0.5) {
                return err(
                    &k("core_radius_over_span"),
                    s.core_radius_over_span,
                    "must lie in (0, 0.5)",
                );
            }
            if !(s.ac_aft_of_cg_m.is_finite() && s.ac_below_cg_m.is_finite()) {
                return err(&k("ac_aft_of_cg_m"), s.ac_aft_of_cg_m, "must be finite");
            }
        }
        let d = &self.decay;
        if !positive(d.circulation_time_over_t0) {
            return err(
                "decay.circulation_time_over_t0",
                d.circulation_time_over_t0,
                "must be positive (use a large value for no decay)",
            );
        }
        if !(d.eddy_viscosity_m2ps >= 0.0 && d.eddy_viscosity_m2ps.is_finite()) {
            return err(
                "decay.eddy_viscosity_m2ps",
                d.eddy_viscosity_m2ps,
                "must be >= 0",
            );
        }
        let sw = &self.switch;
        if !(sw.ramp_duration_s >= 0.0 && sw.on_time_s.is_finite()) {
            return err("switch.ramp_duration_s", sw.ramp_duration_s, "must be >= 0");
        }
        let r = &self.receiver;
        // At most MAX_LINE_POINTS per line: the model allocates every point (a count near
        // usize::MAX overflowed the sum and the allocation).
        for (key, n, min) in [
            ("receiver.span_points", r.span_points, 2),
            ("receiver.fuselage_points", r.fuselage_points, 2),
            ("receiver.fin_points", r.fin_points, 0),
        ] {
            if !(min..=MAX_LINE_POINTS).contains(&n) {
                return err(
                    key,
                    n as f64,
                    if min == 2 {
                        "must lie in [2, 10000]"
                    } else {
                        "must lie in [0, 10000]"
                    },
                );
            }
        }
        if !positive(r.span_m) {
            return err("receiver.span_m", r.span_m, "must be positive");
        }
        if !positive(r.fuselage_length_m) {
            return err(
                "receiver.fuselage_length_m",
                r.fuselage_length_m,
                "must be positive",
            );
        }
        let wl = &r.wing;
        if !(-75.0..75.0).contains(&wl.sweep_deg) {
            return err(
                "receiver.wing.sweep_deg",
                wl.sweep_deg,
                "must lie in (-75, 75) deg",
            );
        }
        if !(-45.0..45.0).contains(&wl.dihedral_deg) {
            return err(
                "receiver.wing.dihedral_deg",
                wl.dihedral_deg,
                "must lie in (-45, 45) deg",
            );
        }
        let half = 0.5 * r.fuselage_length_m;
        if !(-half..=half).contains(&wl.ac_aft_of_cg_m) {
            return err(
                "receiver.wing.ac_aft_of_cg_m",
                wl.ac_aft_of_cg_m,
                "must lie within half the fuselage length of the c.g.",
            );
        }
        if !(0.0..=1.0).contains(&wl.mac_station_over_semispan) {
            return err(
                "receiver.wing.mac_station_over_semispan",
                wl.mac_station_over_semispan,
                "must lie in [0, 1]",
            );
        }
        if r.fin_points > 0 && !positive(r.fin_height_m) {
            return err(
                "receiver.fin_height_m",
                r.fin_height_m,
                "must be positive when fin_points > 0",
            );
        }
        let n = &self.nominal_tanker;
        for (key, v) in [
            ("nominal_tanker.mass_kg", n.mass_kg),
            ("nominal_tanker.airspeed_mps", n.airspeed_mps),
            ("nominal_tanker.wing_area_m2", n.wing_area_m2),
            ("nominal_tanker.cla_per_rad", n.cla_per_rad),
        ] {
            if !positive(v) {
                return err(key, v, "must be positive and finite");
            }
        }
        if !(0.0..=11_000.0).contains(&n.altitude_m) {
            return err(
                "nominal_tanker.altitude_m",
                n.altitude_m,
                "must lie in [0, 11000] m (ISA troposphere)",
            );
        }
        Ok(())
    }
}
