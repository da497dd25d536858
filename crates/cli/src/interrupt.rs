//! Ctrl-C (SIGINT): the first one asks the command to stop cleanly (finished sweep runs are kept,
//! `.partial` files stay, one line on stderr, exit 130); a second one kills the process.

use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The exit code of a command stopped by SIGINT (128 + 2, as shells report it).
pub const EXIT_CODE: u8 = 130;

#[cfg(unix)]
extern "C" fn on_sigint(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
    // a second Ctrl-C gets the default action (the process ends at once)
    // SAFETY: signal() with SIG_DFL is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, libc::SIG_DFL);
    }
}

/// Catch SIGINT (call once, before the work starts).
pub fn install() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic and resets the disposition.
    unsafe {
        libc::signal(libc::SIGINT, on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t);
    }
}

/// Whether SIGINT has arrived (or [`request`] was called).
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Ask the command to stop as if SIGINT had arrived (`AEROARM_TEST_INTERRUPT_AFTER`, tests).
pub fn request() {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// `AEROARM_TEST_INTERRUPT_AFTER=N` (tests only): a sweep behaves as if interrupted once N runs
/// have finished in this process.
pub fn test_stop_after() -> Option<usize> {
    std::env::var("AEROARM_TEST_INTERRUPT_AFTER").ok()?.parse().ok()
}

/// A recorder that fails once SIGINT has arrived, so that a run stops at its next row (planar
/// rows, or the 3-D runner's with `R = Row3`).
pub struct Interruptible<'a, R = aeroarm_sim::runner::Row>(pub &'a mut dyn aeroarm_sim::runner::Recorder<R>);

impl<R> aeroarm_sim::runner::Recorder<R> for Interruptible<'_, R> {
    fn record(&mut self, row: &R) -> std::io::Result<()> {
        if interrupted() {
            return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted (SIGINT)"));
        }
        self.0.record(row)
    }
}
