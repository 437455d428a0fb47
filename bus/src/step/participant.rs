//! The participant trait: what a service implements. One struct, one `step`.

use crate::base::fault::FaultKind;
use crate::base::topic::Topic;
use crate::platform::shm::ShmError;
use crate::transport::mailbox::Mailbox;
use crate::transport::ports::{from_box, receive_one, PortError};
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use serde::de::DeserializeOwned;
use std::path::PathBuf;

/// What a participant's constructor gets from the scenario.
#[derive(Debug, Clone)]
pub struct BuildContext {
    /// Role this participant is bound to (e.g. `receiver-control`).
    pub role: String,
    /// Step length in seconds.
    pub dt_s: f64,
    /// Scenario file (for error messages and for files named relative to it).
    pub scenario_path: PathBuf,
    /// The role's `params` table (empty if absent).
    pub params: toml::Table,
}

/// A participant could not be built from its scenario entry.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BuildError {
    /// The role's `params` table does not fit the participant's (an unknown or missing
    /// field, a wrong type: serde's message), or is refused as a whole.
    #[error("{}: [roles.{role}.params]: {message}", file.display())]
    Params {
        /// The scenario file.
        file: PathBuf,
        /// The role.
        role: String,
        /// Why.
        message: String,
    },
    /// Parameter `key` is refused (out of range: the message names the limits).
    #[error("{}{}: [roles.{role}.params]: `{key}` {message}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Param {
        /// The scenario file.
        file: PathBuf,
        /// The line of the key in the file, where known.
        line: Option<usize>,
        /// The role.
        role: String,
        /// The parameter.
        key: String,
        /// Why, e.g. "= -1 is out of range: allowed > 0".
        message: String,
    },
    /// A participant in another language does not match the service (its types or sizes).
    #[error("{0}")]
    Mismatch(String),
    /// The role's scenario entry is refused at a key other than a parameter (an FMU role's
    /// `fmu`, `map`, `reads`, `writes`).
    #[error("{message}")]
    At {
        /// 1-based line in the scenario file.
        line: usize,
        /// Dotted key, `roles.<role>.<key>`.
        key: String,
        /// Why.
        message: String,
    },
    /// The service cannot be built so (e.g. it has no Rust implementation), in its words.
    #[error("{0}")]
    Refused(String),
}

impl BuildContext {
    /// Deserialises the role's `params` table into `T` (use `#[serde(deny_unknown_fields)]`);
    /// the error names the file, the table and the key.
    pub fn params<T: DeserializeOwned>(&self) -> Result<T, BuildError> {
        T::deserialize(toml::Value::Table(self.params.clone()))
            .map_err(|e| self.params_error(e.to_string().trim()))
    }

    /// [`BuildError::Params`] of this role.
    pub fn params_error(&self, message: impl std::fmt::Display) -> BuildError {
        BuildError::Params {
            file: self.scenario_path.clone(),
            role: self.role.clone(),
            message: message.to_string(),
        }
    }

    /// [`BuildError::Param`] of this role's parameter `key` (`line`: where it is, if known).
    pub fn param_error(
        &self,
        key: &str,
        line: Option<usize>,
        message: impl std::fmt::Display,
    ) -> BuildError {
        BuildError::Param {
            file: self.scenario_path.clone(),
            line,
            role: self.role.clone(),
            key: key.to_string(),
            message: message.to_string(),
        }
    }
}

/// A step failed inside the participant.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StepError {
    /// An input is outside what the model takes: `<topic> <field> <message>`.
    #[error("{topic} {field} {message}")]
    Input {
        /// The input's topic.
        topic: String,
        /// The field.
        field: String,
        /// Why, e.g. "= 3 is outside 0 ..= 2".
        message: String,
    },
    /// A participant in another language reported a fault (the C ABI's `ls_fail`).
    #[error("its {call} callback returned {code}: {message}")]
    Foreign {
        /// The callback (`step`, `init`, `restore`).
        call: String,
        /// Its return code.
        code: i32,
        /// Its message.
        message: String,
    },
    /// The model failed (a solver, an injected fault), in its words.
    #[error("{0}")]
    Model(String),
}

