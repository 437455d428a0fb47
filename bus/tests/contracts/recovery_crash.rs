//! Crash recovery (issue 7, Show 2): SIGKILL of a controller, of a source service (the
//! fixture's reference, standing in for the vortex: a stage-0 role read by others) and of the
//! plant mid-run, under `[run] on_crash = "restart"`: the run completes and its record is
//! byte-identical to an uninterrupted run; the detection time is printed. So is a participant
//! that dies in the stop, after the last step, and a participant or the recorder that dies
//! before its hello (issue 14, item 1).

use crate::support::harness::{read_record, run, scratch, stderr, write_scenario};
use crate::swap_support::{
    events, fault_and_compare, run_with_fault, scenario, unix_ns, LiveRun, OneRestart, EXE,
};

const T_END_S: &str = "40";

fn kill_and_compare(role: &str, at_step: u64, wait: &str) {
    let dir = scratch(&format!("recovery-{role}-{wait}"));
    let path = write_scenario(&dir, "s", &scenario(wait, "restart"));
    let base = dir.join("base");
    let o = run(EXE, &path, &base, &["--in-process", "--t-end", T_END_S]);
    assert!(o.status.success(), "{}", stderr(&o));

    // Paced (20 virtual s per wall s, in windows of 40 steps): unpaced, the 4 000 steps take
    // less than the progress file's period, and the kill could land after the end.
    let live = LiveRun::start_with(
        &path,
        &dir.join("crash"),
        T_END_S.parse().unwrap(),
        &["--pace", "20"],
    );
    live.wait_step(at_step);
    let victim = live.pid(role);
    let killed_ns = unix_ns();
    // SAFETY: signalling a process of the run we started.
    assert_eq!(
        unsafe { libc::kill(victim as libc::pid_t, libc::SIGKILL) },
        0
    );
    let out = live.out.clone();
    let o = live.finish();
    assert!(o.status.success(), "{role}: {}", stderr(&o));

    let ev = events(&out);
    assert_eq!(ev.len(), 1, "{role}: one restart expected: {ev:?}");
    let e = &ev[0];
    assert_eq!(e["kind"], "restart", "{e}");
    assert_eq!(e["role"], role);
    assert_eq!(e["old_pid"], u64::from(victim));
    assert_eq!(e["new_epoch"], 1);
    let step = e["step"].as_u64().unwrap();
    assert!(step >= at_step && step < 4000, "restart step {step}");
    let seen = e["seen_unix_ns"].as_u64().unwrap() as u128;
    let bound = e["bound_unix_ns"].as_u64().unwrap() as u128;
    let detect_ms = seen.saturating_sub(killed_ns) as f64 / 1e6;
    let restart_ms = (bound - seen) as f64 / 1e6;
    eprintln!(
        "recovery of `{role}` ({wait}): killed pid {victim}, restarted at step {step}, detected {detect_ms:.1} ms after the kill, replacement bound {restart_ms:.1} ms later"
    );
    // The stated bound: the dead-node watch lists nodes every 20 ms; a replacement's hello
    // (spawned by the launcher within its 2 ms poll) also reveals the death.
    assert!(detect_ms < 1000.0, "detection took {detect_ms} ms");
    assert!(
        read_record(&out) == read_record(&base),
        "{role}: the record after a crash and restart differs from the uninterrupted run"
    );
    assert!(!read_record(&out).is_empty());
}

#[test]
fn sigkill_of_the_controller_is_restarted_with_an_identical_record() {
    kill_and_compare("controller", 800, "block");
}

#[test]
fn sigkill_of_the_reference_service_is_restarted_with_an_identical_record() {
    kill_and_compare("reference", 1500, "futex");
}

#[test]
fn sigkill_of_the_plant_is_restarted_with_an_identical_record() {
    kill_and_compare("plant", 1200, "spin");
}

#[test]
fn without_the_restart_policy_a_crash_still_stops_the_run() {
    let dir = scratch("recovery-stop");
    let path = write_scenario(&dir, "s", &scenario("block", "stop"));
    let live = LiveRun::start_with(&path, &dir.join("crash"), 40.0, &["--pace", "20"]);
    live.wait_step(500);
    let victim = live.pid("controller");
    // SAFETY: signalling a process of the run we started.
    assert_eq!(
        unsafe { libc::kill(victim as libc::pid_t, libc::SIGKILL) },
        0
    );
    let o = live.finish();
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(err.contains("controller") && err.contains("dead"), "{err}");
}

/// The plant aborts when its stop tick comes (every step done): its replacement is bound and
/// stopped, and the run completes with the record unchanged.
#[test]
fn a_participant_dying_in_the_stop_is_replaced_and_the_run_completes() {
    fault_and_compare(
        "recovery-in-stop",
        &scenario("futex", "restart"),
        T_END_S,
        "crash-at-stop:plant",
        &OneRestart {
            said: "was killed by signal 6",
            role: "plant",
            step: 4000,
        },
    );
}

#[test]
fn without_the_restart_policy_a_death_in_the_stop_still_stops_the_run() {
    let dir = scratch("recovery-in-stop-stop");
    let path = write_scenario(&dir, "s", &scenario("futex", "stop"));
    let o = run_with_fault(&path, &dir.join("run"), T_END_S, "crash-at-stop:plant");
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("error: ") && err.contains("service `plant`") && err.contains("signal 6"),
        "{err}"
    );
}

/// `role` aborts when the hello tick comes, before it answers: its replacement's hello binds
/// the role and the run completes with the record unchanged.
fn crash_at_hello_and_compare(role: &str) {
    let event = fault_and_compare(
        &format!("recovery-at-hello-{role}"),
        &scenario("futex", "restart"),
        T_END_S,
        &format!("crash-at-hello:{role}"),
        &OneRestart {
            said: "was killed by signal 6; restarting it",
            role,
            step: 0,
        },
    );
    assert_eq!(event["new_epoch"], 1);
}

#[test]
fn a_participant_dying_before_its_hello_is_replaced_and_the_run_completes() {
    crash_at_hello_and_compare("plant");
}

#[test]
fn a_recorder_dying_before_its_hello_is_replaced_and_the_run_completes() {
    crash_at_hello_and_compare("recorder");
}

#[test]
fn without_the_restart_policy_a_death_before_the_hello_still_stops_the_run() {
    let dir = scratch("recovery-at-hello-stop");
    let path = write_scenario(&dir, "s", &scenario("futex", "stop"));
    let o = run_with_fault(&path, &dir.join("run"), T_END_S, "crash-at-hello:plant");
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("error: ") && err.contains("`plant`") && err.contains("signal 6"),
        "{err}"
    );
}

/// The recorder aborts as it starts and the scheduler sets up its ports 1 s late: the
/// replacement's own hello comes before the scheduler listens, so it answers the scheduler's
/// hello tick instead, and the run completes with the record unchanged.
#[test]
fn a_replacement_started_before_the_scheduler_listens_still_connects() {
    fault_and_compare(
        "recovery-before-scheduler",
        &scenario("futex", "restart"),
        T_END_S,
        "crash-at-start:recorder,late-start:scheduler",
        &OneRestart {
            said: "was killed by signal 6; restarting it",
            role: "recorder",
            step: 0,
        },
    );
}
