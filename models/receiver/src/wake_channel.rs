//! The wake channel of the tanker-motion feedforward (issue 13): the tanker's motion also
//! acts on the receiver through its wake (paper Sec. IV), whose circulation follows the
//! tanker's lift, Gamma = L/(rho V b0), and whose trailing filaments follow its angle of
//! attack. In a turn the lift grows with the load factor (1/cos 38 deg = 1.27 at
//! 2.2 deg/s, tanker case 2) and the downwash at contact with it (5.15 to 6.18 m/s), a
//! change the integrators take tens of seconds to follow: most of the x error the static
//! decoupling of [`crate::feedforward`] leaves in the turn.
//!
//! The receiver predicts that change with its own copy of the wake model
//! (`data/wake.toml`, the vortex's default) from the same measured tanker motion w: the
//! tanker's airspeed, angle of attack and sideslip from its velocity in B_T (no wind), its
//! lift from the kinematics, `L = -m_T (omega_T x v_T - g) . z_W` (Eq. 2 along the lift
//! axis, with v_T_dot and the thrust's share neglected; m_T the design tanker mass of the
//! receiver's `[design]` table), at the design altitude's density. The change of the
//! effective wind is this prediction for the measured w less the one for straight flight
//! at the commanded speed (whose wake the integrators have already taken up), both at the
//! reference position and the receiver's attitude. It is decoupled like w (Pi_W, Gamma_W,
//! [`crate::feedforward::DecouplingPoint`]).

use crate::feedforward::{Disturbance, WindChange};
use crate::plant::ReceiverPlant;
use nalgebra::Vector3;
use refuel_models::atmosphere::Atmosphere;
use refuel_models::frames::r_b_w;
use refuel_models::motion::TankerMotion;
use refuel_wake::model::Wake;
use refuel_wake::params::WakeParams;

/// The receiver's prediction of the tanker's wake at itself.
#[derive(Debug, Clone)]
pub struct WakeChannel {
    wake: Wake,
    tanker_mass_kg: f64,
    density_kgpm3: f64,
}

impl WakeChannel {
    /// With the project's wake data at full strength, the design tanker mass and altitude.
    #[must_use]
    pub fn new(plant: &ReceiverPlant) -> Self {
        Self::with_wake(plant, WakeParams::project_default())
    }

    /// As [`WakeChannel::new`] with the wake data `params` (its switch-on ignored: the
    /// prediction is of the wake at full strength).
    #[must_use]
    pub fn with_wake(plant: &ReceiverPlant, mut params: WakeParams) -> Self {
        params.switch.on_time_s = 0.0;
        params.switch.ramp_duration_s = 0.0;
        let d = &plant.params.design;
        Self {
            wake: Wake::new(params),
            tanker_mass_kg: d.tanker_mass_kg,
            density_kgpm3: Atmosphere::isa(d.altitude_m).density_kgpm3,
        }
    }

    /// The tanker motion the wake model needs, estimated from w (see the module docs).
    #[must_use]
    pub fn tanker_estimate(&self, w: &Disturbance) -> TankerMotion {
        let v = Vector3::new(w[0], w[1], w[2]);
        let omega = Vector3::new(w[3], w[4], w[5]);
        let g = Vector3::new(w[9], w[10], w[11]);
        let airspeed = v.norm();
        let alpha = v.z.atan2(v.x);
        let beta = (v.y / airspeed).asin();
        let z_w = r_b_w(alpha, beta).column(2).into_owned();
        let lift_n = -self.tanker_mass_kg * (omega.cross(&v) - g).dot(&z_w);
        TankerMotion {
            vel_bt_mps: v,
            omega_bt_radps: omega,
            airspeed_mps: airspeed,
            alpha_rad: alpha,
            beta_rad: beta,
            lift_n,
            tail_lift_n: 0.0,
            density_kgpm3: self.density_kgpm3,
            ..TankerMotion::default()
        }
    }

    /// The predicted effective wind (W, P_w, Q_w, R_w) for a receiver at `xi_bt_m` with
    /// attitude `euler_br_bt_rad` behind a tanker in motion w.
    pub fn wind(
        &mut self,
        w: &Disturbance,
        xi_bt_m: &Vector3<f64>,
        euler_br_bt_rad: &Vector3<f64>,
    ) -> WindChange {
        let m = self.tanker_estimate(w);
        let ew = self.wake.effective_wind(&m, xi_bt_m, euler_br_bt_rad, 0.0);
        let (a, b) = (ew.w_br_mps, ew.pqr_w_radps);
        WindChange::new(a[0], a[1], a[2], b[0], b[1], b[2])
    }

    /// The wind change from `w_straight` (straight flight) to the measured `w`.
    pub fn change(
        &mut self,
        w: &Disturbance,
        w_straight: &Disturbance,
        xi_bt_m: &Vector3<f64>,
        euler_br_bt_rad: &Vector3<f64>,
    ) -> WindChange {
        self.wind(w, xi_bt_m, euler_br_bt_rad) - self.wind(w_straight, xi_bt_m, euler_br_bt_rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ReceiverParams;
    use crate::trim::TrimCondition;
    use refuel_models::G0;

    /// In the steady turns of the design table the kinematic lift is the turn's, W/cos(phi)
    /// (to 1e-5 relative: the level path is not exactly the coordinated turn), with the turn's angle of attack; and at contact the 2.2 deg/s
    /// turn's wake pushes down harder than straight flight's (more downwash, +z in B_R, by
    /// 10 to 30 %: the lift grows by 27 %), with no change for straight flight.
    #[test]
    fn the_kinematic_lift_is_the_turns_and_the_turn_adds_downwash_at_contact() {
        let plant = ReceiverPlant::new(ReceiverParams::load_default().unwrap());
        let mut ch = WakeChannel::new(&plant);
        let w_of = |r: f64| {
            crate::feedforward::disturbance(
                &TrimCondition::design_point(&plant, 200.0, r).tanker.at(0.0),
            )
        };
        for dps in [0.0, 1.7, 2.2, -2.2] {
            let turn = TrimCondition::design_point(&plant, 200.0, f64::to_radians(dps)).tanker;
            let m = ch.tanker_estimate(&w_of(f64::to_radians(dps)));
            let lift = plant.params.design.tanker_mass_kg * G0 / turn.bank_rad().cos();
            assert!(
                (m.lift_n / lift - 1.0).abs() < 1e-5,
                "{dps}: {} vs {lift}",
                m.lift_n
            );
            assert!((m.alpha_rad - turn.alpha_rad).abs() < 1e-12);
            assert!((m.airspeed_mps - 200.0).abs() < 1e-9);
        }
        let xi = Vector3::from(plant.params.design.contact_bt_m);
        let (straight, turn) = (w_of(0.0), w_of(2.2f64.to_radians()));
        let level = Vector3::zeros();
        assert_eq!(
            ch.change(&straight, &straight, &xi, &level),
            WindChange::zeros()
        );
        let w0 = ch.wind(&straight, &xi, &level);
        let dw = ch.change(&turn, &straight, &xi, &level);
        assert!(w0[2] > 1.0, "straight-flight downwash {}", w0[2]);
        assert!(
            (0.1 * w0[2]..0.3 * w0[2]).contains(&dw[2]),
            "downwash {} straight, change {} in the turn",
            w0[2],
            dw[2]
        );
    }
}