/// A lockstep participant: one library object behind one `step`.
///
/// Stamp rule: every input read at step k is stamped k. A participant whose output is the
/// next state ([`Participant::LEADS`], a plant: reads u_k, publishes x_{k+1}) publishes it
/// stamped k+1, and its initial state stamped 0 in the init phase; any other participant
/// publishes its output at step k stamped k. The runtime sets the stamp before `step`.
/// The output is the participant's complete state (contract 3): [`Participant::restore`]
/// rebuilds a fresh instance from the last published sample, for handover.
pub trait Participant: Sized + 'static {
    /// The samples read each step (a tuple of topics, `()` for none).
    type Input: InputSet;
    /// The sample published each step.
    type Output: Topic;
    /// True if the output is the next-step state (stamped k+1), published first at init.
    const LEADS: bool = false;

    /// Builds the participant from its scenario entry.
    fn build(ctx: &BuildContext) -> Result<Self, BuildError>;

    /// Writes the initial output stamped 0 (called once, only when [`Participant::LEADS`];
    /// by default the output stays all zeros).
    fn init(&mut self, out: &mut Self::Output) -> Result<(), StepError> {
        let _ = out;
        Ok(())
    }

    /// Step k: reads `input` (stamped k), writes `out` (stamp already set).
    fn step(
        &mut self,
        k: u64,
        input: &Self::Input,
        out: &mut Self::Output,
    ) -> Result<(), StepError>;

    /// Takes over the state of the last published output (bit-exact handover).
    fn restore(&mut self, last: &Self::Output) -> Result<(), StepError>;
}

/// The most topics a participant reads (the longest [`InputSet`] tuple; the C ABI's array).
pub const MAX_INPUTS: usize = 6;

/// A tuple of topics a participant reads; implemented for `()` and tuples up to six.
pub trait InputSet: Copy + Default + 'static {
    /// Number of topics.
    const ARITY: usize;
    /// Subscribers for each element, over transport `S`.
    type Subs<S: Service>;
    /// Type names, in order.
    fn type_names() -> Vec<&'static str>;
    /// Sizes in bytes, in order.
    fn sizes() -> Vec<usize>;
    /// The tables of the element types, in order.
    fn infos() -> Vec<crate::base::topic::generate::TopicInfo>;
    /// Pointers to the elements (the first [`InputSet::ARITY`] of the array; the rest null),
    /// for a participant behind the C ABI.
    fn pointers(&self) -> [*const u8; 6];
    /// Creates one subscriber per element on the named topics.
    fn subscribe<S: Service>(node: &Node<S>, topics: &[String])
        -> Result<Self::Subs<S>, PortError>;
    /// Takes exactly one sample from each topic into `self`, refusing any stamp but `k`.
    fn receive<S: Service>(
        &mut self,
        subs: &Self::Subs<S>,
        topics: &[String],
        k: u64,
    ) -> Result<(), FaultKind>;
    /// Last-sample mailboxes of each element (see [`crate::transport::mailbox`]).
    type Boxes;
    /// Opens the mailbox of each read topic.
    fn open_boxes(prefix: &str, topics: &[String]) -> Result<Self::Boxes, ShmError>;
    /// Takes over: fills `self` from the mailboxes with the samples stamped `k`.
    fn fill_from_boxes(
        &mut self,
        boxes: &Self::Boxes,
        topics: &[String],
        k: u64,
    ) -> Result<(), FaultKind>;
    /// Takes over: drops every sample stamped `k` or earlier, held or queued on the
    /// subscribers (a candidate's queues hold whatever arrived before it was bound; the step
    /// in flight reads the mailboxes). A later sample (a same-stage plant's next state) is
    /// kept in `held`, its bit set in `mask`.
    fn drain_before<S: Service>(subs: &Self::Subs<S>, k: u64, held: &mut Self, mask: &mut u8);
    /// A candidate on standby: empties the queues, keeping the newest sample of each topic
    /// in `held` (it may be the next state a same-stage plant published before the
    /// candidate's first tick).
    fn keep_latest<S: Service>(subs: &Self::Subs<S>, held: &mut Self, mask: &mut u8);
    /// As [`InputSet::receive`], taking the elements whose bit is set in `mask` from `held`
    /// (and clearing the bit) instead of the subscriber.
    fn receive_held<S: Service>(
        &mut self,
        subs: &Self::Subs<S>,
        topics: &[String],
        k: u64,
        held: &Self,
        mask: &mut u8,
    ) -> Result<(), FaultKind>;
}

impl InputSet for () {
    const ARITY: usize = 0;
    type Subs<S: Service> = ();
    fn type_names() -> Vec<&'static str> {
        Vec::new()
    }
    fn sizes() -> Vec<usize> {
        Vec::new()
    }
    fn infos() -> Vec<crate::base::topic::generate::TopicInfo> {
        Vec::new()
    }
    fn pointers(&self) -> [*const u8; 6] {
        [core::ptr::null(); 6]
    }
    fn subscribe<S: Service>(_: &Node<S>, _: &[String]) -> Result<(), PortError> {
        Ok(())
    }
    fn receive<S: Service>(&mut self, _: &(), _: &[String], _: u64) -> Result<(), FaultKind> {
        Ok(())
    }
    type Boxes = ();
    fn open_boxes(_: &str, _: &[String]) -> Result<(), ShmError> {
        Ok(())
    }
    fn fill_from_boxes(&mut self, _: &(), _: &[String], _: u64) -> Result<(), FaultKind> {
        Ok(())
    }
    fn drain_before<S: Service>(_: &(), _: u64, _: &mut (), _: &mut u8) {}
    fn keep_latest<S: Service>(_: &(), _: &mut (), _: &mut u8) {}
    fn receive_held<S: Service>(
        &mut self,
        _: &(),
        _: &[String],
        _: u64,
        _: &(),
        _: &mut u8,
    ) -> Result<(), FaultKind> {
        Ok(())
    }
}

