//! Last-sample mailboxes: every participant copies each sample it publishes into a
//! shared-memory slot of its topic (`/dev/shm/<prefix>last_<topic>`, removed with
//! the run's other files), so a process that takes a role over (a swap or a crash
//! restart) finds its predecessor's last state and the inputs of the step in flight
//! without replay from iceoryx2, whose subscribers only see samples sent after they connect.
//!
//! A ring of [`MAILBOX_SLOTS`] slots per topic, chosen by stamp: a reader asking for stamp k
//! finds it while the writer (a leading plant of the same stage) already writes k+1, and the
//! recorder finds every step it may lag behind (at most [`crate::transport::protocol::RECORDER_LAG`]):
//! it records from here, so a recorder that replaces a dead one reads the steps its
//! predecessor had not recorded (iceoryx2 would not deliver them again). Each slot is
//! `[seq u64][stamp u64][sent u64][payload]`; `seq` is odd while the writer copies, `sent`
//! is set after the iceoryx2 send returned (a takeover then does not publish it again).

use crate::base::topic::Topic;
use crate::platform::shm::{map_named_shm, ShmError};
use crate::transport::protocol::RECORDER_LAG;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicU64, Ordering};

const HEADER: usize = 24;

/// Slots of a topic's mailbox: more than the recorder's lag plus the next-step state, so
/// stamp k stays until stamp k + [`MAILBOX_SLOTS`] is written, which the release gate holds
/// back until the recorder has recorded step k.
pub const MAILBOX_SLOTS: u64 = 2 * RECORDER_LAG;
const _: () = assert!(MAILBOX_SLOTS > RECORDER_LAG + 2);

/// The mailbox of one topic whose samples are `payload` bytes (a declared topic's, or the
/// bytes of a compiled one under [`Mailbox`]).
pub struct RawMailbox {
    base: *mut u8,
    size: usize,
    payload: usize,
}

// SAFETY: the mapping is shared memory accessed through atomics and whole-slot copies
// guarded by the sequence word.
unsafe impl Send for RawMailbox {}

/// Shared-memory object name of a topic's mailbox.
#[must_use]
pub fn mailbox_name(prefix: &str, topic: &str) -> String {
    format!("/{prefix}last_{}", topic.replace('/', "_"))
}

impl RawMailbox {
    fn slot_size(payload: usize) -> usize {
        (HEADER + payload).next_multiple_of(8)
    }

    /// Opens (or creates, zero-filled) the mailbox of `topic`, samples of `payload` bytes, in
    /// the run with iceoryx2 `prefix`. An empty prefix gives a private mailbox of this process
    /// (no file; in-process runs, where no process takes a role over).
    pub fn open(prefix: &str, topic: &str, payload: usize) -> Result<Self, ShmError> {
        let size = MAILBOX_SLOTS as usize * Self::slot_size(payload);
        if prefix.is_empty() {
            // SAFETY: an anonymous shared mapping of `size` bytes; the result is checked.
            let p = unsafe {
                libc::mmap(
                    core::ptr::null_mut(),
                    size,
                    libc::PROT_READ | libc::PROT_WRITE,
                    libc::MAP_SHARED | libc::MAP_ANONYMOUS,
                    -1,
                    0,
                )
            };
            if p == libc::MAP_FAILED {
                return Err(ShmError::Map {
                    name: "<anonymous>".to_string(),
                    source: std::io::Error::last_os_error(),
                });
            }
            return Ok(Self {
                base: p.cast(),
                size,
                payload,
            });
        }
        let base = map_named_shm(&mailbox_name(prefix, topic), size)?;
        Ok(Self {
            base,
            size,
            payload,
        })
    }

    /// Bytes of one sample.
    #[must_use]
    pub fn payload(&self) -> usize {
        self.payload
    }

    fn slot(&self, stamp: u64) -> *mut u8 {
        // SAFETY: the slot index is below MAILBOX_SLOTS, inside the mapping.
        unsafe {
            self.base
                .add((stamp % MAILBOX_SLOTS) as usize * Self::slot_size(self.payload))
        }
    }

