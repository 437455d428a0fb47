//! The paper's Figs. 1 and 2 for the three tanker cases:
//! `cargo run --release -p refuel-tanker --example turn_figures -- OUT_DIR`.
//!
//! Each case flies straight and level at 200 m/s, 7010 m, and starts its U-turn command at
//! t = 200 s (the paper turns once the receiver is in contact, after about 200 s). Prints a
//! one-line summary per case (heading change, altitude excursion, peak bank and pitch).

use anyhow::{Context, Result};
use refuel_plots::tanker::{turn_figures, TurnSeries};
use refuel_tanker::autopilot::AutopilotDesign;
use refuel_tanker::params::TankerParams;
use refuel_tanker::sim::{simulate, SimConfig};
use refuel_tanker::turn::{TankerCase, TurnCommand};
use std::path::PathBuf;

/// Step-on time of the turn command, s.
const T_ON_S: f64 = 200.0;

fn main() -> Result<()> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .context("usage: turn_figures OUT_DIR")?,
    );
    let params = TankerParams::kc135r();
    let autopilot = AutopilotDesign::paper(&params)?.autopilot();
    let mut series = Vec::new();
    for case in TankerCase::ALL {
        let cfg = SimConfig::paper(case, T_ON_S);
        let tr = simulate(&params, &autopilot, &cfg)?;
        let t_off = TurnCommand::new(case, T_ON_S).t_off_s();
        let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
        let filter = match case {
            TankerCase::One | TankerCase::Two => "1/((10s+1)^3 (s+1))",
            TankerCase::Three => "1/(10s+1)^2",
        };
        let s = TurnSeries {
            label: format!(
                "case {}: {:.1} deg/s, {filter}",
                case.number(),
                case.yaw_rate_radps().to_degrees()
            ),
            t_s: tr.t_s.clone(),
            north_m: tr.north_m.clone(),
            east_m: tr.east_m.clone(),
            altitude_m: tr.altitude_m.clone(),
            theta_deg: deg(&tr.theta_rad),
            phi_deg: deg(&tr.phi_rad),
            turn_start_s: T_ON_S,
            turn_end_s: t_off + 60.0,
        };
        let n = tr.t_s.len();
        let h = tr.altitude_m.iter().map(|h| h - cfg.altitude_m);
        let (h_lo, h_hi) = h.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        println!(
            "case {}: heading change {:.3} deg, altitude {h_lo:+.3} .. {h_hi:+.3} m, max bank {:.2} deg, max pitch {:.2} deg, east extent {:.0} m",
            case.number(),
            (tr.psi_rad[n - 1] - tr.psi_rad[0]).to_degrees(),
            max_abs(&s.phi_deg),
            max_abs(&s.theta_deg),
            max_abs(&s.east_m),
        );
        series.push(s);
    }
    for p in turn_figures(&series, &out)? {
        println!("wrote {}", p.display());
    }
    Ok(())
}
