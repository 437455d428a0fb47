//! Issue 17: the autopilot over the whole envelope (180..220 m/s, -3..+3 deg/s, 6010..8010 m):
//! trims that follow the command, mirrored left turns, a stable loop everywhere, and the
//! coordinated bank in steady turns of both directions.

use nalgebra::{DMatrix, SVector};
use refuel_models::control::envelope::ENVELOPE;
use refuel_models::control::schedule::ScheduleMode;
use refuel_models::G0;
use refuel_tanker::autopilot::{AutopilotDesign, TANKER_MIRROR};
use refuel_tanker::linearise::{design_state, linearise, NXR, NY};
use refuel_tanker::params::TankerParams;
use refuel_tanker::plant::{idx, NU};
use refuel_tanker::sim::{ClosedLoop, SimConfig};
use refuel_tanker::trim::{trim, TrimCondition};
use refuel_tanker::turn::{TankerCase, TurnDirection, TurnPlan};

fn exact_trim(p: &TankerParams, v: f64, h: f64, r: f64) -> refuel_tanker::trim::Trim {
    trim(
        p,
        &TrimCondition {
            airspeed_mps: v,
            altitude_m: h,
            yaw_rate_radps: r,
        },
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Between the nodes (mid-cells, the worst place for bilinear interpolation) the
/// table's trim is within 0.01 deg of the exact trim in bank, pitch and alpha; at the
/// paper's rates (nodes) it is the exact trim.
#[test]
fn trim_table_follows_the_commanded_condition_between_the_nodes() {
    let p = TankerParams::kc135r();
    let d = AutopilotDesign::paper(&p).unwrap();
    let law = d.law(ScheduleMode::Envelope);
    let mut worst: f64 = 0.0;
    for v in [182.5, 197.5, 217.5] {
        for r_dps in [0.05, 1.65, 2.15, 2.95, -1.65] {
            let r = f64::to_radians(r_dps);
            let exact = design_state(&exact_trim(&p, v, 7010.0, r).state);
            let table = law.blend(v, r).x_trim;
            for i in [2, 6, 7] {
                worst = worst.max((exact[i] - table[i]).abs().to_degrees());
            }
        }
    }
    eprintln!("largest alpha/phi/theta interpolation error between nodes: {worst:.2e} deg");
    assert!(worst < 0.01, "{worst} deg");
    for r_dps in [1.7, 2.2] {
        let exact = exact_trim(&p, 200.0, 7010.0, f64::to_radians(r_dps));
        let pt = law.blend(200.0, f64::to_radians(r_dps));
        assert!((pt.x_trim - design_state(&exact.state)).amax() < 1e-6);
        assert!((pt.u_trim - exact.input.to_vector()).amax() < 1e-8);
    }
}

/// The plant is mirror-symmetric: the exact trim of a left turn is the mirror image of
/// the right turn's (what the table's left half assumes), to the trim's tolerance.
#[test]
fn left_turn_trim_is_the_mirror_of_the_right_turn_trim() {
    let p = TankerParams::kc135r();
    for r_dps in [1.7, 2.2, 3.0] {
        let r = f64::to_radians(r_dps);
        let right = exact_trim(&p, 200.0, 7010.0, r);
        let left = exact_trim(&p, 200.0, 7010.0, -r);
        let xr = TANKER_MIRROR.x.vector(&design_state(&right.state));
        let ur = TANKER_MIRROR.u.vector(&right.input.to_vector());
        assert!((design_state(&left.state) - xr).amax() < 1e-9, "{r_dps}");
        assert!((left.input.to_vector() - ur).amax() < 1e-9, "{r_dps}");
        assert!(left.state.phi_rad() < -0.4);
    }
}

/// The scheduled gains close a stable loop on the linearised plant everywhere in the
/// envelope: its corners in airspeed and altitude, straight flight and both directions at
/// the paper's rates and at the envelope's limit, with the gains the law schedules there
/// (held at the 1.7 deg/s and 200 m/s design points beyond them).
#[test]
fn scheduled_loop_is_stable_over_the_envelope() {
    let p = TankerParams::kc135r();
    let d = AutopilotDesign::paper(&p).unwrap();
    let law = d.law(ScheduleMode::Envelope);
    let mut worst = f64::NEG_INFINITY;
    let [v_lo, v_hi] = ENVELOPE.airspeed_mps;
    let [h_lo, h_hi] = ENVELOPE.altitude_m;
    let r_max = ENVELOPE.max_yaw_rate_radps.to_degrees();
    for v in [v_lo, 200.0, v_hi] {
        for h in [h_lo, 7010.0, h_hi] {
            for r_dps in [-r_max, -2.2, -1.7, 0.0, 1.7, 2.2, r_max] {
                let r = f64::to_radians(r_dps);
                let m = linearise(&p, &exact_trim(&p, v, h, r));
                let mut a = DMatrix::zeros(NXR + NY, NXR + NY);
                a.view_mut((0, 0), (NXR, NXR)).copy_from(&m.a);
                a.view_mut((NXR, 0), (NY, NXR)).copy_from(&m.c);
                let mut b = DMatrix::zeros(NXR + NY, NU);
                b.view_mut((0, 0), (NXR, NU)).copy_from(&m.b);
                let pt = law.blend(v, r);
                let mut k = DMatrix::zeros(NU, NXR + NY);
                for i in 0..NU {
                    for j in 0..NXR {
                        k[(i, j)] = pt.kx[(i, j)];
                    }
                    for j in 0..NY {
                        k[(i, NXR + j)] = pt.ki[(i, j)];
                    }
                }
                let max_re = (a - b * k)
                    .complex_eigenvalues()
                    .iter()
                    .map(|e| e.re)
                    .fold(f64::NEG_INFINITY, f64::max);
                assert!(max_re < -1e-3, "V {v} h {h} r {r_dps}: {max_re}");
                worst = worst.max(max_re);
            }
        }
    }
    eprintln!("slowest closed-loop eigenvalue over the envelope: {worst:.4} 1/s");
}

fn turn_run(case: TankerCase, dir: TurnDirection) -> (Vec<SVector<f64, 13>>, TurnPlan) {
    let p = TankerParams::kc135r();
    let ap = AutopilotDesign::paper(&p).unwrap().autopilot();
    let plan = TurnPlan::new(case, case.yaw_rate_radps(), dir, &[5.0]).unwrap();
    let cfg = SimConfig::planned(plan);
    let mut cl = ClosedLoop::new(&p, &ap, &cfg).unwrap();
    let mut xs = Vec::with_capacity(cfg.steps as usize);
    for _ in 0..cfg.steps {
        cl.step(&p);
        xs.push(cl.state.x);
    }
    (xs, plan)
}

/// In the steady part of each U-turn (the last 5 s before the step switches off) the
/// bank is within 1 deg of the coordinated bank atan(V psi_dot / g) of the step's rate,
/// at 1.7 and 2.2 deg/s, to the right and to the left; and the left turn is the mirror
/// image of the right one over the whole run (lateral states opposite, the rest equal).
#[test]
fn steady_turn_bank_is_coordinated_and_left_mirrors_right() {
    for case in [TankerCase::One, TankerCase::Two] {
        let (right, plan) = turn_run(case, TurnDirection::Right);
        let (left, _) = turn_run(case, TurnDirection::Left);
        let k_off = (plan.off_s(0) / 0.01) as usize;
        let ideal = (200.0 * plan.rate_radps / G0).atan();
        for (xs, sign) in [(&right, 1.0), (&left, -1.0)] {
            for x in &xs[k_off - 500..k_off] {
                let bank = sign * x[idx::PHI];
                assert!(
                    (bank - ideal).abs().to_degrees() < 1.0,
                    "case {}: bank {} deg vs {} deg",
                    case.number(),
                    bank.to_degrees(),
                    ideal.to_degrees()
                );
            }
        }
        let lateral = [idx::BETA, idx::P, idx::R, idx::PHI, idx::PSI, idx::EAST];
        let mut worst: f64 = 0.0;
        for (r, l) in right.iter().zip(&left) {
            for i in 0..13 {
                let s = if lateral.contains(&i) { -1.0 } else { 1.0 };
                let scale = r[i].abs().max(1.0);
                worst = worst.max((l[i] - s * r[i]).abs() / scale);
            }
        }
        eprintln!(
            "case {}: left vs mirrored right, largest relative difference {worst:e}",
            case.number()
        );
        assert!(worst < 1e-12, "{worst}");
    }
}
