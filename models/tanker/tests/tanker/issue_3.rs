//! Issue 3 ("Show"): the five acceptance properties of the tanker.

use nalgebra::{SVector, Vector3};
use refuel_models::frames::{body_velocity_from_wind, r_b_ref_from_euler_zyx};
use refuel_models::G0;
use refuel_tanker::autopilot::{paper_grid, AutopilotDesign, NZ};
use refuel_tanker::params::TankerParams;
use refuel_tanker::plant::{evaluate, idx, step_with, Forces, TankerInput, TankerState, NX};
use refuel_tanker::sim::{simulate, SimConfig};
use refuel_tanker::trim::{trim, TrimCondition};
use refuel_tanker::turn::TankerCase;

fn condition(v: f64, psi_dot_degps: f64) -> TrimCondition {
    TrimCondition {
        airspeed_mps: v,
        altitude_m: 7010.0,
        yaw_rate_radps: psi_dot_degps.to_radians(),
    }
}

/// Show 1: the scaled trim residual is below 1e-8 at the four design points.
#[test]
fn show1_trim_residual_below_1e_8_at_the_four_points() {
    let p = TankerParams::kc135r();
    let g = paper_grid();
    for v in g.v_mps {
        for r in g.psi_dot_radps {
            let c = TrimCondition {
                airspeed_mps: v,
                altitude_m: 7010.0,
                yaw_rate_radps: r,
            };
            let t = trim(&p, &c).unwrap();
            let res = refuel_tanker::trim::scaled_residual(&p, &c, &t.state, &t.input);
            let norm = res.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            assert!(norm < 1e-8, "V {v} psi_dot {r}: residual {norm:e}");
            assert_eq!(norm, t.residual);
        }
    }
}

/// Show 2: in each steady turn the bank is within 0.5 deg of atan(V psi_dot / g) and the
/// load factor |f| / g (aerodynamic + thrust specific force) is 1 / cos(phi) (to the
/// pitch correction, 0.5 %) and exactly sqrt(1 + (V psi_dot / g)^2).
#[test]
fn show2_steady_turn_bank_and_load_factor() {
    let p = TankerParams::kc135r();
    // MODEL-DATA.md sanity values (tag C): bank deg, load factor (0: not listed).
    let cases = [
        (200.0, 1.7, 31.2, 1.169),
        (200.0, 2.2, 38.1, 1.270),
        (180.0, 1.7, 28.6, 0.0),
        (180.0, 2.2, 35.2, 0.0),
    ];
    for (v, r, bank_sheet_deg, n_sheet) in cases {
        let c = condition(v, r);
        let t = trim(&p, &c).unwrap();
        let phi = t.state.phi_rad();
        let ideal = (v * c.yaw_rate_radps / G0).atan();
        assert!(
            (phi - ideal).abs().to_degrees() < 0.5,
            "V {v} r {r}: phi {} vs {}",
            phi.to_degrees(),
            ideal.to_degrees()
        );
        assert!((phi.to_degrees() - bank_sheet_deg).abs() < 0.5);
        let e = evaluate(&p, &t.state, &t.input, Forces::ALL);
        let n = e.specific_force_bt_mps2.norm() / G0;
        // 1 / cos(phi) holds to the small effect of pitch on the bank (theta 3-5 deg).
        let n_bank = 1.0 / phi.cos();
        assert!(
            (n - n_bank).abs() < 5e-3 * n_bank,
            "V {v} r {r}: n {n} vs 1/cos phi {n_bank}"
        );
        // Level circle at speed V: |f| = sqrt(g^2 + (V psi_dot)^2) exactly.
        let n_exact = (1.0 + (v * c.yaw_rate_radps / G0).powi(2)).sqrt();
        assert!((n - n_exact).abs() < 1e-7, "n {n} vs {n_exact}");
        if n_sheet > 0.0 {
            assert!((n - n_sheet).abs() < 0.005, "n {n} vs sheet {n_sheet}");
        }
    }
}

/// Show 3: Riccati residual small relative to ||Q||; every closed-loop eigenvalue of
/// A_aug - B_aug K in the open left half plane, at every point.
#[test]
fn show3_riccati_residual_and_closed_loop_eigenvalues() {
    let p = TankerParams::kc135r();
    let d = AutopilotDesign::paper(&p).unwrap();
    for pt in d.points.iter().flatten() {
        let l = &pt.lqi;
        assert_eq!((l.a_aug.shape(), l.k.shape()), ((NZ, NZ), (4, NZ)));
        assert!(
            l.riccati_relative_residual < 1e-9,
            "{}",
            l.riccati_relative_residual
        );
        let eig = (&l.a_aug - &l.b_aug * &l.k).complex_eigenvalues();
        let max_re = eig.iter().map(|e| e.re).fold(f64::NEG_INFINITY, f64::max);
        assert!(max_re < -1e-3, "closed-loop eigenvalue real part {max_re}");
        // The open loop has the pure integrators of the augmentation (and the altitude
        // mode): without feedback it is not asymptotically stable.
        let open = l.a_aug.complex_eigenvalues();
        assert!(open.iter().any(|e| e.re > -1e-6));
    }
}

