//! Issue 17: the receiver's law over the whole envelope (180..220 m/s, -3..+3 deg/s,
//! 6010..8010 m): trims that follow the schedule, mirrored left turns, and a stable loop
//! on the full plant everywhere, in every allocation case.

use nalgebra::DVector;
use refuel_models::control::envelope::ENVELOPE;
use refuel_models::numerics::jacobian_central;
use refuel_receiver::controller::{ControllerState, ReceiverController, ScheduleCommand};
use refuel_receiver::design::{trim_table, Allocation, ReceiverDesign, RECEIVER_MIRROR};
use refuel_receiver::params::ReceiverParams;
use refuel_receiver::plant::{ReceiverPlant, StateVector, WindInput, I_ALPHA, I_EULER, N_STATE};
use refuel_receiver::sim::state_at_trim;
use refuel_receiver::trim::{trim, TrimCondition};

fn plant() -> ReceiverPlant {
    ReceiverPlant::new(ReceiverParams::load_default().unwrap())
}

/// Between the nodes the table's trim is within 0.01 deg of the exact trim in alpha and
/// the relative attitude; a left turn's exact trim is the mirror image of the right's.
#[test]
fn trim_table_interpolates_and_left_turns_mirror() {
    let p = plant();
    let table = trim_table(&p).unwrap();
    let mut worst: f64 = 0.0;
    for v in [182.5, 207.5] {
        for r_dps in [0.05, 1.65, 2.15, 2.95] {
            let r = f64::to_radians(r_dps);
            let exact = trim(&p, &TrimCondition::design_point(&p, v, r)).unwrap();
            let (x, _) = table.at(v, r);
            for i in [I_ALPHA, I_EULER, I_EULER + 1, I_EULER + 2] {
                worst = worst.max((x[i] - exact.x[i]).abs().to_degrees());
            }
            let left = trim(&p, &TrimCondition::design_point(&p, v, -r)).unwrap();
            assert!((left.x - RECEIVER_MIRROR.x.vector(&exact.x)).amax() < 1e-8);
            assert!((left.u - RECEIVER_MIRROR.u.vector(&exact.u)).amax() < 1e-9);
        }
    }
    eprintln!("largest interpolation error between nodes: {worst:.2e} deg");
    assert!(worst < 0.01, "{worst}");
}

/// The scheduled controller closed around the full plant (servos and engine included,
/// Eqs. 5-8 linearised numerically) is stable at the envelope's corners in airspeed and
/// altitude, in straight flight and in both directions at the paper's rates and at the
/// envelope's limit, in every allocation case (gains held at the design grid's edge
/// beyond 200 m/s and 1.7 deg/s).
#[test]
fn scheduled_loop_is_stable_over_the_envelope_in_every_case() {
    let p = plant();
    let [v_lo, v_hi] = ENVELOPE.airspeed_mps;
    let [h_lo, h_hi] = ENVELOPE.altitude_m;
    let r_max = ENVELOPE.max_yaw_rate_radps.to_degrees();
    let mut worst = f64::NEG_INFINITY;
    for case in [Allocation::Case1, Allocation::Case2, Allocation::Case3] {
        let law = ReceiverDesign::new(&p, case).unwrap().law();
        for v in [v_lo, 200.0, v_hi] {
            for h in [h_lo, 7010.0, h_hi] {
                for r_dps in [-r_max, -2.2, -1.7, 0.0, 1.7, 2.2, r_max] {
                    let r = f64::to_radians(r_dps);
                    let cond = TrimCondition::at_altitude(&p, v, r, h);
                    let exact = trim(&p, &cond).unwrap();
                    let x_trim = state_at_trim(&exact);
                    let motion = cond.tanker.at(0.0);
                    let sched = ScheduleCommand {
                        tanker_speed_mps: v,
                        yaw_rate_radps: r,
                    };
                    // The law's own trims are the table's (at 7010 m, interpolated): the
                    // loop is linearised at the exact trim with the law's gains, i.e. at the
                    // equilibrium the integrators settle to (the offset u_exact - u_law is
                    // what they supply), not at a point where a servo sits on its rate limit.
                    let zero = ControllerState {
                        error_integral_m_s: [0.0; 3],
                        schedule_yaw_rate_radps: r,
                    };
                    let offset =
                        exact.u
                            - ReceiverController::from_state(law.clone(), case, 10.0, &zero)
                                .command(&x_trim, &cond.xi_bt_m, &sched);
                    let f = |z: &DVector<f64>| {
                        let x = StateVector::from_iterator(z.rows(0, N_STATE).iter().copied());
                        let s = ControllerState {
                            error_integral_m_s: [z[N_STATE], z[N_STATE + 1], z[N_STATE + 2]],
                            schedule_yaw_rate_radps: r,
                        };
                        let ctl = ReceiverController::from_state(law.clone(), case, 10.0, &s);
                        let u = ctl.command(&x, &cond.xi_bt_m, &sched) + offset;
                        let dx = p.derivative(&x, &u, &motion, &WindInput::default());
                        let e = x.fixed_rows::<3>(0) - cond.xi_bt_m;
                        DVector::from_iterator(N_STATE + 3, dx.iter().chain(e.iter()).copied())
                    };
                    let z0 =
                        DVector::from_iterator(N_STATE + 3, x_trim.iter().copied().chain([0.0; 3]));
                    let max_re = jacobian_central(f, &z0, 1e-7)
                        .complex_eigenvalues()
                        .iter()
                        .map(|e| e.re)
                        .fold(f64::NEG_INFINITY, f64::max);
                    assert!(
                        max_re < -1e-3,
                        "case {} V {v} h {h} r {r_dps}: {max_re}",
                        case.number()
                    );
                    worst = worst.max(max_re);
                }
            }
        }
    }
    eprintln!("slowest closed-loop eigenvalue over the envelope and the cases: {worst:.4} 1/s");
}
