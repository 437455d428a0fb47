//! Contract 3 (state on the bus): a fresh participant restored from the last published sample
//! continues bit-exactly, the basis of a live controller swap.

use crate::support::fixtures::{ControlLag, DoubleIntegrator, FixControl, FixPlantState};
use lockstep::step::participant::{BuildContext, Participant};

fn ctx(role: &str, params: &str) -> BuildContext {
    BuildContext {
        role: role.into(),
        dt_s: 0.01,
        scenario_path: "handover.toml".into(),
        params: toml::from_str(params).unwrap(),
    }
}

fn force(k: u64) -> FixControl {
    FixControl {
        step: k,
        force_n: (k as f64 * 0.37).sin() * 3.0,
        saturated: 0,
    }
}

#[test]
fn restored_plant_and_lag_continue_bit_exactly() {
    let plant_params = "mass_kg = 2.0\npos0_m = 0.25\nvel0_mps = -0.1";
    let mut a = DoubleIntegrator::<FixPlantState>::build(&ctx("plant", plant_params)).unwrap();
    let mut b = DoubleIntegrator::<FixPlantState>::build(&ctx("plant", plant_params)).unwrap();
    let mut lag_a = ControlLag::build(&ctx("lag", "alpha = 0.3")).unwrap();
    let mut lag_b = ControlLag::build(&ctx("lag", "alpha = 0.3")).unwrap();
    let (mut xa, mut xb) = (FixPlantState::default(), FixPlantState::default());
    let (mut ua, mut ub) = (FixControl::default(), FixControl::default());
    for k in 0..2000 {
        if k == 1000 {
            // Swap both processes: fresh instances built from the scenario, restored from
            // the last samples they published.
            b = DoubleIntegrator::<FixPlantState>::build(&ctx("plant", plant_params)).unwrap();
            b.restore(&xb).unwrap();
            lag_b = ControlLag::build(&ctx("lag", "alpha = 0.3")).unwrap();
            lag_b.restore(&ub).unwrap();
        }
        lag_a.step(k, &(force(k),), &mut ua).unwrap();
        lag_b.step(k, &(force(k),), &mut ub).unwrap();
        a.step(k, &(ua,), &mut xa).unwrap();
        b.step(k, &(ub,), &mut xb).unwrap();
        assert_eq!(
            (xa.pos_m.to_bits(), xa.vel_mps.to_bits()),
            (xb.pos_m.to_bits(), xb.vel_mps.to_bits()),
            "step {k}"
        );
        assert_eq!(ua.force_n.to_bits(), ub.force_n.to_bits(), "step {k}");
    }
    assert!(xa.pos_m.abs() > 0.0);
}
