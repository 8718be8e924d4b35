//! `tlsph.run`: a case built and stepped on worker threads of its own, while the calling
//! Python thread waits without the GIL (so other Python threads, and other runs, go on) and
//! wakes ten times a second to take Ctrl-C (`KeyboardInterrupt`, checked on the main thread),
//! the stop of an ensemble ([`StopFlag`]), and to show the progress (the `tlsph` command's bar,
//! or a Python callback). The run stops as `tlsph run` stops on Ctrl-C: the outputs so far are
//! written (with an output directory, the same files, the checkpoint included) and kept in
//! memory.

use crate::arrays::{columns, xt};
use crate::cases::cores;
use crate::errors;
use crate::json::object;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;
use tlsph::case;
use tlsph::memory::Limit;
use tlsph::output::{run_prepared_collecting, Collected, Progress, RunOptions};
use tlsph_cli::message::stopped_run;
use tlsph_cli::progress::Bar;
use tlsph_cli::workers::{pool, threads_for};

/// How long the calling thread waits for the run between two looks at Ctrl-C, the stop flag
/// and the progress.
const WAKE: Duration = Duration::from_millis(100);

/// A flag that stops the runs it is given to (`tlsph.ensemble` sets it on Ctrl-C): each stops
/// as on Ctrl-C, with its outputs so far.
#[pyclass(frozen, module = "tlsph._tlsph")]
#[derive(Default)]
pub struct StopFlag(Arc<AtomicBool>);

#[pymethods]
impl StopFlag {
    /// A flag not set.
    #[new]
    fn new() -> Self {
        StopFlag::default()
    }

    /// Sets the flag: the runs given it stop within a tenth of a second.
    fn set(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// Whether the flag is set.
    fn is_set(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// What the run's thread and the calling thread share.
#[derive(Default)]
struct Shared {
    /// The simulated time after the last step (the bits of an `f64`).
    time: AtomicU64,
    /// The steps so far.
    steps: AtomicU64,
    /// The run should stop.
    stop: AtomicBool,
    /// The run has ended.
    done: Mutex<bool>,
    ended: Condvar,
}

impl Shared {
    /// The run's observer: keeps the progress, says whether to go on.
    fn observe(&self, p: &Progress) -> bool {
        self.time.store(p.time.to_bits(), Ordering::Relaxed);
        self.steps.store(p.steps, Ordering::Relaxed);
        !self.stop.load(Ordering::Relaxed)
    }

    /// The progress so far, of a run to `end_time`.
    fn progress(&self, end_time: f64) -> Progress {
        Progress {
            time: f64::from_bits(self.time.load(Ordering::Relaxed)),
            end_time,
            steps: self.steps.load(Ordering::Relaxed),
        }
    }

    /// Marks the run ended and wakes the calling thread.
    fn finish(&self) {
        *self.done.lock().unwrap_or_else(|e| e.into_inner()) = true;
        self.ended.notify_all();
    }

    /// Waits up to `timeout` for the end of the run; whether it has ended.
    fn wait(&self, timeout: Duration) -> bool {
        let done = self.done.lock().unwrap_or_else(|e| e.into_inner());
        let (done, _) = self
            .ended
            .wait_timeout_while(done, timeout, |done| !*done)
            .unwrap_or_else(|e| e.into_inner());
        *done
    }
}

/// Marks the run ended when it is dropped: at the end of the run's thread, also where the run
/// panics, so that the calling thread never waits for a run that is gone.
struct Ending<'a>(&'a Shared);

impl Drop for Ending<'_> {
    fn drop(&mut self) {
        self.0.finish();
    }
}

/// Runs the case `text` (`origin` names it in messages) with the overrides `overrides` on
/// `threads` worker threads (default: one per 1,500 bonds, at most the cores, as `tlsph run`),
/// writing the outputs of `tlsph run --out OUT` into `out` where it is given (`plots`: the
/// figures too; `keep_checkpoint`: as `--keep-checkpoint`) and nothing elsewhere; `bar`: the
/// `tlsph` command's progress bar on a terminal; `callback(time, end_time, steps)`: called
/// ten times a second and at the end; `stop`: stops the run when set. Returns the outputs as
/// dicts of numpy arrays and the summary, with `raise`: the exception that stopped the run
/// (`KeyboardInterrupt`, `tlsph.UnstableError`, the callback's), `None` where it completed.
#[pyfunction]
#[pyo3(signature = (text, origin, overrides, threads=None, out=None, bar=false, callback=None,
                    stop=None, plots=true, keep_checkpoint=false, memory_limit=None))]
