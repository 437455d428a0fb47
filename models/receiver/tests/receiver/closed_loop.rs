//! Issue 4, tests 3-5: the closed-loop approach without wake, the held effectors of
//! allocation cases 2 and 3, and the actuator limits.

use nalgebra::Vector3;
use refuel_receiver::actuators::{
    Controls, CLAMSHELL, CONTROL_NAMES, N_DEFLECTIONS, PITCH_FLAP, THROTTLE, TV_DY, TV_DZ,
};
use refuel_receiver::controller::{ReceiverController, ScheduleCommand};
use refuel_receiver::design::{Allocation, ReceiverDesign};
use refuel_receiver::params::ReceiverParams;
use refuel_receiver::plant::{ReceiverPlant, WindInput, I_DEFL};
use refuel_receiver::reference::Reference;
use refuel_receiver::sim::{simulate, state_at_trim, straight_approach, Trace};
use refuel_receiver::trim::{trim, TrimCondition};

const DT: f64 = 0.01;
/// A deflection within 0.05 deg of its limit counts as sitting on it (the servo approaches
/// a clamped command exponentially).
const ON_LIMIT_TOL_RAD: f64 = 0.05 * std::f64::consts::PI / 180.0;

fn plant() -> ReceiverPlant {
    ReceiverPlant::new(ReceiverParams::load_default().unwrap())
}

fn contact() -> Vector3<f64> {
    Vector3::from(Reference::paper().params.contact_bt_m)
}

/// Largest |xi - contact| for t >= t_from.
fn hold_error(trace: &Trace, t_from: f64) -> f64 {
    trace
        .rows
        .iter()
        .filter(|r| r.t_s >= t_from)
        .map(|r| (r.x.fixed_rows::<3>(0) - contact()).norm())
        .fold(0.0, f64::max)
}

/// Position and rate limits hold at every step; returns the longest time any
/// deflection spent on its position limit, s.
fn check_limits(plant: &ReceiverPlant, trace: &Trace) -> f64 {
    let a = &plant.actuators;
    let mut on_limit_steps = [0u64; N_DEFLECTIONS];
    let mut longest = 0u64;
    for w in trace.rows.windows(2) {
        for i in 0..N_DEFLECTIONS {
            let (p0, p1) = (w[0].x[I_DEFL + i], w[1].x[I_DEFL + i]);
            assert!(
                p1.abs() <= a.limit_rad[i],
                "{} at {} s: {p1}",
                CONTROL_NAMES[i],
                w[1].t_s
            );
            let rate = (p1 - p0).abs() / DT;
            assert!(
                rate <= a.rate_limit_radps[i] * (1.0 + 1e-9),
                "{} rate {rate} rad/s at {} s",
                CONTROL_NAMES[i],
                w[1].t_s
            );
            if a.on_limit(i, p1, ON_LIMIT_TOL_RAD) {
                on_limit_steps[i] += 1;
                longest = longest.max(on_limit_steps[i]);
            } else {
                on_limit_steps[i] = 0;
            }
        }
    }
    longest as f64 * DT
}

fn summary(name: &str, trace: &Trace) {
    let mut max_track = 0.0f64;
    let mut max_defl = [0.0f64; N_DEFLECTIONS];
    let (mut thr_min, mut thr_max) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in &trace.rows {
        max_track = max_track.max((r.x.fixed_rows::<3>(0) - r.xi_ref_bt_m).norm());
        for (i, m) in max_defl.iter_mut().enumerate() {
            *m = m.max(r.x[I_DEFL + i].abs().to_degrees());
        }
        thr_min = thr_min.min(r.u[THROTTLE]);
        thr_max = thr_max.max(r.u[THROTTLE]);
    }
    eprintln!(
        "{name}: max tracking error {max_track:.3} m, hold error after 230 s {:.2e} m, \
         max |deflection| deg {:?}, throttle {thr_min:.3}..{thr_max:.3}",
        hold_error(trace, 230.0),
        max_defl.map(|d| (d * 100.0).round() / 100.0)
    );
}

/// Issue tests 3 and 5: without wake the case-1 approach reaches contact and holds it
/// within 0.1 m once settled; no actuator exceeds its limits, none sits on a limit > 1 s.
#[test]
fn case1_approach_reaches_and_holds_contact() {
    let p = plant();
    let trace = straight_approach(&p, Allocation::Case1, 200.0, 300.0).unwrap();
    summary("case 1", &trace);
    assert!(
        hold_error(&trace, 230.0) < 0.1,
        "{}",
        hold_error(&trace, 230.0)
    );
    assert!(check_limits(&p, &trace) <= 1.0);
}

