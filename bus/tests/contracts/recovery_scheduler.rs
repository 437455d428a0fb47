//! The scheduler restarted (issue 14, item 1): under `on_crash = "restart"` a scheduler
//! SIGKILLed at any step, or stopped (SIGSTOP) past the launcher's hang bound, is replaced
//! by one that takes the run over from the step words, and `record/` (the MCAP and the CSV
//! export) ends byte-identical to an undisturbed run's; the restart is a role event of the
//! same shape as a participant's, and it counts against the scheduler's restart budget.

use crate::support::harness::{
    manifest, read_record, run, scratch, stderr, write_scenario, Scratch,
};
use crate::swap_support::{edited, run_with_fault, scenario, unix_ns, LiveRun, EXE};
use lockstep::scheduler::{read_events, EventKind, RoleEvent};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const T_END_S: f64 = 40.0;
const N_STEPS: u64 = 4000;

/// The undisturbed run of the scenario at `path`, in-process.
fn baseline(dir: &Path, path: &Path) -> std::path::PathBuf {
    let base = dir.join("base");
    let o = run(EXE, path, &base, &["--in-process", "--t-end", "40"]);
    assert!(o.status.success(), "{}", stderr(&o));
    base
}

/// The scheduler's restart events of the run in `out`.
fn scheduler_restarts(out: &Path) -> Vec<RoleEvent> {
    read_events(out)
        .into_iter()
        .filter(|e| e.role == "scheduler")
        .collect()
}

/// Waits until the run in `out` logged the scheduler restart of epoch `epoch`.
fn wait_restart(out: &Path, epoch: u32) -> RoleEvent {
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        if let Some(e) = scheduler_restarts(out)
            .into_iter()
            .find(|e| e.new_epoch == epoch)
        {
            return e;
        }
        assert!(
            Instant::now() < end,
            "no scheduler restart of epoch {epoch}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn signal(pid: u64, sig: libc::c_int) {
    // SAFETY: signalling a process of the run this test started.
    assert_eq!(unsafe { libc::kill(pid as libc::pid_t, sig) }, 0);
}

/// SIGKILLs the scheduler once the run has begun step `k` and checks the run goes on to a
/// record byte-identical to the undisturbed one's.
fn kill_scheduler_and_compare(wait: &str, k: u64) {
    let dir = scratch(&format!("scheduler-kill-{k}"));
    let path = write_scenario(&dir, "s", &scenario(wait, "restart"));
    let base = baseline(&dir, &path);
    // Paced at 1000 steps/s: the late kill (300 steps before the end) lands in the steps
    // even when the progress file (100 ms) is read late on a loaded machine.
    let live = LiveRun::start_with(&path, &dir.join("run"), T_END_S, &["--pace", "10"]);
    live.wait_step(k);
    let victim = u64::from(live.pid("scheduler"));
    let killed_ns = unix_ns();
    signal(victim, libc::SIGKILL);
    let out = live.out.clone();
    let o = live.finish();
    let err = stderr(&o);
    assert!(o.status.success(), "step {k}: {err}");
    assert!(
        err.contains(&format!(
            "the scheduler (pid {victim}) was killed by signal 9 (SIGKILL); restarting it"
        )),
        "{err}"
    );
    let ev = scheduler_restarts(&out);
    assert_eq!(ev.len(), 1, "one scheduler restart expected: {ev:?}");
    let e = &ev[0];
    assert_eq!(e.kind.as_str(), "restart");
    assert_eq!(
        (e.old_pid, e.old_epoch, e.new_epoch),
        (victim, 0, 1),
        "{e:?}"
    );
    // A kill after the last step is taken over too: its replacement runs the stop.
    assert!((k..=N_STEPS).contains(&e.step), "restart step {}", e.step);
    assert_eq!(
        manifest(&out)["pids"]["scheduler@1"].as_u64(),
        Some(e.new_pid),
        "the manifest names the replacement"
    );
    assert!(e.reason.contains("SIGKILL"), "{e:?}");
    assert!(killed_ns <= e.seen_unix_ns && e.seen_unix_ns <= e.bound_unix_ns);
    eprintln!(
        "scheduler killed at step >= {k} ({wait}): detected {:.1} ms after the kill, run going on {:.1} ms later at step {}",
        (e.seen_unix_ns - killed_ns) as f64 / 1e6,
        (e.bound_unix_ns - e.seen_unix_ns) as f64 / 1e6,
        e.step
    );
    assert!(
        read_record(&out) == read_record(&base),
        "step {k}: the record differs from the undisturbed run's"
    );
    assert!(read_record(&out).contains_key("run.mcap"));
    let m = manifest(&out);
    let prefix = m["iceoryx2"]["prefix"].as_str().unwrap();
    assert!(
        lockstep::base::isolation::shm_files_with_prefix(prefix).is_empty(),
        "the replaced scheduler's files are gone"
    );
}

#[test]
fn a_scheduler_killed_early_is_replaced_and_the_record_is_byte_identical() {
    kill_scheduler_and_compare("futex", 150);
}

#[test]
fn a_scheduler_killed_mid_run_is_replaced_and_the_record_is_byte_identical() {
    kill_scheduler_and_compare("block", 2000);
}

#[test]
fn a_scheduler_killed_late_is_replaced_and_the_record_is_byte_identical() {
    kill_scheduler_and_compare("hybrid", 3700);
}

/// Signals the controller with `sig` and SIGKILLs the scheduler once the run is at step
/// 1200; checks the run completes with the undisturbed record, and returns the controller's
/// old pid and the run's role events.
fn scheduler_killed_with_the_controller(name: &str, sig: libc::c_int) -> (u64, Vec<RoleEvent>) {
    let dir = scratch(name);
    let path = write_scenario(&dir, "s", &scenario("futex", "restart"));
    let base = baseline(&dir, &path);
    let live = LiveRun::start_with(&path, &dir.join("run"), T_END_S, &["--pace", "20"]);
    live.wait_step(1200);
    let (scheduler, controller) = (
        u64::from(live.pid("scheduler")),
        u64::from(live.pid("controller")),
    );
    signal(controller, sig);
    signal(scheduler, libc::SIGKILL);
    let out = live.out.clone();
    let o = live.finish();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        read_record(&out) == read_record(&base),
        "the record differs from the undisturbed run's"
    );
    (controller, read_events(&out))
}

