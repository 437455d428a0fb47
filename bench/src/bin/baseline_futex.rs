//! Raw hand-off floor: a futex ping-pong between two processes (an `AtomicU32` pair in a
//! `MAP_SHARED` segment, shared by `fork`) and a `park`/`unpark` ping-pong between two
//! threads. Records the round trip (timed by the initiator) and the one-way responder to
//! initiator hand-off (from a `CLOCK_MONOTONIC` stamp the responder writes just before it
//! rings), pinned as `--cores` says.
//!
//! `cargo run --release -p refuel-bench --bin baseline_futex -- --kind process --cores 0,0`

use anyhow::{bail, Context, Result};
use clap::{Parser, ValueEnum};
use lockstep::platform::pin::pin_to_cpu;
use refuel_bench::args::CommonArgs;
use refuel_bench::clock::mono_now_ns;
use refuel_bench::futex;
use refuel_bench::latency::LatencyHistogram;
use refuel_bench::report::{Measurement, Metric};
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::Thread;
use std::time::{Duration, Instant};

/// Futex / park-unpark ping-pong baseline.
#[derive(Debug, Parser)]
#[command(about)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// `process`: raw futex on a shared mmap between two processes; `thread`: park/unpark.
    #[arg(long, value_enum, default_value_t = Kind::Process)]
    kind: Kind,
}

/// Which participants ping-pong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Kind {
    /// Two processes, raw `FUTEX_WAIT`/`FUTEX_WAKE` on a `MAP_SHARED` word.
    Process,
    /// Two threads, `std::thread::park`/`unpark`.
    Thread,
}

/// Sequence value that tells the responder to stop.
const STOP: u32 = u32::MAX;

/// A value on its own cache line.
#[repr(C, align(64))]
struct Line<T>(T);

/// The words both participants share; all-zero bytes are a valid initial state.
#[repr(C)]
struct Bells {
    /// Last sequence number the initiator rang.
    ping: Line<AtomicU32>,
    /// Last sequence number the responder answered.
    pong: Line<AtomicU32>,
    /// `CLOCK_MONOTONIC` ns at which the responder rang `pong`.
    pong_sent_ns: Line<AtomicU64>,
}

/// One direction of the ping-pong: a sequence word and how its waiter sleeps and is woken.
trait Bell {
    /// Publishes `seq` and wakes the waiter.
    fn ring(&self, seq: u32);
    /// Sleeps until the word differs from `last`; returns the new value.
    fn wait_past(&self, last: u32) -> u32;
}

/// A word in shared memory, waited on with a raw futex.
struct FutexBell<'a>(&'a AtomicU32);

impl Bell for FutexBell<'_> {
    fn ring(&self, seq: u32) {
        self.0.store(seq, Ordering::Release);
        futex::wake_one(self.0);
    }
    fn wait_past(&self, last: u32) -> u32 {
        loop {
            let v = self.0.load(Ordering::Acquire);
            if v != last {
                return v;
            }
            futex::wait(self.0, last);
        }
    }
}

/// A word in process memory whose waiter thread parks.
struct ParkBell<'a> {
    word: &'a AtomicU32,
    waiter: Thread,
}

impl Bell for ParkBell<'_> {
    fn ring(&self, seq: u32) {
        self.word.store(seq, Ordering::Release);
        self.waiter.unpark();
    }
    fn wait_past(&self, last: u32) -> u32 {
        loop {
            let v = self.word.load(Ordering::Acquire);
            if v != last {
                return v;
            }
            std::thread::park();
        }
    }
}

/// Latencies the initiator recorded.
struct Recorded {
    round_trip: LatencyHistogram,
    one_way: LatencyHistogram,
    elapsed: Duration,
}

/// Rings `ping` with 1, 2, ... and waits for the same number on `pong`; records after `warmup`.
fn initiate(
    ping: &impl Bell,
    pong: &impl Bell,
    pong_sent_ns: &AtomicU64,
    common: &CommonArgs,
) -> Recorded {
    let mut rec = Recorded {
        round_trip: LatencyHistogram::new(),
        one_way: LatencyHistogram::new(),
        elapsed: Duration::ZERO,
    };
    let total = common.total_iterations() as u32;
    let mut start = Instant::now();
    for seq in 1..=total {
        if u64::from(seq) == common.warmup + 1 {
            start = Instant::now();
        }
        let t0 = mono_now_ns();
        ping.ring(seq);
        let got = pong.wait_past(seq - 1);
        let t1 = mono_now_ns();
        debug_assert_eq!(got, seq);
        if u64::from(seq) > common.warmup {
            rec.round_trip.record_ns(t1 - t0);
            rec.one_way
                .record_ns(t1.saturating_sub(pong_sent_ns.load(Ordering::Acquire)));
        }
    }
    rec.elapsed = start.elapsed();
    ping.ring(STOP);
    rec
}

