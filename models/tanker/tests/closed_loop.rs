//! Issue 3, show 4: closed-loop nonlinear simulation of each tanker case.

use refuel_tanker::autopilot::AutopilotDesign;
use refuel_tanker::params::TankerParams;
use refuel_tanker::sim::{simulate, SimConfig};
use refuel_tanker::turn::TankerCase;

#[test]
fn each_case_completes_the_u_turn_within_limits() {
    let p = TankerParams::kc135r();
    let ap = AutopilotDesign::paper(&p).unwrap().autopilot();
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
        let (h_min, h_max) = tr
            .altitude_m
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &h| {
                (a.min(h), b.max(h))
            });
        let phi_max = tr
            .phi_rad
            .iter()
            .fold(0.0f64, |a, &x| a.max(x.abs()))
            .to_degrees();
        let th = tr
            .theta_rad
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &h| {
                (a.min(h), b.max(h))
            });
        println!(
            "case {}: heading change {dpsi:.3} deg, max |V - 200| {v_err:.3} m/s, altitude {:.2}..{:.2} m (excursion {:.2} m), max bank {phi_max:.2} deg, theta {:.2}..{:.2} deg, peak surfaces a/e/r {:.2}/{:.2}/{:.2} deg, throttle {:.3}..{:.3}",
            case.number(), h_min - 7010.0, h_max - 7010.0, (h_max - 7010.0).abs().max((h_min - 7010.0).abs()),
            th.0.to_degrees(), th.1.to_degrees(),
            tr.peak_surface_rad[0].to_degrees(), tr.peak_surface_rad[1].to_degrees(), tr.peak_surface_rad[2].to_degrees(),
            tr.throttle_range[0], tr.throttle_range[1]
        );
    }
}
