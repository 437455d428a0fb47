//! The run's segment of step words (`/dev/shm/<prefix>doorbells`, removed with the run's
//! other files): the doorbell words the futex and event waits sleep on, the ack countdown,
//! the stamp words of the dataflow (release gate, one per topic, completed, declined), one
//! lane per role, and the table of claimed wake names. See [`crate::dataflow`] for what the
//! words mean.

use crate::platform::shm::{map_named_shm, ShmError};
use crate::transport::words::{StepWords, Word};
use crossbeam::utils::CachePadded;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};

/// Version of this segment's layout and of the meaning of its words; raised with every
/// change of either (2: the release gate counts 56 bits; 3: lanes cache-padded).
pub const LAYOUT_VERSION: u32 = 3;

/// Number of doorbell words (wake names hash into them; a collision only wakes one waiter
/// more, who re-polls and sleeps again).
const WORDS: usize = 1024;
/// Stamp words (`u64`) after the countdown line: [`TICKED`], then one per topic.
pub const STAMP_WORDS: usize = 64;
/// The release gate: k + 1 once step k is released (low 56 bits) and how far above it the
/// horizon lies, below which participants release steps themselves (high 8 bits).
pub const TICKED: usize = 0;
/// The stamp word holding k + 1 once every role has acknowledged step k.
pub const COMPLETED: usize = STAMP_WORDS - 1;
/// The stamp word holding k + 1 when the last participant of step k did not release step
/// k + 1 below the horizon (the recorder lagged): the scheduler takes the boundary.
pub const DECLINED: usize = STAMP_WORDS - 2;
/// Role lanes after the stamp words, each padded to its own cache lines
/// ([`CachePadded`]: 128 bytes on x86_64, where the spatial prefetcher pulls lines in
/// pairs, so that two roles' lanes never share a pair), in the scheduler's slot order.
pub const LANES: usize = 32;
const LANE_STRIDE: usize = std::mem::size_of::<CachePadded<Lane>>();
const STAMPS_AT: usize = WORDS * 4 + 64;
const LANES_AT: usize = (STAMPS_AT + STAMP_WORDS * 8).next_multiple_of(LANE_STRIDE);
/// The doorbell words, one cache line holding the ack countdown (outside the hashed range,
/// so no ring ever touches it), the stamp words, then the role lanes.
/// Wake names claimed so far (FNV-1a hash, 0 = free), one per doorbell word in use: a name
/// gets a word of its own (no two waiters share one by a hash collision).
const NAMES: usize = 64;
const NAMES_AT: usize = LANES_AT + LANES * LANE_STRIDE;
const SIZE: usize = NAMES_AT + NAMES * 8;

/// The step hand-off words of one role (see [`crate::dataflow`]).
#[repr(C)]
pub struct Lane {
    /// Epoch of the bound process (low 32 bits) and of its shadow + 1 (high 32 bits, 0: none).
    pub bound: AtomicU64,
    /// k + 1 once the bound process has acknowledged step k.
    pub acked: AtomicU64,
    /// k + 1 once the shadow has acknowledged step k.
    pub shadow_acked: AtomicU64,
    /// Tick messages the scheduler has sent the role (bumped after each send): a waiting
    /// process looks at its tick queue only when this moved.
    pub ticks_sent: AtomicU64,
    /// Ack messages the role's processes have sent (bumped after each send): the scheduler
    /// looks at the role's ack queue only when this moved.
    pub acks_sent: AtomicU64,
}

/// A mapping of the run's doorbell segment.
pub struct StepSegment {
    base: *mut AtomicU32,
}

// SAFETY: the mapping is only accessed through atomics.
unsafe impl Send for StepSegment {}

impl StepSegment {
    /// Opens (or creates, zero-filled) the doorbell segment of the run with iceoryx2 `prefix`.
    pub fn open(prefix: &str) -> Result<Self, ShmError> {
        let name = format!("/{prefix}doorbells");
        let base = map_named_shm(&name, SIZE)?;
        let segment = Self { base: base.cast() };
        // The first process of the run stamps the layout version; every other checks it (a
        // participant built from another version of the bus, a stale C ABI library, say,
        // would read the words otherwise).
        let version = segment.version();
        match version.compare_exchange(0, LAYOUT_VERSION, Ordering::AcqRel, Ordering::Acquire) {
            Ok(_) => Ok(segment),
            Err(v) if v == LAYOUT_VERSION => Ok(segment),
            Err(v) => Err(ShmError::Layout {
                name,
                found: v,
                ours: LAYOUT_VERSION,
            }),
        }
    }

    /// The layout version word (in the countdown's cache line).
    fn version(&self) -> &AtomicU32 {
        // SAFETY: word WORDS + 2 is in the trailing cache line, inside the mapping.
        unsafe { &*self.base.add(WORDS + 2) }
    }