/// Issue test 4 (case 2) and 5: thrust vectoring stays exactly 0, commanded and actual.
#[test]
fn case2_keeps_thrust_vectoring_exactly_zero() {
    let p = plant();
    let trace = straight_approach(&p, Allocation::Case2, 200.0, 300.0).unwrap();
    summary("case 2", &trace);
    for r in &trace.rows {
        for i in [TV_DY, TV_DZ] {
            assert_eq!(r.u[i], 0.0, "command {} at {} s", CONTROL_NAMES[i], r.t_s);
            assert_eq!(
                r.x[I_DEFL + i],
                0.0,
                "position {} at {} s",
                CONTROL_NAMES[i],
                r.t_s
            );
        }
    }
    assert!(hold_error(&trace, 230.0) < 0.1);
    assert!(check_limits(&p, &trace) <= 1.0);
}

/// Issue test 4 (case 3) and 5: pitch flap and clamshell stay exactly at the scheduled
/// trim, which is the exact straight-flight trim made mirror-symmetric (clamshell 0).
#[test]
fn case3_keeps_pitch_flap_and_clamshell_exactly_at_trim() {
    let p = plant();
    let trace = straight_approach(&p, Allocation::Case3, 200.0, 300.0).unwrap();
    summary("case 3", &trace);
    let exact = trim(&p, &TrimCondition::design_point(&p, 200.0, 0.0)).unwrap();
    let law = ReceiverDesign::new(&p, Allocation::Case3).unwrap().law();
    let t = law.blend(200.0, 0.0);
    assert!((t.u_trim - exact.u).amax() < 1e-12 && t.u_trim[CLAMSHELL] == 0.0);
    let t = t.u_trim;
    for r in &trace.rows {
        for i in [PITCH_FLAP, CLAMSHELL] {
            assert_eq!(r.u[i], t[i], "command {} at {} s", CONTROL_NAMES[i], r.t_s);
            assert_eq!(
                r.x[I_DEFL + i],
                t[i],
                "position {} at {} s",
                CONTROL_NAMES[i],
                r.t_s
            );
        }
    }
    assert!(hold_error(&trace, 230.0) < 0.1);
    assert!(check_limits(&p, &trace) <= 1.0);
}

/// Case 3 in a steady tanker turn with the yaw-rate schedule moving through the
/// 1/(10s+1) filter: the held effectors follow the scheduled trim bit-exactly, and the
/// receiver keeps contact.
#[test]
fn case3_in_a_turn_holds_effectors_at_the_scheduled_trim() {
    let p = plant();
    let design = ReceiverDesign::new(&p, Allocation::Case3).unwrap();
    let law = design.law();
    let r_dps = 1.7f64.to_radians();
    let cond = TrimCondition::design_point(&p, 200.0, r_dps);
    let x0 = state_at_trim(&trim(&p, &cond).unwrap());
    let reference = Reference::new(refuel_receiver::reference::ReferenceParams {
        observation_bt_m: cond.xi_bt_m.into(),
        lateral_start_s: 1000.0,
        forward_start_s: 1100.0,
        flyaway_start_s: 1200.0,
        ..Default::default()
    })
    .unwrap();
    let mut ctl = ReceiverController::new(law.clone(), Allocation::Case3, 10.0, 0.5 * r_dps);
    let sched = ScheduleCommand {
        tanker_speed_mps: 200.0,
        yaw_rate_radps: r_dps,
    };
    let turn = cond.tanker;
    let trace = simulate(
        &p,
        &mut ctl,
        &reference,
        x0,
        DT,
        6000,
        |t| turn.at(t),
        |_| sched,
        |_, _, _| WindInput::default(),
    );
    for r in &trace.rows {
        let u_trim = law
            .blend(200.0, r.controller.schedule_yaw_rate_radps)
            .u_trim;
        assert_eq!(r.u[PITCH_FLAP], u_trim[PITCH_FLAP]);
        assert_eq!(r.u[CLAMSHELL], u_trim[CLAMSHELL]);
    }
    let last = trace.rows.last().unwrap();
    assert!((last.x.fixed_rows::<3>(0) - cond.xi_bt_m).norm() < 0.1);
    assert!(check_limits(&p, &trace) <= 1.0);
}

