//! The receiver's equations of motion relative to the tanker (paper Eqs. 5-8).
//!
//! Sign convention: the paper writes S(a) b for b x a (its Eq. 7 reads
//! R R_dot^T = -S(omega), which fixes S(a) b = -(a x b)). Below every cross product is
//! written out with the usual `a.cross(&b)` = a x b, so the code reads
//! - Eq. (5): xi_dot = R_BRBT^T (R_BRWR V_w + W) - R_BTI r_dot_BT - omega_BT x xi
//! - Eq. (6): E^-1 [ -omega_BR x (R_BRWR V_w + W) - W_dot
//!   + (R_BRBT R_BTI M_R + R_BRWR A_R + P_R) / m ], omega_BR = omega_BRBT + R_BRBT omega_BT
//! - Eq. (7): z-y-x Euler rates of B_R w.r.t. B_T from omega_BRBT
//! - Eq. (8): omega_dot_BRBT = I^-1 (M - omega_BR x I omega_BR)
//!   + omega_BRBT x R_BRBT omega_BT - R_BRBT omega_dot_BT
//!
//! The state also holds the engine thrust and the five servo positions.
//!
//! Fuel transfer (issue 13, beyond the paper, which names fuel transfer and the time
//! variation of the receiver's inertia as disturbances only): a control volume fixed to the
//! airframe takes on fuel at q kg/s ([`MassProperties`], [`refuel_models::mass::FuelFlow`]).
//! Modified:
//! - Eq. (6): divided by m(t) = m0 + f(t) (gravity m(t) g), plus the momentum the fuel
//!   brings in, q (v_f - v) / m: it enters at the receptacle with the velocity of the
//!   tanker-fixed point there (the boom's nozzle), so v_f - v = -xi_dot (Eq. 5): a damping
//!   of the relative motion (about 1 N at 13 kg/s and 0.1 m/s);
//! - Eq. (8): I(t) about the moved c.g. d(t) (the tanks 0.3 m ahead: d reaches 5 cm at
//!   3 000 kg, about 10 kN m of pitching moment M - d x F in the turn, which the integrators
//!   must trim out), and -I_dot omega (the fuel spun up to the receiver's rotation in the
//!   tanks) plus q r_p x (v_f - v) (the receptacle taken at the reference point, r_p = -d).
//!
//! Neglected, with their size: the fuel's own speed along the boom relative to the nozzle
//! (MODEL-DATA.md: about 1 m/s, a 13 N constant push that the integrators take as a trim
//! change; its direction and the line's area are not in the data), the fuel in the lines
//! (a constant mass, part of neither aircraft), and the c.g.'s drift through the airframe,
//! d_dot (2e-4 m/s), in the kinematics: the state's position xi is the reference point's.

use crate::actuators::{Actuators, Controls, Deflections, N_DEFLECTIONS, THROTTLE};
use crate::aero::{loads, AirData};
use crate::params::ReceiverParams;
use nalgebra::{Matrix3, SVector, Vector3};
use refuel_models::atmosphere::Atmosphere;
use refuel_models::frames::{
    body_velocity_from_wind, euler_rates_zyx, r_b_ref_from_euler_zyx, wind_axis_rates,
};
use refuel_models::integrate::rk4_step;
use refuel_models::mass::MassProperties;
use refuel_models::motion::TankerMotion;

/// Length of the plant state vector.
pub const N_STATE: usize = 18;
/// Length of the rigid-body + engine part used for design (no servo states).
pub const N_RIGID: usize = 13;
/// The plant state as one vector: x, y, z (m, B_T), V (m/s), beta, alpha, phi, theta,
/// psi (rad), p, q, r (rad/s, B_R), thrust (N), five deflections (rad).
pub type StateVector = SVector<f64, N_STATE>;
/// Index of V in [`StateVector`].
pub const I_V: usize = 3;
/// Index of beta.
pub const I_BETA: usize = 4;
/// Index of alpha.
pub const I_ALPHA: usize = 5;
/// Index of phi (relative roll); theta and psi follow.
pub const I_EULER: usize = 6;
/// Index of p (relative body rate); q and r follow.
pub const I_OMEGA: usize = 9;
/// Index of the engine thrust.
pub const I_THRUST: usize = 12;
/// Index of the first deflection.
pub const I_DEFL: usize = 13;