macro_rules! impl_input_set {
    ($n:expr; $($t:ident $i:tt),+) => {
        impl<$($t: Topic),+> InputSet for ($($t,)+) {
            const ARITY: usize = $n;
            type Subs<S: Service> = ($(Subscriber<S, $t, ()>,)+);
            fn type_names() -> Vec<&'static str> {
                vec![$($t::TYPE_NAME),+]
            }
            fn sizes() -> Vec<usize> {
                vec![$(core::mem::size_of::<$t>()),+]
            }
            fn infos() -> Vec<crate::base::topic::generate::TopicInfo> {
                vec![$(crate::base::topic::generate::TopicInfo::of::<$t>()),+]
            }
            fn pointers(&self) -> [*const u8; 6] {
                let mut p = [core::ptr::null(); 6];
                $( p[$i] = core::ptr::from_ref(&self.$i).cast::<u8>(); )+
                p
            }
            fn subscribe<S: Service>(node: &Node<S>, topics: &[String]) -> Result<Self::Subs<S>, PortError> {
                if topics.len() != $n {
                    return Err(PortError::Arity { expected: $n, got: topics.len() });
                }
                Ok(($(crate::transport::ports::subscriber::<S, $t>(node, &topics[$i], false)?,)+))
            }
            fn receive<S: Service>(&mut self, subs: &Self::Subs<S>, topics: &[String], k: u64) -> Result<(), FaultKind> {
                $( self.$i = receive_one(&subs.$i, &topics[$i], k)?; )+
                Ok(())
            }
            type Boxes = ($(Mailbox<$t>,)+);
            fn open_boxes(prefix: &str, topics: &[String]) -> Result<Self::Boxes, ShmError> {
                Ok(($(Mailbox::<$t>::open(prefix, &topics[$i])?,)+))
            }
            fn fill_from_boxes(&mut self, boxes: &Self::Boxes, topics: &[String], k: u64) -> Result<(), FaultKind> {
                $( self.$i = from_box(&boxes.$i, &topics[$i], k)?; )+
                Ok(())
            }
            fn drain_before<S: Service>(subs: &Self::Subs<S>, k: u64, held: &mut Self, mask: &mut u8) {
                $(
                    if *mask & (1 << $i) != 0 && held.$i.stamp() <= k {
                        *mask &= !(1 << $i);
                    }
                    while *mask & (1 << $i) == 0 {
                        match subs.$i.receive() {
                            Ok(Some(sample)) if sample.payload().stamp() > k => {
                                held.$i = *sample.payload();
                                *mask |= 1 << $i;
                            }
                            Ok(Some(_)) => {}
                            _ => break,
                        }
                    }
                )+
            }
            fn keep_latest<S: Service>(subs: &Self::Subs<S>, held: &mut Self, mask: &mut u8) {
                $(
                    while let Ok(Some(sample)) = subs.$i.receive() {
                        held.$i = *sample.payload();
                        *mask |= 1 << $i;
                    }
                )+
            }
            fn receive_held<S: Service>(
                &mut self,
                subs: &Self::Subs<S>,
                topics: &[String],
                k: u64,
                held: &Self,
                mask: &mut u8,
            ) -> Result<(), FaultKind> {
                $(
                    if *mask & (1 << $i) != 0 {
                        *mask &= !(1 << $i);
                        if held.$i.stamp() != k {
                            return Err(FaultKind::WrongStamp {
                                topic: topics[$i].clone(),
                                expected: k,
                                got: held.$i.stamp(),
                            });
                        }
                        self.$i = held.$i;
                    } else {
                        self.$i = receive_one(&subs.$i, &topics[$i], k)?;
                    }
                )+
                Ok(())
            }
        }
    };
}

impl_input_set!(1; A 0);
impl_input_set!(2; A 0, B 1);
impl_input_set!(3; A 0, B 1, C 2);
impl_input_set!(4; A 0, B 1, C 2, D 3);
impl_input_set!(5; A 0, B 1, C 2, D 3, E 4);
impl_input_set!(6; A 0, B 1, C 2, D 3, E 4, F 5);