pub fn run<'py>(
    py: Python<'py>,
    text: &str,
    origin: &str,
    overrides: Vec<String>,
    threads: Option<usize>,
    out: Option<PathBuf>,
    bar: bool,
    callback: Option<Bound<'py, PyAny>>,
    stop: Option<Bound<'py, StopFlag>>,
    plots: bool,
    keep_checkpoint: bool,
    memory_limit: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let loaded = case::load_str(text, origin, &overrides).map_err(|e| errors::tlsph(py, e))?;
    let limit = memory_limit.map_or(Limit::Machine, Limit::Bytes);
    let pool_error = |e: rayon::ThreadPoolBuildError| PyRuntimeError::new_err(e.to_string());
    // The set-up runs its neighbour search on the threads asked for, else on every core; the
    // run then gets the threads `tlsph run` would give it (the results do not depend on them).
    let build_threads = threads.unwrap_or_else(cores);
    let build_pool = pool(build_threads).map_err(pool_error)?;
    let (built, chosen) = py.detach(|| {
        build_pool.install(|| {
            let mut chosen = threads;
            let built = case::build_within(&loaded, limit, &mut |budget| {
                chosen.get_or_insert_with(|| threads_for(budget.estimate.counts.bonds));
            });
            (built, chosen)
        })
    });
    let mut prepared = built.map_err(|e| errors::tlsph(py, e))?;
    py.check_signals()?;
    let threads = chosen.unwrap_or(build_threads);
    let run_pool = if threads == build_threads {
        build_pool
    } else {
        pool(threads).map_err(pool_error)?
    };
    let opts = RunOptions {
        out_dir: out.clone(),
        threads,
        plots,
        restart: false,
        keep_checkpoint,
    };
    let end_time = prepared.end_time();
    let shared = Shared::default();
    let mut collected = Collected::default();
    let mut raised: Option<PyErr> = None;
    let result = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let _ending = Ending(&shared);
            run_pool.install(|| {
                run_prepared_collecting(
                    &mut prepared,
                    &opts,
                    &mut |p| shared.observe(p),
                    &mut collected,
                )
            })
        });
        let mut bar = if bar {
            Bar::on_terminal(end_time)
        } else {
            None
        };
        let mut shown = u64::MAX;
        loop {
            let done = py.detach(|| shared.wait(WAKE));
            if raised.is_none() {
                if let Err(e) = py.check_signals() {
                    raised = Some(e);
                } else if stop.as_ref().is_some_and(|s| s.get().is_set()) {
                    raised = Some(PyKeyboardInterrupt::new_err("stopped"));
                }
                if raised.is_some() {
                    shared.stop.store(true, Ordering::Relaxed);
                }
            }
            let progress = shared.progress(end_time);
            if let Some(bar) = &mut bar {
                bar.update(&progress);
            }
            let show = raised.is_none() && progress.steps != shown;
            if let Some(callback) = callback.as_ref().filter(|_| show) {
                shown = progress.steps;
                if let Err(e) = callback.call1((progress.time, progress.end_time, progress.steps)) {
                    raised = Some(e);
                    shared.stop.store(true, Ordering::Relaxed);
                }
            }
            if done {
                break;
            }
        }
        if let Some(bar) = &bar {
            bar.finish();
        }
        worker.join()
    });
    let result = result.map_err(|_| PyRuntimeError::new_err("the run's thread panicked"))?;
    let interrupted = matches!(result, Err(tlsph::Error::Interrupted { .. }));
    let context = out.as_deref().map(|dir| stopped_run(dir, interrupted));
    let exception = match (result, collected.summary.is_some()) {
        (Ok(_), _) => raised,
        (Err(e), true) => {
            let error = errors::tlsph_after(py, e, context);
            match raised {
                // Ctrl-C and the ensemble's stop: `KeyboardInterrupt` with the message of the
                // interrupted run.
                Some(r) if r.is_instance_of::<PyKeyboardInterrupt>(py) => Some(error),
                // The callback's own exception.
                Some(r) => Some(r),
                None => Some(error),
            }
        }
        // The run failed before it could write its outputs (a file it could not write).
        (Err(e), false) => return Err(errors::tlsph_after(py, e, context)),
    };
    let dict = PyDict::new(py);
    dict.set_item("threads", threads)?;
    dict.set_item(
        "gauges",
        columns(py, std::mem::take(&mut collected.gauges))?,
    )?;
    dict.set_item(
        "energy",
        columns(py, std::mem::take(&mut collected.energy))?,
    )?;
    dict.set_item(
        "xt_stress",
        xt(py, std::mem::take(&mut collected.xt_stress), "stress")?,
    )?;
    dict.set_item(
        "xt_damage",
        xt(py, std::mem::take(&mut collected.xt_damage), "damage")?,
    )?;
    dict.set_item(
        "final",
        columns(py, std::mem::take(&mut collected.final_state))?,
    )?;
    let faces = match collected.faces.take() {
        Some(t) => Some(columns(py, t)?),
        None => None,
    };
    dict.set_item("faces", faces)?;
    dict.set_item(
        "cracks",
        columns(py, std::mem::take(&mut collected.cracks))?,
    )?;
    let summary = match &collected.summary {
        Some(s) => Some(object(py, s)?),
        None => None,
    };
    dict.set_item("summary", summary)?;
    dict.set_item("raise", exception.map(|e| e.into_value(py)))?;
    Ok(dict)
}
