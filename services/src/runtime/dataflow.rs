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

use crate::runtime::futex::{DoorbellSegment, STAMP_WORDS, TICKED};
use crate::runtime::registry::Registry;
use crate::runtime::wait::{Doorbell, WaitStrategy};
use crate::scenario::Scenario;
use iceoryx2::prelude::*;
use refuel_schema::control::wake_service;
use std::sync::atomic::Ordering;

/// Who a process waits for and whom it wakes, from the scenario (no allocation per step).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FlowPlan {
    /// Stamp words of the topics read.
    reads: Vec<usize>,
    /// Stamp word of the topic written (none for the recorder, a shadow, the scheduler).
    output: Option<usize>,
    /// True if the output is the next state (stamped k + 1 at step k).
    leads: bool,
    /// The roles that read the output (the recorder included): wake name and stamp words read.
    consumers: Vec<(String, Vec<usize>)>,
}

/// Stamp word of topic `i` of the scenario's topic list.
fn topic_word(i: usize) -> usize {
    i + 1
}

impl FlowPlan {
    /// A plan that waits for nothing and wakes nobody (a process that only reports an error).
    #[must_use]
    pub fn none() -> Self {
        Self::default()
    }

    fn words(scenario: &Scenario, topics: &[String]) -> Result<Vec<usize>, String> {
        if scenario.topics.len() >= STAMP_WORDS {
            return Err(format!(
                "{} topics; the dataflow words hold at most {}",
                scenario.topics.len(),
                STAMP_WORDS - 1
            ));
        }
        topics
            .iter()
            .map(|t| {
                scenario
                    .topics
                    .iter()
                    .position(|b| &b.name == t)
                    .map(topic_word)
                    .ok_or_else(|| format!("topic `{t}` has no writer in the scenario"))
            })
            .collect()
    }

    fn all_topics(scenario: &Scenario) -> Vec<String> {
        scenario.topics.iter().map(|t| t.name.clone()).collect()
    }

    /// Every consumer of `topic` (roles that read it, then the recorder).
    fn consumers_of(scenario: &Scenario, topic: &str) -> Result<Vec<(String, Vec<usize>)>, String> {
        let mut out = Vec::new();
        for (role, r) in &scenario.roles {
            if r.reads.iter().any(|t| t == topic) {
                out.push((wake_service(role), Self::words(scenario, &r.reads)?));
            }
        }
        out.push((
            wake_service("recorder"),
            Self::words(scenario, &Self::all_topics(scenario))?,
        ));
        Ok(out)
    }

    /// The plan of `role` (`recorder` included).
    pub fn for_role(scenario: &Scenario, registry: &Registry, role: &str) -> Result<Self, String> {
        if role == "recorder" {
            return Ok(Self {
                reads: Self::words(scenario, &Self::all_topics(scenario))?,
                ..Self::default()
            });
        }
        let r = scenario
            .roles
            .get(role)
            .ok_or_else(|| format!("scenario has no role `{role}`"))?;
        let leads = registry.get(&r.service).is_some_and(|e| e.leads);
        Ok(Self {
            reads: Self::words(scenario, &r.reads)?,
            output: Some(Self::words(scenario, std::slice::from_ref(&r.writes))?[0]),
            leads,
            consumers: Self::consumers_of(scenario, &r.writes)?,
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
            reads: plan.reads,
            ..Self::default()
        })
    }

    /// The scheduler's plan: every role and the recorder are its consumers (through the tick).
    pub fn for_scheduler(scenario: &Scenario) -> Result<Self, String> {
        let mut consumers = Vec::new();
        for (role, r) in &scenario.roles {
            consumers.push((wake_service(role), Self::words(scenario, &r.reads)?));
        }
        consumers.push((
            wake_service("recorder"),
            Self::words(scenario, &Self::all_topics(scenario))?,
        ));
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
            .map(|(wake, _)| Doorbell::new(node, strategy, wake))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            segment: DoorbellSegment::open(&prefix)?,
            plan,
            bells,
        })
    }

    fn published_through(&self, words: &[usize], k: u64) -> bool {
        words
            .iter()
            .all(|&w| self.segment.stamp(w).load(Ordering::SeqCst) > k)
    }

    /// True once every input of step k (stamped k) is on the bus.
    #[must_use]
    pub fn inputs_ready(&self, k: u64) -> bool {
        self.published_through(&self.plan.reads, k)
    }

    fn wake_ready(&self, k: u64) -> Result<(), String> {
        if self.segment.stamp(TICKED).load(Ordering::SeqCst) <= k {
            return Ok(());
        }
        for ((_, reads), bell) in self.plan.consumers.iter().zip(&self.bells) {
            if self.published_through(reads, k) {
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

    /// Scheduler: the ticks of step k are out; wakes every role whose inputs are there.
    pub fn ticked(&self, k: u64) -> Result<(), String> {
        self.segment
            .stamp(TICKED)
            .fetch_max(k + 1, Ordering::SeqCst);
        self.wake_ready(k)
    }
}
