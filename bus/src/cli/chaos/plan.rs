//! The trial plan of `chaos`: which processes get which fault in which phase, drawn from a
//! seed so that the same command plans the same trials on every machine and build.

use std::fmt;

/// splitmix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
/// OOPSLA 2014). A few lines rather than a crate: the bus depends on no RNG (fastrand is in
/// Cargo.lock only through another crate), and a plan must stay the same for a seed across
/// crate versions, which this sequence does by definition.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// The sequence of `seed`.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)` (`lo` if the range is empty), by Lemire's multiply-shift.
    pub fn in_range(&mut self, lo: u64, hi: u64) -> u64 {
        if hi <= lo {
            return lo;
        }
        let span = u128::from(hi - lo);
        lo + ((u128::from(self.next_u64()) * span) >> 64) as u64
    }

    /// One of `items` (`items` must not be empty).
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.in_range(0, items.len() as u64) as usize]
    }
}

/// When in the run the fault lands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, clap::ValueEnum)]
pub enum Phase {
    /// Before the first step (processes spawned, connecting, initialising).
    Start,
    /// At a random step in the middle 80 % of the run.
    Stepping,
    /// While a live swap of a participant (same service, same parameters) is under way:
    /// the candidate is spawned and not yet bound.
    Swap,
    /// While a shadow of a participant runs beside it.
    Shadow,
    /// In the last 5 % of the steps (the last step and the stop included).
    Stop,
}

impl Phase {
    /// Every phase, in table order.
    pub const ALL: [Self; 5] = [
        Self::Start,
        Self::Stepping,
        Self::Swap,
        Self::Shadow,
        Self::Stop,
    ];

    /// The flag's spelling.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Start => "start",
            Self::Stepping => "stepping",
            Self::Swap => "swap",
            Self::Shadow => "shadow",
            Self::Stop => "stop",
        }
    }

    /// The steps `[lo, hi)` the phase's trigger step is drawn from, for a run of `n` steps.
    #[must_use]
    pub fn window(self, n: u64) -> (u64, u64) {
        let tenth = n / 10;
        match self {
            Self::Start => (0, 0),
            Self::Stepping => (tenth, n - tenth),
            Self::Swap => (tenth, n - 2 * tenth),
            Self::Shadow => (tenth, n - 3 * tenth),
            Self::Stop => (n - (n / 20).max(1), n),
        }
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What is done to a process.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, clap::ValueEnum)]
pub enum Fault {
    /// SIGKILL.
    Kill,
    /// SIGSTOP, never continued: held past the run's hang deadline (its stage deadline);
    /// the process is killed after the run if it is still there.
    Stop,
}

impl Fault {
    /// The flag's spelling.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Kill => "kill",
            Self::Stop => "stop",
        }
    }

    /// The signal delivered.
    #[must_use]
    pub fn signal(self) -> libc::c_int {
        match self {
            Self::Kill => libc::SIGKILL,
            Self::Stop => libc::SIGSTOP,
        }
    }
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One process to fault: the process serving `role` when the fault is due.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Target {
    /// Role (a participant, `recorder` or `scheduler`).
    pub role: String,
    /// What it gets.
    pub fault: Fault,
}

/// One trial.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TrialPlan {
    /// 0-based trial number.
    pub index: u32,
    /// When the fault lands.
    pub phase: Phase,
    /// One or two processes, of different roles.
    pub targets: Vec<Target>,
    /// The fault (stepping, stop) or the swap request (swap, shadow) is due once the run
    /// has begun this step.
    pub at_step: u64,
    /// Start phase: the delay after the processes are spawned, ms.
    pub delay_ms: u64,
    /// Swap and shadow phases: the participant swapped or shadowed.
    pub swap_role: Option<String>,
}

/// What the trials are drawn from.
#[derive(Debug, Clone)]
pub struct PlanSpace {
    /// Roles a fault may target.
    pub roles: Vec<String>,
    /// Participants (the roles a swap may take).
    pub participants: Vec<String>,
    /// Participants that can be shadowed (not plants).
    pub shadowable: Vec<String>,
    /// Faults to draw from.
    pub faults: Vec<Fault>,
    /// Phases to draw from.
    pub phases: Vec<Phase>,
    /// Steps of the run.
    pub n_steps: u64,
}

/// The plan of `trials` trials from `seed`. Every (first target's role, phase) pair is
/// covered in turn, in an order shuffled by the seed, so N trials spread evenly over the
/// table; the rest (fault, step, a second target in one trial of four, the swapped role) is
/// drawn per trial. `space`'s lists must not be empty (`shadowable` only without the shadow
/// phase).
#[must_use]
pub fn plan(seed: u64, trials: u32, space: &PlanSpace) -> Vec<TrialPlan> {
    let mut cells: Vec<(&String, Phase)> = space
        .roles
        .iter()
        .flat_map(|r| space.phases.iter().map(move |p| (r, *p)))
        .collect();
    let mut rng = SplitMix64::new(seed);
    // Fisher-Yates.
    for i in (1..cells.len()).rev() {
        let j = rng.in_range(0, i as u64 + 1) as usize;
        cells.swap(i, j);
    }
    (0..trials)
        .map(|index| {
            let (role, phase) = cells[index as usize % cells.len()];
            draw(seed, index, role, phase, 0, space)
        })
        .collect()
}

