//! Cooperative cancellation and progress of long work, one [`Token`] per call.
//!
//! A [`Token`] is a cheap handle (an `Arc`) holding a cancelled flag, progress counters
//! `(done, total)` and an optional parent: a token is cancelled when it or any of its
//! ancestors is. Work runs with a token *current on its thread* ([`with_token`]); long
//! loops (multigrid iterations and levels, time steps, marched rows, assembly blocks,
//! Monte Carlo batches) call the free functions [`check`] / [`requested`] and report
//! with [`progress_start`] / [`progress_add`], which act on the current thread's token.
//! A thread with no token is never cancelled and its progress is dropped, so library
//! users (and the Rust tests) need no set-up.
//!
//! The thread-local does not follow work onto rayon's threads: a parallel loop captures
//! `let tok = cancel::current();` outside its closure and checks `tok` inside.
//!
//! A cancelled computation returns [`SfrError::Interrupted`] and leaves no partial result
//! behind. Work that cannot check (faer's sparse LU) runs through [`abandonable`]: on a
//! detached thread owning its inputs, so that a cancelled caller returns at once and the
//! thread finishes and frees its data by itself.
//!
//! The Python bindings make one token per call, a child of the caller's inherited token
//! (`sfr._cancel`): Ctrl-C or a raising progress callback cancels only that call and
//! the work it started (a sweep's workers), never another thread's calls.

use crate::error::{Result, SfrError};
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

#[derive(Debug, Default)]
struct Inner {
    cancelled: AtomicBool,
    done: AtomicU64,
    total: AtomicU64,
    parent: Option<Token>,
}

/// A cancellation token with its own progress counters (clones share both).
#[derive(Debug, Clone, Default)]
pub struct Token(Arc<Inner>);

impl Token {
    /// A fresh token: not cancelled, no parent, progress `(0, 0)`.
    pub fn new() -> Self {
        Self::default()
    }

    /// A new token cancelled whenever `self` (or one of its ancestors) is; its progress
    /// counters are its own.
    pub fn child(&self) -> Self {
        Token(Arc::new(Inner { parent: Some(self.clone()), ..Inner::default() }))
    }

    /// Asks the work running with this token (or a descendant) to stop at its next check.
    pub fn cancel(&self) {
        self.0.cancelled.store(true, Ordering::SeqCst);
    }

    /// Whether this token or one of its ancestors was cancelled.
    #[inline]
    pub fn is_cancelled(&self) -> bool {
        let mut t = &self.0;
        loop {
            if t.cancelled.load(Ordering::Relaxed) {
                return true;
            }
            match &t.parent {
                Some(p) => t = &p.0,
                None => return false,
            }
        }
    }

    /// `Err(SfrError::Interrupted)` if the token is cancelled.
    #[inline]
    pub fn check(&self) -> Result<()> {
        if self.is_cancelled() {
            Err(SfrError::Interrupted)
        } else {
            Ok(())
        }
    }

    /// Restarts the progress counters at `(0, total)`.
    pub fn progress_start(&self, total: u64) {
        self.0.done.store(0, Ordering::SeqCst);
        self.0.total.store(total, Ordering::SeqCst);
    }

    /// Records `n` more units done.
    pub fn progress_add(&self, n: u64) {
        self.0.done.fetch_add(n, Ordering::Relaxed);
    }

    /// `(done, total)` of the work reporting to this token.
    pub fn progress(&self) -> (u64, u64) {
        (self.0.done.load(Ordering::Relaxed), self.0.total.load(Ordering::Relaxed))
    }

    /// Whether two handles are the same token.
    pub fn same(&self, other: &Token) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

thread_local! {
    static CURRENT: RefCell<Option<Token>> = const { RefCell::new(None) };
}

/// Runs `f` with `tok` as the current thread's token (restored afterwards, also on panic).
pub fn with_token<R>(tok: &Token, f: impl FnOnce() -> R) -> R {
    struct Restore(Option<Token>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let prev = self.0.take();
            CURRENT.with(|c| *c.borrow_mut() = prev);
        }
    }
    let prev = CURRENT.with(|c| c.borrow_mut().replace(tok.clone()));
    let _restore = Restore(prev);
    f()
}

/// The current thread's token, if one is set.
pub fn current_token() -> Option<Token> {
    CURRENT.with(|c| c.borrow().clone())
}

/// The current thread's token, or (none set) a fresh one nobody else holds: never
/// cancelled, its progress unseen. Capture it before a parallel loop and check it inside.
pub fn current() -> Token {
    current_token().unwrap_or_default()
}

/// Whether the current thread's token was cancelled (`false` without a token).
#[inline]
pub fn requested() -> bool {
    CURRENT.with(|c| c.borrow().as_ref().is_some_and(Token::is_cancelled))
}

/// `Err(SfrError::Interrupted)` if the current thread's token was cancelled.
#[inline]
pub fn check() -> Result<()> {
    if requested() {
        Err(SfrError::Interrupted)
    } else {
        Ok(())
    }
}

/// Starts progress reporting of `total` units (walks, steps) on the current thread's
/// token (ignored without one).
pub fn progress_start(total: u64) {
    CURRENT.with(|c| {
        if let Some(t) = c.borrow().as_ref() {
            t.progress_start(total)
        }
    })
}

/// Records `n` more units done on the current thread's token (ignored without one).
pub fn progress_add(n: u64) {
    CURRENT.with(|c| {
        if let Some(t) = c.borrow().as_ref() {
            t.progress_add(n)
        }
    })
}

/// `(done, total)` of the current thread's token (`(0, 0)` without one).
pub fn progress() -> (u64, u64) {
    current_token().map_or((0, 0), |t| t.progress())
}

/// How often [`abandonable`] looks at the token while its worker runs.
const ABANDON_POLL: Duration = Duration::from_millis(10);