    fn word(slot: *mut u8, i: usize) -> &'static AtomicU64 {
        // SAFETY: the three header words are 8-aligned (page-aligned mapping, 8-multiple
        // slots) and live as long as the mapping, which outlives every use here.
        unsafe { &*slot.add(8 * i).cast::<AtomicU64>() }
    }

    /// Copies the sample at `src` (`payload` bytes, stamped `stamp`) into the slot of its
    /// stamp, not yet marked sent (allocation-free).
    ///
    /// # Safety
    /// `src` points at `payload` readable bytes.
    pub unsafe fn write_from(&self, stamp: u64, src: *const u8) {
        let slot = self.slot(stamp);
        let seq = Self::word(slot, 0);
        let s = seq.load(Ordering::Relaxed);
        seq.store(s | 1, Ordering::Relaxed);
        std::sync::atomic::fence(Ordering::Release);
        Self::word(slot, 2).store(0, Ordering::Relaxed);
        Self::word(slot, 1).store(stamp, Ordering::Relaxed);
        // SAFETY: the payload region holds `payload` bytes after the header; the caller
        // vouches for `src`.
        unsafe { core::ptr::copy_nonoverlapping(src, slot.add(HEADER), self.payload) };
        seq.store((s | 1) + 1, Ordering::Release);
    }

    /// Copies `sample` (its stamp in its first 8 bytes) into the slot of its stamp.
    ///
    /// # Panics
    /// If `sample` is not `payload` bytes.
    pub fn write(&self, sample: &[u8]) {
        assert_eq!(sample.len(), self.payload, "a sample of the mailbox's size");
        let stamp = u64::from_ne_bytes(sample[..8].try_into().expect("a stamp"));
        // SAFETY: `sample` holds `payload` bytes.
        unsafe { self.write_from(stamp, sample.as_ptr()) };
    }

    /// Marks the sample stamped `stamp` as sent on the bus.
    pub fn mark_sent(&self, stamp: u64) {
        let slot = self.slot(stamp);
        if Self::word(slot, 1).load(Ordering::Acquire) == stamp {
            Self::word(slot, 2).store(1, Ordering::Release);
        }
    }

    /// Copies the sample stamped `stamp` to `dst` (`payload` bytes) and says whether it was
    /// sent, if the mailbox holds it; `dst` may be overwritten with a torn copy otherwise.
    ///
    /// # Safety
    /// `dst` points at `payload` writable bytes, for which any bit pattern is valid.
    pub unsafe fn read_to(&self, stamp: u64, dst: *mut u8) -> Option<bool> {
        let slot = self.slot(stamp);
        let seq = Self::word(slot, 0);
        for _ in 0..1000 {
            let before = seq.load(Ordering::Acquire);
            if before & 1 == 1 {
                std::thread::yield_now();
                continue;
            }
            if before == 0 || Self::word(slot, 1).load(Ordering::Acquire) != stamp {
                return None;
            }
            let sent = Self::word(slot, 2).load(Ordering::Acquire) == 1;
            // SAFETY: as in `write_from`; a torn copy is discarded by the sequence check below.
            unsafe { core::ptr::copy_nonoverlapping(slot.add(HEADER), dst, self.payload) };
            std::sync::atomic::fence(Ordering::Acquire);
            // SAFETY: `dst` holds at least the 8 stamp bytes just copied.
            let got = unsafe { dst.cast::<u64>().read_unaligned() };
            if seq.load(Ordering::Relaxed) == before && got == stamp {
                return Some(sent);
            }
        }
        None
    }

    /// As [`RawMailbox::read_to`] into `out` (`payload` bytes).
    ///
    /// # Panics
    /// If `out` is not `payload` bytes.
    pub fn read(&self, stamp: u64, out: &mut [u8]) -> Option<bool> {
        assert_eq!(out.len(), self.payload, "a buffer of the mailbox's size");
        // SAFETY: `out` holds `payload` writable bytes.
        unsafe { self.read_to(stamp, out.as_mut_ptr()) }
    }
}