/// The receiver's state relative to the tanker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReceiverState {
    /// Relative position xi of the receiver c.g. from the tanker c.g., in B_T, m.
    pub xi_bt_m: Vector3<f64>,
    /// Airspeed V, m/s.
    pub airspeed_mps: f64,
    /// Sideslip beta, rad.
    pub beta_rad: f64,
    /// Angle of attack alpha, rad.
    pub alpha_rad: f64,
    /// z-y-x Euler angles (phi, theta, psi) of B_R relative to B_T, rad.
    pub euler_br_bt_rad: Vector3<f64>,
    /// Body rates of B_R relative to B_T, in B_R, rad/s.
    pub omega_br_bt_radps: Vector3<f64>,
    /// Engine thrust, N.
    pub thrust_n: f64,
    /// Servo positions: elevon, pitch flap, clamshell, delta_y, delta_z, rad.
    pub deflections_rad: Deflections,
}

impl ReceiverState {
    /// As a plant vector.
    #[must_use]
    pub fn to_vector(&self) -> StateVector {
        let mut x = StateVector::zeros();
        x.fixed_rows_mut::<3>(0).copy_from(&self.xi_bt_m);
        x[I_V] = self.airspeed_mps;
        x[I_BETA] = self.beta_rad;
        x[I_ALPHA] = self.alpha_rad;
        x.fixed_rows_mut::<3>(I_EULER)
            .copy_from(&self.euler_br_bt_rad);
        x.fixed_rows_mut::<3>(I_OMEGA)
            .copy_from(&self.omega_br_bt_radps);
        x[I_THRUST] = self.thrust_n;
        x.fixed_rows_mut::<N_DEFLECTIONS>(I_DEFL)
            .copy_from(&self.deflections_rad);
        x
    }

    /// From a plant vector.
    #[must_use]
    pub fn from_vector(x: &StateVector) -> Self {
        Self {
            xi_bt_m: x.fixed_rows::<3>(0).into_owned(),
            airspeed_mps: x[I_V],
            beta_rad: x[I_BETA],
            alpha_rad: x[I_ALPHA],
            euler_br_bt_rad: x.fixed_rows::<3>(I_EULER).into_owned(),
            omega_br_bt_radps: x.fixed_rows::<3>(I_OMEGA).into_owned(),
            thrust_n: x[I_THRUST],
            deflections_rad: x.fixed_rows::<N_DEFLECTIONS>(I_DEFL).into_owned(),
        }
    }
}

/// Wind terms at the receiver c.g., in B_R (uniform approximations from the wake model).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WindInput {
    /// W: velocity of the local air relative to the ground, in B_R, m/s.
    pub wind_br_mps: Vector3<f64>,
    /// W_dot: time derivative of the B_R components of W, m/s^2 (Eq. 6).
    pub wind_dot_br_mps2: Vector3<f64>,
    /// Rotational wind (P_w, Q_w, R_w), rad/s: aerodynamic rates are body rates minus these.
    pub omega_wind_br_radps: Vector3<f64>,
}

/// The receiver plant: parameters plus the precomputed inertia inverse and actuators.
#[derive(Debug, Clone, PartialEq)]
pub struct ReceiverPlant {
    /// Parameters.
    pub params: ReceiverParams,
    /// Actuator and engine model.
    pub actuators: Actuators,
    inertia: Matrix3<f64>,
    inertia_inv: Matrix3<f64>,
}

impl ReceiverPlant {
    /// Build from parameters (validated: the inertia is positive definite).
    #[must_use]
    pub fn new(params: ReceiverParams) -> Self {
        let inertia = params.inertia();
        let inertia_inv = inertia
            .try_inverse()
            .expect("validated parameters give an invertible inertia");
        Self {
            actuators: Actuators::new(&params),
            params,
            inertia,
            inertia_inv,
        }
    }

    /// The data file's mass properties (no fuel taken on).
    #[must_use]
    pub fn nominal_mass(&self) -> MassProperties {
        MassProperties::nominal(self.params.mass.mass_kg, self.inertia, self.inertia_inv)
    }

