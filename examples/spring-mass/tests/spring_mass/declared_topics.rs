//! A topic declared in the scenario with the fields of a compiled one is that type on the bus:
//! the controller role of `scenario-declared.toml` has no service, writes the declared
//! `force` (the fields of `spring::Force`), and the compiled Rust plant reads it; the record
//! is the Rust controller's, and a crash of the Python process on the declared topic is taken
//! over without a bit lost.

use crate::foreign_participants::{
    example, libc_kill, manifest, record_hash, reference, run, start, stderr, wait_for_step,
    Scratch,
};

fn declared_scenario(dir: &std::path::Path, run_extra: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(example().join("scenario-declared.toml")).unwrap();
    let text = text
        .replace(
            "t_end_s = 10.0       # 1 000 steps",
            &format!("t_end_s = 10.0\n{run_extra}"),
        )
        .replace(
            "\"python/controller.py\"",
            &format!(
                "{:?}",
                example().join("python/controller.py").display().to_string()
            ),
        );
    let path = dir.join("declared.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_declared_topic_with_a_compiled_topics_fields_is_that_type_and_records_the_same_bytes() {
    let dir = Scratch::new("declared");
    let want = reference(&dir.0);
    let out = dir.0.join("declared");
    let o = run(&declared_scenario(&dir.0, ""), &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let m = manifest(&out);
    let topics: serde_json::Value = m["topics"].clone();
    let force = topics
        .as_array()
        .and_then(|t| t.iter().find(|t| t["name"] == "force"))
        .unwrap_or_else(|| panic!("no force topic in {topics}"));
    // The compiled type's name, hash included (examples/spring-mass/src/lib.rs).
    assert_eq!(
        force["type_name"], "spring::Force/v1/a4f62ad37226bc93",
        "{force}"
    );
    assert_eq!(
        record_hash(&out),
        want,
        "the CSVs of the Rust controller's run"
    );
}

#[test]
fn a_crashed_exec_role_on_a_declared_topic_is_restarted_and_the_record_is_unchanged() {
    let dir = Scratch::new("declared-crash");
    let want = reference(&dir.0);
    let out = dir.0.join("crashed");
    let child = start(
        &declared_scenario(&dir.0, "on_crash = \"restart\""),
        &out,
        "4",
    );
    wait_for_step(&out, 200);
    let pid = manifest(&out)["pids"]["controller"].as_i64().unwrap();
    // SAFETY: the controller is a child of the run this test started.
    assert_eq!(unsafe { libc_kill(pid as i32, 9) }, 0);
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let events = lockstep::scheduler::read_events(&out);
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(
        (events[0].kind, events[0].role.as_str(), events[0].old_pid),
        (
            lockstep::scheduler::EventKind::Restart,
            "controller",
            pid as u64
        ),
        "{events:?}"
    );
    assert!((200..1000).contains(&events[0].step), "{events:?}");
    assert_eq!(record_hash(&out), want);
}
