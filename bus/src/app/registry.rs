//! The registry: service name -> constructor, and topic type -> recorder tap. A binary builds
//! one with its services and hands it to the command line ([`crate::cli::App`]), which spawns
//! the same binary for every role.

use crate::base::topic::generate::TopicInfo;
use crate::base::topic::Topic;
use crate::record::sample_io::{
    BoxReader, Queued, RawBoxReader, RawReader, RawWriter, SampleReader, SampleWriter, StepReader,
    TypedReader, TypedWriter,
};
use crate::record::RecorderError;
use crate::record::{CsvTap, RecordError, TypedTap};
use crate::step::foreign::{self, Callbacks};
use crate::step::participant::{BuildContext, BuildError, InputSet, Participant};
use crate::step::stepper::{ParticipantStepper, RolePorts, Stepper, StepperError};
use crate::transport::ports::PortError;
use iceoryx2::config::Config;
use iceoryx2::prelude::*;
use std::path::Path;

/// Builds a stepper of one participant type over one transport (its service's entry first).
pub type BuildFn =
    fn(&ServiceEntry, &BuildContext, &RolePorts, &Config) -> Result<Box<dyn Stepper>, StepperError>;
/// Builds a stepper of a foreign participant (callbacks) for one service's types.
pub type ForeignBuildFn = fn(
    &ServiceEntry,
    &BuildContext,
    &RolePorts,
    &Config,
    Callbacks,
) -> Result<Box<dyn Stepper>, StepperError>;
/// Refuses a role's parameters (and an FMU role's binding) before the run starts.
pub type CheckFn = fn(&ServiceEntry, &BuildContext, &RolePorts) -> Result<(), BuildError>;
/// Creates a record tap of one topic type over transport `S` (the type's table first).
pub type TapFn<S> =
    fn(&TopicInfo, &Node<S>, &str, &Path, f64) -> Result<Box<dyn CsvTap>, RecordError>;

/// Subscribes to a topic of one type over transport `S`, untyped (buffer in samples).
pub type ReaderFn<S> =
    fn(&TopicInfo, &Node<S>, &str, usize) -> Result<Box<dyn SampleReader>, PortError>;
/// Creates the recorder's reader of a topic on a node (buffer: a subscriber's, in-process).
pub type StepReaderFn<S> =
    fn(&TopicInfo, &Node<S>, &str, usize) -> Result<Box<dyn StepReader>, RecorderError>;
/// Creates a publisher on a topic of one type over shared memory, untyped.
pub type WriterFn =
    fn(&TopicInfo, &Node<ipc::Service>, &str) -> Result<Box<dyn SampleWriter>, PortError>;

pub use crate::base::names::{RECORDER, SCHEDULER};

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
    step_reader_ipc: StepReaderFn<ipc::Service>,
    step_reader_local: StepReaderFn<local::Service>,
    writer: WriterFn,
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
    /// Input topic tables, in order.
    pub input_infos: Vec<TopicInfo>,
    /// Whether the output is the next-step state (stamped k+1).
    pub leads: bool,
    /// False for an interface registered without a Rust implementation (its roles run
    /// foreign participants, `exec`).
    pub native: bool,
    build_ipc: BuildFn,
    build_local: BuildFn,
    build_foreign: ForeignBuildFn,
    check: CheckFn,
    /// An FMU role's binding (its service is the FMU).
    pub fmu: Option<std::sync::Arc<crate::fmu::FmuSpec>>,
}

impl ServiceEntry {
    /// Builds the participant once without ports, to refuse bad parameters before a run starts.
    pub fn check(&self, ctx: &BuildContext, spec: &RolePorts) -> Result<(), BuildError> {
        (self.check)(self, ctx, spec)
    }

    /// Builds the stepper of a foreign participant of this service (its samples are the
    /// service's; `callbacks` declare theirs, which must be the same).
    pub fn build_foreign(
        &self,
        ctx: &BuildContext,
        spec: &RolePorts,
        config: &Config,
        callbacks: Callbacks,
    ) -> Result<Box<dyn Stepper>, StepperError> {
        (self.build_foreign)(self, ctx, spec, config, callbacks)
    }