/// Issue test 5, the limits themselves: violent bang-bang commands far beyond every
/// limit never move a deflection past its position or rate limit.
#[test]
fn actuators_enforce_limits_under_violent_commands() {
    let p = plant();
    let cond = TrimCondition::design_point(&p, 200.0, 0.0);
    let mut x = state_at_trim(&trim(&p, &cond).unwrap());
    let mut rows = Vec::new();
    for k in 0..600u64 {
        let t = k as f64 * DT;
        let sign = if (k / 150) % 2 == 0 { 1.0 } else { -1.0 };
        let mut u = Controls::from_element(5.0 * sign);
        u[THROTTLE] = 0.3;
        rows.push(refuel_receiver::sim::TraceRow {
            t_s: t,
            x,
            u,
            xi_ref_bt_m: Vector3::zeros(),
            controller: Default::default(),
        });
        x = p.step(&x, &u, &WindInput::default(), DT, |tau| {
            cond.tanker.at(t + tau)
        });
    }
    let trace = Trace { rows };
    let longest = check_limits(&p, &trace);
    // The commands do drive the deflections onto their limits.
    assert!(longest > 0.3, "{longest}");
}

/// Issue test 2, on the real plant: the controller closed around the full plant (servo
/// lags and engine included, nonlinear Eqs. 5-8 linearised numerically) is stable at
/// every scheduling point in every allocation case.
#[test]
fn full_plant_closed_loop_is_stable_at_every_point_and_case() {
    use nalgebra::DVector;
    use refuel_models::numerics::jacobian_central;
    use refuel_receiver::controller::ControllerState;
    use refuel_receiver::plant::{StateVector, N_STATE};
    let p = plant();
    for case in [Allocation::Case1, Allocation::Case2, Allocation::Case3] {
        let law = ReceiverDesign::new(&p, case).unwrap().law();
        for v in [180.0, 200.0] {
            for r_dps in [0.0f64, 1.7] {
                let r = r_dps.to_radians();
                let cond = TrimCondition::design_point(&p, v, r);
                let x_trim = state_at_trim(&trim(&p, &cond).unwrap());
                let motion = cond.tanker.at(0.0);
                let sched = ScheduleCommand {
                    tanker_speed_mps: v,
                    yaw_rate_radps: r,
                };
                let f = |z: &DVector<f64>| {
                    let x = StateVector::from_iterator(z.rows(0, N_STATE).iter().copied());
                    let s = ControllerState {
                        error_integral_m_s: [z[N_STATE], z[N_STATE + 1], z[N_STATE + 2]],
                        schedule_yaw_rate_radps: r,
                    };
                    let ctl = ReceiverController::from_state(law.clone(), case, 10.0, &s);
                    let u = ctl.command(&x, &cond.xi_bt_m, &sched);
                    let dx = p.derivative(&x, &u, &motion, &WindInput::default());
                    let e = x.fixed_rows::<3>(0) - cond.xi_bt_m;
                    DVector::from_iterator(N_STATE + 3, dx.iter().chain(e.iter()).copied())
                };
                let z0 =
                    DVector::from_iterator(N_STATE + 3, x_trim.iter().copied().chain([0.0; 3]));
                let j = jacobian_central(f, &z0, 1e-7);
                let max_re = j
                    .complex_eigenvalues()
                    .iter()
                    .map(|e| e.re)
                    .fold(f64::NEG_INFINITY, f64::max);
                eprintln!(
                    "case {} V {v} psi_dot {r_dps}: max Re {max_re:.4} 1/s",
                    case.number()
                );
                assert!(max_re < -1e-3, "case {case:?} V {v} r {r_dps}: {max_re}");
            }
        }
    }
}

/// Handover: a controller rebuilt from `state()` continues bit-identically, and two
/// runs of the same approach are bit-identical (determinism).
#[test]
fn controller_handover_and_runs_are_bit_exact() {
    let p = plant();
    let a = straight_approach(&p, Allocation::Case1, 200.0, 60.0).unwrap();
    let b = straight_approach(&p, Allocation::Case1, 200.0, 60.0).unwrap();
    assert_eq!(a, b);
    let law = ReceiverDesign::new(&p, Allocation::Case1).unwrap().law();
    let row = &a.rows[3000];
    let sched = ScheduleCommand {
        tanker_speed_mps: 200.0,
        yaw_rate_radps: 0.0,
    };
    let mut resumed = ReceiverController::from_state(law, Allocation::Case1, 10.0, &row.controller);
    assert_eq!(resumed.state(), row.controller);
    let u = resumed.step(&row.x, &row.xi_ref_bt_m, &sched, DT);
    assert_eq!(u, row.u);
    assert_eq!(resumed.state(), a.rows[3001].controller);
}

