//! Issue 4, test 1: the relative equations (Eqs. 5-8) agree with an independent
//! inertial-frame integration of the same receiver over a tanker that turns, climbs,
//! pitches and rolls, once the inertial result is transformed into B_T.
//!
//! The inertial model is the textbook flat-earth 6-DOF: position and velocity in I,
//! attitude as a quaternion (q_dot = q (x) (0, omega) / 2), Euler's equation for the
//! body rates. It shares only the load model (`aero::loads`) with the plant, so any
//! error in the relative kinematics or in the transport terms of Eqs. (5)-(8) shows.
//! The tanker is analytic with exact rates and angular accelerations.
//!
//! Bound: both are RK4 at the same dt on exact right-hand sides, but in different
//! coordinates, so they differ by the two global truncation errors, O(dt^4). The test
//! checks the difference at dt = 0.01 s over 60 s against a bound and that halving dt
//! shrinks it by about 2^4 (so it is truncation, not a modelling difference).

use nalgebra::{Matrix3, Quaternion, Rotation3, SVector, UnitQuaternion, Vector3};
use refuel_models::atmosphere::Atmosphere;
use refuel_models::frames::{
    body_rates_from_euler_rates, r_b_ref_from_euler_zyx, wind_from_body_velocity,
};
use refuel_models::motion::TankerMotion;
use refuel_models::motion_builders::body_rate_derivative;
use refuel_receiver::actuators::{Controls, Deflections, PITCH_FLAP, THROTTLE};
use refuel_receiver::aero::{loads, AirData};
use refuel_receiver::params::ReceiverParams;
use refuel_receiver::plant::{ReceiverPlant, ReceiverState, StateVector, WindInput};

/// Analytic tanker: constant-rate climbing turn of the velocity, with pitch and bank
/// oscillating about their means (so omega and omega_dot vary in time).
struct AnalyticTanker {
    speed_mps: f64,
    turn_radps: f64,
    climb_rad: f64,
    altitude0_m: f64,
}

impl AnalyticTanker {
    /// Euler angles and their first and second derivatives at t.
    fn euler(&self, t: f64) -> [Vector3<f64>; 3] {
        let (a, w1, b, w2) = (0.02, 0.3, 0.05, 0.2);
        let (th0, ph0) = (0.06, 0.4);
        [
            Vector3::new(
                ph0 + b * (w2 * t).sin(),
                th0 + a * (w1 * t).sin(),
                self.turn_radps * t,
            ),
            Vector3::new(
                b * w2 * (w2 * t).cos(),
                a * w1 * (w1 * t).cos(),
                self.turn_radps,
            ),
            Vector3::new(
                -b * w2 * w2 * (w2 * t).sin(),
                -a * w1 * w1 * (w1 * t).sin(),
                0.0,
            ),
        ]
    }

    fn at(&self, t: f64) -> TankerMotion {
        let [e, ed, edd] = self.euler(t);
        let omega = body_rates_from_euler_rates(e.x, e.y, &ed);
        let omega_dot = body_rate_derivative(&e, &ed, &edd);
        let (v, w, g) = (self.speed_mps, self.turn_radps, self.climb_rad);
        let chi = w * t;
        let vel_i = v * Vector3::new(g.cos() * chi.cos(), g.cos() * chi.sin(), -g.sin());
        let pos_i = Vector3::new(
            v * g.cos() * chi.sin() / w,
            v * g.cos() * (1.0 - chi.cos()) / w,
            -self.altitude0_m - v * g.sin() * t,
        );
        TankerMotion {
            pos_i_m: pos_i,
            vel_bt_mps: r_b_ref_from_euler_zyx(e.x, e.y, e.z) * vel_i,
            euler_bt_i_rad: e,
            omega_bt_radps: omega,
            omega_dot_bt_radps2: omega_dot,
            airspeed_mps: v,
            ..TankerMotion::default()
        }
    }
}

/// Inertial 6-DOF state: r_I (0..3), v_I (3..6), quaternion w,i,j,k of B_R in I (6..10),
/// omega_BR in B_R (10..13).
type Inertial = SVector<f64, 13>;

struct InertialReceiver<'a> {
    params: &'a ReceiverParams,
    defl: Deflections,
    thrust_n: f64,
    inertia: Matrix3<f64>,
    /// Constant inertial wind (air velocity over the ground) in I, m/s.
    wind_i_mps: Vector3<f64>,
}

