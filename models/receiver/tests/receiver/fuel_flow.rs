//! Fuel taken on in contact (issue 13): the momentum the fuel brings in, q (v_f - v) / m
//! with v_f the velocity of the tanker-fixed point at the receptacle, is the only change a
//! flow makes to the translational equation (Eq. 6) at a given mass, and it damps the
//! receiver's motion relative to the tanker.

use nalgebra::Vector3;
use refuel_models::motion::TankerMotion;
use refuel_receiver::actuators::{Controls, THROTTLE};
use refuel_receiver::params::ReceiverParams;
use refuel_receiver::plant::{ReceiverPlant, ReceiverState, WindInput, I_OMEGA, I_V};

/// Tanker straight and level at 200 m/s, the receiver aligned with it at 201 m/s, alpha =
/// beta = 0, no rotation: xi_dot = (1, 0, 0) m/s and V_dot changes by -q / m exactly.
#[test]
fn fuel_entering_at_the_tankers_velocity_damps_the_relative_speed() {
    let plant = ReceiverPlant::new(ReceiverParams::load_default().unwrap());
    let tanker = TankerMotion {
        pos_i_m: Vector3::new(0.0, 0.0, -7010.0),
        vel_bt_mps: Vector3::new(200.0, 0.0, 0.0),
        airspeed_mps: 200.0,
        ..TankerMotion::default()
    };
    let s = ReceiverState {
        xi_bt_m: Vector3::new(-25.33, 0.0, 6.46),
        airspeed_mps: 201.0,
        beta_rad: 0.0,
        alpha_rad: 0.0,
        euler_br_bt_rad: Vector3::zeros(),
        omega_br_bt_radps: Vector3::zeros(),
        thrust_n: 20_000.0,
        deflections_rad: Default::default(),
    };
    let x = s.to_vector();
    let mut cmd = Controls::zeros();
    cmd[THROTTLE] = 0.3;
    let wind = WindInput::default();
    let (fuel, q) = (1500.0, 13.0);
    let still = plant.mass_in_transfer(fuel, 0.0);
    let flowing = plant.mass_in_transfer(fuel, q);
    let d0 = plant.derivative_with_mass(&x, &cmd, &tanker, &wind, &still);
    let d1 = plant.derivative_with_mass(&x, &cmd, &tanker, &wind, &flowing);
    let expected = -q * 1.0 / still.mass_kg;
    let dv = d1[I_V] - d0[I_V];
    assert!(
        (dv - expected).abs() <= 1e-9 * expected.abs(),
        "V_dot changes by {dv}, expected {expected}"
    );
    // Everything else is unchanged: beta, alpha (the push is along V), and, without
    // rotation, the body rates (I_dot omega = 0, the receptacle's moment arm is the c.g.
    // shift, the push along it has no moment about the c.g. here).
    for i in (0..d0.len()).filter(|&i| i != I_V) {
        let tol = if (I_OMEGA..I_OMEGA + 3).contains(&i) {
            1e-15
        } else {
            0.0
        };
        assert!(
            (d1[i] - d0[i]).abs() <= tol,
            "state {i}: {} vs {}",
            d1[i],
            d0[i]
        );
    }
    // No flow: the mass properties of the fuel on board, bit for bit.
    assert_eq!(
        plant.mass_in_transfer(fuel, 0.0),
        plant.mass_with_fuel(fuel)
    );
}
