//! Raw iceoryx2 0.10 floors between two processes (this binary re-spawns itself as the
//! responder), pinned as `--cores` says:
//!
//! - `--kind pubsub`: publish-subscribe ping (one service) and pong (another), both sides
//!   spinning on `receive()`, every sample loaned before its round trip starts. Records the
//!   round trip and the one-way pong (from the `CLOCK_MONOTONIC` stamp inside the sample).
//! - `--kind event`: Notifier/Listener ping and pong, both sides in `blocking_wait` (the
//!   default `ipc::Service` event). Records the round trip only (an event carries no stamp).
//!
//! Each run uses its own iceoryx2 prefix and root path and removes `/dev/shm/<prefix>*` and
//! the root at the end, also after an error.
//!
//! `cargo run --release -p refuel-bench --bin baseline_iceoryx2 -- --kind pubsub --cores 0,1`

use anyhow::{bail, Context, Result};
use clap::{Parser, ValueEnum};
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use lockstep::platform::pin::pin_to_cpu;
use refuel_bench::args::CommonArgs;
use refuel_bench::clock::mono_now_ns;
use refuel_bench::iox::IoxIsolation;
use refuel_bench::latency::LatencyHistogram;
use refuel_bench::report::{Measurement, Metric};
use std::path::PathBuf;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

/// iceoryx2 pub-sub (spin) and event (blocking) ping-pong baselines.
#[derive(Debug, Parser)]
#[command(about)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// `pubsub`: spin on `receive()`, sample loaned ahead; `event`: Listener `blocking_wait`.
    #[arg(long, value_enum, default_value_t = Kind::Pubsub)]
    kind: Kind,
    /// Internal: run as the responder process.
    #[arg(long, hide = true)]
    responder: bool,
    /// Internal: the initiator's iceoryx2 prefix.
    #[arg(long, hide = true)]
    iox_prefix: Option<String>,
    /// Internal: the initiator's iceoryx2 root path.
    #[arg(long, hide = true)]
    iox_root: Option<PathBuf>,
}

/// Which iceoryx2 mechanism ping-pongs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Kind {
    /// Publish-subscribe, both sides spinning on `receive()`.
    Pubsub,
    /// Event (Notifier/Listener), both sides blocking.
    Event,
}

impl Kind {
    fn slug(self) -> &'static str {
        match self {
            Kind::Pubsub => "iox2-pubsub-spin",
            Kind::Event => "iox2-event-block",
        }
    }
    fn describe(self) -> &'static str {
        match self {
            Kind::Pubsub => "iceoryx2 pub-sub, spin, loaned ahead",
            Kind::Event => "iceoryx2 event (default), blocking",
        }
    }
    fn arg(self) -> &'static str {
        match self {
            Kind::Pubsub => "pubsub",
            Kind::Event => "event",
        }
    }
}

/// The ping and pong payload.
#[derive(Debug, Clone, Copy, Default, ZeroCopySend)]
#[repr(C)]
#[type_name("refuel_bench::Ping_v1")]
struct Ping {
    /// Round-trip number; [`STOP_SEQ`] ends the responder.
    seq: u64,
    /// `CLOCK_MONOTONIC` ns just before the sample was sent.
    sent_ns: u64,
}

/// Sequence number that tells the responder to stop.
const STOP_SEQ: u64 = u64::MAX;
/// Event id that tells the event responder to stop (ordinary pings use the default id 0).
const STOP_EVENT: EventId = EventId::new(1);
/// How long start-up (responder connecting) may take.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(10);

const PING: &str = "refuel-bench/ping";
const PONG: &str = "refuel-bench/pong";

type PubSub =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, Ping, ()>;
type Event = iceoryx2::service::port_factory::event::PortFactory<ipc::Service>;

/// Opens (responder) or creates (initiator) a one-publisher, one-subscriber service whose
/// subscriber holds one sample, no history.
fn pubsub_service(node: &Node<ipc::Service>, name: &str, create: bool) -> Result<PubSub> {
    let builder = node
        .service_builder(&ServiceName::new(name)?)
        .publish_subscribe::<Ping>()
        .max_publishers(1)
        .max_subscribers(1)
        .history_size(0)
        .subscriber_max_buffer_size(1)
        .enable_safe_overflow(true);
    let service = if create {
        builder.create().map_err(|e| anyhow::anyhow!("{e:?}"))
    } else {
        builder.open().map_err(|e| anyhow::anyhow!("{e:?}"))
    };
    service.with_context(|| format!("pub-sub service {name}"))
}

fn event_service(node: &Node<ipc::Service>, name: &str, create: bool) -> Result<Event> {
    let builder = node
        .service_builder(&ServiceName::new(name)?)
        .event()
        .max_notifiers(1)
        .max_listeners(1);
    let service = if create {
        builder.create().map_err(|e| anyhow::anyhow!("{e:?}"))
    } else {
        builder.open().map_err(|e| anyhow::anyhow!("{e:?}"))
    };
    service.with_context(|| format!("event service {name}"))
}