/// Answers every ping with the same number on `pong` until [`STOP`].
fn respond(ping: &impl Bell, pong: &impl Bell, pong_sent_ns: &AtomicU64) {
    let mut last = 0;
    loop {
        let seq = ping.wait_past(last);
        if seq == STOP {
            return;
        }
        pong_sent_ns.store(mono_now_ns(), Ordering::Release);
        pong.ring(seq);
        last = seq;
    }
}

/// An anonymous `MAP_SHARED` mapping holding one zeroed [`Bells`], inherited across `fork`.
struct SharedBells {
    ptr: *mut Bells,
}

impl SharedBells {
    fn new() -> Result<Self> {
        // SAFETY: a fresh anonymous mapping, no file; checked for MAP_FAILED below.
        let ptr = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                std::mem::size_of::<Bells>(),
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_SHARED | libc::MAP_ANONYMOUS,
                -1,
                0,
            )
        };
        if ptr == libc::MAP_FAILED {
            bail!(
                "mmap of the shared futex words failed: {}",
                std::io::Error::last_os_error()
            );
        }
        Ok(Self { ptr: ptr.cast() })
    }

    fn bells(&self) -> &Bells {
        // SAFETY: page-aligned (>= 64), sized for Bells, zero-filled by the kernel, and all-zero
        // is a valid Bells (atomics of 0); only atomics are accessed through it.
        unsafe { &*self.ptr }
    }
}

impl Drop for SharedBells {
    fn drop(&mut self) {
        // SAFETY: the mapping made in `new`, unmapped once.
        unsafe { libc::munmap(self.ptr.cast(), std::mem::size_of::<Bells>()) };
    }
}

fn run_processes(common: &CommonArgs) -> Result<Recorded> {
    let shared = SharedBells::new()?;
    let bells = shared.bells();
    let placement = common.placement();
    // SAFETY: the process is single-threaded here, so the child may run arbitrary code.
    let pid = unsafe { libc::fork() };
    if pid < 0 {
        bail!("fork failed: {}", std::io::Error::last_os_error());
    }
    if pid == 0 {
        // Child: the responder. Dies with the parent; never returns into the parent's code.
        // SAFETY: prctl with PR_SET_PDEATHSIG has no memory effects.
        unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) };
        let code = match pin_to_cpu(placement.core_responder) {
            Ok(()) => {
                respond(
                    &FutexBell(&bells.ping.0),
                    &FutexBell(&bells.pong.0),
                    &bells.pong_sent_ns.0,
                );
                0
            }
            Err(e) => {
                eprintln!("responder: {e}");
                1
            }
        };
        // SAFETY: leave the forked child without running the parent's destructors.
        unsafe { libc::_exit(code) };
    }
    pin_to_cpu(placement.core_initiator)?;
    let rec = initiate(
        &FutexBell(&bells.ping.0),
        &FutexBell(&bells.pong.0),
        &bells.pong_sent_ns.0,
        common,
    );
    let mut status = 0;
    // SAFETY: waits for our own child.
    let rc = unsafe { libc::waitpid(pid, &mut status, 0) };
    if rc != pid || !libc::WIFEXITED(status) || libc::WEXITSTATUS(status) != 0 {
        bail!("futex responder process {pid} did not exit cleanly (status {status:#x})");
    }
    Ok(rec)
}

fn run_threads(common: &CommonArgs) -> Result<Recorded> {
    let placement = common.placement();
    let words = Arc::new((AtomicU32::new(0), AtomicU32::new(0), AtomicU64::new(0)));
    pin_to_cpu(placement.core_initiator)?;
    let initiator = std::thread::current();
    let responder = {
        let words = Arc::clone(&words);
        std::thread::Builder::new()
            .name("responder".into())
            .spawn(move || -> std::io::Result<()> {
                pin_to_cpu(placement.core_responder)?;
                let ping = ParkBell {
                    word: &words.0,
                    waiter: std::thread::current(),
                };
                let pong = ParkBell {
                    word: &words.1,
                    waiter: initiator,
                };
                respond(&ping, &pong, &words.2);
                Ok(())
            })
            .context("spawning the responder thread")?
    };
    let ping = ParkBell {
        word: &words.0,
        waiter: responder.thread().clone(),
    };
    let pong = ParkBell {
        word: &words.1,
        waiter: std::thread::current(),
    };
    let rec = initiate(&ping, &pong, &words.2, common);
    match responder.join() {
        Ok(result) => result.context("responder thread")?,
        Err(_) => bail!("responder thread panicked"),
    }
    Ok(rec)
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    if cli.common.total_iterations() >= u64::from(STOP) {
        bail!(
            "warmup + iterations = {} must stay below {STOP}",
            cli.common.total_iterations()
        );
    }
    let (slug, name, rec) = match cli.kind {
        Kind::Process => (
            "futex-process",
            "futex, 2 processes",
            run_processes(&cli.common)?,
        ),
        Kind::Thread => (
            "park-thread",
            "park/unpark, 2 threads",
            run_threads(&cli.common)?,
        ),
    };
    for (metric, latency) in [
        (Metric::RoundTrip, &rec.round_trip),
        (Metric::OneWay, &rec.one_way),
    ] {
        Measurement {
            mechanism_slug: slug,
            mechanism: name,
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