/// Time after which |xi - contact| stays below `tol`, s.
fn settle_time(trace: &Trace, tol: f64) -> f64 {
    trace
        .rows
        .iter()
        .rev()
        .find(|r| (r.x.fixed_rows::<3>(0) - contact()).norm() >= tol)
        .map_or(0.0, |r| r.t_s)
}

/// A steady uniform downwash of 5 m/s (the wake's value at contact, MODEL-DATA.md),
/// ramped on smoothly from 10 s: the integrators still hold contact within 0.1 m, and
/// the steady thrust rises by about W w / V (the lift tilts back by w / V), which is
/// MODEL-DATA.md's 3.7 kN.
#[test]
fn downwash_raises_thrust_by_weight_times_w_over_v_and_contact_holds() {
    use refuel_receiver::plant::I_THRUST;
    use refuel_receiver::sim::straight_approach_with_wind;
    let p = plant();
    let w = 5.0;
    // Smoothstep ramp over 10..20 s, with its exact derivative as W_dot.
    let ramp = |t: f64| {
        let u = ((t - 10.0) / 10.0).clamp(0.0, 1.0);
        let du = if (0.0..1.0).contains(&((t - 10.0) / 10.0)) {
            0.1
        } else {
            0.0
        };
        (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) * du)
    };
    let calm = straight_approach(&p, Allocation::Case1, 200.0, 300.0).unwrap();
    let windy = straight_approach_with_wind(&p, Allocation::Case1, 200.0, 300.0, |t, x, _| {
        let (s, sd) = ramp(t);
        // Downwash along the tanker's z axis, expressed in B_R.
        let e = x.fixed_rows::<3>(refuel_receiver::plant::I_EULER);
        let r_br_bt = refuel_models::frames::r_b_ref_from_euler_zyx(e[0], e[1], e[2]);
        WindInput {
            wind_br_mps: r_br_bt * Vector3::new(0.0, 0.0, w * s),
            wind_dot_br_mps2: r_br_bt * Vector3::new(0.0, 0.0, w * sd),
            omega_wind_br_radps: Vector3::zeros(),
        }
    })
    .unwrap();
    summary("case 1, 5 m/s downwash", &windy);
    let (ts_calm, ts_windy) = (settle_time(&calm, 0.1), settle_time(&windy, 0.1));
    eprintln!("settle to 0.1 m: calm {ts_calm:.2} s, downwash {ts_windy:.2} s");
    assert!(
        hold_error(&windy, 230.0) < 0.1,
        "{}",
        hold_error(&windy, 230.0)
    );
    let dt_n = windy.rows.last().unwrap().x[I_THRUST] - calm.rows.last().unwrap().x[I_THRUST];
    let expect = p.params.mass.mass_kg * refuel_models::G0 * w / 200.0;
    eprintln!("thrust rise {dt_n:.0} N, W w / V = {expect:.0} N");
    assert!((dt_n / expect - 1.0).abs() < 0.05, "{dt_n} vs {expect}");
    assert!(check_limits(&p, &windy) <= 1.0);
}

/// A kinematic tanker entering a coordinated level turn: yaw rate rises from 0 to
/// `r_radps` by a minimum-jerk blend over [t0, t0 + dur]; bank tan(phi) = V psi_dot / g,
/// pitch tan(theta) = cos(phi) tan(alpha) keep the flight path level. Exact angular
/// rates and accelerations; the position is not tracked (only the altitude matters to
/// the receiver plant).
struct TurnEntry {
    v_mps: f64,
    alpha_rad: f64,
    r_radps: f64,
    t0_s: f64,
    dur_s: f64,
    altitude_m: f64,
}