    /// The mass properties with `fuel_kg` taken on into the data file's `[fuel]` tanks.
    #[must_use]
    pub fn mass_with_fuel(&self, fuel_kg: f64) -> MassProperties {
        self.nominal_mass()
            .with_fuel(&self.params.fuel.tanks(), fuel_kg)
    }

    /// The mass properties with `fuel_kg` taken on and `rate_kgps` flowing in at the
    /// receptacle (taken at the reference point).
    #[must_use]
    pub fn mass_in_transfer(&self, fuel_kg: f64, rate_kgps: f64) -> MassProperties {
        self.nominal_mass().with_fuel_flow(
            &self.params.fuel.tanks(),
            fuel_kg,
            rate_kgps,
            &Vector3::zeros(),
        )
    }

    /// The state derivative (Eqs. 5-8, engine, servos) with commands `cmd`, tanker
    /// motion `tanker` and wind `wind` at this instant, at the data file's mass.
    #[must_use]
    pub fn derivative(
        &self,
        x: &StateVector,
        cmd: &Controls,
        tanker: &TankerMotion,
        wind: &WindInput,
    ) -> StateVector {
        self.derivative_with_mass(x, cmd, tanker, wind, &self.nominal_mass())
    }

    /// [`Self::derivative`] at the mass properties `mass`.
    #[must_use]
    pub fn derivative_with_mass(
        &self,
        x: &StateVector,
        cmd: &Controls,
        tanker: &TankerMotion,
        wind: &WindInput,
        mass: &MassProperties,
    ) -> StateVector {
        let defl: Deflections = x.fixed_rows::<N_DEFLECTIONS>(I_DEFL).into_owned();
        let rigid = self.rigid_derivative(x, &defl, tanker, wind, mass, None);
        let mut dx = StateVector::zeros();
        dx.fixed_rows_mut::<I_THRUST>(0)
            .copy_from(&rigid.fixed_rows::<I_THRUST>(0));
        dx[I_THRUST] = self.actuators.thrust_rate(cmd[THROTTLE], x[I_THRUST]);
        dx.fixed_rows_mut::<N_DEFLECTIONS>(I_DEFL)
            .copy_from(&self.actuators.servo_rates(cmd, &defl));
        dx
    }

    /// Derivative of the design model: rigid body + engine (13 states) with the
    /// deflections equal to their commands (servos taken as ideal) and throttle `u[5]`.
    #[must_use]
    pub fn design_derivative(
        &self,
        x: &SVector<f64, N_RIGID>,
        u: &Controls,
        tanker: &TankerMotion,
    ) -> SVector<f64, N_RIGID> {
        self.design_derivative_in(x, u, tanker, None, &WindInput::default())
    }

    /// [`Self::design_derivative`] with gravity in B_T given directly, `gravity_bt_mps2`
    /// (instead of from the tanker's Euler angles): the linearisation of the feedforward
    /// treats it as an input (`crate::feedforward`).
    #[must_use]
    pub fn design_derivative_in_gravity(
        &self,
        x: &SVector<f64, N_RIGID>,
        u: &Controls,
        tanker: &TankerMotion,
        gravity_bt_mps2: &Vector3<f64>,
    ) -> SVector<f64, N_RIGID> {
        self.design_derivative_in(x, u, tanker, Some(gravity_bt_mps2), &WindInput::default())
    }

    /// [`Self::design_derivative`] in the wind `wind` (the feedforward's wake channel
    /// linearises in it, `crate::feedforward`).
    #[must_use]
    pub fn design_derivative_in_wind(
        &self,
        x: &SVector<f64, N_RIGID>,
        u: &Controls,
        tanker: &TankerMotion,
        wind: &WindInput,
    ) -> SVector<f64, N_RIGID> {
        self.design_derivative_in(x, u, tanker, None, wind)
    }

    fn design_derivative_in(
        &self,
        x: &SVector<f64, N_RIGID>,
        u: &Controls,
        tanker: &TankerMotion,
        gravity_bt_mps2: Option<&Vector3<f64>>,
        wind: &WindInput,
    ) -> SVector<f64, N_RIGID> {
        let mut full = StateVector::zeros();
        full.fixed_rows_mut::<N_RIGID>(0).copy_from(x);
        let defl: Deflections = u.fixed_rows::<N_DEFLECTIONS>(0).into_owned();
        let mut d = self.rigid_derivative(
            &full,
            &defl,
            tanker,
            wind,
            &self.nominal_mass(),
            gravity_bt_mps2,
        );
        d[I_THRUST] = self.actuators.thrust_rate(u[THROTTLE], x[I_THRUST]);
        d.fixed_rows::<N_RIGID>(0).into_owned()
    }

