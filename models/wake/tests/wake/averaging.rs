//! The averaging returns value and slopes of an exactly linear field (issue 5, show 3).
use refuel_wake::params::{ReceiverLines, WingLine};
use refuel_wake::SamplePoints;

fn lines(fin_points: usize) -> ReceiverLines {
    ReceiverLines {
        span_m: 11.4,
        span_points: 11,
        fuselage_length_m: 11.0,
        fuselage_points: 9,
        fin_arm_m: 4.0,
        fin_height_m: 3.0,
        fin_points,
        wing: WingLine::default(),
    }
}

/// The linear field V(p) = V0 + G p at the sample points, SoA.
fn linear_field(sp: &SamplePoints, v0: [f64; 3], g: [[f64; 3]; 3]) -> [Vec<f64>; 3] {
    std::array::from_fn(|c| {
        (0..sp.len())
            .map(|i| v0[c] + g[c][0] * sp.x_m[i] + g[c][1] * sp.y_m[i] + g[c][2] * sp.z_m[i])
            .collect()
    })
}

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 1e-13 * (1.0 + want.abs()),
        "{what}: got {got:e} want {want:e}"
    );
}

#[test]
fn a_linear_field_averages_to_its_value_and_slopes() {
    let v0 = [0.7, -2.3, 5.1];
    // Rows: gradient of u, v, w with respect to (x, y, z), 1/s.
    let g = [
        [0.013, -0.02, 0.004],
        [0.031, 0.017, -0.05],
        [-0.047, 0.062, 0.009],
    ];
    for fin in [0, 5] {
        let sp = SamplePoints::new(&lines(fin));
        let [u, v, w] = linear_field(&sp, v0, g);
        let e = sp.average(&u, &v, &w);
        close(e.w_br_mps[0], v0[0], "Wx is u at the c.g.");
        close(e.w_br_mps[2], v0[2], "Wz is w at the c.g.");
        close(e.pqr_w_radps[0], g[2][1], "Pw = dw/dy");
        close(e.pqr_w_radps[1], -g[2][0], "Qw = -dw/dx");
        close(e.pqr_w_radps[2], g[1][0], "Rw = dv/dx");
        if fin == 0 {
            close(e.w_br_mps[1], v0[1], "Wy is v at the c.g.");
        } else {
            // Fuselage and fin mean: v at the centroid of those points.
            let n = 9.0 + fin as f64;
            let (cx, cz) = (9.0 * 0.0 + fin as f64 * -4.0, fin as f64 * -1.5);
            close(
                e.w_br_mps[1],
                v0[1] + g[1][0] * cx / n + g[1][2] * cz / n,
                "Wy over fuselage and fin",
            );
        }
    }
}

#[test]
fn a_rigid_air_rotation_is_seen_as_the_opposite_body_rotation() {
    // Air rotating rigidly at omega about the c.g.: V = omega x p. The body rates that make
    // the same relative flow are -omega, so (Pw, Qw, Rw) must equal omega.
    let omega = [0.02, -0.05, 0.03];
    let sp = SamplePoints::new(&lines(0));
    let g = [
        [0.0, -omega[2], omega[1]],
        [omega[2], 0.0, -omega[0]],
        [-omega[1], omega[0], 0.0],
    ];
    let [u, v, w] = linear_field(&sp, [0.0; 3], g);
    let e = sp.average(&u, &v, &w);
    for (got, want) in e.pqr_w_radps.iter().zip(omega) {
        close(*got, want, "rotational wind equals the air's rotation");
    }
}

#[test]
fn points_lie_on_their_lines_with_the_configured_counts() {
    let sp = SamplePoints::new(&lines(5));
    assert_eq!(sp.len(), 25);
    let span_extent = sp.y_m.iter().cloned().fold(f64::MIN, f64::max);
    assert!(
        span_extent < 5.7 && span_extent > 5.0,
        "span midpoints inside the tips: {span_extent}"
    );
    let fin_top = sp.z_m[20..].iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        fin_top > -3.0 && fin_top < -2.5,
        "fin points up to its height: {fin_top}"
    );
    assert!(sp.x_m[20..].iter().all(|&x| x == -4.0));
}

/// A swept, dihedralled span line through an a.c. aft of the c.g. (issue 17): the span
/// means are the field at the line's centroid, and the slopes stay exact, because the
/// line's x and z are even in y (symmetric points), so they do not leak into dw/dy.
#[test]
fn a_swept_span_line_averages_at_its_centroid_with_exact_slopes() {
    let wing = WingLine {
        sweep_deg: 59.0,
        dihedral_deg: 5.0,
        ac_aft_of_cg_m: 0.31,
        mac_station_over_semispan: 0.36,
    };
    let l = ReceiverLines { wing, ..lines(0) };
    let sp = SamplePoints::new(&l);
    let ns = l.span_points;
    let cx = sp.x_m[..ns].iter().sum::<f64>() / ns as f64;
    let cz = sp.z_m[..ns].iter().sum::<f64>() / ns as f64;
    assert!(cx < -1.0 && cz < 0.0, "centroid aft and up: {cx} {cz}");
    // The quarter-chord line passes through the a.c. at the MAC station.
    let y_mac = 0.36 * 0.5 * 11.4;
    assert!((wing.point_m(y_mac, 11.4)[0] + 0.31).abs() < 1e-12);
    assert_eq!(wing.point_m(-2.0, 11.4)[0], wing.point_m(2.0, 11.4)[0]);
    let v0 = [0.7, -2.3, 5.1];
    let g = [
        [0.013, -0.02, 0.004],
        [0.031, 0.017, -0.05],
        [-0.047, 0.062, 0.009],
    ];
    let [u, v, w] = linear_field(&sp, v0, g);
    let e = sp.average(&u, &v, &w);
    close(
        e.w_br_mps[0],
        v0[0] + g[0][0] * cx + g[0][2] * cz,
        "Wx at the centroid",
    );
    close(
        e.w_br_mps[2],
        v0[2] + g[2][0] * cx + g[2][2] * cz,
        "Wz at the centroid",
    );
    close(e.w_br_mps[1], v0[1], "Wy over the fuselage");
    close(e.pqr_w_radps[0], g[2][1], "Pw = dw/dy");
    close(e.pqr_w_radps[1], -g[2][0], "Qw = -dw/dx");
    close(e.pqr_w_radps[2], g[1][0], "Rw = dv/dx");
}
