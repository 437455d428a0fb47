//! Shadow mode and promotion (issue 7): a shadow of the controller runs beside it on the same
//! inputs, its commands go to `<run>/shadow/` and are not applied; promoted, it takes the role
//! over with its own state. With the same build, the shadow's commands equal the live ones
//! bit for bit (divergence 0) and the record equals the run without either.

use crate::support::harness::{csv, read_record, run, scratch, stderr, write_scenario};
use crate::swap_support::{events, scenario, swap, LiveRun, EXE};

#[test]
fn same_build_shadow_matches_the_live_controller_and_its_promotion_changes_nothing() {
    let dir = scratch("shadow");
    let path = write_scenario(&dir, "s", &scenario("futex", "stop"));
    let base = dir.join("base");
    let o = run(EXE, &path, &base, &["--in-process", "--t-end", "60"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let live = LiveRun::start_with(&path, &dir.join("run"), 60.0, &["--pace", "10"]);
    live.wait_step(800);
    let o = swap(&live.out, "controller", &["--shadow"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("shadow of `controller`"));
    live.wait_step(3000);
    let o = swap(&live.out, "controller", &["--promote"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let refused = swap(&live.out, "plant", &["--shadow"]);
    assert_eq!(refused.status.code(), Some(2), "{}", stderr(&refused));
    assert!(
        stderr(&refused).contains("only controllers can be shadowed"),
        "{}",
        stderr(&refused)
    );
    let out = live.out.clone();
    let o = live.finish();
    assert!(o.status.success(), "{}", stderr(&o));

    let ev = events(&out);
    let kinds: Vec<&str> = ev.iter().map(|e| e["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["shadow", "promote", "refused"], "{ev:?}");
    let (from, to) = (
        ev[0]["step"].as_u64().unwrap(),
        ev[1]["step"].as_u64().unwrap(),
    );
    assert!(800 <= from && from < to && to < 6000, "{from} {to}");
    assert_eq!(
        ev[1]["old_pid"], ev[0]["old_pid"],
        "the original controller retires"
    );
    assert!(ev[1]["reason"]
        .as_str()
        .unwrap()
        .contains(&ev[0]["new_pid"].to_string()));

    let shadow = std::fs::read(out.join("shadow/fix_control_shadow.csv")).unwrap();
    let (header, rows) = csv(&shadow);
    assert_eq!(header[..3], ["step", "t", "force_n"]);
    let steps: Vec<u64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(
        steps,
        (from..to).collect::<Vec<_>>(),
        "the shadow ran every step until the promotion"
    );
    let record = read_record(&out);
    let (_, live_rows) = csv(&record["fix_control.csv"]);
    for r in &rows {
        let k: usize = r[0].parse().unwrap();
        assert_eq!(r, &live_rows[k], "shadow and live differ at step {k}");
    }
    let divergence = std::fs::read_to_string(out.join("shadow/divergence.md")).unwrap();
    assert!(
        divergence.contains("| force_n | 0.000e0 | - |"),
        "{divergence}"
    );
    assert!(
        record == read_record(&base),
        "shadow or promotion changed the record"
    );
}