/// The scheduler and the controller killed at once: the replacement scheduler finds the
/// controller's lane epoch silent and its replacement answering, binds the replacement, which
/// runs the step in flight; the record is the undisturbed one's.
#[test]
fn a_scheduler_killed_with_a_participant_is_replaced_with_it_and_the_record_is_byte_identical() {
    let (controller, ev) =
        scheduler_killed_with_the_controller("scheduler-and-controller", libc::SIGKILL);
    let restarted = |role: &str| ev.iter().filter(|e| e.role == role).count();
    assert_eq!(
        (restarted("scheduler"), restarted("controller")),
        (1, 1),
        "{ev:?}"
    );
    let c = ev.iter().find(|e| e.role == "controller").unwrap();
    assert_eq!((c.old_pid, c.new_epoch), (controller, 1), "{c:?}");
}

/// A scheduler killed while a participant is stopped (SIGSTOP; found by `refuel chaos`): the
/// replacement, whose hello the stopped controller cannot answer, ends it after a bound and
/// binds the launcher's replacement; the record is the undisturbed one's.
#[test]
fn a_scheduler_killed_with_a_participant_stopped_ends_it_and_the_record_is_byte_identical() {
    let (controller, ev) =
        scheduler_killed_with_the_controller("scheduler-and-stopped", libc::SIGSTOP);
    let c = ev
        .iter()
        .find(|e| e.role == "controller")
        .unwrap_or_else(|| panic!("no controller restart: {ev:?}"));
    assert_eq!(c.old_pid, controller, "{c:?}");
}