/// Show 4: closed-loop nonlinear simulation of each case. Speed within 1 m/s of the
/// command, heading change 180 +- 2 deg, no commanded surface beyond +-20 deg; the
/// altitude excursion during the turn is printed (run with --nocapture).
#[test]
fn show4_closed_loop_u_turn_of_each_case() {
    let p = TankerParams::kc135r();
    let ap = AutopilotDesign::paper(&p).unwrap().autopilot();
    let limit = 20f64.to_radians();
    for case in TankerCase::ALL {
        let cfg = SimConfig::paper(case, 20.0);
        let tr = simulate(&p, &ap, &cfg).unwrap();
        let n = tr.t_s.len();
        let dpsi = (tr.psi_rad[n - 1] - tr.psi_rad[0]).to_degrees();
        let v_err = tr
            .airspeed_mps
            .iter()
            .map(|v| (v - 200.0).abs())
            .fold(0.0, f64::max);
        let h_dev: Vec<f64> = tr.altitude_m.iter().map(|h| h - 7010.0).collect();
        let h_lo = h_dev.iter().cloned().fold(f64::INFINITY, f64::min);
        let h_hi = h_dev.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let bank = tr
            .phi_rad
            .iter()
            .fold(0.0f64, |a, &x| a.max(x.abs()))
            .to_degrees();
        let th_lo = tr
            .theta_rad
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min)
            .to_degrees();
        let th_hi = tr
            .theta_rad
            .iter()
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max)
            .to_degrees();
        let [pa, pe, pr] = tr.peak_surface_rad.map(f64::to_degrees);
        println!(
            "tanker case {}: heading change {dpsi:.3} deg; max |V - 200| {v_err:.4} m/s; \
             altitude deviation {h_lo:+.3} .. {h_hi:+.3} m; max bank {bank:.2} deg; \
             pitch {th_lo:.2} .. {th_hi:.2} deg; peak |aileron| {pa:.2}, |elevator| {pe:.2}, \
             |rudder| {pr:.2} deg; throttle {:.3} .. {:.3}",
            case.number(),
            tr.throttle_range[0],
            tr.throttle_range[1]
        );
        assert!(v_err < 1.0, "case {}: speed error {v_err}", case.number());
        assert!(
            (dpsi - 180.0).abs() < 2.0,
            "case {}: heading change {dpsi}",
            case.number()
        );
        assert!(
            tr.peak_surface_rad.iter().all(|&s| s < limit),
            "case {}: surfaces {:?}",
            case.number(),
            tr.peak_surface_rad
        );
        assert!((0.0..=1.0).contains(&tr.throttle_range[0]) && tr.throttle_range[1] <= 1.0);
        // The turn really happened: bank near the commanded turn's, then level again.
        let ideal = (200.0 * case.yaw_rate_radps() / G0).atan().to_degrees();
        assert!(
            bank > ideal - 2.0 && bank < ideal + 1.0,
            "case {}: bank {bank} vs {ideal}",
            case.number()
        );
        let end = tr.final_state.unwrap();
        assert!(end.phi_rad().abs().to_degrees() < 0.5 && (end.altitude_m() - 7010.0).abs() < 0.5);
        // Small but not zero (the paper's words); bounded here by 5 m.
        let excursion = h_lo.abs().max(h_hi.abs());
        assert!(
            excursion > 1e-3 && excursion < 5.0,
            "case {}: altitude excursion {excursion}",
            case.number()
        );
    }
}

/// Same configuration twice: bit-identical traces.
#[test]
fn closed_loop_run_is_deterministic() {
    let p = TankerParams::kc135r();
    let ap = AutopilotDesign::paper(&p).unwrap().autopilot();
    let mut cfg = SimConfig::paper(TankerCase::Two, 5.0);
    cfg.steps = 6_000;
    let a = simulate(&p, &ap, &cfg).unwrap();
    let b = simulate(&p, &ap, &cfg).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.phi_rad), bits(&b.phi_rad));
    assert_eq!(bits(&a.altitude_m), bits(&b.altitude_m));
    assert_eq!(
        a.final_state.unwrap().x.map(f64::to_bits),
        b.final_state.unwrap().x.map(f64::to_bits)
    );
}

