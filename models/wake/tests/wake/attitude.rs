//! The receiver's attitude enters only through R_BR_BT.
use nalgebra::Vector3;
use refuel_models::frames::r_b_ref_from_euler_zyx;
use refuel_wake::{Wake, WakeParams};

#[test]
fn euler_and_rotation_forms_agree_bit_for_bit() {
    let p = WakeParams::project_default();
    let m = p.nominal_tanker.motion();
    let mut wake = Wake::new(p);
    let xi = Vector3::new(-25.0, 4.0, 7.0);
    let eu = Vector3::new(0.1, -0.05, 0.2);
    let a = wake.effective_wind(&m, &xi, &eu, 30.0);
    let r = r_b_ref_from_euler_zyx(eu.x, eu.y, eu.z);
    let b = wake.effective_wind_with_rotation(&m, &xi, &r, 30.0);
    assert_eq!(a, b);
}

#[test]
fn yawing_the_receiver_by_half_a_turn_reverses_the_horizontal_wind_and_keeps_downwash() {
    // psi = pi: x_R = -x_T, y_R = -y_T, z_R = z_T. On the centreline at contact, the
    // span line maps onto itself (mirrored) and Wz is a span mean: it must not change.
    let p = WakeParams::project_default();
    let m = p.nominal_tanker.motion();
    let mut wake = Wake::new(p);
    let xi = Vector3::new(-25.33, 0.0, 6.46);
    let a = wake.effective_wind(&m, &xi, &Vector3::zeros(), 30.0);
    let b = wake.effective_wind(&m, &xi, &Vector3::new(0.0, 0.0, std::f64::consts::PI), 30.0);
    assert!((a.w_br_mps[2] - b.w_br_mps[2]).abs() < 1e-9, "{a:?} {b:?}");
    assert!((a.w_br_mps[0] + b.w_br_mps[0]).abs() < 1e-9, "{a:?} {b:?}");
    assert!(a.w_br_mps[2] > 3.0);
}
