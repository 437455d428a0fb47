//! Dataflow order within a step: the scheduler ticks every role of step k at once, and each
//! role runs as soon as its inputs stamped k are on the bus; whoever completes a role's
//! inputs (the scheduler's tick or the last producer's publish) wakes it.
//!
//! The stages of the scenario stay what they were, a validated order (a role reads same-step
//! topics of earlier stages only, plant states of the previous step): the inputs a role takes
//! are the same samples, stamp-checked on receipt, so the record is the same bit for bit. What
//! goes is the scheduler's round trip between stages: one barrier per step instead of one per
//! stage (the paper's scenario: 8 wake-ups per step instead of 12 on one core).
//!
//! Readiness lives in stamp words of the run's doorbell segment
//! ([`crate::runtime::futex::DoorbellSegment::stamp`]): [`TICKED`] holds k + 1 once step k's
//! ticks are out; each topic's word holds its last sent stamp + 1. A publisher stores its
//! word, then reads the others' (sequentially consistent), so of two producers finishing at
//! once at least one sees the consumer ready. A wake-up is only a hint: a woken role re-checks
//! its inputs, and a missed one costs one timed wait (20 ms), never a sample.

use crate::runtime::futex::{DoorbellSegment, LANES, STAMP_WORDS, TICKED};
use crate::runtime::registry::Registry;
use crate::runtime::wait::{Doorbell, WaitStrategy};
use crate::scenario::Scenario;
use iceoryx2::prelude::*;
use refuel_schema::control::wake_service;
use std::sync::atomic::Ordering;

/// One input a step waits for: step k needs the topic's stamp word above k + `lead` (lead 1:
/// the recorder waits for a plant's next state, so it records step k only once every role
/// has done step k, and a fault at step k leaves the same record however the race goes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Need {
    word: usize,
    lead: u64,
}

/// A process woken by this one's output.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Consumer {
    wake: String,
    needs: Vec<Need>,
    /// The lead with which it needs this output (the scheduler's tick: 0).
    lead: u64,
}

/// Who a process waits for and whom it wakes, from the scenario (no allocation per step).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FlowPlan {
    /// What a step waits for.
    needs: Vec<Need>,
    /// Stamp word of the topic written (none for the recorder, a shadow, the scheduler).
    output: Option<usize>,
    /// True if the output is the next state (stamped k + 1 at step k).
    leads: bool,
    /// The roles that read the output, the recorder included.
    consumers: Vec<Consumer>,
    /// Lane of the role (its slot in the scheduler's order: stages, then the recorder).
    lane: Option<usize>,
    /// True for a shadow (it answers in the lane's shadow words).
    shadow: bool,
}

impl FlowPlan {
    /// A plan that waits for nothing and wakes nobody (a process that only reports an error).
    #[must_use]
    pub fn none() -> Self {
        Self::default()
    }

    /// Stamp word of `topic` (the scenario's topic list, after [`TICKED`]).
    fn word(scenario: &Scenario, topic: &str) -> Result<usize, String> {
        if scenario.topics.len() >= STAMP_WORDS {
            return Err(format!(
                "{} topics; the dataflow words hold at most {}",
                scenario.topics.len(),
                STAMP_WORDS - 1
            ));
        }
        scenario
            .topics
            .iter()
            .position(|b| b.name == topic)
            .map(|i| i + 1)
            .ok_or_else(|| format!("topic `{topic}` has no writer in the scenario"))
    }

    /// True if `topic` is a next-step state (its writer's service leads).
    fn topic_leads(scenario: &Scenario, registry: &Registry, topic: &str) -> bool {
        scenario
            .topics
            .iter()
            .find(|b| b.name == topic)
            .and_then(|b| scenario.roles.get(&b.writer))
            .and_then(|r| registry.get(&r.service))
            .is_some_and(|e| e.leads)
    }

    fn role_needs(scenario: &Scenario, role: &str) -> Result<Vec<Need>, String> {
        let r = scenario
            .roles
            .get(role)
            .ok_or_else(|| format!("scenario has no role `{role}`"))?;
        r.reads
            .iter()
            .map(|t| {
                Ok(Need {
                    word: Self::word(scenario, t)?,
                    lead: 0,
                })
            })
            .collect()
    }