impl TurnEntry {
    fn at(&self, t: f64) -> refuel_models::motion::TankerMotion {
        use refuel_models::frames::body_rates_from_euler_rates;
        use refuel_models::motion_builders::body_rate_derivative;
        let u = ((t - self.t0_s) / self.dur_s).clamp(0.0, 1.0);
        let inside = t > self.t0_s && t < self.t0_s + self.dur_s;
        let (r, d) = (self.r_radps, self.dur_s);
        // psi and its derivatives: s(u) = 10u^3 - 15u^4 + 6u^5 scales the yaw rate.
        let psi = if t <= self.t0_s + d {
            r * d * u.powi(4) * (2.5 - 3.0 * u + u * u)
        } else {
            r * (0.5 * d + t - self.t0_s - d)
        };
        let pd = r * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let (pdd, pddd) = if inside {
            (
                r * 30.0 * u * u * (1.0 - u) * (1.0 - u) / d,
                r * 60.0 * u * (1.0 - 3.0 * u + 2.0 * u * u) / (d * d),
            )
        } else {
            (0.0, 0.0)
        };
        // phi = atan(k psi_dot).
        let k = self.v_mps / refuel_models::G0;
        let a = 1.0 + k * k * pd * pd;
        let phi = (k * pd).atan();
        let fd = k * pdd / a;
        let fdd = k * pddd / a - 2.0 * k * k * k * pd * pdd * pdd / (a * a);
        // theta = atan(g), g = cos(phi) tan(alpha).
        let ta = self.alpha_rad.tan();
        let (sf, cf) = phi.sin_cos();
        let g = cf * ta;
        let gd = -sf * fd * ta;
        let gdd = -(cf * fd * fd + sf * fdd) * ta;
        let b = 1.0 + g * g;
        let theta = g.atan();
        let td = gd / b;
        let tdd = gdd / b - 2.0 * g * gd * gd / (b * b);
        let e = Vector3::new(phi, theta, psi);
        let ed = Vector3::new(fd, td, pd);
        let edd = Vector3::new(fdd, tdd, pdd);
        refuel_models::motion::TankerMotion {
            pos_i_m: Vector3::new(0.0, 0.0, -self.altitude_m),
            vel_bt_mps: self.v_mps * Vector3::new(self.alpha_rad.cos(), 0.0, self.alpha_rad.sin()),
            euler_bt_i_rad: e,
            omega_bt_radps: body_rates_from_euler_rates(phi, theta, &ed),
            omega_dot_bt_radps2: body_rate_derivative(&e, &ed, &edd),
            airspeed_mps: self.v_mps,
            alpha_rad: self.alpha_rad,
            ..Default::default()
        }
    }
}

/// Stationkeeping while the tanker enters a 1.7 deg/s turn (no wake), every allocation
/// case: deviations from contact stay bounded during the entry and vanish in the steady
/// turn (the integrators and the scheduled trim take the new condition).
#[test]
fn stationkeeping_through_a_turn_entry_in_every_case() {
    let p = plant();
    let r = 1.7f64.to_radians();
    let straight = TrimCondition::design_point(&p, 200.0, 0.0);
    let turning = TrimCondition::design_point(&p, 200.0, r);
    let tanker = TurnEntry {
        v_mps: 200.0,
        alpha_rad: straight.tanker.alpha_rad,
        r_radps: r,
        t0_s: 10.0,
        dur_s: 40.0,
        altitude_m: 7010.0,
    };
    // The entry ends on the design point's steady turn (up to the tanker's alpha).
    let end = tanker.at(60.0);
    assert!((end.euler_bt_i_rad.x - turning.tanker.bank_rad()).abs() < 1e-12);
    let reference = Reference::new(refuel_receiver::reference::ReferenceParams {
        observation_bt_m: straight.xi_bt_m.into(),
        lateral_start_s: 1000.0,
        forward_start_s: 1100.0,
        flyaway_start_s: 1200.0,
        ..Default::default()
    })
    .unwrap();
    let x0 = state_at_trim(&trim(&p, &straight).unwrap());
    for case in [Allocation::Case1, Allocation::Case2, Allocation::Case3] {
        let law = ReceiverDesign::new(&p, case).unwrap().law();
        let mut ctl = ReceiverController::new(law, case, 10.0, 0.0);
        let trace = simulate(
            &p,
            &mut ctl,
            &reference,
            x0,
            DT,
            25_000,
            |t| tanker.at(t),
            |t| ScheduleCommand {
                tanker_speed_mps: 200.0,
                yaw_rate_radps: if t >= tanker.t0_s { r } else { 0.0 },
            },
            |_, _, _| WindInput::default(),
        );
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for row in &trace.rows {
            for i in 0..3 {
                let d = row.x[i] - straight.xi_bt_m[i];
                lo[i] = lo[i].min(d);
                hi[i] = hi[i].max(d);
            }
        }
        let fmt = |i: usize| format!("{:+.3}..{:+.3}", lo[i], hi[i]);
        eprintln!(
            "case {} turn entry: dx {} m, dy {} m, dz {} m, hold after 200 s {:.2e} m",
            case.number(),
            fmt(0),
            fmt(1),
            fmt(2),
            hold_error(&trace, 200.0)
        );
        for i in 0..3 {
            assert!(hi[i] - lo[i] < 2.0, "case {case:?} axis {i}: {}", fmt(i));
        }
        assert!(
            hold_error(&trace, 200.0) < 0.1,
            "{}",
            hold_error(&trace, 200.0)
        );
        assert!(check_limits(&p, &trace) <= 1.0);
    }
}
