//! The Python module's observer of long work. The library reports to it from the
//! thread that computes; the Python thread that waits for the result ([`show`], called
//! by `convert::compute` every 50 ms and at the end) draws the stages that have run for
//! a second as tqdm bars when tqdm is installed, and sends the job's log lines to the
//! `seatdyn` logger (`logging.getLogger("seatdyn")`, level INFO), so that nothing is
//! printed unless the user asks for it.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use seatdyn::progress::{Observer, StageInfo};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// What the computing thread reported and the waiting thread has not shown yet.
#[derive(Default)]
struct Reported {
    /// Stages running: their description, count done and note.
    stages: Vec<(StageInfo, u64, String)>,
    /// Stages ended since the last show.
    ended: Vec<u64>,
    notes: Vec<String>,
}

/// The observer: the reports, and the tqdm bars drawn for them (by stage id).
#[derive(Default)]
pub(crate) struct Watch {
    reported: Mutex<Reported>,
    bars: Mutex<Vec<(u64, Py<PyAny>)>>,
}

impl Observer for Watch {
    fn begin(&self, stage: &StageInfo) {
        self.lock().stages.push((stage.clone(), 0, String::new()));
    }
    fn progress(&self, stage: &StageInfo, done: u64, note: &str) {
        if let Some(s) = self.lock().stages.iter_mut().find(|s| s.0.id == stage.id) {
            (s.1, s.2) = (done, note.to_string());
        }
    }
    fn end(&self, stage: &StageInfo, _note: &str) {
        let mut r = self.lock();
        r.stages.retain(|s| s.0.id != stage.id);
        r.ended.push(stage.id);
    }
    fn note(&self, text: &str) {
        self.lock().notes.push(text.to_string());
    }
}

impl Watch {
    fn lock(&self) -> std::sync::MutexGuard<'_, Reported> {
        self.reported.lock().unwrap_or_else(|e| e.into_inner())
    }
}

static WATCH: Mutex<Option<Arc<Watch>>> = Mutex::new(None);

/// Installs the observer (once, when the module is imported).
pub(crate) fn install() {
    let watch = Arc::new(Watch::default());
    *WATCH.lock().unwrap_or_else(|e| e.into_inner()) = Some(watch.clone());
    seatdyn::progress::set_observer(Some(watch));
}

/// Shows what was reported since the last call: log lines to the `seatdyn` logger,
/// stages older than a second as tqdm bars (closed when their stage ends). A display
/// that fails (tqdm missing, a closed stream) is left out silently: progress is never
/// worth an error.
pub(crate) fn show(py: Python<'_>) {
    let Some(watch) = WATCH.lock().unwrap_or_else(|e| e.into_inner()).clone() else { return };
    let (notes, ended, stages) = {
        let mut r = watch.lock();
        (std::mem::take(&mut r.notes), std::mem::take(&mut r.ended), r.stages.clone())
    };
    if !notes.is_empty() {
        if let Ok(logger) = py.import("logging").and_then(|l| l.call_method1("getLogger", ("seatdyn",))) {
            for n in notes {
                let _ = logger.call_method1("info", (n,));
            }
        }
    }
    let mut bars = watch.bars.lock().unwrap_or_else(|e| e.into_inner());
    bars.retain(|(id, bar)| {
        let keep = !ended.contains(id);
        if !keep {
            let _ = bar.call_method0(py, "close");
        }
        keep
    });
    for (info, done, note) in stages {
        if info.started.elapsed() < Duration::from_secs(1) {
            continue;
        }
        let bar = match bars.iter().find(|(id, _)| *id == info.id) {
            Some((_, b)) => b.clone_ref(py),
            None => match new_bar(py, &info) {
                Some(b) => {
                    bars.push((info.id, b.clone_ref(py)));
                    b
                }
                None => return,
            },
        };
        let b = bar.bind(py);
        let _ = b.setattr("n", done.min(info.total));
        let _ = b.call_method1("set_postfix_str", (note,));
        let _ = b.call_method0("refresh");
    }
}

/// A tqdm bar for `stage`, or `None` without tqdm.
fn new_bar(py: Python<'_>, stage: &StageInfo) -> Option<Py<PyAny>> {
    let tqdm = py.import("tqdm.auto").or_else(|_| py.import("tqdm")).ok()?.getattr("tqdm").ok()?;
    let kw = PyDict::new(py);
    kw.set_item("total", stage.total).ok()?;
    kw.set_item("desc", &stage.name).ok()?;
    kw.set_item("unit", &stage.unit).ok()?;
    kw.set_item("leave", false).ok()?;
    tqdm.call((), Some(&kw)).ok().map(Bound::unbind)
}
