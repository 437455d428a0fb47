//! Test participants of the bus's own unit tests: a counter and a follower that doubles it,
//! on their own topics (nothing of any application).

use crate::app::registry::Registry;
use crate::base::isolation::BusIsolation;
use crate::base::names::Namespace;
use crate::step::participant::{BuildContext, BuildError, Participant, StepError};
use std::path::PathBuf;

crate::topic! {
    /// A counter's state: n(k + 1) = n(k) + 1.
    pub struct Count = "test::Count/v1/01f46146412f63e6" {
        /// The count.
        n: f64 = "1",
    }
}

crate::topic! {
    /// Twice the count.
    pub struct Double = "test::Double/v1/88714b789e3f22ac" {
        /// Twice the count read at step k.
        twice: f64 = "1",
    }
}

/// A plant: publishes n(k + 1) stamped k + 1.
pub struct Counter {
    n: f64,
}

impl Participant for Counter {
    type Input = ();
    type Output = Count;
    const LEADS: bool = true;
    fn build(_: &BuildContext) -> Result<Self, BuildError> {
        Ok(Self { n: 0.0 })
    }
    fn step(&mut self, _: u64, (): &(), out: &mut Count) -> Result<(), StepError> {
        self.n += 1.0;
        out.n = self.n;
        Ok(())
    }
    fn restore(&mut self, last: &Count) -> Result<(), StepError> {
        self.n = last.n;
        Ok(())
    }
}

/// A controller: publishes 2 n(k) stamped k.
pub struct Doubler;

impl Participant for Doubler {
    type Input = (Count,);
    type Output = Double;
    fn build(_: &BuildContext) -> Result<Self, BuildError> {
        Ok(Self)
    }
    fn step(&mut self, _: u64, (c,): &(Count,), out: &mut Double) -> Result<(), StepError> {
        out.twice = 2.0 * c.n;
        Ok(())
    }
    fn restore(&mut self, _: &Double) -> Result<(), StepError> {
        Ok(())
    }
}

/// The registry of the two.
pub fn registry() -> Registry {
    let mut r = Registry::new();
    r.register::<Counter>("counter")
        .register::<Doubler>("doubler");
    r
}

/// A scenario of the two, 1 s of 10 ms steps.
pub const SCENARIO: &str = r#"
[run]
dt_s = 0.01
t_end_s = 1.0

[schedule]
stages = [["doubler"], ["counter"]]

[roles.counter]
service = "counter"
writes = "test/count"

[roles.doubler]
service = "doubler"
reads = ["test/count"]
writes = "test/double"
"#;

/// A fresh isolation in the `lockstep-test` namespace.
pub fn isolation() -> BusIsolation {
    BusIsolation::fresh(&Namespace::new("lockstep-test").expect("valid"))
}

/// A fresh scratch directory.
pub fn scratch(name: &str) -> PathBuf {
    static N: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let dir = std::env::temp_dir().join(format!(
        "lockstep-{name}-{}-{}",
        std::process::id(),
        N.fetch_add(1, std::sync::atomic::Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}
