//! Futex operations on the doorbell words of the run's segment (`segment.rs`). The
//! sender increments the word and wakes its waiters; a waiter sleeps only while the word still
//! has the value it read before its last poll, so a ring between poll and sleep is never lost.
//! Payloads stay in iceoryx2 samples; this only replaces the wake-up path, which costs
//! 7-8 us per hand-off through iceoryx2's default event against ~1.5 us for a bare futex
//! (measured on the 2-vCPU machines this was built on).

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

/// Bit 0 of a doorbell word: a waiter sleeps (or is about to) on it. The other bits count
/// rings, so a ring only makes the `FUTEX_WAKE` call when somebody may sleep.
const SLEEPER: u32 = 1;

/// Sets the sleeper bit of a word that still reads `seen` (its value before the caller's
/// last poll); false if a ring came in since (the caller polls again instead of sleeping).
pub fn arm(word: &AtomicU32, seen: u32) -> bool {
    seen & SLEEPER != 0
        || word
            .compare_exchange(seen, seen | SLEEPER, Ordering::AcqRel, Ordering::Acquire)
            .is_ok()
}

/// Sleeps while the word still reads `seen`, at most `timeout` (after [`arm`]).
pub fn wait(word: &AtomicU32, seen: u32, timeout: Duration) {
    if !arm(word, seen) {
        return;
    }
    let ts = libc::timespec {
        tv_sec: timeout.as_secs() as libc::time_t,
        tv_nsec: libc::c_long::from(timeout.subsec_nanos() as i32),
    };
    // SAFETY: FUTEX_WAIT on an aligned u32 in a shared mapping, with a valid timespec.
    unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr(),
            libc::FUTEX_WAIT,
            seen | SLEEPER,
            &ts as *const libc::timespec,
            0usize,
            0u32,
        );
    }
}

/// Bumps the word, clearing the sleeper bit; true if it was set (somebody may sleep).
pub fn bump(word: &AtomicU32) -> bool {
    let old = word
        .fetch_update(Ordering::AcqRel, Ordering::Relaxed, |v| {
            Some(v.wrapping_add(2) & !SLEEPER)
        })
        .unwrap_or_else(|v| v);
    old & SLEEPER != 0
}

/// Bumps the word and, if its sleeper bit was set, wakes every waiter.
pub fn ring(word: &AtomicU32) {
    if !bump(word) {
        return;
    }
    // SAFETY: FUTEX_WAKE on an aligned u32 in a shared mapping.
    unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr(),
            libc::FUTEX_WAKE,
            i32::MAX,
            0usize,
            0usize,
            0u32,
        );
    }
}

/// Arms the countdown of a barrier that waits for `n` acks (before its ticks go out).
pub fn arm_countdown(word: &AtomicU32, n: u32) {
    word.store(n, Ordering::Release);
}

/// Counts one ack down; true if it was the last one (or the count is off: armed for fewer,
/// or not armed), i.e. the acknowledging side should wake the scheduler. A wrong count
/// costs at most one timed wait of the scheduler, never a lost ack: it polls every ack.
pub fn count_down(word: &AtomicU32) -> bool {
    (word.fetch_sub(1, Ordering::AcqRel) as i32) <= 1
}