    /// What a raw participant of this service reads and writes.
    #[must_use]
    pub fn raw_types(&self) -> crate::step::raw::RawTypes<'_> {
        crate::step::raw::RawTypes {
            leads: self.leads,
            inputs: &self.input_infos,
            output: &self.output.info,
            // Whoever serves an FMU role keeps its inputs, for an FMU that re-simulates.
            log_inputs: self.fmu.is_some(),
        }
    }

    /// Builds the stepper of this service's own implementation on transport `S`.
    pub fn build<S: Transport>(
        &self,
        ctx: &BuildContext,
        spec: &RolePorts,
        config: &Config,
    ) -> Result<Box<dyn Stepper>, StepperError> {
        (S::build_fn(self))(self, ctx, spec, config)
    }

    /// The service of a role on topics declared in data, without a compiled type: it reads
    /// `inputs` and writes `output` (a plant if `leads`); served by an `exec` participant,
    /// or by `build` (`None`: only `exec`), in the role's own process.
    #[must_use]
    pub fn declared(
        name: &'static str,
        output: TopicInfo,
        inputs: Vec<TopicInfo>,
        leads: bool,
        build: Option<BuildFn>,
    ) -> Self {
        Self {
            name,
            output: TopicEntry::declared(output),
            inputs: inputs.iter().map(|i| i.type_name).collect(),
            input_infos: inputs,
            leads,
            native: build.is_some(),
            build_ipc: build.unwrap_or(refuse_declared),
            build_local: refuse_declared,
            build_foreign: build_declared_foreign,
            check: no_check,
            fmu: None,
        }
    }

    /// The service of an FMU role: the FMU `spec` served in the role's own process, reading
    /// `inputs` and writing `output` (a plant if `leads`).
    #[must_use]
    pub fn fmu(
        spec: crate::fmu::FmuSpec,
        output: TopicInfo,
        inputs: Vec<TopicInfo>,
        leads: bool,
    ) -> Self {
        Self {
            check: check_fmu,
            fmu: Some(std::sync::Arc::new(spec)),
            ..Self::declared("fmu", output, inputs, leads, Some(build_fmu))
        }
    }
}

impl core::fmt::Debug for ServiceEntry {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ServiceEntry")
            .field("name", &self.name)
            .field("output", &self.output.type_name)
            .field("inputs", &self.inputs)
            .field("leads", &self.leads)
            .field("native", &self.native)
            .finish_non_exhaustive()
    }
}

impl PartialEq for ServiceEntry {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
            && self.output.type_name == other.output.type_name
            && self.inputs == other.inputs
            && self.leads == other.leads
            && self.native == other.native
    }
}

fn fmu_spec(entry: &ServiceEntry) -> &crate::fmu::FmuSpec {
    entry
        .fmu
        .as_deref()
        .expect("an FMU role's entry carries its spec")
}

fn check_fmu(
    entry: &ServiceEntry,
    ctx: &BuildContext,
    ports: &RolePorts,
) -> Result<(), BuildError> {
    crate::fmu::check_fmu(fmu_spec(entry), entry.raw_types(), ctx, ports)
}

fn build_fmu(
    entry: &ServiceEntry,
    ctx: &BuildContext,
    ports: &RolePorts,
    config: &Config,
) -> Result<Box<dyn Stepper>, StepperError> {
    crate::fmu::build_fmu(fmu_spec(entry), entry.raw_types(), ctx, ports, config)
}

fn refuse_declared(
    entry: &ServiceEntry,
    ctx: &BuildContext,
    _: &RolePorts,
    _: &Config,
) -> Result<Box<dyn Stepper>, StepperError> {
    Err(BuildError::Refused(format!(
        "role `{}` (`{}`) is served by its `exec` command only, in a process of its own",
        ctx.role, entry.name
    ))
    .into())
}

fn build_declared_foreign(
    entry: &ServiceEntry,
    ctx: &BuildContext,
    spec: &RolePorts,
    config: &Config,
    callbacks: Callbacks,
) -> Result<Box<dyn Stepper>, StepperError> {
    foreign::build_raw_stepper(ctx, entry.name, spec, entry.raw_types(), config, callbacks)
}

