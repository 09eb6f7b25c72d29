//! The native half of `seatdyn.sweep`: design points, point seeds, and a chunk of
//! points evaluated without the GIL. Distribution over threads or a Dask cluster is
//! the Python half's (`seatdyn/sweep.py`).

use crate::convert::*;
use crate::dynamics::forcing;
use crate::model::PyModel;
use crate::spectral::weighting_arg;
use numpy::Complex64;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use seatdyn::model::simulate::RunOptions;
use seatdyn::solve::Method;
use seatdyn::sweep::{self, Point, Task, Value};

/// grid(factors) -> list of points: the full factorial of `factors` (a list of
/// (parameter path, levels) pairs), the last factor varying fastest; each point a list
/// of (path, value) pairs.
#[pyfunction]
pub(crate) fn grid(py: Python<'_>, factors: Vec<(String, Vec<f64>)>) -> PyResult<Vec<Point>> {
    compute(py, move || sweep::full_factorial(&factors))
}

/// latin_hypercube(bounds, n, seed=0) -> list of points: `n` Latin hypercube samples of
/// the box `bounds` (a list of (path, low, high)); every parameter's range is cut into
/// `n` strata holding one sample each. The same seed gives the same samples.
#[pyfunction]
#[pyo3(signature = (bounds, n, seed = 0))]
pub(crate) fn latin_hypercube(
    py: Python<'_>,
    bounds: Vec<(String, f64, f64)>,
    n: usize,
    seed: u64,
) -> PyResult<Vec<Point>> {
    compute(py, move || sweep::latin_hypercube(&bounds, n, seed))
}

/// point_seed(seed, index) -> int: the random seed of point `index` of a sweep seeded
/// with `seed` (what `Model.reseed` receives for that point).
#[pyfunction]
pub(crate) fn point_seed(seed: u64, index: u64) -> u64 {
    sweep::point_seed(seed, index)
}

/// The options of a task, taken one by one; what is left at the end is refused.
struct Options<'py> {
    task: &'py str,
    left: Bound<'py, PyDict>,
}

impl<'py> Options<'py> {
    fn take<T: for<'a> FromPyObject<'a, 'py>>(&self, key: &str) -> PyResult<Option<T>> {
        match self.left.get_item(key)? {
            None => Ok(None),
            Some(v) => {
                self.left.del_item(key)?;
                if v.is_none() {
                    return Ok(None);
                }
                v.extract::<T>().map(Some).map_err(|_| {
                    input_err(self.left.py(), format!("task `{}`: option `{key}` has the wrong type ({v})", self.task))
                })
            }
        }
    }

    fn finish(&self, known: &str) -> PyResult<()> {
        match self.left.keys().iter().next() {
            None => Ok(()),
            Some(k) => {
                Err(input_err(self.left.py(), format!("task `{}`: unknown option `{k}` (options: {known})", self.task)))
            }
        }
    }

    fn forcing(&self) -> PyResult<seatdyn::jobs::dynamics::Forcing> {
        Ok(forcing(
            self.take("period")?,
            self.take("transient")?,
            self.take("method")?,
            self.take("rtol")?,
            self.take("atol")?,
        ))
    }
}

const FORCING: &str = "period, transient, method, rtol, atol";