/// Spins on `receive()` until a sample arrives; returns its payload.
fn spin_receive(sub: &Subscriber<ipc::Service, Ping, ()>) -> Result<Ping> {
    loop {
        if let Some(sample) = sub.receive()? {
            return Ok(*sample.payload());
        }
    }
}

fn loan(
    publisher: &Publisher<ipc::Service, Ping, ()>,
) -> Result<iceoryx2::sample_mut::SampleMut<ipc::Service, Ping, ()>> {
    Ok(publisher.loan_uninit()?.write_payload(Ping::default()))
}

/// The responder process, killed if still running when dropped.
struct ResponderProcess(Option<Child>);

impl ResponderProcess {
    fn spawn(cli: &Cli, iso: &IoxIsolation) -> Result<Self> {
        let cores = cli.common.cores;
        let child = Command::new(std::env::current_exe()?)
            .args(["--responder", "--kind", cli.kind.arg()])
            .arg("--cores")
            .arg(format!("{},{}", cores[0], cores[1]))
            .arg("--iox-prefix")
            .arg(&iso.prefix)
            .arg("--iox-root")
            .arg(&iso.root)
            .spawn()
            .context("spawning the responder process")?;
        Ok(Self(Some(child)))
    }

    fn is_alive(&mut self) -> bool {
        matches!(self.0.as_mut().map(|c| c.try_wait()), Some(Ok(None)))
    }

    fn wait_success(mut self) -> Result<()> {
        let mut child = self.0.take().expect("child present until waited");
        let status = child.wait()?;
        if !status.success() {
            bail!("responder process {} exited with {status}", child.id());
        }
        Ok(())
    }
}

