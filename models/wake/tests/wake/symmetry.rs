//! Mirror symmetry of the field about the tanker's x-z plane (issue 5, show 2).
use nalgebra::Vector3;
use refuel_wake::{Wake, WakeParams};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn mirroring_y_flips_v_and_keeps_u_and_w_of_the_induced_field() {
    let p = WakeParams::project_default();
    let m = p.nominal_tanker.motion();
    let wake = Wake::new(p);
    for y in [0.7, 4.0, 12.0, 17.5, 25.0, 60.0] {
        for (x, z) in [(-25.33, 6.46), (-40.0, 2.0), (-10.0, -3.0)] {
            let a = wake.induced_velocity_bt(&m, &[x, y, z], 100.0);
            let b = wake.induced_velocity_bt(&m, &[x, -y, z], 100.0);
            assert!(
                close(a[0], b[0]) && close(a[1], -b[1]) && close(a[2], b[2]),
                "at ({x}, +-{y}, {z}): {a:?} vs {b:?}"
            );
            assert!(a[1].abs() > 1e-6, "non-trivial sidewash at y = {y}: {a:?}");
        }
    }
}

#[test]
fn mirroring_y_flips_wy_p_and_r_and_keeps_wx_wz_and_q_of_the_effective_wind() {
    let p = WakeParams::project_default();
    let m = p.nominal_tanker.motion();
    let mut wake = Wake::new(p);
    for y in [3.0, 10.0, 18.0, 24.0] {
        let a = wake.effective_wind(&m, &Vector3::new(-25.33, y, 6.46), &Vector3::zeros(), 100.0);
        let b = wake.effective_wind(
            &m,
            &Vector3::new(-25.33, -y, 6.46),
            &Vector3::zeros(),
            100.0,
        );
        let (wa, wb, ra, rb) = (a.w_br_mps, b.w_br_mps, a.pqr_w_radps, b.pqr_w_radps);
        assert!(
            close(wa[0], wb[0]) && close(wa[1], -wb[1]) && close(wa[2], wb[2]),
            "W at +-{y}: {wa:?} {wb:?}"
        );
        assert!(
            close(ra[0], -rb[0]) && close(ra[1], rb[1]) && close(ra[2], -rb[2]),
            "PQR at +-{y}: {ra:?} {rb:?}"
        );
        assert!(
            ra[0].abs() > 1e-4,
            "non-trivial rolling gradient at y = {y}: {ra:?}"
        );
    }
    // On the centreline the antisymmetric terms vanish.
    let c = wake.effective_wind(
        &m,
        &Vector3::new(-25.33, 0.0, 6.46),
        &Vector3::zeros(),
        100.0,
    );
    assert!(
        c.w_br_mps[1].abs() < 1e-12
            && c.pqr_w_radps[0].abs() < 1e-12
            && c.pqr_w_radps[2].abs() < 1e-12,
        "{c:?}"
    );
}
