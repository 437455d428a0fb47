//! Live swap (issue 7, Show 1 and 4): the same service swapped in at step k gives a record
//! byte-identical to the run without a swap, for several k and every wait strategy; a
//! candidate with a mismatched schema is refused and the run goes on unharmed.

use crate::support::harness::{read_record, run, scratch, stderr, write_scenario};
use crate::swap_support::{events, scenario, swap, LiveRun, EXE};
use std::path::Path;

const T_END_S: &str = "60";

fn baseline(dir: &Path, path: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    baseline_for(dir, path, T_END_S)
}

fn baseline_for(
    dir: &Path,
    path: &Path,
    t_end: &str,
) -> std::collections::BTreeMap<String, Vec<u8>> {
    let base = dir.join("base");
    let o = run(EXE, path, &base, &["--in-process", "--t-end", t_end]);
    assert!(o.status.success(), "{}", stderr(&o));
    read_record(&base)
}

/// Swaps `controller`, then `plant`, then `controller` again, each requested once the run
/// has passed the given step; returns the steps the swaps took effect at.
fn swap_three_times(wait: &str) -> Vec<u64> {
    let dir = scratch(&format!("swap-{wait}"));
    let path = write_scenario(&dir, "s", &scenario(wait, "stop"));
    let base = baseline(&dir, &path);
    // Paced (15 virtual s per wall s, 4 s in all), so every swap lands before the end
    // even on a loaded machine; pacing does not change the record.
    let live = LiveRun::start_with(
        &path,
        &dir.join("swap"),
        T_END_S.parse().unwrap(),
        &["--pace", "15"],
    );
    let plan = [("controller", 500), ("plant", 2000), ("controller", 3500)];
    for (role, at) in plan {
        live.wait_step(at);
        let o = swap(&live.out, role, &[]);
        assert!(o.status.success(), "swap {role}: {}", stderr(&o));
        let said = String::from_utf8_lossy(&o.stdout);
        assert!(said.contains("bound to pid"), "{said}");
    }
    let out = live.out.clone();
    let o = live.finish();
    assert!(o.status.success(), "{wait}: {}", stderr(&o));
    let ev = events(&out);
    assert_eq!(ev.len(), 3, "{ev:?}");
    let mut steps = Vec::new();
    for (e, (role, at)) in ev.iter().zip(plan) {
        assert_eq!(e["kind"], "swap", "{e}");
        assert_eq!(e["role"], role);
        let k = e["step"].as_u64().unwrap();
        assert!(k >= at && k < 6000, "{e}");
        assert_ne!(e["old_pid"], e["new_pid"]);
        steps.push(k);
    }
    assert_eq!(
        ev[2]["old_pid"], ev[0]["new_pid"],
        "the second controller swap retires the first candidate"
    );
    assert_eq!(ev[2]["new_epoch"], 2);
    assert!(
        read_record(&out) == base,
        "{wait}: a swap changed the record (swaps at {steps:?})"
    );
    steps
}

#[test]
fn same_controller_swapped_in_gives_an_identical_record_block() {
    eprintln!("block: swaps at {:?}", swap_three_times("block"));
}

#[test]
fn same_controller_swapped_in_gives_an_identical_record_futex() {
    eprintln!("futex: swaps at {:?}", swap_three_times("futex"));
}

#[test]
fn same_controller_swapped_in_gives_an_identical_record_spin() {
    eprintln!("spin: swaps at {:?}", swap_three_times("spin"));
}

#[test]
fn same_controller_swapped_in_gives_an_identical_record_hybrid() {
    eprintln!("hybrid: swaps at {:?}", swap_three_times("hybrid"));
}

#[test]
fn candidate_with_a_mismatched_schema_is_refused_and_the_run_goes_on() {
    let dir = scratch("swap-refused");
    let path = write_scenario(&dir, "s", &scenario("block", "stop"));
    let base = baseline_for(&dir, &path, "150");
    // A user's build whose plant publishes another layout of FixPlantState.
    let other = dir.join("other-build.sh");
    std::fs::write(
        &other,
        format!("#!/bin/sh\nREFUEL_FIXTURE_REORDERED_ROLE=plant exec {EXE} \"$@\"\n"),
    )
    .unwrap();
    std::fs::set_permissions(&other, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    // Paced, as above: unpaced, the run can end before the refused candidate says hello;
    // 150 s (10 s of wall time) leave a loaded machine time to start the candidate.
    let live = LiveRun::start_with(&path, &dir.join("run"), 150.0, &["--pace", "15"]);
    live.wait_step(800);
    let old = live.pid("plant");
    let o = swap(&live.out, "plant", &["--exe", other.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("refused")
            && err.contains("refuel::FixPlantState/v1")
            && err.contains("a046c6d99e9d9db7")
            && err.contains("ff5be025bebba1a3")
            && err.contains(&format!("pid {old} keeps the role")),
        "{err}"
    );
    let bad = swap(&live.out, "no-such-role", &[]);
    assert!(!bad.status.success());
    assert!(
        stderr(&bad).contains("role `no-such-role` cannot be swapped"),
        "{}",
        stderr(&bad)
    );
    let out = live.out.clone();
    let o = live.finish();
    assert!(o.status.success(), "{}", stderr(&o));
    let ev = events(&out);
    assert_eq!(ev.len(), 1, "{ev:?}");
    assert_eq!(ev[0]["kind"], "refused");
    assert_eq!(ev[0]["old_pid"], u64::from(old));
    assert!(
        read_record(&out) == base,
        "a refused candidate changed the record"
    );
}
