//! Per-process step statistics for `top`: each participant process keeps, in a small named
//! shared-memory object of its own (`/dev/shm/<prefix>stats.<role>.<epoch>`), its pid, the
//! steps it ran, its waits (the times it found nothing to do and waited to be woken) and a
//! histogram of its step cost (log-linear: 4 buckets per power of two of ns, about 19 %
//! wide). One writer per object; each update is a few relaxed stores, no allocation, and
//! nothing of it reaches a record. `top` maps the objects read-only and never creates one.

use crate::platform::shm::{map_named_shm, ShmError};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Histogram buckets: 4 per power of two up to 2^48 ns.
pub const BUCKETS: usize = 4 * 48;
const MAGIC: u64 = 0x6c6f_636b_7374_6174; // "lockstat"

/// The shared words of one process.
#[repr(C)]
pub struct StatWords {
    magic: AtomicU64,
    /// Process id.
    pub pid: AtomicU64,
    /// Steps run.
    pub steps: AtomicU64,
    /// Waits that found nothing to do.
    pub waits: AtomicU64,
    /// Sum of step costs, ns.
    pub busy_ns: AtomicU64,
    /// Step cost histogram ([`bucket_of`]).
    pub hist: [AtomicU64; BUCKETS],
}

/// The object name of a role's statistics.
#[must_use]
pub fn stats_name(prefix: &str, role: &str, epoch: u32) -> String {
    format!("/{prefix}stats.{role}.{epoch}")
}

/// The bucket of a cost of `ns` nanoseconds.
#[must_use]
pub fn bucket_of(ns: u64) -> usize {
    if ns < 4 {
        return ns as usize;
    }
    let octave = 63 - ns.leading_zeros() as usize; // floor(log2 ns) >= 2
    let sub = ((ns >> (octave - 2)) & 3) as usize;
    (octave * 4 + sub).min(BUCKETS - 1)
}

/// The middle of bucket `b`, ns.
#[must_use]
pub fn bucket_mid_ns(b: usize) -> f64 {
    if b < 4 {
        return b as f64;
    }
    let (octave, sub) = (b / 4, b % 4);
    let lo = (1u64 << octave) as f64 * (1.0 + sub as f64 / 4.0);
    lo * (1.0 + 0.125)
}

/// The `q` quantile (0..1) of a histogram, ns (None when empty).
#[must_use]
pub fn quantile_ns(hist: &[u64], q: f64) -> Option<f64> {
    let total: u64 = hist.iter().sum();
    if total == 0 {
        return None;
    }
    let rank = (q * total as f64).ceil().max(1.0) as u64;
    let mut seen = 0;
    for (b, n) in hist.iter().enumerate() {
        seen += n;
        if seen >= rank {
            return Some(bucket_mid_ns(b));
        }
    }
    None
}

/// A process's statistics, written by the process itself.
pub struct StepStats {
    words: *mut StatWords,
}

// SAFETY: the mapping lives as long as the process; only atomics are accessed through it.
unsafe impl Send for StepStats {}

impl StepStats {
    /// Creates (or reopens) the statistics of `role` at `epoch` in the run with `prefix`.
    pub fn create(prefix: &str, role: &str, epoch: u32) -> Result<Self, ShmError> {
        let p = map_named_shm(
            &stats_name(prefix, role, epoch),
            core::mem::size_of::<StatWords>(),
        )?;
        let words = p.cast::<StatWords>();
        // SAFETY: a fresh (zero-filled) or earlier mapping of a StatWords of this size.
        let w = unsafe { &*words };
        w.pid
            .store(u64::from(std::process::id()), Ordering::Relaxed);
        w.magic.store(MAGIC, Ordering::Release);
        Ok(Self { words })
    }

    fn words(&self) -> &StatWords {
        // SAFETY: mapped in `create`, never unmapped.
        unsafe { &*self.words }
    }

