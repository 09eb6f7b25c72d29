//! `seatdyn.lyapunov`, `seatdyn.poincare` and `seatdyn.bifurcation`: the figures of the
//! CLI's `lyapunov.json`, `poincare.json` and `bifurcation.json`, with the sampled data
//! as numpy arrays.

use crate::convert::*;
use crate::model::PyModel;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use seatdyn::jobs::dynamics::{self, Forcing};

/// The forcing options every dynamics function takes; those not given are the
/// command line's defaults (`Forcing::default()`: 300 transient periods, rtol 1e-9,
/// atol 1e-12).
pub(crate) fn forcing(
    period: Option<f64>,
    transient: Option<usize>,
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> Forcing {
    let d = Forcing::default();
    Forcing {
        period,
        transient: transient.unwrap_or(d.transient),
        method,
        rtol: rtol.unwrap_or(d.rtol),
        atol: atol.unwrap_or(d.atol),
    }
}

/// Rows of equal length as a 2-D array (0 x `width` when there are none).
pub(crate) fn rows<'py>(py: Python<'py>, r: &[Vec<f64>], width: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    matrix(py, &nalgebra::DMatrix::from_fn(r.len(), width, |i, j| r[i][j]))
}

/// lyapunov(model, exponents=None, periods=1000, period=None, transient=300,
/// method=None, rtol=1e-9, atol=1e-12) -> dict: the `exponents` largest Lyapunov
/// exponents (1/s; all when None) of the periodically forced model, averaged over
/// `periods` forcing periods after `transient` ones: the keys of `seatdyn lyapunov`'s
/// lyapunov.json, plus `t_averaged` (s) and `history` (running exponents, 1/s, one row
/// per time).
#[pyfunction]
#[pyo3(signature = (model, exponents = None, periods = seatdyn::defaults::LYAPUNOV_PERIODS, period = None, transient = None, method = None, rtol = None, atol = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn lyapunov<'py>(
    py: Python<'py>,
    model: &PyModel,
    exponents: Option<usize>,
    periods: usize,
    period: Option<f64>,
    transient: Option<usize>,
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (m, f) = (model.inner.clone(), forcing(period, transient, method, rtol, atol));
    let r = compute(py, move || dynamics::exponents(&m, &f, exponents, periods))?;
    let d = typed(py, "LyapunovFigures", &r.figures)?;
    let (t, h): (Vec<f64>, Vec<Vec<f64>>) = r.result.history.into_iter().unzip();
    d.set_item("t_averaged", PyArray1::from_vec(py, t))?;
    d.set_item("history", rows(py, &h, r.result.exponents.len())?)?;
    Ok(d)
}

/// poincare(model, channel, points=200, phase=0.0, lyapunov=False, period=None,
/// transient=300, method=None, rtol=1e-9, atol=1e-12) -> dict: the stroboscopic
/// section (`points` forcing periods after `transient`, at `phase` in [0, 1) of the
/// period) observed on `channel` (a mass node or a state): the keys of poincare.json
/// (`regime`, `period_k`, `dominant_frequencies_hz`, ...), plus `sections` (one state
/// per row, SI), `states` (their names), and `x`, `v` (the channel's displacement, m,
/// and velocity, m/s, 64 samples a period, from the first section) with `fs` (Hz).
#[pyfunction]
#[pyo3(signature = (model, channel, points = seatdyn::defaults::SECTION_POINTS, phase = seatdyn::defaults::SECTION_PHASE, lyapunov = false, period = None, transient = None, method = None, rtol = None, atol = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn poincare<'py>(
    py: Python<'py>,
    model: &PyModel,
    channel: String,
    points: usize,
    phase: f64,
    lyapunov: bool,
    period: Option<f64>,
    transient: Option<usize>,
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (m, f) = (model.inner.clone(), forcing(period, transient, method, rtol, atol));
    let s = compute(py, move || dynamics::section(&m, &f, &channel, points, phase, lyapunov))?;
    let d = typed(py, "SectionFigures", &s.figures)?;
    d.set_item("sections", rows(py, &s.diagnosis.sections, s.states.len())?)?;
    d.set_item("states", s.states)?;
    d.set_item("x", PyArray1::from_vec(py, s.diagnosis.x))?;
    d.set_item("v", PyArray1::from_vec(py, s.diagnosis.v))?;
    d.set_item("fs", s.diagnosis.fs)?;
    Ok(d)
}

/// bifurcation(model, param, values, channel, start="fresh", samples=100,
/// lyapunov=False, period=None, transient=300, method=None, rtol=1e-9, atol=1e-12)
/// -> dict: the brute-force orbit diagram of `channel` over parameter `param` (in the
/// model file's unit for it) at `values`: the keys of bifurcation.json (`regimes`, one
/// dict per value), plus the diagram's points as arrays `parameter`, `forward` (False
/// on the backward leg of "forward-backward") and `value` (the channel's section
/// values, SI), as bifurcation.csv has them.
#[pyfunction]
#[pyo3(signature = (model, param, values, channel, start = seatdyn::defaults::BIFURCATION_START.to_string(), samples = seatdyn::defaults::BIFURCATION_SAMPLES, lyapunov = false, period = None, transient = None, method = None, rtol = None, atol = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn bifurcation<'py>(
    py: Python<'py>,
    model: &PyModel,
    param: String,
    values: &Bound<'py, PyAny>,
    channel: String,
    start: String,
    samples: usize,
    lyapunov: bool,
    period: Option<f64>,
    transient: Option<usize>,
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let values = slice(py, &array1(py, values, "values")?, "values")?.to_vec();
    let (m, f) = (model.inner.clone(), forcing(period, transient, method, rtol, atol));
    let r = compute(py, move || dynamics::orbits(&m, &f, &param, &values, &channel, &start, samples, lyapunov))?;
    let d = typed(py, "BifurcationFigures", &r.figures)?;
    // `parameter` holds the diagram's points; the path swept is `param`.
    d.set_item("param", &r.figures.parameter)?;
    let (mut p, mut fwd, mut v) = (vec![], vec![], vec![]);
    for o in &r.orbit {
        for s in &o.section {
            p.push(o.parameter);
            fwd.push(o.forward);
            v.push(s[r.index]);
        }
    }
    d.set_item("parameter", PyArray1::from_vec(py, p))?;
    d.set_item("forward", PyArray1::from_vec(py, fwd))?;
    d.set_item("value", PyArray1::from_vec(py, v))?;
    Ok(d)
}
