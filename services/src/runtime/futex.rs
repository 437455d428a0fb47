//! A futex doorbell: one `u32` word per wake name in a shared-memory segment of the run
//! (`/dev/shm/<prefix>refuel_doorbells`, removed with the run's other files). The sender
//! increments the word and wakes its waiters; a waiter sleeps only while the word still has
//! the value it read before its last poll, so a ring between poll and sleep is never lost.
//! Payloads stay in iceoryx2 samples; this only replaces the wake-up path, which costs
//! 7-8 us per hand-off through iceoryx2's default event against ~1.5 us for a bare futex
//! (DESIGN.md, measured on these machines).

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

/// Number of doorbell words (wake names hash into them; a collision only wakes one waiter
/// more, who re-polls and sleeps again).
const WORDS: usize = 1024;
const SIZE: usize = WORDS * 4;

/// A mapping of the run's doorbell segment.
pub struct DoorbellSegment {
    base: *mut AtomicU32,
}

// SAFETY: the mapping is only accessed through atomics.
unsafe impl Send for DoorbellSegment {}

/// Opens (or creates, zero-filled) the POSIX shared-memory object `name` (`/<prefix>...`),
/// grows it to `size` bytes (idempotent: every opener does it) and maps it shared,
/// read-write. The doorbell segment and the per-topic mailboxes both use it.
pub fn map_named_shm(name: &str, size: usize) -> Result<*mut u8, String> {
    let name = std::ffi::CString::new(name).map_err(|e| e.to_string())?;
    // SAFETY: plain POSIX shared memory calls on a name of this run; results are checked.
    unsafe {
        let fd = libc::shm_open(name.as_ptr(), libc::O_CREAT | libc::O_RDWR, 0o600);
        if fd < 0 {
            return Err(format!(
                "shm_open {name:?}: {}",
                std::io::Error::last_os_error()
            ));
        }
        if libc::ftruncate(fd, size as libc::off_t) != 0 {
            let e = std::io::Error::last_os_error();
            libc::close(fd);
            return Err(format!("ftruncate {name:?}: {e}"));
        }
        let p = libc::mmap(
            core::ptr::null_mut(),
            size,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_SHARED,
            fd,
            0,
        );
        libc::close(fd);
        if p == libc::MAP_FAILED {
            return Err(format!(
                "mmap {name:?}: {}",
                std::io::Error::last_os_error()
            ));
        }
        Ok(p.cast())
    }
}

impl DoorbellSegment {
    /// Opens (or creates, zero-filled) the doorbell segment of the run with iceoryx2 `prefix`.
    pub fn open(prefix: &str) -> Result<Self, String> {
        let base = map_named_shm(&format!("/{prefix}refuel_doorbells"), SIZE)?;
        Ok(Self { base: base.cast() })
    }

    /// The word index of a wake name (FNV-1a of the name, modulo the word count).
    #[must_use]
    pub fn index(wake: &str) -> usize {
        let h = wake.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
        });
        (h % WORDS as u64) as usize
    }

    /// The word at `index` (taken modulo the word count).
    #[must_use]
    pub fn word(&self, index: usize) -> &AtomicU32 {
        // SAFETY: index % WORDS is inside the mapping, which lives as long as self.
        unsafe { &*self.base.add(index % WORDS) }
    }
}

impl Drop for DoorbellSegment {
    fn drop(&mut self) {
        // SAFETY: unmapping our own mapping.
        unsafe { libc::munmap(self.base.cast(), SIZE) };
    }
}

/// Sleeps while `word == expected`, at most `timeout`.
pub fn wait(word: &AtomicU32, expected: u32, timeout: Duration) {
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
            expected,
            &ts as *const libc::timespec,
            0usize,
            0u32,
        );
    }
}

/// Bumps the word and wakes every waiter on it.
pub fn ring(word: &AtomicU32) {
    word.fetch_add(1, Ordering::Release);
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