    fn recorder_needs(scenario: &Scenario, registry: &Registry) -> Result<Vec<Need>, String> {
        scenario
            .topics
            .iter()
            .map(|t| {
                Ok(Need {
                    word: Self::word(scenario, &t.name)?,
                    lead: u64::from(Self::topic_leads(scenario, registry, &t.name)),
                })
            })
            .collect()
    }

    /// The lane of `role`: its position in the stages, the recorder after every role.
    fn lane_of(scenario: &Scenario, role: &str) -> Result<usize, String> {
        let roles: Vec<&String> = scenario.stages.iter().flatten().collect();
        if roles.len() >= LANES {
            return Err(format!(
                "{} roles; the step lanes hold at most {} (the recorder takes one)",
                roles.len(),
                LANES - 1
            ));
        }
        if role == "recorder" {
            return Ok(roles.len());
        }
        roles
            .iter()
            .position(|r| *r == role)
            .ok_or_else(|| format!("role `{role}` is in no stage"))
    }

    /// Every consumer of `topic` (roles that read it, then the recorder).
    fn consumers_of(
        scenario: &Scenario,
        registry: &Registry,
        topic: &str,
    ) -> Result<Vec<Consumer>, String> {
        let mut out = Vec::new();
        for (role, r) in &scenario.roles {
            if r.reads.iter().any(|t| t == topic) {
                out.push(Consumer {
                    wake: wake_service(role),
                    needs: Self::role_needs(scenario, role)?,
                    lead: 0,
                });
            }
        }
        out.push(Consumer {
            wake: wake_service("recorder"),
            needs: Self::recorder_needs(scenario, registry)?,
            lead: u64::from(Self::topic_leads(scenario, registry, topic)),
        });
        Ok(out)
    }

    /// The plan of `role` (`recorder` included).
    pub fn for_role(scenario: &Scenario, registry: &Registry, role: &str) -> Result<Self, String> {
        let lane = Some(Self::lane_of(scenario, role)?);
        if role == "recorder" {
            return Ok(Self {
                needs: Self::recorder_needs(scenario, registry)?,
                lane,
                ..Self::default()
            });
        }
        let r = &scenario.roles[role];
        Ok(Self {
            needs: Self::role_needs(scenario, role)?,
            output: Some(Self::word(scenario, &r.writes)?),
            leads: Self::topic_leads(scenario, registry, &r.writes),
            consumers: Self::consumers_of(scenario, registry, &r.writes)?,
            lane,
            shadow: false,
        })
    }

    /// The plan of a shadow of `role`: its inputs, no output anyone waits for.
    pub fn for_shadow(
        scenario: &Scenario,
        registry: &Registry,
        role: &str,
    ) -> Result<Self, String> {
        let plan = Self::for_role(scenario, registry, role)?;
        Ok(Self {
            needs: plan.needs,
            lane: plan.lane,
            shadow: true,
            ..Self::default()
        })
    }

    /// The scheduler's plan: every role is its consumer (through the tick). The recorder is
    /// not: at the tick of step k no role has done step k, so the recorder is never ready
    /// then; its last producer wakes it.
    pub fn for_scheduler(scenario: &Scenario) -> Result<Self, String> {
        let mut consumers = Vec::new();
        for role in scenario.roles.keys() {
            consumers.push(Consumer {
                wake: wake_service(role),
                needs: Self::role_needs(scenario, role)?,
                lead: 0,
            });
        }
        Self::lane_of(scenario, "recorder")?;
        Ok(Self {
            consumers,
            ..Self::default()
        })
    }
}

/// A process's view of the stamp words, with a doorbell per consumer.
pub struct Dataflow<S: Service> {
    segment: DoorbellSegment,
    plan: FlowPlan,
    bells: Vec<Doorbell<S>>,
}

