//! The default wait strategy (`wait = "auto"`, or no `wait` at all): the fastest strategy
//! that is safe on the machine the run starts on, chosen from the CPUs this process may use,
//! the number of processes of the run and whether the run is paced.
//!
//! * A core per process, unpaced: `spin`. A hand-off is a cache line moving between cores,
//!   nobody waits for a core.
//! * More processes than cores, unpaced: `hybrid`, a spin of at most `hybrid_spin_us` (50 us)
//!   then a sleep on the futex word. A hand-off that lands within the spin costs no wake-up;
//!   a longer wait gives the core away, so the spin holds a core another process needs for
//!   50 us at most. On 2 vCPUs and 8 processes (`bench/results/e2e.md`, the paper's 45 000
//!   steps) unbounded spinning is fastest on an idle machine and slowest under a parallel
//!   build, a futex sleep the reverse, and across cores its wake-up varies 2x from run to
//!   run; hybrid is close to the best in both.
//! * Paced: `futex`. The processes wait most of their wall time between steps.
//!
//! The choice never changes a record: records are bit-identical across strategies.

use super::WaitStrategy;

/// A scenario's `wait`: `auto` (the default) or a strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WaitChoice {
    /// Chosen at start by [`choose`].
    #[default]
    Auto,
    /// This strategy.
    Fixed(WaitStrategy),
}

impl std::str::FromStr for WaitChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "auto" {
            return Ok(Self::Auto);
        }
        s.parse().map(Self::Fixed).map_err(|_| {
            format!("`{s}` is not a wait strategy; choose auto, spin, block, hybrid or futex")
        })
    }
}

impl<'de> serde::Deserialize<'de> for WaitChoice {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// What the default chose, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AutoWait {
    /// The strategy.
    pub strategy: WaitStrategy,
    /// One line for the manifest and the console: the facts and the rule applied.
    pub reason: String,
}

/// Chooses the wait of a run of `processes` processes on `cpus` CPUs.
#[must_use]
pub fn choose(cpus: usize, processes: usize, paced: bool) -> AutoWait {
    let facts = format!("{processes} processes on {cpus} CPUs");
    let (strategy, rule) = if paced {
        (WaitStrategy::Futex, "paced: sleep between steps")
    } else if cpus >= processes {
        (WaitStrategy::Spin, "a core per process: spin")
    } else {
        (
            WaitStrategy::Hybrid,
            "more processes than cores: spin 50 us at most, then sleep",
        )
    };
    AutoWait {
        strategy,
        reason: format!("auto: {facts}, {rule} -> {strategy}"),
    }
}

/// The CPUs this process may run on (its affinity mask and cgroup quota), at least 1.
#[must_use]
pub fn usable_cpus() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paced_runs_sleep_whatever_the_cores() {
        for cpus in [1, 2, 8, 64] {
            let a = choose(cpus, 8, true);
            assert_eq!(a.strategy, WaitStrategy::Futex, "{cpus} CPUs");
            assert_eq!(
                a.reason,
                format!("auto: 8 processes on {cpus} CPUs, paced: sleep between steps -> futex")
            );
        }
    }

    #[test]
    fn unpaced_runs_spin_only_with_a_core_each_and_say_why() {
        assert_eq!(
            choose(8, 8, false).reason,
            "auto: 8 processes on 8 CPUs, a core per process: spin -> spin"
        );
        let a = choose(2, 8, false);
        assert_eq!(a.strategy, WaitStrategy::Hybrid);
        assert_eq!(
            a.reason,
            "auto: 8 processes on 2 CPUs, more processes than cores: spin 50 us at most, then sleep -> hybrid"
        );
    }

    #[test]
    fn a_choice_is_auto_or_a_strategy() {
        assert_eq!("auto".parse(), Ok(WaitChoice::Auto));
        assert_eq!("futex".parse(), Ok(WaitChoice::Fixed(WaitStrategy::Futex)));
        assert_eq!(
            "fast".parse::<WaitChoice>(),
            Err("`fast` is not a wait strategy; choose auto, spin, block, hybrid or futex".into())
        );
    }

    #[test]
    fn usable_cpus_is_at_least_one() {
        assert!(usable_cpus() >= 1);
    }
}