/// Show 5: with aerodynamics, thrust and gravity off the rigid body conserves kinetic
/// energy, angular momentum (in I) and linear momentum to integration accuracy.
#[test]
fn show5_free_rigid_body_conserves_energy_and_momentum() {
    let p = TankerParams::kc135r();
    let mut x = SVector::<f64, NX>::zeros();
    x[idx::V] = 200.0;
    x[idx::ALPHA] = 0.1;
    x[idx::BETA] = 0.05;
    x[idx::P] = 0.2;
    x[idx::Q] = 0.02;
    x[idx::R] = 0.03;
    x[idx::PHI] = 0.3;
    x[idx::THETA] = 0.2;
    x[idx::PSI] = -1.0;
    x[idx::DOWN] = -7010.0;
    x[idx::THRUST] = 80_000.0;
    let inertia = p.inertia();
    let m = p.mass.mass_kg;
    let invariants = |s: &TankerState| {
        let w = s.omega_bt_radps();
        let ke = 0.5 * m * s.airspeed_mps().powi(2) + 0.5 * w.dot(&(inertia * w));
        let r_i_b = r_b_ref_from_euler_zyx(s.phi_rad(), s.theta_rad(), s.psi_rad()).transpose();
        let h_i = r_i_b * (inertia * w);
        let v_i = r_i_b * body_velocity_from_wind(s.airspeed_mps(), s.alpha_rad(), s.beta_rad());
        (ke, h_i, v_i)
    };
    let mut s = TankerState { x };
    let (ke0, h0, v0) = invariants(&s);
    let u = TankerInput {
        aileron_rad: 0.2,
        elevator_rad: -0.1,
        rudder_rad: 0.1,
        throttle: 1.0,
    };
    let dt = 0.01;
    let mut rotated = 0.0;
    for _ in 0..3_000 {
        s = step_with(&p, &s, &u, Forces::NONE, dt);
        rotated += dt * s.omega_bt_radps().norm();
    }
    let (ke, h, v) = invariants(&s);
    assert!(rotated > 5.0, "the body really tumbled: {rotated} rad");
    assert!(
        ((ke - ke0) / ke0).abs() < 1e-10,
        "energy drift {}",
        (ke - ke0) / ke0
    );
    assert!(
        (h - h0).norm() / h0.norm() < 1e-9,
        "angular momentum drift {}",
        (h - h0).norm() / h0.norm()
    );
    assert!(
        (v - v0).norm() < 1e-8 * 200.0,
        "velocity drift {}",
        (v - v0).norm()
    );
    // Free flight is a straight line at constant velocity.
    let travelled = s.pos_i_m() - Vector3::new(0.0, 0.0, -7010.0);
    assert!(
        (travelled - v0 * 30.0).norm() < 1e-6,
        "{}",
        (travelled - v0 * 30.0).norm()
    );
    // Rotational energy alone is conserved too (no aero moment, no thrust moment).
    let w0 = TankerState { x }.omega_bt_radps();
    let w1 = s.omega_bt_radps();
    let rot = |w: Vector3<f64>| 0.5 * w.dot(&(inertia * w));
    assert!(((rot(w1) - rot(w0)) / rot(w0)).abs() < 1e-9);
}

/// Contract 3 (state on the bus): a loop rebuilt mid-turn from the plant state, the
/// autopilot state and the turn-filter state continues bit-identically.
#[test]
fn closed_loop_resumes_bit_exactly_from_published_state() {
    use refuel_tanker::autopilot::Autopilot;
    use refuel_tanker::sim::ClosedLoop;
    use refuel_tanker::turn::TurnCommand;
    let p = TankerParams::kc135r();
    let ap = AutopilotDesign::paper(&p).unwrap().autopilot();
    let cfg = SimConfig::paper(TankerCase::One, 1.0);
    let mut a = ClosedLoop::new(&p, &ap, &cfg).unwrap();
    for _ in 0..3_000 {
        a.step(&p);
    }
    // Publish plain data only, then rebuild from it.
    let (x, ap_state, turn_state, k) = (a.state.x, a.autopilot.state(), a.turn.state(), a.k);
    let mut b = ClosedLoop::from_parts(
        TankerState { x },
        Autopilot::from_state(ap.schedule().clone(), ap_state),
        TurnCommand::from_state(TankerCase::One, 1.0, turn_state),
        k,
        &cfg,
    );
    assert!(a.state.phi_rad().to_degrees() > 5.0, "resumed mid-turn");
    for _ in 0..2_000 {
        let ua = a.step(&p).1;
        let ub = b.step(&p).1;
        assert_eq!(
            ua.to_vector().map(f64::to_bits),
            ub.to_vector().map(f64::to_bits)
        );
    }
    assert_eq!(a, b);
}