impl<S: Service> Dataflow<S> {
    /// Opens the run's stamp words and a doorbell to each consumer of `plan`.
    pub fn open(node: &Node<S>, strategy: WaitStrategy, plan: FlowPlan) -> Result<Self, String> {
        let prefix = node.config().global.prefix.to_string();
        let bells = plan
            .consumers
            .iter()
            .map(|c| Doorbell::new(node, strategy, &c.wake))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            segment: DoorbellSegment::open(&prefix)?,
            plan,
            bells,
        })
    }

    fn ready(&self, needs: &[Need], k: u64) -> bool {
        needs
            .iter()
            .all(|n| self.segment.stamp(n.word).load(Ordering::SeqCst) > k + n.lead)
    }

    /// True once everything step k waits for is on the bus.
    #[must_use]
    pub fn inputs_ready(&self, k: u64) -> bool {
        self.ready(&self.plan.needs, k)
    }

    /// Wakes each consumer that the sample stamped `stamp` (or the tick of step `stamp`)
    /// made ready for its step `stamp - lead`.
    fn wake_ready(&self, stamp: u64) -> Result<(), String> {
        let ticked = self.segment.stamp(TICKED).load(Ordering::SeqCst);
        for (c, bell) in self.plan.consumers.iter().zip(&self.bells) {
            let Some(k) = stamp.checked_sub(c.lead) else {
                continue;
            };
            if ticked > k && self.ready(&c.needs, k) {
                bell.ring()?;
            }
        }
        Ok(())
    }

    /// Producer: the output of step k (or the initial state, `init`) is sent; wakes the
    /// consumers whose inputs of that stamp it completed.
    pub fn published(&self, k: u64, init: bool) -> Result<(), String> {
        let Some(w) = self.plan.output else {
            return Ok(());
        };
        let stamp = match (init, self.plan.leads) {
            (true, true) => 0,
            (true, false) => return Ok(()),
            (false, true) => k + 1,
            (false, false) => k,
        };
        self.segment.stamp(w).fetch_max(stamp + 1, Ordering::SeqCst);
        self.wake_ready(stamp)
    }

    /// Scheduler: step k is released (every lane's binding is set); wakes every role
    /// whose inputs are there.
    pub fn ticked(&self, k: u64) -> Result<(), String> {
        self.segment
            .stamp(TICKED)
            .fetch_max(k + 1, Ordering::SeqCst);
        self.wake_ready(k)
    }

    /// Participant serving `epoch`: the step to run now, if any: the released step k, when
    /// k >= `next` (not run yet), the lane is bound to this process and the inputs are in.
    #[must_use]
    pub fn runnable(&self, epoch: u32, next: u64) -> Option<u64> {
        let lane = self.segment.lane(self.plan.lane?);
        let k = self
            .segment
            .stamp(TICKED)
            .load(Ordering::SeqCst)
            .checked_sub(1)?;
        let bound = lane.bound.load(Ordering::Acquire);
        let mine = if self.plan.shadow {
            bound >> 32 == u64::from(epoch) + 1
        } else {
            bound as u32 == epoch
        };
        (k >= next && mine && self.inputs_ready(k)).then_some(k)
    }

    /// Participant: step k is done (the scheduler reads it in [`Dataflow::acked`]).
    pub fn ack(&self, k: u64) {
        if let Some(i) = self.plan.lane {
            let lane = self.segment.lane(i);
            let word = if self.plan.shadow {
                &lane.shadow_acked
            } else {
                &lane.acked
            };
            word.store(k + 1, Ordering::Release);
        }
    }

    /// Scheduler: lane `i` is served by `epoch`, and by a shadow of `shadow` if any (set
    /// before the step is released).
    pub fn bind(&self, i: usize, epoch: u32, shadow: Option<u32>) {
        let high = shadow.map_or(0, |e| u64::from(e) + 1);
        self.segment
            .lane(i)
            .bound
            .store(u64::from(epoch) | high << 32, Ordering::Release);
    }

    /// Scheduler: true if lane `i`'s process (or its shadow) has acknowledged step k.
    #[must_use]
    pub fn acked(&self, i: usize, k: u64, shadow: bool) -> bool {
        let lane = self.segment.lane(i);
        let word = if shadow {
            &lane.shadow_acked
        } else {
            &lane.acked
        };
        word.load(Ordering::Acquire) > k
    }
}