impl InertialReceiver<'_> {
    fn r_i_b(s: &Inertial) -> Matrix3<f64> {
        UnitQuaternion::from_quaternion(Quaternion::new(s[6], s[7], s[8], s[9]))
            .to_rotation_matrix()
            .into_inner()
    }

    fn derivative(&self, s: &Inertial) -> Inertial {
        let m = self.params.mass.mass_kg;
        let r_i_b = Self::r_i_b(s);
        let vel_i = Vector3::new(s[3], s[4], s[5]);
        let omega = Vector3::new(s[10], s[11], s[12]);
        let v_b = r_i_b.transpose() * (vel_i - self.wind_i_mps);
        let (v, alpha, beta) = wind_from_body_velocity(&v_b);
        let air = AirData {
            airspeed_mps: v,
            alpha_rad: alpha,
            beta_rad: beta,
            rates_br_radps: omega,
            density_kgpm3: Atmosphere::isa(-s[2]).density_kgpm3,
        };
        let ld = loads(self.params, &air, &self.defl, self.thrust_n);
        let acc_i = r_i_b * ld.force_br_n / m + Vector3::new(0.0, 0.0, refuel_models::G0);
        let q = Quaternion::new(s[6], s[7], s[8], s[9]);
        let q_dot = q * Quaternion::new(0.0, omega.x, omega.y, omega.z) * 0.5;
        let omega_dot = self.inertia.try_inverse().unwrap()
            * (ld.moment_br_nm - omega.cross(&(self.inertia * omega)));
        let mut d = Inertial::zeros();
        d.fixed_rows_mut::<3>(0).copy_from(&vel_i);
        d.fixed_rows_mut::<3>(3).copy_from(&acc_i);
        d[6] = q_dot.w;
        d[7] = q_dot.i;
        d[8] = q_dot.j;
        d[9] = q_dot.k;
        d.fixed_rows_mut::<3>(10).copy_from(&omega_dot);
        d
    }
}

struct Errors {
    position_m: f64,
    attitude_rad: f64,
    airspeed_mps: f64,
    distance_m: f64,
}

fn run(dt: f64, t_end: f64) -> Errors {
    let params = ReceiverParams::load_default().unwrap();
    let plant = ReceiverPlant::new(params);
    let tanker = AnalyticTanker {
        speed_mps: 200.0,
        turn_radps: 1.7f64.to_radians(),
        climb_rad: 0.03,
        altitude0_m: 7010.0,
    };
    let mut defl = Deflections::zeros();
    defl[PITCH_FLAP] = -0.006;
    let mut cmd = Controls::zeros();
    cmd.fixed_rows_mut::<5>(0).copy_from(&defl);
    cmd[THROTTLE] = 0.32;
    let thrust = cmd[THROTTLE] * params.engine.max_thrust_n;
    let s0 = ReceiverState {
        xi_bt_m: Vector3::new(-25.33, 0.0, 6.46),
        airspeed_mps: 201.0,
        beta_rad: 0.01,
        alpha_rad: 0.06,
        euler_br_bt_rad: Vector3::new(-0.35, -0.03, 0.02),
        omega_br_bt_radps: Vector3::new(0.01, -0.005, 0.002),
        thrust_n: thrust,
        deflections_rad: defl,
    };

    // Same physical initial condition in I.
    let m0 = tanker.at(0.0);
    let e = m0.euler_bt_i_rad;
    let r_bt_i = r_b_ref_from_euler_zyx(e.x, e.y, e.z);
    let r_br_bt = r_b_ref_from_euler_zyx(
        s0.euler_br_bt_rad.x,
        s0.euler_br_bt_rad.y,
        s0.euler_br_bt_rad.z,
    );
    let r_br_i = r_br_bt * r_bt_i;
    let va_br =
        refuel_models::frames::body_velocity_from_wind(s0.airspeed_mps, s0.alpha_rad, s0.beta_rad);
    let q0 =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r_br_i.transpose()));
    let mut si = Inertial::zeros();
    si.fixed_rows_mut::<3>(0)
        .copy_from(&(m0.pos_i_m + r_bt_i.transpose() * s0.xi_bt_m));
    si.fixed_rows_mut::<3>(3)
        .copy_from(&(r_br_i.transpose() * va_br));
    si[6] = q0.w;
    si[7] = q0.i;
    si[8] = q0.j;
    si[9] = q0.k;
    si.fixed_rows_mut::<3>(10)
        .copy_from(&(s0.omega_br_bt_radps + r_br_bt * m0.omega_bt_radps));

    let inertial = InertialReceiver {
        params: &params,
        defl,
        thrust_n: thrust,
        inertia: params.inertia(),
        wind_i_mps: Vector3::zeros(),
    };
    let mut x: StateVector = s0.to_vector();
    let n = (t_end / dt).round() as u64;
    for k in 0..n {
        let t0 = k as f64 * dt;
        x = plant.step(&x, &cmd, &WindInput::default(), dt, |tau| {
            tanker.at(t0 + tau)
        });
        si = refuel_models::integrate::rk4_step(&si, dt, |s| inertial.derivative(s));
    }
    let t = n as f64 * dt;
    let mt = tanker.at(t);
    let e = mt.euler_bt_i_rad;
    let r_bt_i = r_b_ref_from_euler_zyx(e.x, e.y, e.z);
    let xi_inertial = r_bt_i * (Vector3::new(si[0], si[1], si[2]) - mt.pos_i_m);
    let r_br_bt_inertial = InertialReceiver::r_i_b(&si).transpose() * r_bt_i.transpose();
    let rel = ReceiverState::from_vector(&x);
    let r_br_bt_rel = r_b_ref_from_euler_zyx(
        rel.euler_br_bt_rad.x,
        rel.euler_br_bt_rad.y,
        rel.euler_br_bt_rad.z,
    );
    // Attitude error: rotation angle of R_rel R_inertial^T, from its skew part (exact
    // to first order and well conditioned near zero, unlike acos of the trace).
    let d = r_br_bt_rel * r_br_bt_inertial.transpose();
    let attitude_rad = (0.5
        * Vector3::new(
            d[(2, 1)] - d[(1, 2)],
            d[(0, 2)] - d[(2, 0)],
            d[(1, 0)] - d[(0, 1)],
        )
        .norm())
    .asin();
    let v_b = InertialReceiver::r_i_b(&si).transpose() * Vector3::new(si[3], si[4], si[5]);
    Errors {
        position_m: (xi_inertial - rel.xi_bt_m).norm(),
        attitude_rad,
        airspeed_mps: (v_b.norm() - rel.airspeed_mps).abs(),
        distance_m: rel.xi_bt_m.norm(),
    }
}