/// A scheduler killed while a shadow of the controller runs: the replacement finds the shadow
/// in the controller's lane and keeps it running; it records every step from its start to the
/// end, equal to the live commands, and the live record is the undisturbed run's.
#[test]
fn a_scheduler_killed_while_a_shadow_runs_is_replaced_and_the_shadow_runs_on() {
    let dir = scratch("scheduler-shadow");
    let path = write_scenario(&dir, "s", &scenario("futex", "restart"));
    let base = baseline(&dir, &path);
    let live = LiveRun::start_with(&path, &dir.join("run"), T_END_S, &["--pace", "10"]);
    live.wait_step(500);
    let o = crate::swap_support::swap(&live.out, "controller", &["--shadow"]);
    assert!(o.status.success(), "{}", stderr(&o));
    live.wait_step(1500);
    let victim = u64::from(live.pid("scheduler"));
    signal(victim, libc::SIGKILL);
    let out = live.out.clone();
    let o = live.finish();
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    let ev = read_events(&out);
    let kinds: Vec<(&str, &str)> = ev
        .iter()
        .map(|e| (e.kind.as_str(), e.role.as_str()))
        .collect();
    assert_eq!(
        kinds,
        [("shadow", "controller"), ("restart", "scheduler")],
        "{ev:?}"
    );
    let from = ev[0].step;
    let shadow = std::fs::read(out.join("shadow/fix_control_shadow.csv")).unwrap();
    let (_, rows) = crate::support::harness::csv(&shadow);
    let steps: Vec<u64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(
        steps,
        (from..N_STEPS).collect::<Vec<_>>(),
        "the shadow ran every step from its start to the end"
    );
    let record = read_record(&out);
    let (_, live_rows) = crate::support::harness::csv(&record["fix_control.csv"]);
    for r in &rows {
        let k: usize = r[0].parse().unwrap();
        assert_eq!(r, &live_rows[k], "shadow and live differ at step {k}");
    }
    assert!(
        record == read_record(&base),
        "the record differs from the undisturbed run's"
    );
}

