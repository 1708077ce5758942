//! Work off the GIL that still stops on Ctrl-C and reports progress to Python.
//!
//! Python delivers a signal to the main thread, and only code holding the GIL there can
//! see it (`PyErr_CheckSignals`). Two shapes:
//!
//! - [`on_this_thread`] (one run): the simulation runs on the calling thread with the GIL
//!   released, and its progress hook takes the GIL back every [`POLL`] to check the
//!   signals and call the callback. (A run on a fresh thread was measured 2–30 % slower,
//!   51–66 ms against 50.5 ms for the baseline: a new thread's stack and allocator arena.)
//! - [`detached`] (sweeps, the study: the work is on a rayon pool anyway): the work runs on
//!   a scoped thread that never touches Python, and the caller waits for it with the GIL
//!   released, waking every [`POLL`] to check the signals and call the callback.
//!
//! A pending `KeyboardInterrupt`, or an exception from the callback, cancels the work: the
//! simulation sees it at its next step and returns, and the exception propagates.

use pyo3::panic::PanicException;
use pyo3::prelude::*;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// How often the waiting thread checks for signals and reports progress.
pub const POLL: Duration = Duration::from_millis(50);

/// What the work and the waiting thread share.
pub struct Shared {
    /// Set by the waiting thread: stop as soon as possible.
    pub cancel: AtomicBool,
    done: AtomicU64,
    total: AtomicU64,
}

impl Shared {
    fn new() -> Self {
        Shared {
            cancel: AtomicBool::new(false),
            done: AtomicU64::new(f64::NAN.to_bits()),
            total: AtomicU64::new(f64::NAN.to_bits()),
        }
    }

    /// Record progress: `done` of `total` (a fraction of 1 for a run, runs for a sweep).
    pub fn set_progress(&self, done: f64, total: f64) {
        self.done.store(done.to_bits(), Ordering::Relaxed);
        self.total.store(total.to_bits(), Ordering::Relaxed);
    }

    fn progress(&self) -> Option<(f64, f64)> {
        let done = f64::from_bits(self.done.load(Ordering::Relaxed));
        let total = f64::from_bits(self.total.load(Ordering::Relaxed));
        (!done.is_nan()).then_some((done, total))
    }
}

/// What a progress report calls: Python code, with the GIL, given `(done, total)`.
pub type Report<'a> = dyn Fn(Python<'_>, f64, f64) -> PyResult<()> + 'a;

/// Run `work` off the GIL; see the module documentation. Returns the work's result, or
/// the exception that cancelled it (`KeyboardInterrupt`, or the callback's), or a
/// `PanicException` if the work panicked.
pub fn detached<R: Send>(
    py: Python<'_>,
    report: &Report<'_>,
    work: impl FnOnce(&Shared) -> R + Send,
) -> PyResult<R> {
    let shared = Shared::new();
    let (sender, mut receiver) = mpsc::channel::<()>();
    std::thread::scope(|scope| {
        let shared = &shared;
        let handle = scope.spawn(move || {
            let result = work(shared);
            // The receiver may be gone only if the waiting thread panicked.
            let _ = sender.send(());
            result
        });
        let mut failure: Option<PyErr> = None;
        let mut shown = None;
        loop {
            let (back, finished) = py.detach(move || {
                let finished = !matches!(
                    receiver.recv_timeout(POLL),
                    Err(mpsc::RecvTimeoutError::Timeout)
                );
                (receiver, finished)
            });
            receiver = back;
            if failure.is_none() {
                let now = shared.progress();
                let check = py.check_signals().and_then(|()| match now {
                    Some((done, total)) if now != shown => report(py, done, total),
                    _ => Ok(()),
                });
                shown = now;
                if let Err(e) = check {
                    shared.cancel.store(true, Ordering::Relaxed);
                    failure = Some(e);
                }
            }
            if finished {
                break;
            }
        }
        let result = handle.join().map_err(|panic| {
            let message = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            PanicException::new_err(format!("linkdyn panicked: {message}"))
        })?;
        match failure {
            Some(e) => Err(e),
            None => Ok(result),
        }
    })
}

/// A progress hook of a simulation: the fraction done; `Break` stops it.
pub type Hook<'a> = dyn FnMut(f64) -> ControlFlow<()> + 'a;

/// Run `work` on this thread with the GIL released. The hook it is given checks the
/// signals and calls `progress(fraction)` every [`POLL`]; a pending exception breaks
/// the work, and is returned in place of its result. `progress(1.0)` is called at the
/// end of work that finished.
pub fn on_this_thread<R: Send>(
    py: Python<'_>,
    progress: Option<Py<PyAny>>,
    work: impl FnOnce(&mut Hook<'_>) -> R + Send,
) -> PyResult<R> {
    let mut failure: Option<PyErr> = None;
    let result = py.detach(|| {
        let mut last = Instant::now();
        let mut hook = |fraction: f64| {
            if last.elapsed() < POLL {
                return ControlFlow::Continue(());
            }
            last = Instant::now();
            Python::attach(|py| {
                let checked = py.check_signals().and_then(|()| match &progress {
                    Some(f) => f.bind(py).call1((fraction,)).map(drop),
                    None => Ok(()),
                });
                match checked {
                    Ok(()) => ControlFlow::Continue(()),
                    Err(e) => {
                        failure = Some(e);
                        ControlFlow::Break(())
                    }
                }
            })
        };
        work(&mut hook)
    });
    if let Some(e) = failure {
        return Err(e);
    }
    if let Some(f) = &progress {
        f.bind(py).call1((1.0,))?;
    }
    Ok(result)
}
