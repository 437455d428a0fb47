//! Live swap as a user drives it (issue 16), on the paper's scenario with real processes:
//! promoting a shadow makes the shadow's own configuration live, bumplessly; `--set` starts a
//! candidate with a changed parameter, or is refused naming the key and its limits, leaving
//! the run as it was; the manifest lists the parameters of every epoch.

use crate::support::{col, csv_rows};
use crate::support::{manifest, scratch, wait_step};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

const EXE: &str = env!("CARGO_BIN_EXE_refuel");

fn scenario(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper-t1-a1.toml");
    let path = dir.join("paper.toml");
    std::fs::copy(root, &path).unwrap();
    path
}

fn start(path: &Path, out: &Path, t_end: &str, pace: &str) -> Child {
    Command::new(EXE)
        .args([
            "run",
            "--no-figures",
            "--pace",
            pace,
            "--t-end",
            t_end,
            "--scenario",
        ])
        .arg(path)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn swap(out: &Path, args: &[&str]) -> Output {
    Command::new(EXE)
        .args(["swap", "receiver-control", "--run"])
        .arg(out)
        .args(args)
        .output()
        .unwrap()
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The rows of `summary.md`'s live-changes table: (time, step, role, kind, from -> to).
fn summary_changes(out: &Path) -> (String, Vec<[String; 5]>) {
    let text = std::fs::read_to_string(out.join("summary.md")).unwrap();
    let table = text
        .split("## Live changes")
        .nth(1)
        .unwrap_or_else(|| panic!("summary.md has no live-changes section:\n{text}"))
        .split("\n## ")
        .next()
        .unwrap_or_default();
    let rows = table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| time"))
        .map(|l| {
            let c: Vec<String> = l.split('|').map(|c| c.trim().to_string()).collect();
            [
                c[1].clone(),
                c[2].clone(),
                c[3].clone(),
                c[4].clone(),
                c[5].clone(),
            ]
        })
        .collect();
    (text, rows)
}

/// Shadow in allocation case 3 mid-turn, then promote: from the promotion step the record's
/// `allocation` is 3, and the command on case 3's inputs jumps by less than the bound of the
/// allocation-swap test (0.02 rad): the shadow's wound-up integrators are not what goes live.
#[test]
fn promoting_a_shadow_of_allocation_3_makes_allocation_3_live_bumplessly() {
    let dir = scratch("promote");
    let out = dir.join("run");
    let child = start(&scenario(&dir), &out, "260", "30");
    wait_step(&out, 20_500);
    ok(&swap(&out, &["--shadow", "--allocation", "3"]));
    wait_step(&out, 22_000);
    let refused = swap(&out, &["--promote", "--set", "allocation=2"]);
    let why = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success(), "{why}");
    assert!(
        why.contains("--promote makes the shadow's own configuration live; it takes no --set"),
        "the refusal names its reason: {why}"
    );
    ok(&swap(&out, &["--promote"]));
    let o = child.wait_with_output().unwrap();
    ok(&o);
    let m = manifest(&out);
    let events = m["events"].as_array().unwrap();
    let kinds: Vec<&str> = events.iter().map(|e| e["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["shadow", "promote"], "{events:?}");
    let k = events[1]["step"].as_u64().unwrap() as usize;
    let promoted = m["epochs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["reason"] == "promote")
        .unwrap();
    assert_eq!(promoted["params"]["allocation"], 3, "{promoted}");
    let (h, u) = csv_rows(&out, "receiver-control");
    let alloc = col(&h, "allocation");
    assert!(u[..k].iter().all(|r| r[alloc] == 1.0));
    assert!(
        u[k..].iter().all(|r| r[alloc] == 3.0),
        "allocation 3 live from step {k}"
    );
    for name in [
        "deflection_cmd_rad_0",
        "deflection_cmd_rad_3",
        "deflection_cmd_rad_4",
        "throttle_cmd",
    ] {
        let c = col(&h, name);
        let jump = (u[k][c] - u[k - 1][c]).abs();
        eprintln!("{name}: jump at the promotion {jump:.3e}");
        assert!(jump < 0.02, "{name} jumps by {jump} at the promotion");
    }
    // summary.md lists the shadow and the promotion (time, kind, from -> to) and says which
    // allocation was live when.
    let (text, rows) = summary_changes(&out);
    let k_shadow = events[0]["step"].as_u64().unwrap();
    let t = |step: u64| format!("{:.2}", step as f64 * 0.01);
    assert_eq!(
        rows,
        [
            [
                t(k_shadow),
                k_shadow.to_string(),
                "receiver-control".into(),
                "shadow".into(),
                "allocation 1 -> 3".into()
            ],
            [
                t(k as u64),
                k.to_string(),
                "receiver-control".into(),
                "promote".into(),
                "allocation 1 -> 3".into()
            ],
        ],
        "{text}"
    );
    assert!(
        text.contains(&format!("allocation 1 until {} s, then 3", t(k as u64))),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--set allocation=7` is refused naming the key and its limits, before any process starts;
/// `--set allocation=2` binds, the record says so, and the manifest lists both epochs'
/// parameters.
#[test]
fn swap_with_set_binds_a_valid_value_and_refuses_an_invalid_one_naming_its_limits() {
    let dir = scratch("set");
    let out = dir.join("run");
    let child = start(&scenario(&dir), &out, "60", "20");
    wait_step(&out, 1000);
    let bad = swap(&out, &["--set", "allocation=7"]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{err}");
    assert!(
        err.contains("`allocation`") && err.contains("keeps the role"),
        "{err}"
    );
    assert!(
        err.contains("1, 2 or 3") || err.contains("1 ..= 3") || err.contains("1..=3"),
        "{err}"
    );
    ok(&swap(&out, &["--set", "allocation=2"]));
    let o = child.wait_with_output().unwrap();
    ok(&o);
    let m = manifest(&out);
    let events = m["events"].as_array().unwrap();
    assert_eq!(
        events.len(),
        1,
        "only the valid candidate was bound: {events:?}"
    );
    assert_eq!(
        (events[0]["kind"].as_str(), events[0]["role"].as_str()),
        (Some("swap"), Some("receiver-control")),
        "{events:?}"
    );
    let k = events[0]["step"].as_u64().unwrap() as usize;
    let epochs = m["epochs"].as_array().unwrap();
    assert_eq!(
        epochs.len(),
        1,
        "the refused candidate never started: {epochs:?}"
    );
    assert_eq!(epochs[0]["params"]["allocation"], 2);
    assert_eq!(m["roles"]["receiver-control"]["params"]["allocation"], 1);
    let (h, u) = csv_rows(&out, "receiver-control");
    let alloc = col(&h, "allocation");
    assert!(u[..k].iter().all(|r| r[alloc] == 1.0) && u[k..].iter().all(|r| r[alloc] == 2.0));
    // The swapped run's summary.md lists the swap: its time, kind and allocation 1 -> 2; the
    // console line says it too.
    let (text, rows) = summary_changes(&out);
    let t = format!("{:.2}", k as f64 * 0.01);
    assert_eq!(
        rows,
        [[
            t.clone(),
            k.to_string(),
            "receiver-control".into(),
            "swap".into(),
            "allocation 1 -> 2".into()
        ]],
        "{text}"
    );
    assert!(
        text.contains(&format!("allocation 1 until {t} s, then 2")),
        "{text}"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(&format!(
            "receiver-control swap at {t} s (allocation 1 -> 2"
        )),
        "{stdout}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