impl Drop for ResponderProcess {
    fn drop(&mut self) {
        if let Some(child) = self.0.as_mut() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Latencies the initiator recorded.
struct Recorded {
    round_trip: LatencyHistogram,
    one_way: Option<LatencyHistogram>,
    elapsed: Duration,
}

fn initiate_pubsub(cli: &Cli, node: &Node<ipc::Service>, iso: &IoxIsolation) -> Result<Recorded> {
    let ping_service = pubsub_service(node, PING, true)?;
    let pong_service = pubsub_service(node, PONG, true)?;
    let publisher = ping_service.publisher_builder().create()?;
    let subscriber = pong_service.subscriber_builder().create()?;
    let mut responder = ResponderProcess::spawn(cli, iso)?;

    // Hand-shake: send seq 0 until it reaches a subscriber, then wait for its pong.
    let deadline = Instant::now() + CONNECT_TIMEOUT;
    while loan(&publisher)?.send()? == 0 {
        if !responder.is_alive() || Instant::now() > deadline {
            bail!("the responder did not subscribe within {CONNECT_TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    while subscriber.receive()?.is_none() {
        if !responder.is_alive() || Instant::now() > deadline {
            bail!("the responder did not answer within {CONNECT_TIMEOUT:?}");
        }
    }

    let common = &cli.common;
    let mut round_trip = LatencyHistogram::new();
    let mut one_way = LatencyHistogram::new();
    let mut next = loan(&publisher)?;
    let mut start = Instant::now();
    for seq in 1..=common.total_iterations() {
        if seq == common.warmup + 1 {
            start = Instant::now();
        }
        let t0 = mono_now_ns();
        *next.payload_mut() = Ping { seq, sent_ns: t0 };
        next.send()?;
        let pong = spin_receive(&subscriber)?;
        let t1 = mono_now_ns();
        if pong.seq != seq {
            bail!("pong {} answered ping {seq}", pong.seq);
        }
        if seq > common.warmup {
            round_trip.record_ns(t1 - t0);
            one_way.record_ns(t1.saturating_sub(pong.sent_ns));
        }
        next = loan(&publisher)?;
    }
    let elapsed = start.elapsed();
    *next.payload_mut() = Ping {
        seq: STOP_SEQ,
        sent_ns: 0,
    };
    next.send()?;
    responder.wait_success()?;
    Ok(Recorded {
        round_trip,
        one_way: Some(one_way),
        elapsed,
    })
}

fn respond_pubsub(node: &Node<ipc::Service>) -> Result<()> {
    let ping_service = pubsub_service(node, PING, false)?;
    let pong_service = pubsub_service(node, PONG, false)?;
    let subscriber = ping_service.subscriber_builder().create()?;
    let publisher = pong_service.publisher_builder().create()?;
    let mut next = loan(&publisher)?;
    loop {
        let ping = spin_receive(&subscriber)?;
        if ping.seq == STOP_SEQ {
            return Ok(());
        }
        *next.payload_mut() = Ping {
            seq: ping.seq,
            sent_ns: mono_now_ns(),
        };
        next.send()?;
        next = loan(&publisher)?;
    }
}

/// Blocks until at least one event arrives; returns whether it was [`STOP_EVENT`].
fn wait_event(listener: &iceoryx2::port::listener::Listener<ipc::Service>) -> Result<bool> {
    let mut stop = false;
    loop {
        let n = listener.blocking_wait(|a| stop |= a.id == STOP_EVENT)?;
        if n > 0 {
            return Ok(stop);
        }
    }
}

fn initiate_event(cli: &Cli, node: &Node<ipc::Service>, iso: &IoxIsolation) -> Result<Recorded> {
    let ping_service = event_service(node, PING, true)?;
    let pong_service = event_service(node, PONG, true)?;
    let notifier = ping_service.notifier_builder().create()?;
    let listener = pong_service.listener_builder().create()?;
    let mut responder = ResponderProcess::spawn(cli, iso)?;

    // Hand-shake: notify until a listener receives it, then wait for the answer.
    let deadline = Instant::now() + CONNECT_TIMEOUT;
    while notifier.notify()? == 0 {
        if !responder.is_alive() || Instant::now() > deadline {
            bail!("the responder did not listen within {CONNECT_TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    if listener.timed_wait(|_| {}, CONNECT_TIMEOUT)? == 0 {
        bail!("the responder did not answer within {CONNECT_TIMEOUT:?}");
    }

    let common = &cli.common;
    let mut round_trip = LatencyHistogram::new();
    let mut start = Instant::now();
    for k in 1..=common.total_iterations() {
        if k == common.warmup + 1 {
            start = Instant::now();
        }
        let t0 = mono_now_ns();
        notifier.notify()?;
        wait_event(&listener)?;
        let t1 = mono_now_ns();
        if k > common.warmup {
            round_trip.record_ns(t1 - t0);
        }
    }
    let elapsed = start.elapsed();
    notifier.notify_with_custom_event_id(STOP_EVENT)?;
    responder.wait_success()?;
    Ok(Recorded {
        round_trip,
        one_way: None,
        elapsed,
    })
}

fn respond_event(node: &Node<ipc::Service>) -> Result<()> {
    let ping_service = event_service(node, PING, false)?;
    let pong_service = event_service(node, PONG, false)?;
    let listener = ping_service.listener_builder().create()?;
    let notifier = pong_service.notifier_builder().create()?;
    while !wait_event(&listener)? {
        notifier.notify()?;
    }
    Ok(())
}

fn node(iso: &IoxIsolation) -> Result<Node<ipc::Service>> {
    NodeBuilder::new()
        .config(&iso.config()?)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(|e| anyhow::anyhow!("creating the iceoryx2 node: {e:?}"))
}

fn run_responder(cli: &Cli) -> Result<()> {
    // SAFETY: prctl with PR_SET_PDEATHSIG has no memory effects; the responder dies with
    // the initiator instead of spinning forever.
    unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) };
    let iso = IoxIsolation {
        prefix: cli.iox_prefix.clone().context("--iox-prefix is required")?,
        root: cli.iox_root.clone().context("--iox-root is required")?,
    };
    pin_to_cpu(cli.common.placement().core_responder)?;
    let node = node(&iso)?;
    match cli.kind {
        Kind::Pubsub => respond_pubsub(&node),
        Kind::Event => respond_event(&node),
    }
}

fn run_initiator(cli: &Cli, iso: &IoxIsolation) -> Result<Recorded> {
    pin_to_cpu(cli.common.placement().core_initiator)?;
    let node = node(iso)?;
    match cli.kind {
        Kind::Pubsub => initiate_pubsub(cli, &node, iso),
        Kind::Event => initiate_event(cli, &node, iso),
    }
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    set_log_level(LogLevel::Error);
    if cli.responder {
        return run_responder(&cli);
    }
    let iso = IoxIsolation::for_this_process(cli.kind.arg());
    let recorded = run_initiator(&cli, &iso);
    iso.remove_resources().with_context(|| {
        format!(
            "removing /dev/shm/{}* and {}",
            iso.prefix,
            iso.root.display()
        )
    })?;
    let rec = recorded?;
    let mut measured = vec![(Metric::RoundTrip, &rec.round_trip)];
    if let Some(one_way) = &rec.one_way {
        measured.push((Metric::OneWay, one_way));
    }
    for (metric, latency) in measured {
        Measurement {
            mechanism_slug: cli.kind.slug(),
            mechanism: cli.kind.describe(),
            placement: cli.common.placement(),
            metric,
            latency,
            elapsed: rec.elapsed,
        }
        .report(&cli.common.out)
        .with_context(|| format!("writing results to {}", cli.common.out.display()))?;
    }
    Ok(())
}
