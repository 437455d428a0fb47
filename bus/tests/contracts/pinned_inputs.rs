//! Pinned inputs (issue 14, item 4): a replacement runs the scenario as loaded at start
//! (copied into `<run>/pinned/`), not the file edited mid-run, and the build the run started
//! with: a rebuilt binary is refused, the run stops naming both hashes.

use crate::support::harness::{read_record, run, scratch, stderr, write_scenario};
use crate::swap_support::{events, scenario, LiveRun, EXE};

#[test]
fn a_replacement_runs_the_scenario_as_loaded_not_as_edited_mid_run() {
    let dir = scratch("pinned-scenario");
    let text = scenario("block", "restart");
    let path = write_scenario(&dir, "s", &text);
    let base = dir.join("base");
    let o = run(EXE, &path, &base, &["--in-process", "--t-end", "40"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let live = LiveRun::start_with(&path, &dir.join("run"), 40.0, &["--pace", "20"]);
    live.wait_step(1000);
    // Another controller gain: a replacement reading this file would change the record.
    let edited = text.replace("kp_npm = 8.0", "kp_npm = 20.0");
    assert_ne!(edited, text);
    std::fs::write(&path, &edited).unwrap();
    let victim = live.pid("controller");
    // SAFETY: signalling a process of the run we started.
    assert_eq!(
        unsafe { libc::kill(victim as libc::pid_t, libc::SIGKILL) },
        0
    );
    let out = live.out.clone();
    let o = live.finish();
    assert!(o.status.success(), "{}", stderr(&o));
    let ev = events(&out);
    assert_eq!(ev.len(), 1, "{ev:?}");
    assert_eq!(
        (ev[0]["kind"].as_str(), ev[0]["role"].as_str()),
        (Some("restart"), Some("controller"))
    );
    let pinned = out.join("pinned").join(path.file_name().unwrap());
    assert_eq!(std::fs::read_to_string(&pinned).unwrap(), text);
    let hash = std::fs::read_to_string(out.join("pinned/exe.sha256")).unwrap();
    assert_eq!(hash.split_whitespace().next().unwrap().len(), 64, "{hash}");
    assert!(
        read_record(&out) == read_record(&base),
        "the replacement ran the edited scenario: the record differs"
    );
}

#[test]
fn a_binary_rebuilt_mid_run_is_not_restarted_and_the_run_says_why() {
    let dir = scratch("pinned-exe");
    let exe = dir.join("app");
    std::fs::copy(EXE, &exe).unwrap();
    let path = write_scenario(&dir, "s", &scenario("block", "restart"));
    let out = dir.join("run");
    let child = std::process::Command::new(&exe)
        .args(["run", "--scenario"])
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .args(["--t-end", "40", "--pace", "20"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let live = LiveRun::attach(child, &out);
    live.wait_step(800);
    // "Rebuilt": another file in its place (the running processes keep theirs).
    let mut bytes = std::fs::read(&exe).unwrap();
    bytes.extend_from_slice(b"another build");
    let fresh = dir.join("app.new");
    std::fs::write(&fresh, &bytes).unwrap();
    std::fs::set_permissions(&fresh, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    std::fs::rename(&fresh, &exe).unwrap();
    let victim = live.pid("controller");
    // SAFETY: signalling a process of the run we started.
    assert_eq!(
        unsafe { libc::kill(victim as libc::pid_t, libc::SIGKILL) },
        0
    );
    let o = live.finish();
    let err = stderr(&o);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("`controller` not restarted: the binary")
            && err.contains("changed since the run started"),
        "{err}"
    );
}

/// A swap's `--exe` that others may write is refused (someone else could change what it
/// runs), naming the file and its mode; the run goes on undisturbed.
#[test]
fn a_swap_to_a_binary_others_may_write_is_refused_and_the_run_goes_on() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("trust-exe");
    let exe = dir.join("shared-app");
    std::fs::copy(EXE, &exe).unwrap();
    std::fs::set_permissions(&exe, std::fs::Permissions::from_mode(0o777)).unwrap();
    let path = write_scenario(&dir, "s", &scenario("block", "stop"));
    let live = LiveRun::start_with(&path, &dir.join("run"), 40.0, &["--pace", "20"]);
    live.wait_step(300);
    let requests = live.out.join("requests");
    let mode = std::fs::metadata(&requests).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o700, "the requests directory is owner-only");
    let o = crate::swap_support::swap(&live.out, "controller", &["--exe", exe.to_str().unwrap()]);
    let said = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert!(!o.status.success(), "{said}");
    assert!(
        said.contains("has mode 777") && said.contains("write it"),
        "{said}"
    );
    let out = live.out.clone();
    let o = live.finish();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(events(&out).is_empty(), "nothing was swapped");
}
