//! `seatdyn.periodic_orbit` and `seatdyn.continuation`: the figures of the CLI's
//! `orbit.json` and `bifurcations.json`, with the orbits and branch points as numpy
//! arrays.

use crate::convert::*;
use crate::dynamics::rows;
use crate::model::PyModel;
use numpy::PyArray1;
use pyo3::prelude::*;
use seatdyn::jobs::continuation::{self as job, Guess, Steps};
use seatdyn::jobs::dynamics::Forcing;
use seatdyn_dynamics::shooting::Multiplier;

/// The forcing options of the shooting functions; those not given are the command
/// line's defaults (`seatdyn::defaults::SHOOTING_*`: 300 transient periods, rtol 1e-10, atol 1e-13; DOP853).
fn forcing(
    forcing_period: Option<f64>,
    transient: Option<usize>,
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> Forcing {
    Forcing {
        period: forcing_period,
        transient: transient.unwrap_or(seatdyn::defaults::SHOOTING_TRANSIENT),
        method,
        rtol: rtol.unwrap_or(seatdyn::defaults::SHOOTING_RTOL),
        atol: atol.unwrap_or(seatdyn::defaults::SHOOTING_ATOL),
    }
}

fn guess_of(py: Python<'_>, guess: Option<&Bound<'_, PyAny>>) -> PyResult<Guess> {
    Ok(match guess {
        None => Guess::Settled,
        Some(g) => Guess::State(slice(py, &array1(py, g, "guess")?, "guess")?.to_vec()),
    })
}

/// Multipliers as a complex numpy array, one row per orbit.
fn complex_rows<'py>(py: Python<'py>, m: &[&[Multiplier]]) -> PyResult<Bound<'py, PyAny>> {
    let width = m.first().map_or(0, |r| r.len());
    let re: Vec<Vec<f64>> = m.iter().map(|r| r.iter().map(|x| x.re).collect()).collect();
    let im: Vec<Vec<f64>> = m.iter().map(|r| r.iter().map(|x| x.im).collect()).collect();
    let (re, im) = (rows(py, &re, width)?, rows(py, &im, width)?);
    let j = nalgebra::Complex::<f64>::new(0.0, 1.0);
    re.into_any().call_method1("__add__", (im.into_any().call_method1("__mul__", (j,))?,))
}

/// periodic_orbit(model, period_k=1, guess=None, forcing_period=None, transient=300,
/// method=None, rtol=1e-10, atol=1e-13) -> dict: the period-`period_k` orbit of the
/// periodically forced model by shooting (Newton on the monodromy matrix), from
/// `guess` (a state array in the order of `states`) or the start state settled over
/// `transient` forcing periods: the keys of `seatdyn orbit`'s orbit.json, plus
/// `states`, `state_array`, `section_array` (one row per forcing period of the orbit),
/// `monodromy` (2-D) and `floquet_multipliers` (complex, largest modulus first).
#[pyfunction]
#[pyo3(signature = (model, period_k = seatdyn::defaults::ORBIT_PERIOD_K, guess = None, forcing_period = None, transient = None, method = None, rtol = None, atol = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn periodic_orbit<'py>(
    py: Python<'py>,
    model: &PyModel,
    period_k: usize,
    guess: Option<&Bound<'py, PyAny>>,
    forcing_period: Option<f64>,
    transient: Option<usize>,
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let g = guess_of(py, guess)?;
    let (m, f) = (model.inner.clone(), forcing(forcing_period, transient, method, rtol, atol));
    let r = compute(py, move || job::periodic_orbit(&m, &f, period_k, &g))?;
    let d = typed(py, "OrbitFigures", &r.figures)?;
    let n = r.states.len();
    d.set_item("states", r.states.clone())?;
    d.set_item("state_array", PyArray1::from_vec(py, r.orbit.state.clone()))?;
    d.set_item("section_array", rows(py, &r.orbit.sections, n)?)?;
    let mono: Vec<Vec<f64>> = r.orbit.monodromy.chunks(n).map(|c| c.to_vec()).collect();
    d.set_item("monodromy", rows(py, &mono, n)?)?;
    d.set_item("floquet_multipliers", complex_rows(py, &[&r.orbit.multipliers])?.get_item(0)?)?;
    Ok(d)
}

/// continuation(model, param, interval, period_k=1, guess=None, ds=None, ds_max=None,
/// max_points=1000, doublings=0, forcing_period=None, transient=300, method=None,
/// rtol=1e-10, atol=1e-13) -> dict: the period-`period_k` orbit followed in `param`
/// (the model file's unit for it) over `interval = (a, b)` by pseudo-arclength
/// continuation, with folds, period doublings and Neimark-Sacker points located and
/// `doublings` period-doubled branches followed: the keys of `seatdyn continue`'s
/// bifurcations.json, plus `states` and `points`, the branch points as arrays (one
/// row per point, as branch.csv has them): `branch`, `period_k`, `parameter`,
/// `stable`, `state` (2-D), `amplitude` (2-D, half the peak-to-peak excursion per
/// state) and `multipliers` (2-D complex).
#[pyfunction]
#[pyo3(signature = (model, param, interval, period_k = seatdyn::defaults::ORBIT_PERIOD_K, guess = None, ds = None, ds_max = None, max_points = seatdyn::defaults::CONTINUATION_MAX_POINTS, doublings = seatdyn::defaults::CONTINUATION_DOUBLINGS, forcing_period = None, transient = None, method = None, rtol = None, atol = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn continuation<'py>(
    py: Python<'py>,
    model: &PyModel,
    param: String,
    interval: (f64, f64),
    period_k: usize,
    guess: Option<&Bound<'py, PyAny>>,
    ds: Option<f64>,
    ds_max: Option<f64>,
    max_points: usize,
    doublings: usize,
    forcing_period: Option<f64>,
    transient: Option<usize>,
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let g = guess_of(py, guess)?;
    let (m, f) = (model.inner.clone(), forcing(forcing_period, transient, method, rtol, atol));
    let steps = Steps { ds, ds_max, max_points, doublings };
    let r = compute(py, move || job::continuation(&m, &f, &param, interval, period_k, &g, &steps))?;
    let d = typed(py, "ContinuationFigures", &r.figures)?;
    let n = r.states.len();
    let (mut branch, mut k, mut p, mut stable, mut state, mut amp, mut mult) =
        (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for (b, br) in r.result.branches.iter().enumerate() {
        for pt in &br.points {
            branch.push(b as i64);
            k.push(br.k as i64);
            p.push(pt.parameter);
            stable.push(pt.orbit.stable());
            state.push(pt.orbit.state.clone());
            amp.push(pt.amplitude.clone());
            mult.push(pt.orbit.multipliers.as_slice());
        }
    }
    d.set_item("states", r.states.clone())?;
    let points = pyo3::types::PyDict::new(py);
    points.set_item("branch", PyArray1::from_vec(py, branch))?;
    points.set_item("period_k", PyArray1::from_vec(py, k))?;
    points.set_item("parameter", PyArray1::from_vec(py, p))?;
    points.set_item("stable", PyArray1::from_vec(py, stable))?;
    points.set_item("state", rows(py, &state, n)?)?;
    points.set_item("amplitude", rows(py, &amp, n)?)?;
    points.set_item("multipliers", complex_rows(py, &mult)?)?;
    d.set_item("points", points)?;
    Ok(d)
}