    /// The word index of a wake name: the first free or matching entry of the name table
    /// from its FNV-1a hash (claimed with a compare-and-swap, so every process of the run finds
    /// the same word and no other name shares it); past a full table, the hash modulo the
    /// word count (a shared word only wakes one waiter more, who polls and sleeps again).
    #[must_use]
    pub fn index(&self, wake: &str) -> usize {
        let h = wake.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
        }) | 1;
        for p in 0..NAMES {
            let i = (h as usize).wrapping_add(p) % NAMES;
            // SAFETY: entry i < NAMES of the name table, 8-aligned, inside the mapping.
            let entry = unsafe {
                &*self
                    .base
                    .cast::<u8>()
                    .add(NAMES_AT + 8 * i)
                    .cast::<AtomicU64>()
            };
            match entry.compare_exchange(0, h, Ordering::AcqRel, Ordering::Acquire) {
                Ok(_) => return i,
                Err(cur) if cur == h => return i,
                Err(_) => {}
            }
        }
        NAMES + (h % (WORDS - NAMES) as u64) as usize
    }

    /// The word at `index` (taken modulo the word count).
    #[must_use]
    pub fn word(&self, index: usize) -> &AtomicU32 {
        // SAFETY: index % WORDS is inside the mapping, which lives as long as self.
        unsafe { &*self.base.add(index % WORDS) }
    }

    /// Stamp word `i` (< [`STAMP_WORDS`]; see [`crate::dataflow`]).
    #[must_use]
    pub fn stamp(&self, i: usize) -> &AtomicU64 {
        assert!(i < STAMP_WORDS, "stamp word {i} of {STAMP_WORDS}");
        // SAFETY: 8-aligned (page-aligned mapping, offset STAMPS_AT) and inside it.
        unsafe {
            &*self
                .base
                .cast::<u8>()
                .add(STAMPS_AT + 8 * i)
                .cast::<AtomicU64>()
        }
    }

    /// The lane of scheduler slot `i` (< [`LANES`]).
    #[must_use]
    pub fn lane(&self, i: usize) -> &Lane {
        assert!(i < LANES, "lane {i} of {LANES}");
        // SAFETY: aligned (page-aligned mapping, LANES_AT and the stride multiples of the
        // padding's alignment), inside it; Lane is five atomics, valid for any bit pattern
        // (zero-filled at creation).
        unsafe {
            &*self
                .base
                .cast::<u8>()
                .add(LANES_AT + LANE_STRIDE * i)
                .cast::<CachePadded<Lane>>()
        }
    }

    /// The scheduler's ack countdown: the acks the open barrier still waits for.
    #[must_use]
    pub fn countdown(&self) -> &AtomicU32 {
        // SAFETY: word WORDS is the first of the trailing cache line, inside the mapping.
        unsafe { &*self.base.add(WORDS) }
    }

    /// The count the countdown was last armed with (a participant releasing the next step
    /// arms it again with the same count).
    #[must_use]
    pub fn armed(&self) -> &AtomicU32 {
        // SAFETY: word WORDS + 1 is in the trailing cache line, inside the mapping.
        unsafe { &*self.base.add(WORDS + 1) }
    }
}

impl Drop for StepSegment {
    fn drop(&mut self) {
        // SAFETY: unmapping our own mapping.
        unsafe { libc::munmap(self.base.cast(), SIZE) };
    }
}

impl StepSegment {
    fn atomic(&self, w: Word) -> (&AtomicU64, bool) {
        match w {
            Word::Gate => (self.stamp(TICKED), true),
            Word::Stamp(i) => (self.stamp(i), true),
            Word::Completed => (self.stamp(COMPLETED), true),
            Word::Declined => (self.stamp(DECLINED), true),
            Word::Bound(i) => (&self.lane(i).bound, false),
            Word::Acked(i) => (&self.lane(i).acked, false),
            Word::ShadowAcked(i) => (&self.lane(i).shadow_acked, false),
            Word::TicksSent(i) => (&self.lane(i).ticks_sent, false),
            Word::AcksSent(i) => (&self.lane(i).acks_sent, false),
        }
    }
}

impl StepWords for StepSegment {
    fn load(&self, w: Word) -> u64 {
        let (a, seq) = self.atomic(w);
        a.load(if seq {
            Ordering::SeqCst
        } else {
            Ordering::Acquire
        })
    }

    fn store(&self, w: Word, value: u64) {
        let (a, seq) = self.atomic(w);
        a.store(
            value,
            if seq {
                Ordering::SeqCst
            } else {
                Ordering::Release
            },
        );
    }

    fn fetch_max(&self, w: Word, value: u64) {
        let (a, seq) = self.atomic(w);
        a.fetch_max(
            value,
            if seq {
                Ordering::SeqCst
            } else {
                Ordering::AcqRel
            },
        );
    }

    fn fetch_add(&self, w: Word, value: u64) -> u64 {
        let (a, seq) = self.atomic(w);
        a.fetch_add(
            value,
            if seq {
                Ordering::SeqCst
            } else {
                Ordering::AcqRel
            },
        )
    }

    fn compare_exchange(&self, w: Word, current: u64, new: u64) -> Result<u64, u64> {
        let (a, _) = self.atomic(w);
        a.compare_exchange(current, new, Ordering::SeqCst, Ordering::SeqCst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A process of another layout version is refused the run's segment, naming both.
    #[test]
    fn a_segment_of_another_layout_version_is_refused_naming_both() {
        let prefix = format!("lssegtest{}_", std::process::id());
        let first = StepSegment::open(&prefix).unwrap();
        assert!(StepSegment::open(&prefix).is_ok(), "the same version opens");
        first.version().store(LAYOUT_VERSION + 7, Ordering::Release);
        let err = StepSegment::open(&prefix)
            .err()
            .expect("another version is refused");
        let text = err.to_string();
        assert!(
            text.contains(&format!("layout version {}", LAYOUT_VERSION + 7))
                && text.contains(&format!("speaks version {LAYOUT_VERSION}")),
            "{text}"
        );
        drop(first);
        let _ = std::fs::remove_file(format!("/dev/shm/{prefix}doorbells"));
    }
}
