//! The registry: service name -> constructor, and topic type -> recorder tap. A binary builds
//! one with its services and hands it to the command line ([`crate::cli::App`]), which spawns
//! the same binary for every role.

use crate::participant::{BuildContext, BuildError, InputSet, Participant};
use crate::ports::PortError;
use crate::record::sample_io::{SampleReader, SampleWriter, TypedReader, TypedWriter};
use crate::record::{RecordError, RecordTap, Tap};
use crate::stepper::{ParticipantStepper, RoleBindingSpec, Stepper, StepperError};
use crate::topic::generate::TopicInfo;
use crate::topic::Topic;
use iceoryx2::config::Config;
use iceoryx2::prelude::*;
use std::path::Path;

/// Builds a stepper of one participant type over one transport.
pub type BuildFn =
    fn(&BuildContext, &RoleBindingSpec, &Config) -> Result<Box<dyn Stepper>, StepperError>;
/// Creates a record tap of one topic type over transport `S`.
pub type TapFn<S> = fn(&Node<S>, &str, &Path, f64) -> Result<Box<dyn RecordTap>, RecordError>;

/// Subscribes to a topic of one type over transport `S`, untyped (buffer in samples).
pub type ReaderFn<S> = fn(&Node<S>, &str, usize) -> Result<Box<dyn SampleReader>, PortError>;
/// Creates a publisher on a topic of one type over shared memory, untyped.
pub type WriterFn = fn(&Node<ipc::Service>, &str) -> Result<Box<dyn SampleWriter>, PortError>;

/// The role of the scheduler process (no scenario role may take it).
pub const SCHEDULER: &str = "scheduler";
/// The role of the recorder process (no scenario role may take it).
pub const RECORDER: &str = "recorder";

/// A topic type the registry knows.
#[derive(Clone, Copy)]
pub struct TopicEntry {
    /// iceoryx2 type name.
    pub type_name: &'static str,
    /// Its struct name, field table and size.
    pub info: TopicInfo,
    tap_ipc: TapFn<ipc::Service>,
    tap_local: TapFn<local::Service>,
    reader_ipc: ReaderFn<ipc::Service>,
    reader_local: ReaderFn<local::Service>,
    /// Publishes bytes as samples of this type (replay).
    pub writer: WriterFn,
}

/// A service (participant type) the registry knows.
#[derive(Clone)]
pub struct ServiceEntry {
    /// Service name, as scenarios spell it in `[roles.<role>] service = "..."`.
    pub name: &'static str,
    /// Output topic type.
    pub output: TopicEntry,
    /// Input topic type names, in order.
    pub inputs: Vec<&'static str>,
    /// Whether the output is the next-step state (stamped k+1).
    pub leads: bool,
    build_ipc: BuildFn,
    build_local: BuildFn,
    check: fn(&BuildContext) -> Result<(), BuildError>,
}

impl ServiceEntry {
    /// Builds the participant once without ports, to refuse bad parameters before a run starts.
    pub fn check(&self, ctx: &BuildContext) -> Result<(), BuildError> {
        (self.check)(ctx)
    }
}

/// The transports a stepper can be built on.
pub trait Transport: Service {
    /// The constructor of `entry` on this transport.
    fn build_fn(entry: &ServiceEntry) -> BuildFn;
    /// The tap constructor of `entry` on this transport.
    fn tap_fn(entry: &TopicEntry) -> TapFn<Self>;
    /// The untyped subscriber constructor of `entry` on this transport.
    fn reader_fn(entry: &TopicEntry) -> ReaderFn<Self>;
}

impl Transport for ipc::Service {
    fn build_fn(entry: &ServiceEntry) -> BuildFn {
        entry.build_ipc
    }
    fn tap_fn(entry: &TopicEntry) -> TapFn<Self> {
        entry.tap_ipc
    }
    fn reader_fn(entry: &TopicEntry) -> ReaderFn<Self> {
        entry.reader_ipc
    }
}

impl Transport for local::Service {
    fn build_fn(entry: &ServiceEntry) -> BuildFn {
        entry.build_local
    }
    fn tap_fn(entry: &TopicEntry) -> TapFn<Self> {
        entry.tap_local
    }
    fn reader_fn(entry: &TopicEntry) -> ReaderFn<Self> {
        entry.reader_local
    }
}

