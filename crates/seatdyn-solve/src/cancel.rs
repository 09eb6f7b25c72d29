//! Cancellation of long work, for the whole process: a front end requests it (the
//! command line on SIGINT, the Python module when a signal handler raises), and the
//! work checks it where it can stop cleanly: every integration step
//! ([`crate::SolveError::Cancelled`]), every optimizer generation before its
//! checkpoint, every FE and co-simulation step. Work that stops so returns an error;
//! nothing treats it as a failed point or a penalty, and nothing half-done is written.
//!
//! One flag for the process, not a token per call (as polars does): a Ctrl-C stops
//! every computation running, whichever thread started it.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks every running computation to stop at its next check.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Withdraws a request, once the work it stopped has returned.
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Whether a stop was asked for (one relaxed load: cheap enough for every step).
#[inline]
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}
