//! Cooperative cancellation of long work (Ctrl-C from Python).
//!
//! Long loops (multigrid iterations, time steps, Monte Carlo batches) call [`check`]
//! between iterations; the bindings set the flag with [`request`] when Python receives
//! `SIGINT` and clear it with [`reset`] before the next call. A cancelled computation
//! returns [`SfrError::Interrupted`] and leaves no partial result behind.
//!
//! The flag is process-wide (Monte Carlo batches check it on rayon's threads), so it
//! is exercised from Python (`tests/test_interrupt.py`, one call at a time) rather than
//! by Rust unit tests, which run concurrently and would see each other's requests.

use crate::error::{Result, SfrError};
use std::sync::atomic::{AtomicBool, Ordering};

static CANCEL: AtomicBool = AtomicBool::new(false);

/// Asks every running computation to stop at its next check.
pub fn request() {
    CANCEL.store(true, Ordering::SeqCst);
}

/// Clears a cancellation request.
pub fn reset() {
    CANCEL.store(false, Ordering::SeqCst);
}

/// Whether a cancellation was requested.
pub fn requested() -> bool {
    CANCEL.load(Ordering::Relaxed)
}

/// `Err(SfrError::Interrupted)` if a cancellation was requested.
#[inline]
pub fn check() -> Result<()> {
    if requested() {
        Err(SfrError::Interrupted)
    } else {
        Ok(())
    }
}

static DONE: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
static TOTAL: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Starts progress reporting of a long computation of `total` units (walks, steps).
/// Like the cancellation flag the counters are process-wide: they serve a progress bar.
pub fn progress_start(total: u64) {
    DONE.store(0, Ordering::SeqCst);
    TOTAL.store(total, Ordering::SeqCst);
}

/// Records `n` more units done.
pub fn progress_add(n: u64) {
    DONE.fetch_add(n, Ordering::Relaxed);
}

/// `(done, total)` of the current computation.
pub fn progress() -> (u64, u64) {
    (DONE.load(Ordering::Relaxed), TOTAL.load(Ordering::Relaxed))
}