/// The transports a stepper can be built on.
pub trait Transport: Service {
    /// The constructor of `entry` on this transport.
    fn build_fn(entry: &ServiceEntry) -> BuildFn;
    /// The tap constructor of `entry` on this transport.
    fn tap_fn(entry: &TopicEntry) -> TapFn<Self>;
    /// The untyped subscriber constructor of `entry` on this transport.
    fn reader_fn(entry: &TopicEntry) -> ReaderFn<Self>;
    /// The recorder's reader constructor of `entry` on this transport (the mailbox ring over
    /// shared memory, a subscriber in-process).
    fn step_reader_fn(entry: &TopicEntry) -> StepReaderFn<Self>;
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
    fn step_reader_fn(entry: &TopicEntry) -> StepReaderFn<Self> {
        entry.step_reader_ipc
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
    fn step_reader_fn(entry: &TopicEntry) -> StepReaderFn<Self> {
        entry.step_reader_local
    }
}

fn build<P: Participant, S: Service + 'static>(
    _: &ServiceEntry,
    ctx: &BuildContext,
    spec: &RolePorts,
    config: &Config,
) -> Result<Box<dyn Stepper>, StepperError> {
    Ok(Box::new(ParticipantStepper::<P, S>::new(
        ctx, spec, config,
    )?))
}

fn check<P: Participant>(
    _: &ServiceEntry,
    ctx: &BuildContext,
    _: &RolePorts,
) -> Result<(), BuildError> {
    P::build(ctx).map(|_| ())
}

fn no_check(_: &ServiceEntry, _: &BuildContext, _: &RolePorts) -> Result<(), BuildError> {
    Ok(())
}

fn build_foreign<P: Participant>(
    entry: &ServiceEntry,
    ctx: &BuildContext,
    spec: &RolePorts,
    config: &Config,
    callbacks: Callbacks,
) -> Result<Box<dyn Stepper>, StepperError> {
    let service = entry.name;
    if P::LEADS {
        foreign::build_stepper::<P::Input, P::Output, true>(ctx, service, spec, config, callbacks)
    } else {
        foreign::build_stepper::<P::Input, P::Output, false>(ctx, service, spec, config, callbacks)
    }
}

/// The interface of a service without a Rust implementation: its inputs `I`, its output `O`.
struct Interface<I, O, const LEADS: bool>(core::marker::PhantomData<(I, O)>);

impl<I: InputSet, O: crate::base::topic::Topic, const LEADS: bool> Participant
    for Interface<I, O, LEADS>
{
    type Input = I;
    type Output = O;
    const LEADS: bool = LEADS;
    fn build(ctx: &BuildContext) -> Result<Self, BuildError> {
        Err(BuildError::Refused(format!(
            "role `{}`: its service has no Rust implementation; give the role an `exec` command",
            ctx.role
        )))
    }
    fn step(
        &mut self,
        _: u64,
        _: &I,
        _: &mut O,
    ) -> Result<(), crate::step::participant::StepError> {
        unreachable!("an interface is never built")
    }
    fn restore(&mut self, _: &O) -> Result<(), crate::step::participant::StepError> {
        unreachable!("an interface is never built")
    }
}

fn tap<S: Service + 'static, T: Topic>(
    _: &TopicInfo,
    node: &Node<S>,
    topic: &str,
    dir: &Path,
    dt_s: f64,
) -> Result<Box<dyn CsvTap>, RecordError> {
    Ok(Box::new(TypedTap::<S, T>::create(node, topic, dir, dt_s)?))
}

fn reader<S: Service + 'static, T: Topic>(
    _: &TopicInfo,
    node: &Node<S>,
    topic: &str,
    buffer: usize,
) -> Result<Box<dyn SampleReader>, PortError> {
    Ok(Box::new(TypedReader::<S, T>::create(node, topic, buffer)?))
}

fn box_reader<T: Topic>(
    _: &TopicInfo,
    node: &Node<ipc::Service>,
    topic: &str,
    _buffer: usize,
) -> Result<Box<dyn StepReader>, RecorderError> {
    let prefix = String::from_utf8_lossy(node.config().global.prefix.as_bytes()).into_owned();
    Ok(Box::new(BoxReader::<T>::open(&prefix, topic)?))
}

fn queued_reader<T: Topic>(
    info: &TopicInfo,
    node: &Node<local::Service>,
    topic: &str,
    buffer: usize,
) -> Result<Box<dyn StepReader>, RecorderError> {
    Ok(Box::new(Queued(reader::<local::Service, T>(
        info, node, topic, buffer,
    )?)))
}

