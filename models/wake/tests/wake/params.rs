//! Parameter loading, derived geometry, ramp, decay and the W_dot helper.
use refuel_wake::params::{WakeParamsError, DEFAULT_WAKE_TOML};
use refuel_wake::{WakeParams, WindRate};

#[test]
fn the_shipped_data_file_loads_and_derives_the_sheet_values() {
    let p = WakeParams::project_default();
    // b0 = pi b / 4 = 31.32 m for b = 39.88 m (MODEL-DATA.md).
    assert!((p.wing.vortex_span_m() - 31.321).abs() < 1e-3);
    let m = p.nominal_tanker.motion();
    assert!(
        (m.density_kgpm3 - 0.5888).abs() < 5e-4,
        "ISA density at 7010 m"
    );
    // Gamma0 = W/(rho V b0), about 319 m^2/s at 120 t.
    let gamma0 = m.lift_n / (m.density_kgpm3 * m.airspeed_mps * p.wing.vortex_span_m());
    assert!((gamma0 - 319.0).abs() < 2.0, "Gamma0 {gamma0}");
    // CL = W/(qS) = 0.442, alpha = (CL - CL0)/CLa.
    assert!(
        (m.alpha_rad - (0.442 - 0.21) / 4.4).abs() < 5e-4,
        "alpha {}",
        m.alpha_rad
    );
    // Tips displaced by sweep (aft) and dihedral (up) from the apex.
    let (apex, tip) = (p.wing.apex_bt_m(), p.wing.starboard_tip_bt_m());
    let half = 0.5 * p.wing.vortex_span_m();
    assert!((apex[0] - tip[0] - half * 35f64.to_radians().tan()).abs() < 1e-12);
    assert!((apex[2] - tip[2] - half * 7f64.to_radians().tan()).abs() < 1e-12);
}

fn expect_out_of_range(text: &str, key: &str) {
    match WakeParams::from_toml_str(text, "bad.toml") {
        Err(e @ WakeParamsError::OutOfRange { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("bad.toml") && msg.contains(key),
                "message names file and key: {msg}"
            );
        }
        other => panic!("expected OutOfRange for {key}, got {other:?}"),
    }
}

#[test]
fn bad_values_and_unknown_keys_are_rejected_with_file_and_key() {
    expect_out_of_range(
        &DEFAULT_WAKE_TOML.replace("span_m = 39.88", "span_m = -1.0"),
        "wing.span_m",
    );
    expect_out_of_range(
        &DEFAULT_WAKE_TOML.replace("span_points = 11", "span_points = 1"),
        "receiver.span_points",
    );
    expect_out_of_range(
        &DEFAULT_WAKE_TOML.replace("fin_points = 0", "fin_points = 3"),
        "receiver.fin_height_m",
    );
    let unknown = DEFAULT_WAKE_TOML.replace("[core]", "[core]\nradius = 2.0");
    let e = WakeParams::from_toml_str(&unknown, "bad.toml").unwrap_err();
    assert!(
        matches!(e, WakeParamsError::Parse { .. }) && e.to_string().contains("bad.toml"),
        "{e}"
    );
    let profile = DEFAULT_WAKE_TOML.replace("\"burnham-hallock\"", "\"scully\"");
    assert!(WakeParams::from_toml_str(&profile, "bad.toml").is_err());
}

#[test]
fn the_ramp_is_a_c1_smoothstep_from_the_switch_on_time() {
    let s = WakeParams::project_default().switch;
    assert_eq!((s.on_time_s, s.ramp_duration_s), (10.0, 5.0));
    assert_eq!(s.factor(9.999), 0.0);
    assert_eq!(s.factor(10.0), 0.0);
    assert_eq!(s.factor(12.5), 0.5);
    assert_eq!(s.factor(15.0), 1.0);
    // Slope zero at both ends (C1): f(on + d) ~ 3 (d/T)^2.
    let d = 1e-4;
    assert!(s.factor(10.0 + d) < 1e-8 && 1.0 - s.factor(15.0 - d) < 1e-8);
}

#[test]
fn decay_follows_its_closed_forms() {
    let d = WakeParams::project_default().decay;
    let (gamma0, b0) = (319.0, 31.32);
    let t0 = 2.0 * std::f64::consts::PI * b0 * b0 / gamma0;
    assert!((t0 - 19.3).abs() < 0.1, "t0 about 19 s: {t0}");
    let k = d.circulation_time_over_t0;
    assert!((d.circulation_factor(k * t0, gamma0, b0) - (-1.0f64).exp()).abs() < 1e-12);
    assert_eq!(d.circulation_factor(0.0, gamma0, b0), 1.0);
    assert_eq!(d.core_radius2_m2(0.0, 1.2), 1.44);
    assert!((d.core_radius2_m2(2.0, 1.2) - (1.44 + 8.0 * d.eddy_viscosity_m2ps)).abs() < 1e-15);
}

#[test]
fn wind_rate_is_the_backward_difference_and_zero_on_the_first_step() {
    let mut r = WindRate::new(0.01);
    assert_eq!(r.update([1.0, 2.0, 3.0]), [0.0; 3]);
    let d = r.update([1.5, 2.0, 2.0]);
    assert!(
        (d[0] - 50.0).abs() < 1e-12 && d[1] == 0.0 && (d[2] + 100.0).abs() < 1e-12,
        "{d:?}"
    );
    // Resuming from published state gives the same next value.
    let mut resumed = WindRate {
        dt_s: 0.01,
        prev_w_br_mps: r.prev_w_br_mps,
        primed: r.primed,
    };
    assert_eq!(resumed.update([2.0, 2.0, 2.0]), r.update([2.0, 2.0, 2.0]));
}