fn build<P: Participant, S: Service + 'static>(
    ctx: &BuildContext,
    spec: &RoleBindingSpec,
    config: &Config,
) -> Result<Box<dyn Stepper>, StepperError> {
    Ok(Box::new(ParticipantStepper::<P, S>::new(
        ctx, spec, config,
    )?))
}

fn check<P: Participant>(ctx: &BuildContext) -> Result<(), BuildError> {
    P::build(ctx).map(|_| ())
}

fn tap<S: Service + 'static, T: Topic>(
    node: &Node<S>,
    topic: &str,
    dir: &Path,
    dt_s: f64,
) -> Result<Box<dyn RecordTap>, RecordError> {
    Ok(Box::new(Tap::<S, T>::create(node, topic, dir, dt_s)?))
}

fn reader<S: Service + 'static, T: Topic>(
    node: &Node<S>,
    topic: &str,
    buffer: usize,
) -> Result<Box<dyn SampleReader>, PortError> {
    Ok(Box::new(TypedReader::<S, T>::create(node, topic, buffer)?))
}

fn writer<T: Topic>(
    node: &Node<ipc::Service>,
    topic: &str,
) -> Result<Box<dyn SampleWriter>, PortError> {
    Ok(Box::new(TypedWriter::<ipc::Service, T>::create(
        node, topic,
    )?))
}

impl TopicEntry {
    /// The entry of topic type `T`.
    #[must_use]
    pub fn of<T: Topic>() -> Self {
        Self {
            type_name: T::TYPE_NAME,
            info: TopicInfo::of::<T>(),
            tap_ipc: tap::<ipc::Service, T>,
            tap_local: tap::<local::Service, T>,
            reader_ipc: reader::<ipc::Service, T>,
            reader_local: reader::<local::Service, T>,
            writer: writer::<T>,
        }
    }

    /// Subscribes to `topic` over shared memory, untyped, holding up to `buffer` samples
    /// (the live tools: a reader that falls behind loses samples, the writer never waits).
    pub fn reader_ipc(
        &self,
        node: &Node<ipc::Service>,
        topic: &str,
        buffer: usize,
    ) -> Result<Box<dyn SampleReader>, PortError> {
        (self.reader_ipc)(node, topic, buffer)
    }
}

/// Service name -> constructor.
#[derive(Clone, Default)]
pub struct Registry {
    services: Vec<ServiceEntry>,
}

/// Names the recorder and scheduler take; no service or role may use them.
pub const RESERVED_ROLES: [&str; 2] = [RECORDER, SCHEDULER];

impl Registry {
    /// An empty registry.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers participant type `P` under `name` (one line per service).
    ///
    /// # Panics
    /// If `name` is taken or reserved (a programming error in the binary's registry).
    pub fn register<P: Participant>(&mut self, name: &'static str) -> &mut Self {
        assert!(
            self.get(name).is_none(),
            "service `{name}` registered twice"
        );
        assert!(
            !RESERVED_ROLES.contains(&name),
            "service name `{name}` is reserved"
        );
        self.services.push(ServiceEntry {
            name,
            output: TopicEntry::of::<P::Output>(),
            inputs: P::Input::type_names(),
            leads: P::LEADS,
            build_ipc: build::<P, ipc::Service>,
            build_local: build::<P, local::Service>,
            check: check::<P>,
        });
        self
    }

    /// The entry of a service.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<&ServiceEntry> {
        self.services.iter().find(|s| s.name == name)
    }

    /// The topic type named `type_name` (the output of some registered service).
    #[must_use]
    pub fn topic_type(&self, type_name: &str) -> Option<&TopicEntry> {
        self.services
            .iter()
            .map(|s| &s.output)
            .find(|t| t.type_name == type_name)
    }

    /// Every registered service name, sorted.
    #[must_use]
    pub fn names(&self) -> Vec<&'static str> {
        let mut names: Vec<_> = self.services.iter().map(|s| s.name).collect();
        names.sort_unstable();
        names
    }
}
