//! A topic whose creator died after it finalized the static config but before it made the
//! dynamic one (found by `refuel chaos`: a process SIGKILLed in its start) is created again
//! by the next process that opens it. The only test of this binary: it forks, and a fork is
//! only safe with no other test thread running.

use iceoryx2::prelude::*;
use lockstep::base::isolation::BusIsolation;
use lockstep::base::names::Namespace;
use lockstep::transport::control::Tick;
use lockstep::transport::ports::{create_node, publisher, subscriber};
use lockstep::Topic;
use std::collections::BTreeSet;

/// The run's files in `/dev/shm` that end in `suffix`.
fn shm_files(prefix: &str, suffix: &str) -> BTreeSet<String> {
    std::fs::read_dir("/dev/shm")
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(prefix) && n.ends_with(suffix))
        .collect()
}

#[test]
fn a_topic_whose_creator_died_before_its_dynamic_config_is_created_again() {
    let iso = BusIsolation::fresh(&Namespace::new("lockstep-test").unwrap());
    let config = iso.config().unwrap();
    let topic = "test/half-made";
    // SAFETY: this binary runs this one test, so the child is the only thread; it makes the
    // service, removes its dynamic config and ends without running any destructor.
    let child = unsafe { libc::fork() };
    assert!(child >= 0, "fork failed");
    if child == 0 {
        let before = shm_files(&iso.prefix, ".dynamic");
        let node = create_node::<ipc::Service>("creator", &config).unwrap();
        let sub = subscriber::<ipc::Service, Tick>(&node, topic, true).unwrap();
        for f in shm_files(&iso.prefix, ".dynamic").difference(&before) {
            std::fs::remove_file(format!("/dev/shm/{f}")).unwrap();
        }
        std::mem::forget((sub, node));
        // SAFETY: ends the child at once, as a SIGKILL would.
        unsafe { libc::_exit(0) };
    }
    let mut status = 0;
    // SAFETY: waiting for the child forked above.
    assert_eq!(unsafe { libc::waitpid(child, &mut status, 0) }, child);
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "the child failed"
    );
    let node = create_node::<ipc::Service>("opener", &config).unwrap();
    let p = publisher::<ipc::Service, Tick>(&node, topic, true)
        .expect("the half-made topic is created again");
    let s = subscriber::<ipc::Service, Tick>(&node, topic, true).unwrap();
    let mut tick = Tick::default();
    tick.set_stamp(5);
    p.send_copy(tick).unwrap();
    let got = s.receive().unwrap().map(|t| t.payload().stamp());
    assert_eq!(got, Some(5));
    drop((p, s, node));
    iso.remove_files();
}