#[test]
fn analytic_tanker_rates_are_exact() {
    let tanker = AnalyticTanker {
        speed_mps: 200.0,
        turn_radps: 1.7f64.to_radians(),
        climb_rad: 0.03,
        altitude0_m: 7010.0,
    };
    let (t, h) = (13.7, 1e-5);
    let m = tanker.at(t);
    let fd = (tanker.at(t + h).omega_bt_radps - tanker.at(t - h).omega_bt_radps) / (2.0 * h);
    assert!(
        (fd - m.omega_dot_bt_radps2).norm() < 1e-9,
        "{fd} vs {}",
        m.omega_dot_bt_radps2
    );
    let vel_i = (tanker.at(t + h).pos_i_m - tanker.at(t - h).pos_i_m) / (2.0 * h);
    let e = m.euler_bt_i_rad;
    assert!((r_b_ref_from_euler_zyx(e.x, e.y, e.z) * vel_i - m.vel_bt_mps).norm() < 1e-6);
}

#[test]
fn relative_equations_match_inertial_integration_over_a_climbing_turn() {
    let coarse = run(0.02, 60.0);
    let fine = run(0.01, 60.0);
    eprintln!(
        "dt 0.01: position {:.3e} m, attitude {:.3e} rad, airspeed {:.3e} m/s, |xi| {:.1} m; \
         dt 0.02: position {:.3e} m, attitude {:.3e} rad",
        fine.position_m,
        fine.attitude_rad,
        fine.airspeed_mps,
        fine.distance_m,
        coarse.position_m,
        coarse.attitude_rad
    );
    // The receiver flies open loop and drifts well away from the contact point, so the
    // comparison covers large relative positions and attitudes.
    assert!(fine.distance_m > 30.0);
    assert!(
        fine.position_m < 1e-6,
        "position error {:.3e} m",
        fine.position_m
    );
    assert!(
        fine.attitude_rad < 1e-9,
        "attitude error {:.3e} rad",
        fine.attitude_rad
    );
    assert!(
        fine.airspeed_mps < 1e-8,
        "airspeed error {:.3e} m/s",
        fine.airspeed_mps
    );
    // Truncation, not modelling: halving dt divides the difference by about 2^4 = 16.
    let ratio = coarse.position_m / fine.position_m;
    assert!((10.0..24.0).contains(&ratio), "dt-halving ratio {ratio}");
}

/// Relative coordinates (xi, V, beta, alpha, euler, omega_rel) of an inertial state.
fn relative_of(s: &Inertial, m: &TankerMotion, wind_i: &Vector3<f64>) -> [f64; 12] {
    let e = m.euler_bt_i_rad;
    let r_bt_i = r_b_ref_from_euler_zyx(e.x, e.y, e.z);
    let r_i_b = InertialReceiver::r_i_b(s);
    let xi = r_bt_i * (Vector3::new(s[0], s[1], s[2]) - m.pos_i_m);
    let r_br_bt = r_i_b.transpose() * r_bt_i.transpose();
    let (phi, theta, psi) = refuel_models::frames::euler_zyx_from_r_b_ref(&r_br_bt);
    let (v, alpha, beta) =
        wind_from_body_velocity(&(r_i_b.transpose() * (Vector3::new(s[3], s[4], s[5]) - wind_i)));
    let w_rel = Vector3::new(s[10], s[11], s[12]) - r_br_bt * m.omega_bt_radps;
    [
        xi.x, xi.y, xi.z, v, beta, alpha, phi, theta, psi, w_rel.x, w_rel.y, w_rel.z,
    ]
}