/// A run of the fixture scenario (policy `restart`) with `fault` injected, its undisturbed
/// record and its scratch directory, once the process of `role` has stopped itself (the
/// fault is a `hang-at-...` one): (scratch, baseline, run, the held pid).
fn start_held(name: &str, fault: &str, role: &str) -> (Scratch, PathBuf, LiveRun, u32) {
    let dir = scratch(name);
    let path = write_scenario(&dir, "s", &scenario("block", "restart"));
    let base = baseline(&dir, &path);
    let live = LiveRun::start_faulted(&path, &dir.join("run"), T_END_S, &[], Some(fault));
    let end = Instant::now() + Duration::from_secs(30);
    while !live.out.join("manifest.json").exists() {
        assert!(Instant::now() < end, "the run did not start");
        std::thread::sleep(Duration::from_millis(5));
    }
    let held = live.pid(role);
    while !lockstep::platform::procfs::pid_stopped(held) {
        assert!(
            Instant::now() < end,
            "`{role}` did not stop itself ({fault})"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    (dir, base, live, held)
}

/// SIGKILLs the run's scheduler and waits for the run: (the scheduler's pid, the run's
/// directory, the launcher's output).
fn kill_scheduler_and_finish(live: LiveRun) -> (u64, PathBuf, std::process::Output) {
    let victim = u64::from(live.pid("scheduler"));
    signal(victim, libc::SIGKILL);
    let out = live.out.clone();
    (victim, out, live.finish())
}

/// Checks that the run in `out` began its start again once, from the scheduler `victim` to
/// the final start's scheduler, and that its record is the undisturbed one's.
fn assert_started_over(o: &std::process::Output, out: &Path, base: &Path, victim: u64) {
    let err = stderr(o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains(&format!(
            "the scheduler (pid {victim}) was killed by signal"
        )) && err.contains("the start begins again"),
        "{err}"
    );
    let ev = scheduler_restarts(out);
    assert_eq!(ev.len(), 1, "one start-over expected: {ev:?}");
    let e = &ev[0];
    let now_sched = manifest(out)["pids"]["scheduler"].as_u64().unwrap();
    assert_eq!(
        (e.kind, e.step, e.old_pid, e.new_pid),
        (EventKind::StartOver, 0, victim, now_sched),
        "{e:?}"
    );
    assert!(e.seen_unix_ns <= e.bound_unix_ns, "{e:?}");
    assert!(
        read_record(out) == read_record(base),
        "the record differs from the undisturbed run's"
    );
    let prefix = manifest(out)["iceoryx2"]["prefix"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(lockstep::base::isolation::shm_files_with_prefix(&prefix).is_empty());
}

/// A scheduler that dies as it starts (an injected abort, before its ports exist) cannot be
/// taken over (no step was released); nothing is recorded yet, so every process is ended
/// and the start begins again, without the fault: the record is the undisturbed one's.
#[test]
fn a_scheduler_dead_before_step_0_begins_the_start_again_and_the_record_is_byte_identical() {
    let dir = scratch("scheduler-start-over");
    let path = write_scenario(&dir, "s", &scenario("block", "restart"));
    let base = baseline(&dir, &path);
    let out = dir.join("run");
    let o = run_with_fault(&path, &out, "40", "crash-at-start:scheduler");
    // The aborted scheduler's pid is only in the event and the launcher's account.
    let victim = scheduler_restarts(&out).first().map_or(0, |e| e.old_pid);
    assert!(
        stderr(&o).contains(&format!(
            "the scheduler (pid {victim}) was killed by signal 6; restarting it"
        )),
        "{}",
        stderr(&o)
    );
    assert_started_over(&o, &out, &base, victim);
}

/// The scheduler SIGKILLed while it waits for the hello of a participant held (stopped) in
/// its start: every process of that start is ended, the start begins again (the fault is not
/// injected twice) and the record is the undisturbed one's.
#[test]
fn a_scheduler_killed_while_the_start_is_held_begins_it_again_and_the_record_is_byte_identical() {
    let (_dir, base, live, _) = start_held(
        "scheduler-before-step-0",
        "hang-at-hello:controller",
        "controller",
    );
    let (victim, out, o) = kill_scheduler_and_finish(live);
    assert_started_over(&o, &out, &base, victim);
}

/// The scheduler SIGKILLed in the stop, after the recorder finished the record and while a
/// participant is held (stopped) at its stop tick: nothing is left to do but end the rest, and
/// the run completes with the undisturbed record (was: a replacement waited for the hellos of
/// processes gone after their stop and the run failed; found by refuel chaos).
#[test]
fn a_scheduler_killed_after_the_record_is_finished_leaves_a_complete_run() {
    let (_dir, base, live, _) = start_held(
        "scheduler-after-record",
        "hang-at-stop:controller",
        "controller",
    );
    let recorder = live.pid("recorder");
    let end = Instant::now() + Duration::from_secs(30);
    while lockstep::scheduler::pid_alive(u64::from(recorder)) {
        assert!(
            Instant::now() < end,
            "the recorder did not end after its stop"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let (victim, out, o) = kill_scheduler_and_finish(live);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains(&format!(
            "the scheduler (pid {victim}) was killed by signal 9 (SIGKILL) after the recorder had finished the record: the run is complete"
        )),
        "{err}"
    );
    assert!(scheduler_restarts(&out).is_empty(), "no replacement needed");
    assert!(!out.join("fault.txt").exists());
    assert!(
        read_record(&out) == read_record(&base),
        "the record differs from the undisturbed run's"
    );
    assert_eq!(
        manifest(&out)["result"].as_str(),
        Some(format!("completed {N_STEPS} steps").as_str())
    );
}

/// The scheduler SIGKILLed after the last step, while the recorder is held (stopped) at its
/// stop tick: the replacement finds every step done and runs the stop (the held recorder is
/// ended and its replacement finishes the record), and the record is the undisturbed one's
/// (was: the replacement refused, "the stop in flight"; found by refuel chaos).
#[test]
fn a_scheduler_killed_after_the_last_step_is_replaced_by_one_that_runs_the_stop() {
    let (_dir, base, live, _) =
        start_held("scheduler-in-stop", "hang-at-stop:recorder", "recorder");
    let (victim, out, o) = kill_scheduler_and_finish(live);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    let ev = scheduler_restarts(&out);
    assert_eq!(ev.len(), 1, "one scheduler restart expected: {ev:?}");
    assert_eq!(
        (ev[0].old_pid, ev[0].step),
        (victim, N_STEPS),
        "{:?}",
        ev[0]
    );
    assert!(
        read_record(&out) == read_record(&base),
        "the record differs from the undisturbed run's"
    );
}

/// A scheduler stopped (SIGSTOP) for longer than the launcher's hang bound (stage + connect
/// deadlines + 5 s: 8 s here) is ended and replaced, and the record is the undisturbed one's.
#[test]
fn a_stopped_scheduler_is_ended_and_replaced_and_the_record_is_byte_identical() {
    let dir = scratch("scheduler-stop");
    let text = edited(
        &scenario("block", "restart"),
        "stage_timeout_s = 5.0",
        "stage_timeout_s = 1.0\nconnect_timeout_s = 2.0",
    );
    let path = write_scenario(&dir, "s", &text);
    let base = baseline(&dir, &path);
    let live = LiveRun::start_with(&path, &dir.join("run"), T_END_S, &["--pace", "20"]);
    live.wait_step(800);
    let victim = u64::from(live.pid("scheduler"));
    signal(victim, libc::SIGSTOP);
    let out = live.out.clone();
    let o = live.finish();
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains(&format!(
            "the scheduler (pid {victim}) was stopped for 8 s: ending it for a replacement"
        )),
        "{err}"
    );
    let ev = scheduler_restarts(&out);
    assert_eq!(ev.len(), 1, "{ev:?}");
    assert!(
        ev[0].reason.contains("was stopped for") && ev[0].reason.contains("ended by the launcher"),
        "{:?}",
        ev[0]
    );
    assert_eq!(ev[0].old_pid, victim);
    assert!(
        read_record(&out) == read_record(&base),
        "the record after a hung scheduler differs"
    );
}

/// Every replacement killed too: the fourth death within 60 s spends the scheduler's budget
/// and the run stops naming the role and every exit, its record whole up to the held step.
#[test]
fn a_scheduler_killed_after_every_restart_spends_its_budget_and_stops_the_run() {
    let dir = scratch("scheduler-budget");
    let path = write_scenario(&dir, "s", &scenario("block", "restart"));
    let live = LiveRun::start_with(&path, &dir.join("run"), T_END_S, &["--pace", "5"]);
    live.wait_step(100);
    let mut victim = u64::from(live.pid("scheduler"));
    let mut victims = vec![victim];
    for epoch in 1..=3 {
        signal(victim, libc::SIGKILL);
        victim = wait_restart(&live.out, epoch).new_pid;
        victims.push(victim);
    }
    signal(victim, libc::SIGKILL);
    let out = live.out.clone();
    let o = live.finish();
    let err = stderr(&o);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("restart budget of `scheduler` spent: 4 deaths within 60 s"),
        "{err}"
    );
    for pid in &victims {
        assert!(
            err.contains(&format!("pid {pid} was killed by signal 9 (SIGKILL)")),
            "{pid}: {err}"
        );
    }
    assert_eq!(scheduler_restarts(&out).len(), 3);
    let m = manifest(&out);
    assert!(
        m["result"].as_str().unwrap().contains("restart budget"),
        "{m}"
    );
    // Each CSV of the record is the start of the undisturbed run's, a whole number of rows.
    let base = baseline(&dir, &path);
    let (got, want) = (read_record(&out), read_record(&base));
    for (name, bytes) in got.iter().filter(|(n, _)| n.ends_with(".csv")) {
        assert!(
            want[name].starts_with(bytes) && bytes.ends_with(b"\n"),
            "{name}: not a prefix of whole rows of the undisturbed record"
        );
        assert!(
            bytes.len() < want[name].len(),
            "{name}: the run did stop early"
        );
    }
}
