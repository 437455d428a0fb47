//! The default wait strategy (`wait = "auto"`, or no `wait` at all): the fastest strategy
//! that is safe on the machine the run starts on, chosen from the CPUs this process may use,
//! the number of processes of the run, whether the run is paced and what else the machine
//! runs at that moment.
//!
//! * A core per process, unpaced: `spin`. A hand-off is a cache line moving between cores,
//!   nobody waits for a core.
//! * More processes than cores, unpaced, nothing else runnable: `spin`, every poll yielding
//!   the core, so the process with the work gets it at once. On 2 vCPUs and 8 processes
//!   (`bench/results/e2e.md`, the paper's 45 000 steps) it is the fastest strategy by far
//!   on an idle machine (`scripts/bench-e2e.sh`: spin within 1.4x of in-process, hybrid 1.8x).
//! * More processes than cores, unpaced, other work runnable (a build, another run):
//!   `hybrid`, a spin of at most `hybrid_spin_us` (50 us) then a sleep on the futex word. A
//!   hand-off that lands within the spin costs no wake-up; a longer wait gives the core away,
//!   so the spin holds a core another process needs for 50 us at most: spinning processes
//!   would share the cores with that work and slow it and the run down.
//! * Paced: `futex`. The processes wait most of their wall time between steps.
//!
//! What else runs is the kernel's count of runnable tasks (`/proc/loadavg`, fourth field),
//! sampled a few times at start, less the launcher itself: an instant view, unlike the load
//! averages, which still count a build that ended a minute ago. The choice never changes a
//! record: records are bit-identical across strategies.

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
    /// Spread the processes over the CPUs ([`alternate_cpus`]): spinning on an idle machine
    /// with more processes than cores, where it shortens a step (a process that hands a
    /// step on finds the next one on the other core, not behind it in its own queue).
    pub spread: bool,
}

/// The CPU of each process when they are spread: in the order given (the scheduler, the
/// schedule's roles stage by stage, the recorder), each on the next of `cpus`, round robin.
#[must_use]
pub fn alternate_cpus(
    processes: &[&str],
    cpus: &[usize],
) -> std::collections::BTreeMap<String, usize> {
    processes
        .iter()
        .zip(cpus.iter().cycle())
        .map(|(p, c)| ((*p).to_string(), *c))
        .collect()
}

/// The CPUs this process may run on (its affinity mask), in order.
#[must_use]
pub fn allowed_cpus() -> Vec<usize> {
    // SAFETY: a zeroed cpu_set_t is valid; sched_getaffinity writes it; CPU_ISSET reads it.
    unsafe {
        let mut set: libc::cpu_set_t = core::mem::zeroed();
        if libc::sched_getaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return (0..usable_cpus()).collect();
        }
        (0..libc::CPU_SETSIZE as usize)
            .filter(|&c| libc::CPU_ISSET(c, &set))
            .collect()
    }
}

/// Chooses the wait of a run of `processes` processes on `cpus` CPUs, with `others` tasks of
/// other work runnable at start (None: unknown).
#[must_use]
pub fn choose(cpus: usize, processes: usize, paced: bool, others: Option<usize>) -> AutoWait {
    let facts = format!("{processes} processes on {cpus} CPUs");
    let (strategy, rule) = if paced {
        (
            WaitStrategy::Futex,
            "paced: sleep between steps".to_string(),
        )
    } else if cpus >= processes {
        (WaitStrategy::Spin, "a core per process: spin".to_string())
    } else if others == Some(0) {
        (
            WaitStrategy::Spin,
            "more processes than cores, nothing else runnable: spin, each poll yielding the core, the processes spread over the CPUs"
                .to_string(),
        )
    } else {
        let what = others.map_or_else(
            || "other work unknown".to_string(),
            |n| format!("{n} other tasks runnable"),
        );
        (
            WaitStrategy::Hybrid,
            format!("more processes than cores, {what}: spin 50 us at most, then sleep"),
        )
    };
    AutoWait {
        strategy,
        reason: format!("auto: {facts}, {rule} -> {strategy}"),
        spread: !paced && cpus < processes && others == Some(0),
    }
}

