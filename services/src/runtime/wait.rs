//! Wait strategies: how a process waits for the next tick (participant) or ack (scheduler).
//!
//! * `spin`: poll the subscriber; yields the core every 256 polls so that more processes
//!   than cores still make progress (spinning is for one process per core).
//! * `block`: sleep on an iceoryx2 event (`Listener::timed_wait`), woken by the sender's
//!   `Notifier::notify` after it published.
//! * `hybrid`: spin for a bounded time (`hybrid_spin_us`), then block.
//!
//! Payloads always travel in iceoryx2 samples; the event only wakes. A wake-up sent before
//! the wait starts is kept by the event, so no hand-off is lost.

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;
use std::time::{Duration, Instant};

/// How a process waits.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum WaitStrategy {
    /// Busy-poll.
    Spin,
    /// Sleep on an iceoryx2 event.
    Block,
    /// Spin a bounded time, then sleep.
    Hybrid,
}

impl WaitStrategy {
    /// Lower-case name, as on the command line.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            WaitStrategy::Spin => "spin",
            WaitStrategy::Block => "block",
            WaitStrategy::Hybrid => "hybrid",
        }
    }

    /// Whether senders must ring the event after publishing.
    #[must_use]
    pub fn uses_events(self) -> bool {
        !matches!(self, WaitStrategy::Spin)
    }
}

/// Period at which a waiting process runs its housekeeping check (deadline, dead peers).
pub const CHECK_PERIOD: Duration = Duration::from_millis(20);

/// The waiting side: a strategy and, unless spinning, the listener to sleep on.
pub struct Waiter<S: Service> {
    strategy: WaitStrategy,
    spin_budget: Duration,
    listener: Option<Listener<S>>,
}

impl<S: Service> Waiter<S> {
    /// A waiter on event service `wake` (ignored for `spin`).
    pub fn new(
        node: &Node<S>,
        strategy: WaitStrategy,
        spin_budget: Duration,
        wake: &str,
    ) -> Result<Self, String> {
        let listener = if strategy.uses_events() {
            let ev = crate::runtime::bus::open_event(node, wake)?;
            Some(
                ev.listener_builder()
                    .create()
                    .map_err(|e| format!("cannot create listener on `{wake}`: {e:?}"))?,
            )
        } else {
            None
        };
        Ok(Self {
            strategy,
            spin_budget,
            listener,
        })
    }

    /// Waits until `poll` yields a value; runs `check` every [`CHECK_PERIOD`] of waiting
    /// (an error from either ends the wait).
    pub fn wait<T, E>(
        &self,
        mut poll: impl FnMut() -> Result<Option<T>, E>,
        mut check: impl FnMut() -> Result<(), E>,
    ) -> Result<T, E> {
        if let Some(v) = poll()? {
            return Ok(v);
        }
        let start = Instant::now();
        let mut next_check = start + CHECK_PERIOD;
        let mut polls: u32 = 0;
        loop {
            let spinning = match self.strategy {
                WaitStrategy::Spin => true,
                WaitStrategy::Hybrid => start.elapsed() < self.spin_budget,
                WaitStrategy::Block => false,
            };
            match (&self.listener, spinning) {
                (Some(listener), false) => {
                    let _ = listener.timed_wait(|_| {}, CHECK_PERIOD);
                }
                _ => {
                    polls = polls.wrapping_add(1);
                    if polls.is_multiple_of(256) {
                        std::thread::yield_now();
                    } else {
                        core::hint::spin_loop();
                    }
                }
            }
            if let Some(v) = poll()? {
                return Ok(v);
            }
            if (polls.is_multiple_of(64) || !spinning) && Instant::now() >= next_check {
                check()?;
                next_check = Instant::now() + CHECK_PERIOD;
            }
        }
    }
}

/// The sending side: rings the receiver's event after publishing (no-op when spinning).
pub struct Doorbell<S: Service> {
    notifier: Option<Notifier<S>>,
}

impl<S: Service> Doorbell<S> {
    /// A doorbell on event service `wake` (nothing for `spin`).
    pub fn new(node: &Node<S>, strategy: WaitStrategy, wake: &str) -> Result<Self, String> {
        let notifier = if strategy.uses_events() {
            let ev = crate::runtime::bus::open_event(node, wake)?;
            Some(
                ev.notifier_builder()
                    .create()
                    .map_err(|e| format!("cannot create notifier on `{wake}`: {e:?}"))?,
            )
        } else {
            None
        };
        Ok(Self { notifier })
    }

    /// Wakes the receiver.
    pub fn ring(&self) -> Result<(), String> {
        match &self.notifier {
            Some(n) => n
                .notify()
                .map(|_| ())
                .map_err(|e| format!("notify failed: {e:?}")),
            None => Ok(()),
        }
    }
}