fn writer<T: Topic>(
    _: &TopicInfo,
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
            step_reader_ipc: box_reader::<T>,
            step_reader_local: queued_reader::<T>,
            writer: writer::<T>,
        }
    }

    /// The entry of a topic declared in data ([`crate::base::topic::declared`]): raw ports
    /// over shared memory; no CSV tap (shadows) and no in-process transport.
    #[must_use]
    pub fn declared(info: TopicInfo) -> Self {
        Self {
            type_name: info.type_name,
            info,
            tap_ipc: declared_tap::<ipc::Service>,
            tap_local: declared_tap::<local::Service>,
            reader_ipc: raw_reader::<ipc::Service>,
            reader_local: raw_reader::<local::Service>,
            step_reader_ipc: raw_box_reader,
            step_reader_local: raw_queued_reader,
            writer: raw_writer,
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
        (self.reader_ipc)(&self.info, node, topic, buffer)
    }

    /// Creates a record tap of `topic` (a shadow's) in `dir`.
    pub fn tap<S: Transport>(
        &self,
        node: &Node<S>,
        topic: &str,
        dir: &Path,
        dt_s: f64,
    ) -> Result<Box<dyn CsvTap>, RecordError> {
        (S::tap_fn(self))(&self.info, node, topic, dir, dt_s)
    }

    /// Creates the recorder's reader of `topic`.
    pub fn step_reader<S: Transport>(
        &self,
        node: &Node<S>,
        topic: &str,
        buffer: usize,
    ) -> Result<Box<dyn StepReader>, RecorderError> {
        (S::step_reader_fn(self))(&self.info, node, topic, buffer)
    }

    /// Creates a publisher of `topic`'s samples given as bytes (replay).
    pub fn writer(
        &self,
        node: &Node<ipc::Service>,
        topic: &str,
    ) -> Result<Box<dyn SampleWriter>, PortError> {
        (self.writer)(&self.info, node, topic)
    }
}

fn declared_tap<S: Service>(
    info: &TopicInfo,
    _: &Node<S>,
    topic: &str,
    _: &Path,
    _: f64,
) -> Result<Box<dyn CsvTap>, RecordError> {
    Err(RecordError::Unsupported(format!(
        "topic `{topic}` ({}) is declared in the scenario: a shadow of its writer is not supported",
        info.type_name
    )))
}

fn raw_reader<S: Service + 'static>(
    info: &TopicInfo,
    node: &Node<S>,
    topic: &str,
    buffer: usize,
) -> Result<Box<dyn SampleReader>, PortError> {
    Ok(Box::new(RawReader::<S>::create(node, topic, info, buffer)?))
}

fn raw_box_reader(
    info: &TopicInfo,
    node: &Node<ipc::Service>,
    topic: &str,
    _buffer: usize,
) -> Result<Box<dyn StepReader>, RecorderError> {
    let prefix = String::from_utf8_lossy(node.config().global.prefix.as_bytes()).into_owned();
    Ok(Box::new(RawBoxReader::open(&prefix, topic, info)?))
}

fn raw_queued_reader(
    info: &TopicInfo,
    node: &Node<local::Service>,
    topic: &str,
    buffer: usize,
) -> Result<Box<dyn StepReader>, RecorderError> {
    Ok(Box::new(Queued(raw_reader::<local::Service>(
        info, node, topic, buffer,
    )?)))
}

fn raw_writer(
    info: &TopicInfo,
    node: &Node<ipc::Service>,
    topic: &str,
) -> Result<Box<dyn SampleWriter>, PortError> {
    Ok(Box::new(RawWriter::<ipc::Service>::create(
        node, topic, info,
    )?))
}

