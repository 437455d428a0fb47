//! The pattern of MODEL-DATA.md ("Expected pattern 6.46 m below the tanker"), issue 5 show 4.
use nalgebra::Vector3;
use refuel_wake::{EffectiveWind, Wake, WakeParams};

const CONTACT_X_M: f64 = -25.33;
const CONTACT_Z_M: f64 = 6.46;

fn sweep() -> (f64, Vec<(f64, [f64; 3], EffectiveWind)>) {
    let p = WakeParams::project_default();
    let m = p.nominal_tanker.motion();
    let b = p.wing.span_m;
    let mut wake = Wake::new(p);
    let t = p.switch.full_on_time_s();
    let rows = (0..=120)
        .map(|i| {
            let y = b * i as f64 / 100.0;
            let ind = wake.induced_velocity_bt(&m, &[CONTACT_X_M, y, CONTACT_Z_M], t);
            let e = wake.effective_wind(
                &m,
                &Vector3::new(CONTACT_X_M, y, CONTACT_Z_M),
                &Vector3::zeros(),
                t,
            );
            (y / b, ind, e)
        })
        .collect();
    (b, rows)
}

#[test]
fn contact_sees_downwash_and_a_nose_down_pitching_gradient_of_the_expected_size() {
    let (_, rows) = sweep();
    let (_, ind, e) = rows[0];
    assert!(
        (3.5..6.5).contains(&ind[2]),
        "downwash at contact about 5 m/s: {ind:?}"
    );
    assert!(
        (3.5..6.5).contains(&e.w_br_mps[2]),
        "effective Wz about 5 m/s: {e:?}"
    );
    assert!(
        (-0.1..-0.025).contains(&e.pqr_w_radps[1]),
        "Qw about -0.05 rad/s: {e:?}"
    );
    assert!(
        ind[1].abs() < 1e-12 && e.pqr_w_radps[0].abs() < 1e-12,
        "no sidewash or roll on the centreline"
    );
}

#[test]
fn sweeping_laterally_downwash_turns_to_upwash_outboard_with_the_sign_change_between() {
    let (_, rows) = sweep();
    let first_up = rows
        .iter()
        .find(|r| r.2.w_br_mps[2] < 0.0)
        .expect("upwash somewhere outboard");
    assert!(
        (0.35..0.55).contains(&first_up.0),
        "sign change near 0.45 b: at {} b",
        first_up.0
    );
    let (y_peak, peak) = rows
        .iter()
        .map(|r| (r.0, r.2.w_br_mps[2]))
        .fold((0.0, f64::MAX), |a, b| if b.1 < a.1 { b } else { a });
    assert!(
        (0.5..0.8).contains(&y_peak),
        "peak upwash near 0.6 b: at {y_peak} b"
    );
    assert!(
        (-3.0..-0.8).contains(&peak),
        "peak upwash about -1..-2 m/s: {peak}"
    );
    // Strong sidewash and rolling gradient near the sign change, both far above the centreline's.
    let near: Vec<_> = rows
        .iter()
        .filter(|r| (0.35..0.55).contains(&r.0))
        .collect();
    let v_max = near
        .iter()
        .map(|r| r.2.w_br_mps[1].abs())
        .fold(0.0, f64::max);
    let p_max = near
        .iter()
        .map(|r| r.2.pqr_w_radps[0].abs())
        .fold(0.0, f64::max);
    assert!(v_max > 3.0, "strong sidewash near the sign change: {v_max}");
    assert!(
        p_max > 0.2,
        "strong rolling gradient near the sign change: {p_max}"
    );
    // Far outboard the field dies away.
    let last = rows.last().unwrap().2;
    assert!(
        last.w_br_mps[2].abs() < 1.0 && last.w_br_mps[1].abs() < 0.5,
        "weak at 1.2 b: {last:?}"
    );
}

#[test]
fn the_wake_is_off_before_the_switch_on_and_ramps_monotonically_to_full() {
    let p = WakeParams::project_default();
    let m = p.nominal_tanker.motion();
    let mut wake = Wake::new(p);
    let xi = Vector3::new(CONTACT_X_M, 0.0, CONTACT_Z_M);
    let at =
        |wake: &mut Wake, t: f64| wake.effective_wind(&m, &xi, &Vector3::zeros(), t).w_br_mps[2];
    assert_eq!(at(&mut wake, 0.0), 0.0);
    assert_eq!(at(&mut wake, p.switch.on_time_s - 1e-9), 0.0);
    let full = at(&mut wake, p.switch.full_on_time_s());
    assert_eq!(at(&mut wake, 1e4), full, "constant after the ramp");
    let mut prev = 0.0;
    for k in 1..=50 {
        let t = p.switch.on_time_s + p.switch.ramp_duration_s * k as f64 / 50.0;
        let w = at(&mut wake, t);
        assert!(w > prev, "monotone ramp at t = {t}");
        prev = w;
    }
    assert_eq!(prev, full);
}

#[test]
fn decay_is_under_one_percent_at_contact_and_weakens_the_far_wake() {
    let mut p = WakeParams::project_default();
    let m = p.nominal_tanker.motion();
    let t = p.switch.full_on_time_s();
    let with = Wake::new(p);
    p.decay.circulation_time_over_t0 = 1e300;
    p.decay.eddy_viscosity_m2ps = 0.0;
    let without = Wake::new(p);
    let near_a = with.induced_velocity_bt(&m, &[CONTACT_X_M, 0.0, CONTACT_Z_M], t)[2];
    let near_b = without.induced_velocity_bt(&m, &[CONTACT_X_M, 0.0, CONTACT_Z_M], t)[2];
    assert!(
        near_a < near_b && (near_b - near_a) / near_b < 0.01,
        "{near_a} vs {near_b}"
    );
    let far_a = with.induced_velocity_bt(&m, &[-4000.0, 0.0, -200.0], t)[2];
    let far_b = without.induced_velocity_bt(&m, &[-4000.0, 0.0, -200.0], t)[2];
    assert!(
        far_a < 0.9 * far_b,
        "20 s old wake decays: {far_a} vs {far_b}"
    );
}