/// Trial `plan` drawn again (`attempt` 1, 2, ...): the same index, first role and phase,
/// the rest (fault, step, second target, swapped role) drawn anew from the seed and the
/// attempt. For a trial whose fault was not delivered (`chaos` re-draws it, saying so).
#[must_use]
pub fn redraw(seed: u64, plan: &TrialPlan, attempt: u32, space: &PlanSpace) -> TrialPlan {
    draw(
        seed,
        plan.index,
        &plan.targets[0].role,
        plan.phase,
        attempt,
        space,
    )
}

/// Trial `index` of cell (`role`, `phase`); attempt 0 is the plan's first draw.
fn draw(
    seed: u64,
    index: u32,
    role: &String,
    phase: Phase,
    attempt: u32,
    space: &PlanSpace,
) -> TrialPlan {
    let mut rng = SplitMix64::new(
        seed ^ u64::from(index).wrapping_mul(0xa076_1d64_78bd_642f)
            ^ u64::from(attempt).wrapping_mul(0xe703_7ed1_a0b4_28db),
    );
    let mut targets = vec![Target {
        role: role.clone(),
        fault: *rng.pick(&space.faults),
    }];
    let others: Vec<&String> = space.roles.iter().filter(|r| *r != role).collect();
    if !others.is_empty() && rng.in_range(0, 4) == 0 {
        targets.push(Target {
            role: (*rng.pick(&others)).clone(),
            fault: *rng.pick(&space.faults),
        });
    }
    let (lo, hi) = phase.window(space.n_steps);
    TrialPlan {
        index,
        phase,
        targets,
        at_step: rng.in_range(lo, hi),
        delay_ms: if phase == Phase::Start {
            rng.in_range(0, 50)
        } else {
            0
        },
        swap_role: match phase {
            Phase::Swap => Some(rng.pick(&space.participants).clone()),
            Phase::Shadow => Some(rng.pick(&space.shadowable).clone()),
            _ => None,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space() -> PlanSpace {
        let participants: Vec<String> = ["reference", "controller", "plant"]
            .map(String::from)
            .to_vec();
        let mut roles = participants.clone();
        roles.extend(["recorder".to_string(), "scheduler".to_string()]);
        PlanSpace {
            roles,
            shadowable: vec!["controller".into()],
            participants,
            faults: vec![Fault::Kill, Fault::Stop],
            phases: Phase::ALL.to_vec(),
            n_steps: 2000,
        }
    }

    #[test]
    fn splitmix_gives_the_published_first_outputs() {
        // The reference values of splitmix64 seeded with 1234567 (Vigna's splitmix64.c).
        let mut r = SplitMix64::new(1_234_567);
        assert_eq!(r.next_u64(), 6_457_827_717_110_365_317);
        assert_eq!(r.next_u64(), 3_203_168_211_198_807_973);
    }

    #[test]
    fn the_same_seed_plans_the_same_trials_and_another_seed_others() {
        let s = space();
        let a = plan(7, 60, &s);
        assert_eq!(a, plan(7, 60, &s));
        let b = plan(8, 60, &s);
        assert_ne!(a, b);
        let differing = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        assert!(differing > 30, "only {differing} of 60 trials differ");
    }

    #[test]
    fn a_redrawn_trial_keeps_its_cell_and_draws_the_rest_anew() {
        let s = space();
        let first = plan(7, 40, &s);
        let mut changed = 0;
        for p in &first {
            let again = redraw(7, p, 1, &s);
            assert_eq!(again, redraw(7, p, 1, &s), "a re-draw is the seed's");
            assert_eq!(
                (again.index, again.phase, &again.targets[0].role),
                (p.index, p.phase, &p.targets[0].role)
            );
            changed += usize::from(again != *p);
        }
        assert!(changed > 30, "only {changed} of 40 re-draws differ");
    }

    #[test]
    fn a_trial_plans_the_same_whatever_the_number_of_trials() {
        let s = space();
        assert_eq!(plan(3, 10, &s)[..], plan(3, 50, &s)[..10]);
    }

    #[test]
    fn trials_cover_every_role_and_phase_and_stay_in_their_windows() {
        let s = space();
        let trials = plan(1, 25, &s);
        for role in &s.roles {
            for phase in Phase::ALL {
                assert_eq!(
                    trials
                        .iter()
                        .filter(|t| &t.targets[0].role == role && t.phase == phase)
                        .count(),
                    1,
                    "{role} x {phase}"
                );
            }
        }
        for t in &trials {
            let (lo, hi) = t.phase.window(s.n_steps);
            assert!(
                t.phase == Phase::Start || (lo..hi).contains(&t.at_step),
                "{t:?}"
            );
            assert_eq!(
                t.swap_role.is_some(),
                matches!(t.phase, Phase::Swap | Phase::Shadow)
            );
            if let [a, b] = &t.targets[..] {
                assert_ne!(a.role, b.role, "{t:?}");
            }
        }
        assert!(trials.iter().any(|t| t.targets.len() == 2));
        assert!(trials.iter().any(|t| t.targets[0].fault == Fault::Stop));
        assert!(trials.iter().any(|t| t.targets[0].fault == Fault::Kill));
    }

    #[test]
    fn the_phase_windows_hold_for_short_runs() {
        for n in [1, 2, 5, 19, 20, 100] {
            for phase in Phase::ALL {
                let (lo, hi) = phase.window(n);
                assert!(lo <= hi && hi <= n, "{phase} of {n}: {lo}..{hi}");
            }
        }
    }
}