    /// Eqs. (5)-(8): derivative of the first 12 states (entries 12.. are zero), at the mass
    /// properties `mass`; gravity from the tanker's attitude, or `gravity_bt_mps2` in B_T.
    fn rigid_derivative(
        &self,
        x: &StateVector,
        defl: &Deflections,
        tanker: &TankerMotion,
        wind: &WindInput,
        mass: &MassProperties,
        gravity_bt_mps2: Option<&Vector3<f64>>,
    ) -> StateVector {
        let m = mass.mass_kg;
        let xi = x.fixed_rows::<3>(0).into_owned();
        let (v, beta, alpha) = (x[I_V], x[I_BETA], x[I_ALPHA]);
        let (phi, theta, psi) = (x[I_EULER], x[I_EULER + 1], x[I_EULER + 2]);
        let omega_rel: Vector3<f64> = x.fixed_rows::<3>(I_OMEGA).into_owned();
        let r_br_bt = r_b_ref_from_euler_zyx(phi, theta, psi);
        let e_t = tanker.euler_bt_i_rad;
        let r_bt_i = r_b_ref_from_euler_zyx(e_t.x, e_t.y, e_t.z);
        let omega_t = tanker.omega_bt_radps;
        let omega_t_br = r_br_bt * omega_t;
        let omega_br = omega_rel + omega_t_br;
        let va_br = body_velocity_from_wind(v, alpha, beta);
        let vel_br = va_br + wind.wind_br_mps;

        // Eq. (5).
        let xi_dot = r_br_bt.transpose() * vel_br - tanker.vel_bt_mps - omega_t.cross(&xi);

        // Air density at the receiver's altitude.
        let pos_i = tanker.pos_i_m + r_bt_i.transpose() * xi;
        let rho = Atmosphere::isa(-pos_i.z).density_kgpm3;
        let air = AirData {
            airspeed_mps: v,
            alpha_rad: alpha,
            beta_rad: beta,
            rates_br_radps: omega_br - wind.omega_wind_br_radps,
            density_kgpm3: rho,
        };
        let ld = loads(&self.params, &air, defl, x[I_THRUST]);

        // Eq. (6): gravity through R_BRBT R_BTI M_R.
        let gravity_bt_n = match gravity_bt_mps2 {
            None => r_bt_i * Vector3::new(0.0, 0.0, m * refuel_models::G0),
            Some(g) => g * m,
        };
        let gravity_br = r_br_bt * gravity_bt_n;
        let mut va_dot_br =
            -omega_br.cross(&vel_br) - wind.wind_dot_br_mps2 + (gravity_br + ld.force_br_n) / m;
        // Fuel entering at the receptacle with the velocity of the tanker-fixed point there
        // (the boom's nozzle): relative to the receiver, v_f - v = -xi_dot (Eq. 5).
        let fuel_rel_vel_br = r_br_bt * -xi_dot;
        if let Some(flow) = &mass.flow {
            va_dot_br += flow.force_n(&fuel_rel_vel_br) / m;
        }
        let vba_dot = wind_axis_rates(&va_br, &va_dot_br);

        // Eq. (7).
        let euler_dot = euler_rates_zyx(phi, theta, &omega_rel);

        // Eq. (8), about the c.g. (the moments taken there when fuel has moved it).
        let mut moment = mass.moment_about_cg(ld.moment_br_nm, &ld.force_br_n);
        if let Some(flow) = &mass.flow {
            moment += flow.moment_nm(&omega_br, &fuel_rel_vel_br);
        }
        let omega_br_dot =
            mass.inertia_inv * (moment - omega_br.cross(&(mass.inertia_kgm2 * omega_br)));
        let omega_rel_dot =
            omega_br_dot + omega_rel.cross(&omega_t_br) - r_br_bt * tanker.omega_dot_bt_radps2;

        let mut dx = StateVector::zeros();
        dx.fixed_rows_mut::<3>(0).copy_from(&xi_dot);
        dx[I_V] = vba_dot.x;
        dx[I_BETA] = vba_dot.y;
        dx[I_ALPHA] = vba_dot.z;
        dx.fixed_rows_mut::<3>(I_EULER).copy_from(&euler_dot);
        dx.fixed_rows_mut::<3>(I_OMEGA).copy_from(&omega_rel_dot);
        dx
    }