impl Drop for RawMailbox {
    fn drop(&mut self) {
        // SAFETY: unmapping our own mapping.
        unsafe { libc::munmap(self.base.cast(), self.size) };
    }
}

/// The mailbox of one topic of type `T`.
pub struct Mailbox<T: Topic> {
    raw: RawMailbox,
    _t: PhantomData<T>,
}

impl<T: Topic> Mailbox<T> {
    /// Opens (or creates) the mailbox of `topic` (see [`RawMailbox::open`]).
    pub fn open(prefix: &str, topic: &str) -> Result<Self, ShmError> {
        Ok(Self {
            raw: RawMailbox::open(prefix, topic, core::mem::size_of::<T>())?,
            _t: PhantomData,
        })
    }

    /// Copies `sample` into the slot of its stamp, not yet marked sent (allocation-free).
    pub fn write(&self, sample: &T) {
        // SAFETY: `sample` is a `T` of `size_of::<T>()` bytes, the mailbox's payload.
        unsafe {
            self.raw
                .write_from(sample.stamp(), core::ptr::from_ref(sample).cast::<u8>());
        }
    }

    /// Marks the sample stamped `stamp` as sent on the bus.
    pub fn mark_sent(&self, stamp: u64) {
        self.raw.mark_sent(stamp);
    }

    /// The sample stamped `stamp` and whether it was sent, if the mailbox holds it.
    #[must_use]
    pub fn read(&self, stamp: u64) -> Option<(T, bool)> {
        let mut out = T::default();
        // SAFETY: `out` is a `T` (plain data: every bit pattern of its fields is valid but a
        // `bool`'s, which only a sample the bus checked reaches the mailbox with).
        let sent = unsafe {
            self.raw
                .read_to(stamp, core::ptr::from_mut(&mut out).cast::<u8>())
        }?;
        Some((out, sent))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::topic! {
        /// A test topic of one float.
        pub struct Reference = "test::Reference/v1/0000000000000000" {
            /// A float.
            tanker_airspeed_cmd_mps: f64 = "1",
        }
    }

    fn sample(stamp: u64, x: f64) -> Reference {
        let mut r = Reference::default();
        r.set_stamp(stamp);
        r.tanker_airspeed_cmd_mps = x;
        r
    }

    #[test]
    fn the_ring_keeps_k_while_later_stamps_are_written_and_sent_is_tracked() {
        let prefix = format!("lsmbtest{}_", std::process::id());
        let a = Mailbox::<Reference>::open(&prefix, "unit/topic").unwrap();
        let b = Mailbox::<Reference>::open(&prefix, "unit/topic").unwrap();
        assert!(b.read(0).is_none(), "a fresh mailbox holds nothing");
        a.write(&sample(7, 1.5));
        assert_eq!(
            b.read(7).map(|(s, sent)| (s.tanker_airspeed_cmd_mps, sent)),
            Some((1.5, false))
        );
        a.mark_sent(7);
        a.write(&sample(8, 2.5));
        assert_eq!(
            b.read(7)
                .map(|(s, sent)| (s.tanker_airspeed_cmd_mps.to_bits(), sent)),
            Some((1.5f64.to_bits(), true))
        );
        assert_eq!(b.read(8).map(|(_, sent)| sent), Some(false));
        for k in 9..7 + MAILBOX_SLOTS {
            a.write(&sample(k, 3.5));
        }
        assert!(
            b.read(7).is_some(),
            "stamp 7 stays until its slot comes round"
        );
        a.write(&sample(7 + MAILBOX_SLOTS, 3.5));
        assert!(b.read(7).is_none(), "stamp 7 + slots took the slot of 7");
        assert!(b.read(8 + MAILBOX_SLOTS).is_none());
        let private = Mailbox::<Reference>::open("", "unit/topic").unwrap();
        assert!(
            private.read(9).is_none(),
            "a private mailbox shares nothing"
        );
        let _ = std::fs::remove_file(format!("/dev/shm{}", mailbox_name(&prefix, "unit/topic")));
    }
}