/// The task named `name` with its options (a dict; see `seatdyn.sweep`).
fn task(py: Python<'_>, name: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<Task> {
    let o = Options { task: name, left: options.map_or_else(|| Ok(PyDict::new(py)), |d| d.copy())? };
    let t = match name {
        "simulate" => {
            let method = match o.take::<String>("method")? {
                None => None,
                Some(m) => {
                    Some(m.parse::<Method>().map_err(|e| input_err(py, format!("task `simulate`: method {e}")))?)
                }
            };
            let options = RunOptions {
                duration: o.take("duration")?,
                fs: o.take("fs")?,
                method,
                rtol: o.take("rtol")?,
                atol: o.take("atol")?,
                max_steps: o.take("max_steps")?,
                ..RunOptions::default()
            };
            let channels = o.take("channels")?.unwrap_or_default();
            let weighting = weighting_arg(
                py,
                &o.take::<String>("weighting")?.unwrap_or_else(|| seatdyn::defaults::WEIGHTING.into()),
            )?;
            o.finish("duration, fs, method, rtol, atol, max_steps, channels, weighting")?;
            Task::Simulate { options, channels, weighting }
        }
        "frf" => {
            let input = o.take("input")?.ok_or_else(|| input_err(py, "task `frf`: option `input` is required"))?;
            let frequencies: Vec<f64> = o.take("frequencies")?.unwrap_or_else(seatdyn::linear::default_frequencies);
            let t = Task::Frf {
                input,
                output: o.take("output")?,
                kind: o.take("kind")?.unwrap_or_else(|| seatdyn::defaults::FRF_KIND.into()),
                reference: o.take("reference")?,
                frequencies,
            };
            o.finish("input, output, kind, reference, frequencies")?;
            t
        }
        "equilibrium" => {
            o.finish("none")?;
            Task::Equilibrium
        }
        "lyapunov" => {
            let t = Task::Lyapunov {
                forcing: o.forcing()?,
                exponents: o.take("exponents")?,
                periods: o.take("periods")?.unwrap_or(seatdyn::defaults::LYAPUNOV_PERIODS),
            };
            o.finish(&format!("exponents, periods, {FORCING}"))?;
            t
        }
        "poincare" => {
            let t = Task::Poincare {
                forcing: o.forcing()?,
                channel: o
                    .take("channel")?
                    .ok_or_else(|| input_err(py, "task `poincare`: option `channel` is required"))?,
                points: o.take("points")?.unwrap_or(seatdyn::defaults::SECTION_POINTS),
                phase: o.take("phase")?.unwrap_or(seatdyn::defaults::SECTION_PHASE),
                lyapunov: o.take("lyapunov")?.unwrap_or(false),
            };
            o.finish(&format!("channel, points, phase, lyapunov, {FORCING}"))?;
            t
        }
        other => {
            return Err(input_err(
                py,
                format!("task `{other}`: expected simulate, frf, equilibrium, lyapunov, poincare or a callable"),
            ))
        }
    };
    Ok(t)
}

/// _check_task(task, options): raises the error a bad task name or option would raise
/// in every point, before a sweep is sent out.
#[pyfunction]
#[pyo3(signature = (name, options = None))]
pub(crate) fn _check_task(py: Python<'_>, name: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
    task(py, name, options).map(|_| ())
}

/// _evaluate(model, points, indices, seed, task, options=None) -> list: evaluates the
/// built-in `task` at each point (GIL released for the whole chunk); one entry per
/// point, either a dict of figures (floats, complex numbers, strings, None) or the
/// exception the point raised.
#[pyfunction]
#[pyo3(signature = (model, points, indices, seed, name, options = None))]
pub(crate) fn _evaluate<'py>(
    py: Python<'py>,
    model: &PyModel,
    points: Vec<Point>,
    indices: Vec<u64>,
    seed: u64,
    name: &str,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyList>> {
    if points.len() != indices.len() {
        return Err(input_err(py, format!("{} points but {} indices", points.len(), indices.len())));
    }
    let t = task(py, name, options)?;
    let m = model.inner.clone();
    let results = compute(py, move || {
        Ok(points.iter().zip(&indices).map(|(p, &i)| sweep::evaluate(&m, p, i, seed, &t)).collect::<Vec<_>>())
    })?;
    let out = PyList::empty(py);
    for r in results {
        match r {
            Ok(row) => {
                let d = PyDict::new(py);
                for (k, v) in row {
                    match v {
                        Value::Number(x) => d.set_item(k, x)?,
                        Value::Complex(c) => d.set_item(k, Complex64::new(c.re, c.im))?,
                        Value::Text(s) => d.set_item(k, s)?,
                        Value::Missing => d.set_item(k, py.None())?,
                    }
                }
                out.append(d)?;
            }
            Err(f) => out.append(to_py_err(py, f).into_value(py))?,
        }
    }
    Ok(out)
}
