//! Print the tanker autopilot design: `cargo run -p refuel-tanker --example design [-- --json]`.
//! (What `refuel design tanker [--json]` calls.)

use refuel_tanker::autopilot::AutopilotDesign;
use refuel_tanker::design::DesignReport;
use refuel_tanker::params::TankerParams;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let report = DesignReport::new(&AutopilotDesign::paper(&TankerParams::kc135r())?);
    if std::env::args().any(|a| a == "--json") {
        println!("{}", report.to_json());
    } else {
        print!("{}", report.table());
    }
    Ok(())
}
