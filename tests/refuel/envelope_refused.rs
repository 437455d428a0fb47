//! Issue 17, Show 4: a scenario commanding a condition outside the controllers'
//! scheduling envelope (180..220 m/s, -3..+3 deg/s, 6010..8010 m) is refused before
//! anything runs, the error naming the file, the line, the key and the limits.

use std::path::Path;
use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_refuel");

fn refused(name: &str, replace: &str, with: &str) -> (String, usize) {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper-t1-a1.toml"),
    )
    .unwrap();
    assert!(
        base.contains(replace),
        "the paper scenario lacks `{replace}`"
    );
    let text = base.replacen(replace, with, 1);
    let dir = std::env::temp_dir().join(format!("refuel-envelope-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, &text).unwrap();
    let o = Command::new(EXE)
        .args(["run", "--in-process", "--no-figures", "--scenario"])
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(!o.status.success(), "{name}: the run was not refused");
    assert!(
        !dir.join("out").join("record").exists(),
        "{name}: something ran before the refusal"
    );
    let needle = with.lines().next().unwrap();
    let line = text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    std::fs::remove_dir_all(&dir).unwrap();
    (err, line)
}

#[test]
fn out_of_envelope_scenarios_are_refused_with_file_line_key_and_limits() {
    let cases = [
        (
            "airspeed",
            "turn_on_s = 200.0, airspeed_mps = 200.0",
            "turn_on_s = 200.0, airspeed_mps = 230.0",
            "[roles.reference.params]: `airspeed_mps` = 230 m/s is outside the scheduling envelope of the controllers: allowed 180 ..= 220 m/s",
        ),
        (
            "turn-rate",
            "turn_on_s = 200.0,",
            "turn_on_s = 200.0, turn_rate_dps = 3.5, turn_direction = \"left\",",
            "[roles.reference.params]: `turn_rate_dps` = 3.5 deg/s is outside the scheduling envelope of the controllers: allowed -3 ..= 3 deg/s",
        ),
        (
            "altitude",
            "params = { airspeed_mps = 200.0, altitude_m = 7010.0 }\n\n[roles.receiver-control]",
            "params = { airspeed_mps = 200.0, altitude_m = 9000.0 }\n\n[roles.receiver-control]",
            "[roles.tanker-plant.params]: `altitude_m` = 9000 m is outside the scheduling envelope of the controllers: allowed 6010 ..= 8010 m",
        ),
    ];
    for (name, replace, with, expect) in cases {
        let (err, line) = refused(name, replace, with);
        assert!(
            err.contains(&format!("bad.toml:{line}: {expect}")),
            "{name}: line {line}, expected `{expect}` in:\n{err}"
        );
    }
}