/// Tasks of other work runnable now: the fewest of a few samples of the kernel's count of
/// runnable tasks (`/proc/loadavg`), less this process; None if it cannot be read.
#[must_use]
pub fn other_runnable() -> Option<usize> {
    const SAMPLES: usize = 5;
    let mut fewest: Option<usize> = None;
    for i in 0..SAMPLES {
        if i > 0 {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        let running = runnable_in(&std::fs::read_to_string("/proc/loadavg").ok()?)?;
        fewest = Some(fewest.map_or(running, |f| f.min(running)));
    }
    fewest.map(|n| n.saturating_sub(1))
}

/// The runnable tasks in the text of `/proc/loadavg` (`0.52 0.58 0.59 3/467 12345`: 3).
fn runnable_in(loadavg: &str) -> Option<usize> {
    loadavg
        .split_whitespace()
        .nth(3)?
        .split('/')
        .next()?
        .parse()
        .ok()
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
            let a = choose(cpus, 8, true, Some(0));
            assert_eq!(a.strategy, WaitStrategy::Futex, "{cpus} CPUs");
            assert_eq!(
                a.reason,
                format!("auto: 8 processes on {cpus} CPUs, paced: sleep between steps -> futex")
            );
        }
    }

    #[test]
    fn unpaced_runs_spin_with_a_core_each_or_an_idle_machine_and_say_why() {
        assert_eq!(
            choose(8, 8, false, Some(3)).reason,
            "auto: 8 processes on 8 CPUs, a core per process: spin -> spin"
        );
        let idle = choose(2, 8, false, Some(0));
        assert_eq!(idle.strategy, WaitStrategy::Spin);
        assert_eq!(
            idle.reason,
            "auto: 8 processes on 2 CPUs, more processes than cores, nothing else runnable: spin, each poll yielding the core, the processes spread over the CPUs -> spin"
        );
        assert!(idle.spread);
        assert!(!choose(8, 8, false, Some(0)).spread && !choose(2, 8, true, Some(0)).spread);
        let busy = choose(2, 8, false, Some(2));
        assert_eq!(busy.strategy, WaitStrategy::Hybrid);
        assert!(!busy.spread);
        assert_eq!(
            busy.reason,
            "auto: 8 processes on 2 CPUs, more processes than cores, 2 other tasks runnable: spin 50 us at most, then sleep -> hybrid"
        );
        let unknown = choose(2, 8, false, None);
        assert_eq!(unknown.strategy, WaitStrategy::Hybrid);
        assert!(
            unknown.reason.contains("other work unknown"),
            "{}",
            unknown.reason
        );
    }

    #[test]
    fn the_runnable_count_is_the_fourth_field_of_loadavg() {
        assert_eq!(runnable_in("0.52 0.58 0.59 3/467 12345\n"), Some(3));
        assert_eq!(runnable_in("0.52 0.58 0.59\n"), None);
        assert_eq!(runnable_in("0.52 0.58 0.59 x/467 1\n"), None);
        assert!(
            other_runnable().is_some(),
            "/proc/loadavg is readable on Linux"
        );
    }

    #[test]
    fn spread_processes_take_the_cpus_in_turn() {
        let m = alternate_cpus(&["scheduler", "a", "b", "c", "recorder"], &[2, 5]);
        let got: Vec<(&str, usize)> = ["scheduler", "a", "b", "c", "recorder"]
            .iter()
            .map(|r| (*r, m[*r]))
            .collect();
        assert_eq!(
            got,
            [
                ("scheduler", 2),
                ("a", 5),
                ("b", 2),
                ("c", 5),
                ("recorder", 2)
            ]
        );
        assert!(!allowed_cpus().is_empty());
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
    fn usable_cpus_are_at_least_one_and_at_most_the_affinity_mask() {
        // The count is a NonZeroUsize's, so at least 1 by type; what can be wrong is a count
        // above the CPUs this process may run on (the affinity mask bounds it, a cgroup
        // quota may lower it further).
        let usable = usable_cpus();
        assert!(usable >= 1);
        assert!(
            usable <= allowed_cpus().len(),
            "{usable} usable CPUs, affinity mask {:?}",
            allowed_cpus()
        );
    }
}
