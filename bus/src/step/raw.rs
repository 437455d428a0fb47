//! Participants on samples known by their tables only (topics declared in a scenario, FMU
//! variables): a [`RawParticipant`] steps on bytes, and a [`RawStepper`] gives it the ports,
//! stamps, mailboxes, takeover and checks a [`ParticipantStepper`](crate::step::stepper::ParticipantStepper)
//! gives a typed one, in the same order: the protocol is the same, only the samples are
//! bytes laid out as their [`TopicInfo`] says. Shared memory only (a process of its own).

use crate::base::fault::FaultKind;
use crate::base::topic::first_bad_value;
use crate::base::topic::generate::TopicInfo;
use crate::step::participant::StepError;
use crate::step::stepper::{RolePorts, Stepper, StepperError};
use crate::transport::input_log::InputLog;
use crate::transport::mailbox::RawMailbox;
use crate::transport::ports::{
    self, raw_publisher, raw_subscriber, receive_raw, send_raw, take_raw, RawPublisher,
    RawSubscriber,
};
use iceoryx2::config::Config;
use iceoryx2::prelude::*;

/// A participant stepping on samples as bytes (each laid out as its topic's table).
pub trait RawParticipant {
    /// Writes the initial output (plants: stamped 0); `out` is zeroed but for the stamp.
    fn init(&mut self, out: &mut [u8]) -> Result<(), StepError>;
    /// Step k: `inputs[i]` is read topic i's sample stamped k; writes the output into `out`
    /// (zeroed but for its stamp, which must stay).
    fn step(&mut self, k: u64, inputs: &[Vec<u8>], out: &mut [u8]) -> Result<(), StepError>;
    /// Takes over the state the last published output `last` carries.
    fn restore(&mut self, last: &[u8]) -> Result<(), StepError>;
}

fn stamp_of(sample: &[u8]) -> u64 {
    u64::from_ne_bytes(sample[..8].try_into().expect("a stamp"))
}

/// What a raw participant reads and writes: the tables of its inputs (in order) and of its
/// output, and whether it leads (publishes next-step states, stamped k + 1).
#[derive(Debug, Clone, Copy)]
pub struct RawTypes<'a> {
    /// Publishes next-step states.
    pub leads: bool,
    /// The read topics' tables, in the order of `RolePorts::reads`.
    pub inputs: &'a [TopicInfo],
    /// The written topic's table.
    pub output: &'a TopicInfo,
    /// Keep every step's inputs in the role's input log (`transport::input_log`): the role
    /// is one whose state a takeover may have to re-simulate (an FMU role's).
    pub log_inputs: bool,
}

/// A [`RawParticipant`] with its ports on shared memory.
pub struct RawStepper<P: RawParticipant> {
    participant: P,
    leads: bool,
    spec: RolePorts,
    output: TopicInfo,
    subs: Vec<RawSubscriber<ipc::Service>>,
    publisher: RawPublisher<ipc::Service>,
    own_box: RawMailbox,
    restore_box: Option<RawMailbox>,
    in_boxes: Vec<RawMailbox>,
    inputs: Vec<Vec<u8>>,
    /// A sample taken off a queue ahead of its step (see `InputSet::drain_before`).
    held: Vec<Option<Vec<u8>>>,
    out: Vec<u8>,
    boxed_steps: u8,
    crash_after_send: Option<u64>,
    types: Vec<&'static str>,
    log: Option<InputLog>,
    _node: Node<ipc::Service>,
}

impl<P: RawParticipant> RawStepper<P> {
    /// The ports of `participant` for `role`: it reads `spec.reads` (samples of
    /// `types.inputs`, in order) and writes `spec.writes` (of `types.output`).
    pub fn new(
        participant: P,
        role: &str,
        spec: &RolePorts,
        types: RawTypes<'_>,
        config: &Config,
    ) -> Result<Self, StepperError> {
        let RawTypes {
            leads,
            inputs,
            output,
            log_inputs,
        } = types;
        if inputs.len() != spec.reads.len() {
            return Err(ports::PortError::Arity {
                expected: inputs.len(),
                got: spec.reads.len(),
            }
            .into());
        }
        let node = ports::create_node::<ipc::Service>(role, config)?;
        let prefix = String::from_utf8_lossy(config.global.prefix.as_bytes()).into_owned();
        let publisher = raw_publisher(&node, &spec.writes, output)?;
        let mut subs = Vec::new();
        let mut in_boxes = Vec::new();
        for (topic, info) in spec.reads.iter().zip(inputs) {
            subs.push(raw_subscriber(
                &node,
                topic,
                info,
                crate::transport::protocol::SUBSCRIBER_BUFFER,
            )?);
            in_boxes.push(RawMailbox::open(&prefix, topic, info.size)?);
        }
        let restore_box = spec
            .restore_from
            .as_ref()
            .map(|t| RawMailbox::open(&prefix, t, output.size))
            .transpose()?;
        Ok(Self {
            participant,
            leads,
            spec: spec.clone(),
            output: *output,
            subs,
            publisher,
            own_box: RawMailbox::open(&prefix, &spec.writes, output.size)?,
            restore_box,
            in_boxes,
            inputs: inputs.iter().map(|i| vec![0; i.size]).collect(),
            held: vec![None; inputs.len()],
            out: vec![0; output.size],
            boxed_steps: 0,
            crash_after_send: crate::base::step_fault::crash_after_send(role),
            types: inputs.iter().map(|i| i.type_name).collect(),
            log: (log_inputs && !prefix.is_empty())
                .then(|| {
                    let sizes: Vec<usize> = inputs.iter().map(|i| i.size).collect();
                    InputLog::open(&prefix, &spec.writes, &sizes)
                })
                .transpose()?,
            _node: node,
        })
    }

