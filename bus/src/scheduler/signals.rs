//! The scheduler's signals: SIGTERM ends the run in order (the launcher sends it); SIGINT and
//! SIGHUP are the launcher's (Ctrl-C and a closed terminal reach every process of the group).

use std::sync::atomic::{AtomicBool, Ordering};

/// Set by SIGTERM; checked while waiting.
static TERMINATE: AtomicBool = AtomicBool::new(false);

extern "C" fn on_terminate(_: libc::c_int) {
    TERMINATE.store(true, Ordering::SeqCst);
}

/// Installs the SIGTERM handler (and ignores SIGINT and SIGHUP: the launcher owns them).
pub fn install_signal_handlers() {
    // SAFETY: the handler only stores to an atomic.
    unsafe {
        libc::signal(
            libc::SIGTERM,
            on_terminate as *const () as libc::sighandler_t,
        );
        libc::signal(libc::SIGINT, libc::SIG_IGN);
        libc::signal(libc::SIGHUP, libc::SIG_IGN);
    }
}

/// True once SIGTERM arrived.
#[must_use]
pub fn terminated() -> bool {
    TERMINATE.load(Ordering::SeqCst)
}