/// The wind terms of Eqs. (5)-(6) (W and W_dot) and every transport term of Eqs.
/// (5)-(8) at one instant: the relative derivative equals the time derivative of the
/// relative coordinates of an inertial motion in a uniform steady wind (central
/// differences of RK4 sub-steps of the inertial model, h = 1e-3 s).
#[test]
fn relative_derivative_with_wind_matches_inertial_motion() {
    let params = ReceiverParams::load_default().unwrap();
    let plant = ReceiverPlant::new(params);
    let tanker = AnalyticTanker {
        speed_mps: 200.0,
        turn_radps: 1.7f64.to_radians(),
        climb_rad: 0.03,
        altitude0_m: 7010.0,
    };
    let wind_i = Vector3::new(4.0, -3.0, 1.5);
    let t0 = 7.3;
    let m0 = tanker.at(t0);
    let mut defl = Deflections::zeros();
    defl[PITCH_FLAP] = -0.01;
    defl[refuel_receiver::actuators::ELEVON] = 0.02;
    let thrust = 20_000.0;
    let euler = Vector3::new(-0.3, 0.05, 0.1);
    let omega_rel = Vector3::new(0.02, -0.01, 0.015);
    let (v, alpha, beta) = (195.0, 0.07, 0.02);
    // Relative side.
    let e = m0.euler_bt_i_rad;
    let r_bt_i = r_b_ref_from_euler_zyx(e.x, e.y, e.z);
    let r_br_bt = r_b_ref_from_euler_zyx(euler.x, euler.y, euler.z);
    let r_br_i = r_br_bt * r_bt_i;
    let omega_br = omega_rel + r_br_bt * m0.omega_bt_radps;
    let w_br = r_br_i * wind_i;
    let wind = WindInput {
        wind_br_mps: w_br,
        // B_R components of a constant inertial vector rotate at -omega_BR.
        wind_dot_br_mps2: -omega_br.cross(&w_br),
        omega_wind_br_radps: Vector3::zeros(),
    };
    let s = ReceiverState {
        xi_bt_m: Vector3::new(-30.0, 8.0, 5.0),
        airspeed_mps: v,
        beta_rad: beta,
        alpha_rad: alpha,
        euler_br_bt_rad: euler,
        omega_br_bt_radps: omega_rel,
        thrust_n: thrust,
        deflections_rad: defl,
    };
    let mut cmd = Controls::zeros();
    cmd.fixed_rows_mut::<5>(0).copy_from(&defl);
    cmd[THROTTLE] = thrust / params.engine.max_thrust_n;
    let d_rel = plant.derivative(&s.to_vector(), &cmd, &m0, &wind);
    // Inertial side, same physical state.
    let va_br = refuel_models::frames::body_velocity_from_wind(v, alpha, beta);
    let q0 =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r_br_i.transpose()));
    let mut si = Inertial::zeros();
    si.fixed_rows_mut::<3>(0)
        .copy_from(&(m0.pos_i_m + r_bt_i.transpose() * s.xi_bt_m));
    si.fixed_rows_mut::<3>(3)
        .copy_from(&(r_br_i.transpose() * (va_br + w_br)));
    si[6] = q0.w;
    si[7] = q0.i;
    si[8] = q0.j;
    si[9] = q0.k;
    si.fixed_rows_mut::<3>(10).copy_from(&omega_br);
    let inertial = InertialReceiver {
        params: &params,
        defl,
        thrust_n: thrust,
        inertia: params.inertia(),
        wind_i_mps: wind_i,
    };
    let h = 1e-3;
    let fwd = refuel_models::integrate::rk4_step(&si, h, |x| inertial.derivative(x));
    let back = refuel_models::integrate::rk4_step(&si, -h, |x| inertial.derivative(x));
    let (rp, rm) = (
        relative_of(&fwd, &tanker.at(t0 + h), &wind_i),
        relative_of(&back, &tanker.at(t0 - h), &wind_i),
    );
    let r0 = relative_of(&si, &m0, &wind_i);
    for i in 0..12 {
        // The state itself maps back exactly.
        assert!(
            (r0[i] - s.to_vector()[i]).abs() < 1e-9,
            "state {i}: {} vs {}",
            r0[i],
            s.to_vector()[i]
        );
        let fd = (rp[i] - rm[i]) / (2.0 * h);
        let tol = 1e-6 * (1.0 + d_rel[i].abs());
        assert!(
            (fd - d_rel[i]).abs() < tol,
            "rate {i}: inertial {fd} vs relative {}",
            d_rel[i]
        );
    }
}