    /// One step ran from `began` until now; `waits` is the process's wait count so far.
    pub fn stepped(&self, began: Instant, waits: u64) {
        let ns = began.elapsed().as_nanos() as u64;
        let w = self.words();
        // One writer: loads and stores, no read-modify-write needed.
        let add = |a: &AtomicU64, v: u64| a.store(a.load(Ordering::Relaxed) + v, Ordering::Relaxed);
        add(&w.hist[bucket_of(ns)], 1);
        add(&w.busy_ns, ns);
        w.waits.store(waits, Ordering::Relaxed);
        add(&w.steps, 1);
    }
}

/// A snapshot of a process's statistics, read by `top`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StatsSnapshot {
    /// Process id.
    pub pid: u64,
    /// Steps run.
    pub steps: u64,
    /// Waits.
    pub waits: u64,
    /// Sum of step costs, ns.
    pub busy_ns: u64,
    /// Step cost histogram.
    pub hist: Vec<u64>,
}

impl StatsSnapshot {
    /// Reads the statistics of `role` at `epoch`, if the process made them (the object is
    /// opened, never created).
    #[must_use]
    pub fn read(prefix: &str, role: &str, epoch: u32) -> Option<Self> {
        let name = std::ffi::CString::new(stats_name(prefix, role, epoch)).ok()?;
        let size = core::mem::size_of::<StatWords>();
        // SAFETY: open without O_CREAT, map read-only the size the writer made, unmap after
        // copying the words out.
        unsafe {
            let fd = libc::shm_open(name.as_ptr(), libc::O_RDONLY, 0);
            if fd < 0 {
                return None;
            }
            let p = libc::mmap(
                core::ptr::null_mut(),
                size,
                libc::PROT_READ,
                libc::MAP_SHARED,
                fd,
                0,
            );
            libc::close(fd);
            if p == libc::MAP_FAILED {
                return None;
            }
            let w = &*p.cast::<StatWords>();
            let snap = (w.magic.load(Ordering::Acquire) == MAGIC).then(|| Self {
                pid: w.pid.load(Ordering::Relaxed),
                steps: w.steps.load(Ordering::Relaxed),
                waits: w.waits.load(Ordering::Relaxed),
                busy_ns: w.busy_ns.load(Ordering::Relaxed),
                hist: w.hist.iter().map(|h| h.load(Ordering::Relaxed)).collect(),
            });
            libc::munmap(p, size);
            snap
        }
    }

    /// What happened between `earlier` and `self`.
    #[must_use]
    pub fn since(&self, earlier: &Self) -> Self {
        Self {
            pid: self.pid,
            steps: self.steps.saturating_sub(earlier.steps),
            waits: self.waits.saturating_sub(earlier.waits),
            busy_ns: self.busy_ns.saturating_sub(earlier.busy_ns),
            hist: self
                .hist
                .iter()
                .zip(&earlier.hist)
                .map(|(a, b)| a.saturating_sub(*b))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_are_monotonic_and_quantiles_land_in_the_right_one() {
        let mut last = 0;
        for ns in 1..100_000u64 {
            let b = bucket_of(ns);
            assert!(b >= last);
            last = b;
            // The bucket's middle is within 25 % of any value in it.
            let mid = bucket_mid_ns(b);
            assert!(
                (mid - ns as f64).abs() <= 0.25 * ns as f64 + 1.0,
                "{ns}: {mid}"
            );
        }
        let mut hist = vec![0u64; BUCKETS];
        hist[bucket_of(1000)] = 90;
        hist[bucket_of(50_000)] = 10;
        let p50 = quantile_ns(&hist, 0.5).unwrap();
        let p99 = quantile_ns(&hist, 0.99).unwrap();
        assert!((p50 - 1000.0).abs() < 250.0, "{p50}");
        assert!((p99 - 50_000.0).abs() < 12_500.0, "{p99}");
        assert_eq!(quantile_ns(&[0; 4], 0.5), None);
    }
}