/// Runs `f` (which owns its inputs) so that the current thread's token can abandon it:
/// without a token on this thread; else on a detached thread, waiting for it (woken as
/// soon as it ends) while checking the token every 10 ms. Cancelled, it
/// returns `Err(SfrError::Interrupted)` at once; the detached thread runs to its end and
/// drops its data and result by itself. For uninterruptible library calls (the sparse LU).
pub fn abandonable<T, F>(f: F) -> Result<T>
where
    T: Send + 'static,
    F: FnOnce() -> Result<T> + Send + 'static,
{
    let Some(tok) = current_token() else { return f() };
    tok.check()?;
    let (tx, rx) = std::sync::mpsc::sync_channel(1);
    let spawned = std::thread::Builder::new().name("sfr-abandonable".into()).spawn(move || {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
        let _ = tx.send(r); // the receiver is gone when the caller was cancelled
    });
    if let Err(e) = spawned {
        return Err(SfrError::Solver(format!("could not start a worker thread: {e}")));
    }
    loop {
        match rx.recv_timeout(ABANDON_POLL) {
            Ok(Ok(r)) => return r,
            Ok(Err(p)) => std::panic::resume_unwind(p),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => tok.check()?,
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(SfrError::Solver("internal error: the worker thread ended without a result".into()))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    #[test]
    fn no_token_is_never_cancelled_and_drops_progress() {
        assert!(current_token().is_none());
        assert!(!requested());
        assert!(check().is_ok());
        progress_start(10);
        progress_add(3);
        assert_eq!(progress(), (0, 0));
        let t = current();
        assert!(!t.is_cancelled() && !t.same(&current()));
    }

    #[test]
    fn a_cancelled_thread_does_not_stop_another() {
        let (a, b) = (Token::new(), Token::new());
        let ta = {
            let a = a.clone();
            std::thread::spawn(move || {
                with_token(&a, || {
                    let t0 = Instant::now();
                    while check().is_ok() {
                        assert!(t0.elapsed() < Duration::from_secs(10), "never cancelled");
                        std::thread::yield_now();
                    }
                    check()
                })
            })
        };
        let tb = {
            let b = b.clone();
            std::thread::spawn(move || {
                with_token(&b, || {
                    progress_start(1000);
                    for _ in 0..1000 {
                        check()?;
                        progress_add(1);
                        std::thread::sleep(Duration::from_micros(50));
                    }
                    Ok::<_, SfrError>(progress())
                })
            })
        };
        std::thread::sleep(Duration::from_millis(5));
        a.cancel();
        assert!(matches!(ta.join().unwrap(), Err(SfrError::Interrupted)));
        assert_eq!(tb.join().unwrap().unwrap(), (1000, 1000));
        assert!(a.is_cancelled() && !b.is_cancelled());
    }

    #[test]
    fn parent_cancellation_reaches_children_not_the_reverse() {
        let root = Token::new();
        let mid = root.child();
        let (leaf, other) = (mid.child(), root.child());
        leaf.cancel();
        assert!(leaf.is_cancelled() && !mid.is_cancelled() && !root.is_cancelled() && !other.is_cancelled());
        let leaf2 = mid.child();
        root.cancel();
        assert!(mid.is_cancelled() && leaf2.is_cancelled() && other.is_cancelled());
        assert!(with_token(&leaf2, requested));
        assert!(!requested(), "the scope restores the previous (no) token");
    }

    #[test]
    fn progress_is_per_token_and_scopes_nest() {
        let (a, b) = (Token::new(), Token::new());
        with_token(&a, || {
            progress_start(7);
            progress_add(2);
            with_token(&b, || {
                progress_start(100);
                progress_add(50);
            });
            progress_add(1);
        });
        assert_eq!(a.progress(), (3, 7));
        assert_eq!(b.progress(), (50, 100));
        let c = a.child();
        with_token(&c, || progress_start(5));
        assert_eq!((a.progress(), c.progress()), ((3, 7), (0, 5)));
    }

    #[test]
    fn a_token_captured_outside_a_parallel_loop_is_seen_inside() {
        use rayon::prelude::*;
        let t = Token::new();
        t.cancel();
        let seen: usize = with_token(&t, || {
            let tok = current();
            (0..64).into_par_iter().filter(|_| tok.is_cancelled()).count()
        });
        assert_eq!(seen, 64);
    }

    #[test]
    fn abandonable_work_is_abandoned_on_cancel_and_runs_inline_otherwise() {
        // without a token: inline, the result
        assert_eq!(abandonable(|| Ok(41 + 1)).unwrap(), 42);
        let t = Token::new();
        let (tx, rx) = std::sync::mpsc::channel();
        let worker = {
            let t = t.clone();
            std::thread::spawn(move || {
                with_token(&t, || {
                    abandonable(move || {
                        std::thread::sleep(Duration::from_millis(600));
                        let _ = tx.send(());
                        Ok(1)
                    })
                })
            })
        };
        std::thread::sleep(Duration::from_millis(50));
        let t0 = Instant::now();
        t.cancel();
        assert!(matches!(worker.join().unwrap(), Err(SfrError::Interrupted)));
        assert!(t0.elapsed() < Duration::from_millis(300), "returned {:?} after the cancel", t0.elapsed());
        // the abandoned closure still ends by itself
        rx.recv_timeout(Duration::from_secs(5)).unwrap();
        // an uncancelled token gets the result; errors pass through
        let u = Token::new();
        assert_eq!(with_token(&u, || abandonable(|| Ok(7))).unwrap(), 7);
        let e = with_token(&u, || abandonable::<(), _>(|| Err(SfrError::Solver("x".into()))));
        assert!(matches!(e, Err(SfrError::Solver(_))));
    }
}
