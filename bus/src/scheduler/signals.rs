//! The scheduler's signals: SIGTERM ends the run in order (the launcher sends it); SIGINT is
//! the launcher's (Ctrl-C reaches every process of the terminal's group).

use std::sync::atomic::{AtomicBool, Ordering};

/// Set by SIGTERM; checked while waiting.
pub static TERMINATE: AtomicBool = AtomicBool::new(false);

extern "C" fn on_terminate(_: libc::c_int) {
    TERMINATE.store(true, Ordering::SeqCst);
}

/// Installs the SIGTERM handler (and ignores SIGINT: the launcher owns Ctrl-C).
pub fn install_signal_handlers() {
    // SAFETY: the handler only stores to an atomic.
    unsafe {
        libc::signal(
            libc::SIGTERM,
            on_terminate as *const () as libc::sighandler_t,
        );
        libc::signal(libc::SIGINT, libc::SIG_IGN);
    }
}

/// True once SIGTERM arrived.
#[must_use]
pub fn terminated() -> bool {
    TERMINATE.load(Ordering::SeqCst)
}
