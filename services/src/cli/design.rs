//! `refuel design tanker|receiver`: print the gain-scheduled designs (trims, augmented
//! A, B, the weights Q, R and the gains K at each scheduling point), as a table or JSON,
//! and draw the tanker's three turn cases (the paper's Figs. 1-2).

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use refuel_plots::tanker::{turn_figures, TurnSeries};
use refuel_receiver::design::design_report;
use refuel_receiver::params::ReceiverParams;
use refuel_tanker::autopilot::AutopilotDesign;
use refuel_tanker::design::DesignReport;
use refuel_tanker::params::TankerParams;
use refuel_tanker::sim::{simulate, SimConfig};
use refuel_tanker::turn::{TankerCase, TurnCommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `refuel design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// Which controller.
    #[command(subcommand)]
    pub which: Which,
}

/// The designs.
#[derive(Debug, Subcommand)]
pub enum Which {
    /// The KC-135R autopilot (LQR + integral on airspeed, altitude and yaw rate).
    Tanker {
        /// Print JSON: {"points":[{"V","psi_dot","trim","A","B","Q","R","K"}]}.
        #[arg(long)]
        json: bool,
        /// Aircraft data file (default: the embedded data/aircraft/kc135r.toml).
        #[arg(long, value_name = "FILE")]
        aircraft: Option<PathBuf>,
        /// Also fly the three tanker turn cases and write the paper's Figs. 1-2 into DIR.
        #[arg(long, value_name = "DIR")]
        figures: Option<PathBuf>,
        /// Time the turn command steps on in the figure runs, s.
        #[arg(long, default_value_t = 200.0, value_name = "S")]
        turn_on: f64,
    },
    /// The ICE receiver's stationkeeping controller (LQR + integral on x, y, z in B_T).
    Receiver {
        /// Allocation case: 1 effectors + thrust vectoring, 2 effectors only, 3 elevon + thrust vectoring.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=3))]
        allocation: u8,
        /// Print JSON: {"points":[{"V","psi_dot","trim","A","B","Q","R","K"}],"law":{..}}
        /// ("law": the scheduled gains, trim table and mirror the controller runs).
        #[arg(long)]
        json: bool,
        /// Aircraft data file (default: the embedded data/aircraft/ice.toml).
        #[arg(long, value_name = "FILE")]
        aircraft: Option<PathBuf>,
    },
}

/// Runs `refuel design`.
pub fn run(args: DesignArgs) -> Result<ExitCode> {
    match args.which {
        Which::Tanker {
            json,
            aircraft,
            figures,
            turn_on,
        } => {
            let params = match aircraft {
                Some(p) => TankerParams::from_file(&p)?,
                None => TankerParams::kc135r(),
            };
            let design = AutopilotDesign::paper(&params)?;
            let report = DesignReport::new(&design);
            emit(if json {
                report.to_json() + "\n"
            } else {
                report.table()
            })?;
            if let Some(dir) = figures {
                for line in tanker_figures(&params, &design, turn_on, &dir)? {
                    eprintln!("{line}");
                }
            }
        }
        Which::Receiver {
            allocation,
            json,
            aircraft,
        } => {
            let params = match aircraft {
                Some(p) => ReceiverParams::from_file(&p)?,
                None => ReceiverParams::load_default()?,
            };
            let report = design_report(&params, allocation)?;
            emit(if json {
                report.to_json() + "\n"
            } else {
                report.table()
            })?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes `text` to stdout; a closed pipe (`refuel design ... | head`) is not an error.
fn emit(text: String) -> Result<()> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

/// One tanker case flown alone (plant and autopilot, no receiver): what `refuel design
/// tanker --figures` reports and draws.
pub struct TankerTurn {
    /// The case.
    pub case: TankerCase,
    /// Heading change over the run, deg.
    pub heading_change_deg: f64,
    /// Altitude change from the commanded altitude over the run, m.
    pub altitude_m: (f64, f64),
    /// Largest |bank|, deg.
    pub max_bank_deg: f64,
    /// Largest |pitch|, deg.
    pub max_pitch_deg: f64,
    /// The recorded run.
    pub trace: refuel_tanker::sim::TurnTrace,
}

/// Flies the three tanker cases with the turn step on at `t_on_s`.
pub fn tanker_turns(
    params: &TankerParams,
    design: &AutopilotDesign,
    t_on_s: f64,
) -> Result<Vec<TankerTurn>> {
    let autopilot = design.autopilot();
    TankerCase::ALL
        .into_iter()
        .map(|case| {
            let cfg = SimConfig::paper(case, t_on_s);
            let tr = simulate(params, &autopilot, &cfg)
                .with_context(|| format!("tanker case {}", case.number()))?;
            let (h_lo, h_hi) = tr
                .altitude_m
                .iter()
                .map(|h| h - cfg.altitude_m)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                    (a.min(x), b.max(x))
                });
            let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            let n = tr.t_s.len();
            Ok(TankerTurn {
                case,
                heading_change_deg: (tr.psi_rad[n - 1] - tr.psi_rad[0]).to_degrees(),
                altitude_m: (h_lo, h_hi),
                max_bank_deg: max_abs(&tr.phi_rad).to_degrees(),
                max_pitch_deg: max_abs(&tr.theta_rad).to_degrees(),
                trace: tr,
            })
        })
        .collect()
}

/// Flies the three tanker cases (turn on at `t_on_s`) and writes Figs. 1-2 into `dir`;
/// returns one summary line per case and one per file written.
fn tanker_figures(
    params: &TankerParams,
    design: &AutopilotDesign,
    t_on_s: f64,
    dir: &Path,
) -> Result<Vec<String>> {
    let mut series = Vec::new();
    let mut lines = Vec::new();
    for turn in tanker_turns(params, design, t_on_s)? {
        let (case, tr) = (turn.case, &turn.trace);
        let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
        lines.push(format!(
            "tanker case {}: heading change {:.3} deg, altitude {:+.3} .. {:+.3} m, max bank {:.2} deg, max pitch {:.2} deg",
            case.number(),
            turn.heading_change_deg,
            turn.altitude_m.0,
            turn.altitude_m.1,
            turn.max_bank_deg,
            turn.max_pitch_deg,
        ));
        let filter = if case == TankerCase::Three {
            "1/(10s+1)^2"
        } else {
            "1/((10s+1)^3 (s+1))"
        };
        series.push(TurnSeries {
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
            turn_start_s: t_on_s,
            turn_end_s: TurnCommand::new(case, t_on_s).t_off_s() + 60.0,
        });
    }
    for p in turn_figures(&series, dir)? {
        lines.push(format!("wrote {}", p.display()));
    }
    Ok(lines)
}