    fn publish(&mut self, stamp: u64, step: Option<u64>) -> Result<(), FaultKind> {
        if let (Some(log), Some(k)) = (&mut self.log, step) {
            log.write(k, &self.inputs).map_err(|e| {
                FaultKind::Transport(format!("writing the input log {}: {e}", log.name()))
            })?;
        }
        let topic = &self.spec.writes;
        self.out.fill(0);
        self.out[..8].copy_from_slice(&stamp.to_ne_bytes());
        let result = match step {
            None => self.participant.init(&mut self.out),
            Some(k) => self.participant.step(k, &self.inputs, &mut self.out),
        };
        result.map_err(|e| FaultKind::Step(e.to_string()))?;
        if stamp_of(&self.out) != stamp {
            return Err(FaultKind::StampOverwritten {
                topic: topic.clone(),
                expected: stamp,
                got: stamp_of(&self.out),
            });
        }
        if let Some(bad) = first_bad_value(self.output.fields, &self.out) {
            return Err(FaultKind::NonFinite {
                topic: topic.clone(),
                field: bad.field,
                value: bad.value,
            });
        }
        self.own_box.write(&self.out);
        send_raw(&self.publisher, topic, &self.out)?;
        if self.crash_after_send == Some(stamp) {
            // Fault injection (`base::step_fault`): the instant a takeover must survive.
            std::process::abort();
        }
        self.own_box.mark_sent(stamp);
        Ok(())
    }

    /// Drops every queued or held sample stamped `k` or earlier; keeps a later one held.
    fn drain_before(&mut self, k: u64) {
        for (i, sub) in self.subs.iter().enumerate() {
            if self.held[i].as_deref().is_some_and(|h| stamp_of(h) <= k) {
                self.held[i] = None;
            }
            let topic = &self.spec.reads[i];
            while self.held[i].is_none() {
                match take_raw(sub, topic, &mut self.inputs[i]) {
                    Ok(Some(s)) if s > k => self.held[i] = Some(self.inputs[i].clone()),
                    Ok(Some(_)) => {}
                    _ => break,
                }
            }
        }
    }

    fn receive(&mut self, k: u64) -> Result<(), FaultKind> {
        for (i, sub) in self.subs.iter().enumerate() {
            let topic = &self.spec.reads[i];
            match self.held[i].take() {
                Some(h) if stamp_of(&h) != k => {
                    return Err(FaultKind::WrongStamp {
                        topic: topic.clone(),
                        expected: k,
                        got: stamp_of(&h),
                    })
                }
                Some(h) => self.inputs[i].copy_from_slice(&h),
                None => receive_raw(sub, topic, k, &mut self.inputs[i])?,
            }
        }
        Ok(())
    }

    fn fill_from_boxes(&mut self, k: u64) -> Result<(), FaultKind> {
        for (i, b) in self.in_boxes.iter().enumerate() {
            b.read(k, &mut self.inputs[i])
                .ok_or_else(|| FaultKind::MissingSample {
                    topic: format!("{} (mailbox, takeover)", self.spec.reads[i]),
                    expected: k,
                })?;
        }
        Ok(())
    }

    fn restore(&mut self, last: &[u8]) -> Result<(), FaultKind> {
        self.participant
            .restore(last)
            .map_err(|e| FaultKind::Step(e.to_string()))
    }
}

impl<P: RawParticipant> Stepper for RawStepper<P> {
    fn hello(&self) -> String {
        let mut text = format!("w {} {}\n", self.spec.writes, self.output.type_name);
        for (topic, ty) in self.spec.reads.iter().zip(&self.types) {
            text.push_str(&format!("r {topic} {ty}\n"));
        }
        text
    }

    fn init(&mut self) -> Result<(), FaultKind> {
        if self.leads {
            self.publish(0, None)
        } else {
            Ok(())
        }
    }

    fn step(&mut self, k: u64) -> Result<(), FaultKind> {
        if self.boxed_steps > 0 {
            self.boxed_steps -= 1;
            self.drain_before(k);
            self.fill_from_boxes(k)?;
        } else {
            self.receive(k)?;
        }
        let stamp = if self.leads { k + 1 } else { k };
        self.publish(stamp, Some(k))
    }

    fn stop(&mut self, _k_end: u64) -> Result<(), FaultKind> {
        Ok(())
    }

    fn abort(&mut self) {}

    fn standby(&mut self) {
        for (i, sub) in self.subs.iter().enumerate() {
            let topic = &self.spec.reads[i];
            while let Ok(Some(_)) = take_raw(sub, topic, &mut self.inputs[i]) {
                self.held[i] = Some(self.inputs[i].clone());
            }
        }
    }

    fn takeover(&mut self, k: u64) -> Result<(), FaultKind> {
        self.drain_before(k);
        self.boxed_steps = 1;
        let stamp = if self.leads { k + 1 } else { k };
        let mut last = vec![0; self.output.size];
        // Restoring from another topic (a promoted shadow) never finds this step done.
        if self.restore_box.is_none() && self.own_box.read(stamp, &mut last) == Some(true) {
            return self.restore(&last);
        }
        let previous = if self.leads {
            Some(k)
        } else {
            k.checked_sub(1)
        };
        if let Some(prev) = previous {
            let source = self.restore_box.as_ref().unwrap_or(&self.own_box);
            let from = self.spec.restore_from.as_ref().unwrap_or(&self.spec.writes);
            source
                .read(prev, &mut last)
                .ok_or_else(|| FaultKind::MissingSample {
                    topic: format!("{from} (mailbox, takeover)"),
                    expected: prev,
                })?;
            self.restore(&last)?;
        }
        self.fill_from_boxes(k)?;
        self.publish(stamp, Some(k))
    }
}
