//! Raw Linux futex wait and wake on an `AtomicU32`.
//!
//! The shared (non-private) operations, so the word may live in a `MAP_SHARED` segment seen
//! by several processes.

use std::sync::atomic::AtomicU32;

/// Sleeps while `word == expected` (`FUTEX_WAIT`), returning on a wake, a signal, a spurious
/// wake-up, or at once if the word already differs. The caller re-checks the word.
pub fn wait(word: &AtomicU32, expected: u32) {
    // SAFETY: `word` is a valid, aligned u32 for the duration of the call; a null timeout
    // means no timeout. The result is ignored on purpose: EAGAIN (value differs) and EINTR
    // are both "re-check the word".
    unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr(),
            libc::FUTEX_WAIT,
            expected,
            std::ptr::null::<libc::timespec>(),
            std::ptr::null::<u32>(),
            0u32,
        );
    }
}

/// Wakes at most one waiter on `word` (`FUTEX_WAKE`); returns how many were woken.
pub fn wake_one(word: &AtomicU32) -> i64 {
    // SAFETY: `word` is a valid, aligned u32; FUTEX_WAKE only reads its address.
    unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr(),
            libc::FUTEX_WAKE,
            1u32,
            std::ptr::null::<libc::timespec>(),
            std::ptr::null::<u32>(),
            0u32,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::Ordering;
    use std::sync::Arc;

    #[test]
    fn wait_returns_at_once_when_the_word_differs() {
        let word = AtomicU32::new(7);
        wait(&word, 8); // would block forever if the kernel did not compare
        assert_eq!(word.load(Ordering::Acquire), 7);
    }

    #[test]
    fn wake_releases_a_waiting_thread() {
        let word = Arc::new(AtomicU32::new(0));
        let waiter = {
            let word = Arc::clone(&word);
            std::thread::spawn(move || {
                while word.load(Ordering::Acquire) == 0 {
                    wait(&word, 0);
                }
                word.load(Ordering::Acquire)
            })
        };
        std::thread::sleep(std::time::Duration::from_millis(20));
        word.store(5, Ordering::Release);
        wake_one(&word);
        assert_eq!(waiter.join().unwrap(), 5);
    }
}
