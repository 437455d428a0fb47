//! A nominal straight-and-level tanker [`TankerMotion`], for stand-alone use of the wake
//! (`refuel wake`) until the tanker's own trim is wired in.
//!
//! Level flight: L = W = m g0; CL = W/(q S); alpha = (CL - CL0)/CLa; theta = alpha,
//! beta = 0, wings level, heading north; tail load = fraction x W.

use crate::params::NominalTanker;
use nalgebra::Vector3;
use refuel_models::atmosphere::Atmosphere;
use refuel_models::frames::body_velocity_from_wind;
use refuel_models::motion::TankerMotion;
use refuel_models::G0;

impl NominalTanker {
    /// Angle of attack of the level trim, rad.
    #[must_use]
    pub fn alpha_rad(&self) -> f64 {
        let atm = Atmosphere::isa(self.altitude_m);
        let cl = self.mass_kg * G0 / (atm.dynamic_pressure(self.airspeed_mps) * self.wing_area_m2);
        (cl - self.cl0) / self.cla_per_rad
    }

    /// The nominal motion: level, steady, at `altitude_m` (position north 0, east 0).
    #[must_use]
    pub fn motion(&self) -> TankerMotion {
        let atm = Atmosphere::isa(self.altitude_m);
        let weight_n = self.mass_kg * G0;
        let alpha = self.alpha_rad();
        TankerMotion {
            pos_i_m: Vector3::new(0.0, 0.0, -self.altitude_m),
            vel_bt_mps: body_velocity_from_wind(self.airspeed_mps, alpha, 0.0),
            euler_bt_i_rad: Vector3::new(0.0, alpha, 0.0),
            omega_bt_radps: Vector3::zeros(),
            omega_dot_bt_radps2: Vector3::zeros(),
            airspeed_mps: self.airspeed_mps,
            alpha_rad: alpha,
            beta_rad: 0.0,
            lift_n: weight_n,
            tail_lift_n: self.tail_load_fraction * weight_n,
            density_kgpm3: atm.density_kgpm3,
        }
    }
}
