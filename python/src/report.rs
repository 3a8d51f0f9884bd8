//! `Report`: what a command of the CLI prints with `--json` (the same document, to the
//! last digit), the arrays that go with it, and its plots (SVG) drawn on demand. The
//! Python classes of `redarm._results` wrap it.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use redarm::model::Stop;
use serde::Serialize;

/// Draws a report's plots: (file name, SVG text) pairs.
pub type Plots = Box<dyn Fn() -> Result<Vec<(String, String)>, String> + Send + Sync>;

/// One command's result: its JSON document, its arrays, its plots.
#[pyclass(module = "redarm._redarm", frozen)]
pub struct Report {
    kind: &'static str,
    json: String,
    arrays: Py<PyDict>,
    plots: Option<Plots>,
}

impl Report {
    /// `doc` as the CLI prints it (object keys sorted), with `arrays` and `plots`.
    pub fn new(
        py: Python<'_>,
        kind: &'static str,
        doc: &impl Serialize,
        arrays: Vec<(&str, Bound<'_, PyAny>)>,
        plots: Option<Plots>,
    ) -> PyResult<Self> {
        let dict = PyDict::new(py);
        for (k, v) in arrays {
            dict.set_item(k, v)?;
        }
        Ok(Self {
            kind,
            json: to_json(doc),
            arrays: dict.unbind(),
            plots,
        })
    }
}

/// One JSON document, its object keys sorted, as `redarm ... --json` prints it (minus
/// the pretty-printing, which changes no value).
pub fn to_json(doc: &impl Serialize) -> String {
    let value = serde_json::to_value(doc).expect("a report serialises");
    serde_json::to_string(&value).expect("a JSON value serialises")
}

#[pymethods]
impl Report {
    /// Which command made it: ``ik``, ``selfmotion``, ``eval``, ``track``, ...
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }

    /// The JSON document, as the CLI's ``--json`` prints it.
    #[getter]
    fn json(&self) -> &str {
        &self.json
    }

    /// The arrays that go with it (numpy), by name.
    #[getter]
    fn arrays<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.arrays.bind(py).clone()
    }

    /// Whether it has plots.
    #[getter]
    fn has_plots(&self) -> bool {
        self.plots.is_some()
    }

    /// The plots as ``(file name, SVG text)`` pairs (drawn now, GIL released).
    fn plots(&self, py: Python<'_>) -> PyResult<Vec<(String, String)>> {
        match &self.plots {
            None => Ok(Vec::new()),
            Some(draw) => py.detach(draw).map_err(crate::errors::plot),
        }
    }
}

/// Run `work` on a thread of its own while this thread waits with the GIL released,
/// checking for signals (Ctrl-C) and calling `progress(done, total)` on this thread as
/// the work reports it. On a signal, or an exception from `progress`: with `stoppable`,
/// `stop` is requested and the work is awaited (it returns soon, having stopped);
/// without, the call returns at once and the work finishes in the background, its
/// result dropped. The exception is raised either way.
pub fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    stop: &Stop,
    stoppable: bool,
    work: impl FnOnce(&(dyn Fn(usize, usize) + Sync)) -> T + Send + 'static,
) -> PyResult<T> {
    let counts = Arc::new((AtomicUsize::new(0), AtomicUsize::new(0)));
    let (tx, rx) = mpsc::channel();
    let rx = std::sync::Mutex::new(rx);
    let c = counts.clone();
    std::thread::Builder::new()
        .name("redarm-work".into())
        .spawn(move || {
            let report = |d: usize, t: usize| {
                c.1.store(t, Ordering::Relaxed);
                c.0.fetch_max(d, Ordering::Relaxed);
            };
            let _ = tx.send(work(&report));
        })
        .map_err(|e| crate::errors::RedarmError::new_err(format!("cannot start a thread: {e}")))?;
    let mut shown = (0, 0);
    let mut failed: Option<PyErr> = None;
    loop {
        let got = py.detach(|| {
            let rx = rx.lock().unwrap_or_else(|p| p.into_inner());
            rx.recv_timeout(Duration::from_millis(50))
        });
        let now = (
            counts.0.load(Ordering::Relaxed),
            counts.1.load(Ordering::Relaxed),
        );
        if failed.is_none() && now != shown && now.1 > 0 {
            shown = now;
            if let Some(Err(e)) = progress.map(|p| p.call1(now)) {
                failed = Some(e);
            }
        }
        match got {
            Ok(t) => {
                return match failed {
                    Some(e) => Err(e),
                    None => Ok(t),
                };
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(failed.unwrap_or_else(|| {
                    crate::errors::RedarmError::new_err(
                        "the computation ended without a result (a panic)",
                    )
                }));
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
        }
        if failed.is_none()
            && let Err(e) = py.check_signals()
        {
            failed = Some(e);
        }
        if let Some(e) = failed.take() {
            if !stoppable {
                return Err(e);
            }
            stop.request();
            failed = Some(e);
        }
    }
}
