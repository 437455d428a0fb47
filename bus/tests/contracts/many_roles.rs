//! A topic read by many roles: the fixture with 24 more controllers beside its own (27 roles,
//! 29 processes), each reading the plant's state and the reference. Every service takes a
//! port for every role, its shadow or replacement, the recorder, the scheduler and viewers
//! (it took 16, so the 16th reader of the hello topic was refused: found by the growth
//! benchmark).

use crate::support::harness::{
    fixture_scenario, read_record, run, scratch, stderr, write_scenario,
};

const EXE: &str = env!("CARGO_BIN_EXE_lockstep-fixture");
const WATCHERS: usize = 24;

/// The fixture (2 s) with `WATCHERS` more controllers in its controller stage.
fn crowded() -> String {
    let short = fixture_scenario().replacen("t_end_s = 20.0", "t_end_s = 2.0", 1);
    let names: Vec<String> = (1..=WATCHERS).map(|i| format!("\"watch-{i}\"")).collect();
    let mut text = short.replacen(
        "[\"controller\"]",
        &format!("[\"controller\", {}]", names.join(", ")),
        1,
    );
    assert_ne!(text, short, "the fixture has a controller stage");
    for i in 1..=WATCHERS {
        text.push_str(&format!(
            "\n[roles.watch-{i}]\nservice = \"pd-controller\"\nreads = [\"fix/plant-state\", \"fix/reference\"]\nwrites = \"fix/watch-{i}\"\nparams = {{ kp_npm = 8.0, kd_nspm = 3.0, max_force_n = 6.0 }}\n"
        ));
    }
    text
}

#[test]
fn twenty_seven_roles_reading_one_topic_run_and_each_reads_it_whole() {
    let dir = scratch("many-roles");
    let plain = write_scenario(
        &dir,
        "plain",
        &fixture_scenario().replacen("t_end_s = 20.0", "t_end_s = 2.0", 1),
    );
    let base = run(EXE, &plain, &dir.join("plain"), &[]);
    assert!(base.status.success(), "{}", stderr(&base));
    let base = read_record(&dir.join("plain"));

    let s = write_scenario(&dir, "crowded", &crowded());
    for (label, extra) in [("multi", &[][..]), ("in-process", &["--in-process"][..])] {
        let out = dir.join(label);
        let o = run(EXE, &s, &out, extra);
        assert!(o.status.success(), "{label}: {}", stderr(&o));
        let rec = read_record(&out);
        // The watchers change nothing the plant sees...
        assert_eq!(
            rec["fix_plant-state.csv"], base["fix_plant-state.csv"],
            "{label}"
        );
        // ...and each computed the controller's command from the same samples.
        let control = &rec["fix_control.csv"];
        assert_eq!(control, &base["fix_control.csv"], "{label}");
        for i in 1..=WATCHERS {
            let name = format!("fix_watch-{i}.csv");
            let watch = rec
                .get(&name)
                .unwrap_or_else(|| panic!("{label}: no {name} in {:?}", rec.keys()));
            // The same rows but the header's topic name: compare from the second line.
            let body = |b: &[u8]| b.splitn(2, |c| *c == b'\n').nth(1).map(<[u8]>::to_vec);
            assert_eq!(body(watch), body(control), "{label}: {name}");
        }
    }
}