/// Service name -> constructor.
#[derive(Clone, Default)]
pub struct Registry {
    services: Vec<ServiceEntry>,
    /// The stale layout hashes found while registering, one line each.
    stale: Vec<String>,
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
        self.push::<P>(name, true, check::<P>)
    }

    /// Registers the interface of a service implemented only by foreign participants (roles
    /// that name it need an `exec` command): it reads `I`, publishes `O`, and leads (a plant,
    /// publishing next-step states) if `leads`.
    ///
    /// # Panics
    /// As [`Registry::register`].
    pub fn register_interface<I: InputSet, O: crate::base::topic::Topic>(
        &mut self,
        name: &'static str,
        leads: bool,
    ) -> &mut Self {
        if leads {
            self.push::<Interface<I, O, true>>(name, false, no_check)
        } else {
            self.push::<Interface<I, O, false>>(name, false, no_check)
        }
    }

    fn push<P: Participant>(
        &mut self,
        name: &'static str,
        native: bool,
        check: CheckFn,
    ) -> &mut Self {
        // iceoryx2 checks a type's name and size only: the layout hash in the name is what
        // makes a reordered field a refusal, so a stale one is a programming error, said for
        // every type at once by `assert_layouts` (one rebuild fixes them all).
        if let Err(e) = crate::base::topic::check_type_name::<P::Output>() {
            self.stale.push(format!("service `{name}`: {e}"));
        }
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
            input_infos: P::Input::infos(),
            leads: P::LEADS,
            native,
            build_ipc: build::<P, ipc::Service>,
            build_local: build::<P, local::Service>,
            build_foreign: build_foreign::<P>,
            check,
            fmu: None,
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

    /// Panics naming every registered type whose type name carries a stale layout hash
    /// (with the hash its field table gives), if any: [`crate::App::new`] and
    /// [`crate::Scenario::load`] call it, so a registry with one is never used.
    ///
    /// # Panics
    /// If a type name is stale (a programming error in the application's topics).
    pub fn assert_layouts(&self) {
        assert!(
            self.stale.is_empty(),
            "{} type name(s) with a stale layout hash (write the hash the field table gives into each `topic!` name):\n{}",
            self.stale.len(),
            self.stale.join("\n")
        );
    }

    /// Every topic type of the registry (the services' outputs), once each, in the order
    /// of registration.
    #[must_use]
    pub fn topic_types(&self) -> Vec<&TopicEntry> {
        let mut seen = Vec::new();
        for s in &self.services {
            if !seen
                .iter()
                .any(|t: &&TopicEntry| t.type_name == s.output.type_name)
            {
                seen.push(&s.output);
            }
        }
        seen
    }

    /// Every registered service name, sorted.
    #[must_use]
    pub fn names(&self) -> Vec<&'static str> {
        let mut names: Vec<_> = self.services.iter().map(|s| s.name).collect();
        names.sort_unstable();
        names
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::step::participant::StepError;

    crate::topic! {
        /// A sample whose type name carries a made-up layout hash.
        pub struct StaleA = "test::StaleA/v1/0000000000000000" {
            /// A value.
            a: f64 = "1",
        }
    }

    crate::topic! {
        /// Another one.
        pub struct StaleB = "test::StaleB/v1/0000000000000001" {
            /// A value.
            b: f64 = "1",
        }
    }

    struct Emit<T>(std::marker::PhantomData<T>);

    impl<T: Topic> Participant for Emit<T> {
        type Input = ();
        type Output = T;
        fn build(_: &BuildContext) -> Result<Self, BuildError> {
            Ok(Self(std::marker::PhantomData))
        }
        fn step(&mut self, _: u64, (): &(), _: &mut T) -> Result<(), StepError> {
            Ok(())
        }
        fn restore(&mut self, _: &T) -> Result<(), StepError> {
            Ok(())
        }
    }

    #[test]
    fn every_stale_layout_hash_is_named_in_one_message() {
        let mut r = Registry::new();
        r.register::<Emit<StaleA>>("a")
            .register::<Emit<StaleB>>("b");
        let message = std::panic::catch_unwind(|| r.assert_layouts())
            .expect_err("stale hashes are refused")
            .downcast::<String>()
            .expect("a formatted message");
        assert!(
            message.starts_with("2 type name(s) with a stale layout hash"),
            "{message}"
        );
        for (service, name) in [("a", StaleA::TYPE_NAME), ("b", StaleB::TYPE_NAME)] {
            assert!(
                message.contains(&format!("service `{service}`")),
                "{message}"
            );
            assert!(message.contains(name), "{message}");
        }
        let hash = format!("{:016x}", StaleA::computed_layout_hash());
        assert!(
            message.contains(&hash),
            "the right hash is given: {message}"
        );
    }
}
