//! Issue 17, Show 2 and 3: the two racetracks (`scenarios/racetrack-{right,left}.toml`, and
//! the same flown at tanker case 2's 2.2 deg/s), in-process: each completes with the
//! receiver in contact through both U-turns, no effector on a limit for more than 0.1 s,
//! the tanker's steady bank within 1 deg of the coordinated turn's, the heading back to the
//! start; and each left-hand run is the mirror image of the right-hand one over the whole
//! run, wake included.

use refuel::paper::report_run;
use refuel::report::measures::CONTACT_KEPT_RADIUS_M;
use refuel::report::mirror::mirror_difference;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_refuel");

/// Largest |left - M right| allowed (`refuel::report::mirror`: lateral columns change sign,
/// the rest stay), relative to the column's largest magnitude (at least 1): the mirror is
/// exact in the models (multiplying by -1 is exact), but the wake's
/// sums over the receiver's span points and the two vortex filaments of a pair run in
/// the other order in the mirror image, so rounding differs at 1e-16 and the closed loop
/// carries it (under 1e-12 measured over 710 s).
const MIRROR_TOLERANCE: f64 = 1e-9;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("refuel-racetrack-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Runs `scenarios/racetrack-<direction>.toml`, its turns those of `tanker_case`.
fn run(direction: &str, tanker_case: u8) -> PathBuf {
    let out = scratch(&format!("{direction}-{tanker_case}"));
    std::fs::create_dir_all(&out).unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../scenarios/racetrack-{direction}.toml"));
    let text = std::fs::read_to_string(shipped).unwrap();
    assert!(text.contains("tanker_case = 1,"));
    let scenario = out.join("racetrack.toml");
    std::fs::write(
        &scenario,
        text.replacen(
            "tanker_case = 1,",
            &format!("tanker_case = {tanker_case},"),
            1,
        ),
    )
    .unwrap();
    let o = Command::new(EXE)
        .args(["run", "--in-process", "--no-figures", "--scenario"])
        .arg(&scenario)
        .arg("--out")
        .arg(out.join("run"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out.join("run")
}

/// `record/<topic>.csv` as named columns.
fn columns(dir: &Path, topic: &str) -> BTreeMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("record").join(format!("{topic}.csv"))).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut cols: BTreeMap<String, Vec<f64>> =
        header.iter().map(|h| (h.clone(), Vec::new())).collect();
    for l in lines {
        for (h, v) in header.iter().zip(l.split(',')) {
            cols.get_mut(h).unwrap().push(v.parse().unwrap());
        }
    }
    cols
}

/// The shipped racetracks (1.7 deg/s turns), and the same with tanker case 2's 2.2 deg/s.
#[test]
fn racetracks_keep_contact_through_both_turns_and_left_mirrors_right() {
    for tanker_case in [1u8, 2] {
        let (right, left) = (run("right", tanker_case), run("left", tanker_case));
        for (dir, sign) in [(&right, 1.0), (&left, -1.0)] {
            let r = report_run(dir, false).unwrap();
            let m = &r.measures;
            assert_eq!(m.turns.len(), 2, "two U-turns");
            let c = m.contact.expect("contact reached");
            assert!(
                c.kept() && c.window_s.0 < m.turns[0].window_s.0,
                "contact within {CONTACT_KEPT_RADIUS_M} m from before turn 1 to the fly-away: {c:?}"
            );
            assert!(c.window_s.1 >= m.turns[1].window_s.1);
            assert!(m.limits_ok(0.1), "limit dwell {:?}", m.limit_dwell_s);
            for tm in &m.turns {
                assert!(tm.rolled_out_s.is_some(), "rolled out before the fly-away");
                assert_eq!(tm.rate_dps.signum(), sign);
                let ideal = tm.coordinated_bank_deg;
                assert!(
                    (tm.steady_bank_deg.min - ideal).abs() < 1.0
                        && (tm.steady_bank_deg.max - ideal).abs() < 1.0,
                    "steady bank {:?} vs {ideal} deg",
                    tm.steady_bank_deg
                );
            }
            // Two U-turns the same way: the heading comes back to the start's (+-360 deg).
            let psi = &columns(dir, "tanker-state")["euler_bt_i_rad_2"];
            let turned = (psi[psi.len() - 1] - psi[0]).to_degrees();
            assert!(
                (turned - sign * 360.0).abs() < 0.5,
                "heading change {turned} deg"
            );
        }
        let d = mirror_difference(&right, &left).unwrap();
        eprintln!("tanker case {tanker_case}: left vs mirrored right: {d:?}");
        assert!(d.columns > 90 && d.steps == 71_000, "{d:?}");
        assert!(d.relative <= MIRROR_TOLERANCE, "{d:?}");
        for dir in [right, left] {
            std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
        }
    }
}