    /// One RK4 step of `dt` seconds. `tanker_at(tau)` gives the tanker's motion at time
    /// `tau` in [0, dt] into the step (evaluated at 0, dt/2 and dt); commands and wind
    /// are held over the step. Servo positions are clamped into their limits afterwards.
    /// At the data file's mass.
    #[must_use]
    pub fn step(
        &self,
        x: &StateVector,
        cmd: &Controls,
        wind: &WindInput,
        dt: f64,
        tanker_at: impl Fn(f64) -> TankerMotion,
    ) -> StateVector {
        let m = self.nominal_mass();
        self.step_with_mass(x, cmd, wind, dt, tanker_at, &[m, m, m])
    }

    /// [`Self::step`] with the mass properties at the step's start, middle and end
    /// (`mass[0]`, `mass[1]`, `mass[2]`: the fuel taken on changes them through the step).
    #[must_use]
    pub fn step_with_mass(
        &self,
        x: &StateVector,
        cmd: &Controls,
        wind: &WindInput,
        dt: f64,
        tanker_at: impl Fn(f64) -> TankerMotion,
        mass: &[MassProperties; 3],
    ) -> StateVector {
        let stage_motion = [tanker_at(0.0), tanker_at(0.5 * dt), tanker_at(dt)];
        // rk4_step evaluates its slopes at t, t + dt/2, t + dt/2, t + dt, in that order.
        const STAGE: [usize; 4] = [0, 1, 1, 2];
        let mut k = 0;
        let mut next = rk4_step(x, dt, |s| {
            let i = STAGE[k];
            let d = self.derivative_with_mass(s, cmd, &stage_motion[i], wind, &mass[i]);
            k += 1;
            d
        });
        let clamped = self
            .actuators
            .clamp_positions(&next.fixed_rows::<N_DEFLECTIONS>(I_DEFL).into_owned());
        next.fixed_rows_mut::<N_DEFLECTIONS>(I_DEFL)
            .copy_from(&clamped);
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_vector_round_trips() {
        let s = ReceiverState {
            xi_bt_m: Vector3::new(-25.0, 1.0, 6.0),
            airspeed_mps: 200.0,
            beta_rad: 0.01,
            alpha_rad: 0.05,
            euler_br_bt_rad: Vector3::new(0.1, 0.2, 0.3),
            omega_br_bt_radps: Vector3::new(0.01, 0.02, 0.03),
            thrust_n: 18_000.0,
            deflections_rad: Deflections::from([0.1, 0.2, 0.3, 0.4, 0.5]),
        };
        assert_eq!(ReceiverState::from_vector(&s.to_vector()), s);
    }

    /// Flying in formation with a tanker in still air at the same velocity and attitude,
    /// with zero relative rates, the relative position does not move (Eq. 5).
    #[test]
    fn formation_at_rest_has_zero_position_rate() {
        let plant = ReceiverPlant::new(ReceiverParams::load_default().unwrap());
        let tanker = TankerMotion {
            pos_i_m: Vector3::new(0.0, 0.0, -7010.0),
            vel_bt_mps: body_velocity_from_wind(200.0, 0.05, 0.0),
            ..TankerMotion::default()
        };
        let s = ReceiverState {
            xi_bt_m: Vector3::new(-25.33, 0.0, 6.46),
            airspeed_mps: 200.0,
            beta_rad: 0.0,
            alpha_rad: 0.05,
            euler_br_bt_rad: Vector3::zeros(),
            omega_br_bt_radps: Vector3::zeros(),
            thrust_n: 0.0,
            deflections_rad: Deflections::zeros(),
        };
        let d = plant.derivative(
            &s.to_vector(),
            &Controls::zeros(),
            &tanker,
            &WindInput::default(),
        );
        assert!(d.fixed_rows::<3>(0).norm() < 1e-12);
    }
}
