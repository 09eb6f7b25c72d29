//! `seatdyn._seatdyn`: the Python module's native part. It converts between Python /
//! numpy and the `seatdyn` library and holds no numerics: every function here parses
//! its arguments, releases the GIL, calls one library function, and converts the
//! result back. Errors become the exceptions of `seatdyn.errors` (a located input-file
//! problem `ModelError` with `.file`, `.line`, `.field`; other bad input `InputError`;
//! a failed run `RunError`), and a Rust panic becomes `InternalError`, never an abort.

use nalgebra::DMatrix;
use numpy::{Complex64, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use seatdyn::jobs::{comfort as comfort_job, inspect, spectrum};
use seatdyn::model::records::Record;
use seatdyn::model::simulate::RunOptions;
use seatdyn::signal::spectral::{self, Window};
use seatdyn::signal::weighting::Weighting;
use seatdyn::solve::Method;
use seatdyn::{bad, Failure};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The exception of `seatdyn.errors` for a library failure.
fn to_py_err(py: Python<'_>, f: Failure) -> PyErr {
    let made = (|| -> PyResult<PyErr> {
        let errors = py.import("seatdyn.errors")?;
        let exc = match (&f.location, f.code) {
            (Some(loc), _) => errors.getattr("ModelError")?.call1((
                f.message.clone(),
                loc.file.clone(),
                loc.line,
                loc.field.clone(),
            ))?,
            (None, 2) => errors.getattr("InputError")?.call1((f.message.clone(),))?,
            (None, _) => errors.getattr("RunError")?.call1((f.message.clone(),))?,
        };
        Ok(PyErr::from_value(exc))
    })();
    made.unwrap_or_else(|e| e)
}

/// Runs `work` without the GIL; a panic inside it becomes `seatdyn.errors.InternalError`.
fn compute<T: Send>(py: Python<'_>, work: impl FnOnce() -> Result<T, Failure> + Send) -> PyResult<T> {
    let r = py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)));
    match r {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(f)) => Err(to_py_err(py, f)),
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            let errors = py.import("seatdyn.errors")?;
            Err(PyErr::from_value(
                errors
                    .getattr("InternalError")?
                    .call1((format!("internal error (please report it with the input that caused it): {what}"),))?,
            ))
        }
    }
}

fn input_err(py: Python<'_>, msg: impl Into<String>) -> PyErr {
    to_py_err(py, bad(msg))
}

/// A 1-D float64 array as a slice (no copy when it is contiguous), or InputError.
fn slice<'a>(py: Python<'_>, a: &'a PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<&'a [f64]> {
    a.as_slice().map_err(|_| input_err(py, format!("{what}: expected a contiguous 1-D float64 array")))
}

/// An array-like argument as a contiguous 1-D float64 numpy array (numpy converts
/// lists and other dtypes; a 2-D array is refused with its shape).
fn array1<'py>(py: Python<'py>, x: &Bound<'py, PyAny>, what: &str) -> PyResult<PyReadonlyArray1<'py, f64>> {
    let np = py.import("numpy")?;
    let arr =
        np.call_method1("ascontiguousarray", (x, "float64")).map_err(|e| input_err(py, format!("{what}: {e}")))?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    if ndim != 1 {
        let shape = arr.getattr("shape")?.str()?.to_string();
        return Err(input_err(py, format!("{what}: expected a 1-D array, found shape {shape}")));
    }
    Ok(arr.cast_into::<PyArray1<f64>>()?.readonly())
}

/// A serde_json value as a Python object (dict, list, float, int, str, bool, None).
fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        serde_json::Value::Null => py.None().into_bound(py),
        serde_json::Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        serde_json::Value::Number(n) => match n.as_i64() {
            Some(i) => i.into_pyobject(py)?.into_any(),
            None => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        serde_json::Value::String(s) => s.into_pyobject(py)?.into_any(),
        serde_json::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x)?)?;
            }
            l.into_any()
        }
        serde_json::Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = m.row_iter().map(|r| r.iter().copied().collect()).collect();
    if m.nrows() == 0 {
        return PyArray1::<f64>::from_vec(py, vec![]).reshape([0, m.ncols()]);
    }
    PyArray2::from_vec2(py, &rows).map_err(|e| input_err(py, e.to_string()))
}

/// A seat, cushion and occupant model (a seatdyn model file).
///
/// Units are SI throughout: displacements in m (positive up, from the unloaded
/// geometry), velocities in m/s, accelerations in m/s^2, forces in N (connector forces
/// tension positive), frequencies in Hz, times in s.
#[pyclass(name = "Model", module = "seatdyn")]
#[derive(Clone)]
struct PyModel {
    inner: seatdyn::model::Model,
    /// The file text, its name and folder, and every `set` since: what a pickled model
    /// (a Dask task) is rebuilt from.
    text: String,
    file: String,
    dir: PathBuf,
    changes: Vec<(String, f64, Option<String>)>,
}

impl PyModel {
    fn parse(py: Python<'_>, file: String, text: String, dir: PathBuf) -> PyResult<PyModel> {
        let (f, t, d) = (file.clone(), text.clone(), dir.clone());
        let inner = compute(py, move || Ok(seatdyn::model::Model::parse(&f, &t, &d)?))?;
        Ok(PyModel { inner, text, file, dir, changes: vec![] })
    }
}

#[pymethods]
impl PyModel {
    /// Model.load(path) -> Model: reads a model file (TOML).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyModel> {
        let (file, text, dir) = seatdyn::model::Model::read(&path).map_err(|e| to_py_err(py, e.into()))?;
        PyModel::parse(py, file, text, dir)
    }

    /// Model.from_str(text, name="<string>", dir=".") -> Model: parses model text;
    /// `name` labels it in error messages, `dir` resolves relative record paths.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>".to_string(), dir = PathBuf::from(".")))]
    fn from_str(py: Python<'_>, text: String, name: String, dir: PathBuf) -> PyResult<PyModel> {
        PyModel::parse(py, name, text, dir)
    }

    /// Rebuilds a pickled model (used by pickle; see __reduce__).
    #[staticmethod]
    fn _restore(
        py: Python<'_>,
        text: String,
        file: String,
        dir: PathBuf,
        changes: Vec<(String, f64, Option<String>)>,
    ) -> PyResult<PyModel> {
        let mut m = PyModel::parse(py, file, text, dir)?;
        for (p, v, u) in changes {
            m.set(py, &p, v, u)?;
        }
        Ok(m)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let m = slf.borrow();
        let restore = slf.getattr("_restore")?;
        let args = (m.text.clone(), m.file.clone(), m.dir.clone(), m.changes.clone()).into_pyobject(py)?;
        PyTuple::new(py, [restore.into_any(), args.into_any()])
    }

    /// model.set(path, value, unit=None) -> float: changes a parameter (`cushion.k3`);
    /// the value is in `unit` when given (its dimension is checked), else in the unit
    /// the file used for that field (SI if none). Returns the SI value.
    #[pyo3(signature = (path, value, unit = None))]
    fn set(&mut self, py: Python<'_>, path: &str, value: f64, unit: Option<String>) -> PyResult<f64> {
        let v = self.inner.set(path, value, unit.as_deref()).map_err(|e| to_py_err(py, e.into()))?;
        self.changes.push((path.to_string(), value, unit));
        Ok(v)
    }

    /// model.parameters() -> dict: every parameter path and its value in SI units.
    fn parameters(&mut self) -> BTreeMap<String, f64> {
        self.inner.param_list().into_iter().collect()
    }

    /// model.copy() -> Model: an independent copy (a sweep point changes its copy).
    fn copy(&self) -> PyModel {
        self.clone()
    }

    /// model.toml() -> str: the model file's text (changes made by `set` are kept
    /// separately and reapplied when a pickled model is rebuilt).
    fn toml(&self) -> String {
        self.text.clone()
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// model.check() -> dict: assembles the model and lists its nodes, elements,
    /// excitations, states and parameter paths (a bad model raised ModelError already
    /// when it was loaded).
    fn check<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.inner.clone();
        let states = compute(py, move || Ok(seatdyn::model::System::new(&m, vec![], vec![]).state_names()))?;
        let d = PyDict::new(py);
        d.set_item("name", &self.inner.name)?;
        d.set_item("nodes", self.inner.nodes.iter().map(|n| n.name.clone()).collect::<Vec<_>>())?;
        d.set_item("elements", self.inner.elements.iter().map(|e| e.name.clone()).collect::<Vec<_>>())?;
        d.set_item("excitations", self.inner.excitations.iter().map(|e| e.name.clone()).collect::<Vec<_>>())?;
        d.set_item("states", states)?;
        d.set_item("parameters", self.parameters())?;
        Ok(d)
    }

    /// model.equilibrium() -> dict: the static equilibrium: `positions` (node -> m from
    /// the unloaded geometry, positive up), `forces` (element -> N, tension positive),
    /// `extensions` (element -> m), `iterations` and `residual` (N) of the Newton solve
    /// (None when the file's [initial] gives the state).
    fn equilibrium<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.inner.clone();
        let st = compute(py, move || inspect::static_state(&m))?;
        let d = PyDict::new(py);
        let positions = PyDict::new(py);
        for (n, x, _) in &st.positions {
            positions.set_item(n, x)?;
        }
        let (forces, extensions) = (PyDict::new(py), PyDict::new(py));
        for (n, f, u) in &st.elements {
            forces.set_item(n, f)?;
            extensions.set_item(n, u)?;
        }
        d.set_item("positions", positions)?;
        d.set_item("forces", forces)?;
        d.set_item("extensions", extensions)?;
        d.set_item("iterations", st.solve.map(|s| s.0))?;
        d.set_item("residual", st.solve.map(|s| s.1))?;
        Ok(d)
    }

    /// model.simulate(duration=None, fs=None, inputs=None, method=None, rtol=None,
    /// atol=None) -> Run: static equilibrium, then a dynamic run sampled at t = k / fs
    /// (the same numbers as `seatdyn simulate`'s timeseries.csv). `duration` s and `fs`
    /// Hz default to the model's; `inputs` maps a `record` excitation's name to a 1-D
    /// array sampled at `fs` (from t = 0) or to a `(t, y)` pair; `method` is "dopri5",
    /// "dop853" or "radau5".
    #[pyo3(signature = (duration = None, fs = None, inputs = None, method = None, rtol = None, atol = None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate(
        &self,
        py: Python<'_>,
        duration: Option<f64>,
        fs: Option<f64>,
        inputs: Option<&Bound<'_, PyDict>>,
        method: Option<&str>,
        rtol: Option<f64>,
        atol: Option<f64>,
    ) -> PyResult<PyRun> {
        let method = match method {
            None => None,
            Some(m) => Some(
                Method::from_name(m)
                    .ok_or_else(|| input_err(py, format!("method `{m}`: expected dopri5, dop853 or radau5")))?,
            ),
        };
        let mut records = BTreeMap::new();
        if let Some(inputs) = inputs {
            let rate = fs.unwrap_or(self.inner.output.fs);
            for (k, v) in inputs.iter() {
                let name: String = k.extract()?;
                let source = format!("inputs[{name:?}]");
                let rec = if let Ok(t) = v.cast::<PyTuple>() {
                    if t.len() != 2 {
                        return Err(input_err(py, format!("{source}: expected an array or a (t, y) pair")));
                    }
                    let (tt, yy) = (array1(py, &t.get_item(0)?, &source)?, array1(py, &t.get_item(1)?, &source)?);
                    Record::from_samples(&source, slice(py, &tt, &source)?, slice(py, &yy, &source)?)
                } else {
                    let yy = array1(py, &v, &source)?;
                    Record::at_rate(&source, rate, slice(py, &yy, &source)?)
                };
                records.insert(name, rec.map_err(|e| to_py_err(py, e.into()))?);
            }
        }
        let opts = RunOptions { duration, fs, method, rtol, atol, records, ..RunOptions::default() };
        let m = self.inner.clone();
        let run = compute(py, move || seatdyn::run::simulate(&m, &opts, &mut |_, _| {}))?;
        PyRun::new(py, run)
    }

    /// model.frf(input, output=None, kind="transmissibility", frequencies=None,
    /// reference=None) -> complex128 array: the exact frequency response of the model
    /// linearized at its static equilibrium, at `frequencies` (Hz; default 400 values
    /// log-spaced over 0.1-50 Hz). `input`: a base node (unit displacement) or a mass
    /// node (unit force); `output`: a node (`head`, `head.a`), an element force
    /// (`cushion.f`) or "driving"; `kind`: "transmissibility" (-), "apparent-mass"
    /// (kg), "impedance" (N s/m) or "dynamic-stiffness" (N/m).
    #[pyo3(signature = (input, output = None, kind = "transmissibility".to_string(), frequencies = None, reference = None))]
    fn frf<'py>(
        &self,
        py: Python<'py>,
        input: String,
        output: Option<String>,
        kind: String,
        frequencies: Option<&Bound<'py, PyAny>>,
        reference: Option<String>,
    ) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
        let freqs: Vec<f64> = match frequencies {
            Some(f) => slice(py, &array1(py, f, "frequencies")?, "frequencies")?.to_vec(),
            None => (0..400).map(|k| 0.1 * 500f64.powf(k as f64 / 399.0)).collect(),
        };
        let m = self.inner.clone();
        let h = compute(py, move || {
            seatdyn::linear::frequency_response(&m, &input, output.as_deref(), &kind, reference.as_deref(), &freqs)
        })?;
        Ok(PyArray1::from_vec(py, h.into_iter().map(|c| Complex64::new(c.re, c.im)).collect()))
    }

    /// model.modes() -> list of dict: the linear modes at the static equilibrium,
    /// sorted by natural frequency: `eigenvalue` (complex, 1/s), `natural_frequency`
    /// and `damped_frequency` (Hz), `damping_ratio`, `shape` (mass node -> complex
    /// displacement, the largest 1).
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let m = self.inner.clone();
        let modes = compute(py, move || seatdyn::linear::modes(&m))?;
        let l = PyList::empty(py);
        for md in &modes {
            let d = PyDict::new(py);
            d.set_item("eigenvalue", Complex64::new(md.eigenvalue.re, md.eigenvalue.im))?;
            d.set_item("natural_frequency", md.natural_frequency)?;
            d.set_item("damped_frequency", md.damped_frequency)?;
            d.set_item("damping_ratio", md.damping_ratio)?;
            let shape = PyDict::new(py);
            for (n, c) in &md.shape {
                shape.set_item(&self.inner.nodes[*n].name, Complex64::new(c.re, c.im))?;
            }
            d.set_item("shape", shape)?;
            l.append(d)?;
        }
        Ok(l)
    }

    /// model.linearize(inputs, outputs) -> StateSpace: the model linearized at its
    /// static equilibrium, x' = A x + B u, y = C x + D u (deviations from equilibrium,
    /// SI). `inputs`: "BASE.x", "BASE.v" or "BASE.a" (a base driven by displacement,
    /// velocity or acceleration) or "MASS.f" (a force on a mass); `outputs`: "NODE.x",
    /// "NODE.v", "NODE.a", "ELEMENT.f", "ELEMENT.u" or an element state. Unpacks as
    /// `A, B, C, D`; `.states`, `.inputs`, `.outputs` name the signals.
    fn linearize(&self, py: Python<'_>, inputs: Vec<String>, outputs: Vec<String>) -> PyResult<PyStateSpace> {
        let m = self.inner.clone();
        let named = compute(py, move || seatdyn::linear::state_space(&m, &inputs, &outputs))?;
        let ss = &named.model;
        Ok(PyStateSpace {
            a: matrix(py, &ss.a)?.unbind(),
            b: matrix(py, &ss.b)?.unbind(),
            c: matrix(py, &ss.c)?.unbind(),
            d: matrix(py, &ss.d)?.unbind(),
            states: ss.states.clone(),
            inputs: named.inputs,
            outputs: named.outputs,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "<seatdyn.Model {:?} from {}: {} nodes, {} elements>",
            self.inner.name,
            self.file,
            self.inner.nodes.len(),
            self.inner.elements.len()
        )
    }
}

/// A finished run: `run.t` (s), `run[channel]` (numpy arrays, SI), `run.channels`,
/// `run.summary` (the dict of summary.json).
#[pyclass(name = "Run", module = "seatdyn")]
struct PyRun {
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    #[pyo3(get)]
    channels: Vec<String>,
    columns: Vec<Py<PyArray1<f64>>>,
    #[pyo3(get)]
    summary: Py<PyAny>,
}

impl PyRun {
    fn new(py: Python<'_>, run: seatdyn::run::Run) -> PyResult<PyRun> {
        let t = PyArray1::from_vec(py, run.times()).unbind();
        let out = &run.output;
        let columns =
            out.names.iter().map(|n| PyArray1::from_vec(py, out.channel(n).unwrap_or_default()).unbind()).collect();
        Ok(PyRun { t, channels: out.names.clone(), columns, summary: json_to_py(py, &run.summary)?.unbind() })
    }
}

#[pymethods]
impl PyRun {
    fn __getitem__(&self, py: Python<'_>, channel: &str) -> PyResult<Py<PyArray1<f64>>> {
        match self.channels.iter().position(|c| c == channel) {
            Some(i) => Ok(self.columns[i].clone_ref(py)),
            None => {
                Err(PyKeyError::new_err(format!("no channel `{channel}` (channels: {})", self.channels.join(", "))))
            }
        }
    }

    fn __contains__(&self, channel: &str) -> bool {
        self.channels.iter().any(|c| c == channel)
    }

    fn __len__(&self) -> usize {
        self.channels.len()
    }

    /// run.to_pandas() -> pandas.DataFrame indexed by t (s), one column per channel.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas")?;
        let data = PyDict::new(py);
        for (n, c) in self.channels.iter().zip(&self.columns) {
            data.set_item(n, c.clone_ref(py))?;
        }
        let index = pd.call_method1("Index", (self.t.clone_ref(py),))?;
        index.setattr("name", "t")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("index", index)?;
        pd.call_method("DataFrame", (data,), Some(&kwargs))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let n = self.t.bind(py).len();
        format!("<seatdyn.Run: {} channels, {n} samples>", self.channels.len())
    }
}

/// The model linearized at its static equilibrium: `A, B, C, D = ss` (numpy arrays),
/// with the names of its `states`, `inputs` and `outputs`.
#[pyclass(name = "StateSpace", module = "seatdyn")]
struct PyStateSpace {
    #[pyo3(get, name = "A")]
    a: Py<PyArray2<f64>>,
    #[pyo3(get, name = "B")]
    b: Py<PyArray2<f64>>,
    #[pyo3(get, name = "C")]
    c: Py<PyArray2<f64>>,
    #[pyo3(get, name = "D")]
    d: Py<PyArray2<f64>>,
    #[pyo3(get)]
    states: Vec<String>,
    #[pyo3(get)]
    inputs: Vec<String>,
    #[pyo3(get)]
    outputs: Vec<String>,
}

#[pymethods]
impl PyStateSpace {
    fn __len__(&self) -> usize {
        4
    }

    fn __getitem__(&self, py: Python<'_>, i: isize) -> PyResult<Py<PyArray2<f64>>> {
        let m = [&self.a, &self.b, &self.c, &self.d];
        let k = if i < 0 { i + 4 } else { i };
        if !(0..4).contains(&k) {
            return Err(pyo3::exceptions::PyIndexError::new_err("a state space has four matrices: A, B, C, D"));
        }
        Ok(m[k as usize].clone_ref(py))
    }

    fn __repr__(&self) -> String {
        format!(
            "<seatdyn.StateSpace: {} states, inputs {:?}, outputs {:?}>",
            self.states.len(),
            self.inputs,
            self.outputs
        )
    }
}

/// Frequencies (Hz) and a real spectrum, as scipy returns them.
type RealSpectrum<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);
/// Frequencies (Hz) and a complex spectrum.
type ComplexSpectrum<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<Complex64>>);

/// The window argument: a name or an array of samples.
fn window_arg(py: Python<'_>, w: &Bound<'_, PyAny>) -> PyResult<Window> {
    if let Ok(name) = w.extract::<String>() {
        return spectrum::window(&name).map_err(|f| to_py_err(py, f));
    }
    if w.cast::<PyTuple>().is_ok() {
        return Err(input_err(py, "window: parametrized windows (tuples) are not supported; give a name or an array"));
    }
    Ok(Window::Custom(slice(py, &array1(py, w, "window")?, "window")?.to_vec()))
}

fn spectral_err(e: spectral::SpectralError) -> Failure {
    bad(e.to_string())
}

/// Arguments scipy.signal has and seatdyn does not support (other values than these
/// defaults are refused, never ignored).
fn scipy_only(py: Python<'_>, return_onesided: bool, axis: i64, average: &str, ndim_ok: bool) -> PyResult<()> {
    if !return_onesided {
        return Err(input_err(py, "return_onesided=False: only one-sided spectra of real signals are supported"));
    }
    if axis != -1 && !(axis == 0 && ndim_ok) {
        return Err(input_err(py, "axis: only 1-D signals are supported (axis=-1)"));
    }
    if average != "mean" {
        return Err(input_err(py, format!("average `{average}`: only 'mean' is supported")));
    }
    Ok(())
}

/// Welch settings from scipy's arguments; `window` and `detrend` default to scipy's
/// 'hann' and 'constant'.
#[allow(clippy::too_many_arguments)]
fn config(
    py: Python<'_>,
    fs: f64,
    window: Option<&Bound<'_, PyAny>>,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    detrend: Option<&Bound<'_, PyAny>>,
    scaling: &str,
) -> PyResult<spectral::WelchConfig> {
    let detrend = match detrend {
        None => "constant".to_string(),
        Some(d) => detrend_arg(py, d)?,
    };
    let w = match window {
        None => Window::Hann,
        Some(w) => window_arg(py, w)?,
    };
    spectrum::welch_config(fs, w, nperseg, noverlap, nfft, &detrend, scaling).map_err(|f| to_py_err(py, f))
}

/// scipy's `detrend`: 'constant', 'linear' or False.
fn detrend_arg(py: Python<'_>, detrend: &Bound<'_, PyAny>) -> PyResult<String> {
    if detrend.is_instance_of::<pyo3::types::PyBool>() {
        if detrend.extract::<bool>()? {
            return Err(input_err(py, "detrend=True: give 'constant', 'linear' or False"));
        }
        return Ok("none".to_string());
    }
    detrend.extract::<String>().map_err(|_| input_err(py, "detrend: expected 'constant', 'linear' or False"))
}

/// welch(x, fs=1.0, window='hann', nperseg=None, noverlap=None, nfft=None,
/// detrend='constant', return_onesided=True, scaling='density', axis=-1,
/// average='mean') -> (f, Pxx): Welch's power spectral density, as scipy.signal.welch
/// (f in Hz; Pxx in units^2/Hz, or units^2 with scaling='spectrum').
#[pyfunction]
#[pyo3(signature = (x, fs = 1.0, window = None, nperseg = None, noverlap = None, nfft = None, detrend = None, return_onesided = true, scaling = "density", axis = -1, average = "mean"))]
#[allow(clippy::too_many_arguments)]
fn welch<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    fs: f64,
    window: Option<&Bound<'py, PyAny>>,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    detrend: Option<&Bound<'py, PyAny>>,
    return_onesided: bool,
    scaling: &str,
    axis: i64,
    average: &str,
) -> PyResult<RealSpectrum<'py>> {
    scipy_only(py, return_onesided, axis, average, true)?;
    let cfg = config(py, fs, window, nperseg, noverlap, nfft, detrend, scaling)?;
    let xa = array1(py, x, "x")?;
    let xs = slice(py, &xa, "x")?;
    let s = compute(py, move || spectral::welch(xs, &cfg).map_err(spectral_err))?;
    Ok((PyArray1::from_vec(py, s.f), PyArray1::from_vec(py, s.p)))
}

/// csd(x, y, fs=1.0, window='hann', nperseg=None, noverlap=None, nfft=None,
/// detrend='constant', return_onesided=True, scaling='density', axis=-1,
/// average='mean') -> (f, Pxy): cross spectral density (mean of conj(X) Y), as
/// scipy.signal.csd.
#[pyfunction]
#[pyo3(signature = (x, y, fs = 1.0, window = None, nperseg = None, noverlap = None, nfft = None, detrend = None, return_onesided = true, scaling = "density", axis = -1, average = "mean"))]
#[allow(clippy::too_many_arguments)]
fn csd<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    fs: f64,
    window: Option<&Bound<'py, PyAny>>,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    detrend: Option<&Bound<'py, PyAny>>,
    return_onesided: bool,
    scaling: &str,
    axis: i64,
    average: &str,
) -> PyResult<ComplexSpectrum<'py>> {
    scipy_only(py, return_onesided, axis, average, true)?;
    let cfg = config(py, fs, window, nperseg, noverlap, nfft, detrend, scaling)?;
    let (xa, ya) = (array1(py, x, "x")?, array1(py, y, "y")?);
    let (xs, ys) = (slice(py, &xa, "x")?, slice(py, &ya, "y")?);
    let s = compute(py, move || spectral::csd(xs, ys, &cfg).map_err(spectral_err))?;
    Ok((PyArray1::from_vec(py, s.f), PyArray1::from_vec(py, s.p.iter().map(|c| Complex64::new(c.re, c.im)).collect())))
}

/// coherence(x, y, fs=1.0, window='hann', nperseg=None, noverlap=None, nfft=None,
/// detrend='constant', axis=-1) -> (f, Cxy): magnitude squared coherence, as
/// scipy.signal.coherence.
#[pyfunction]
#[pyo3(signature = (x, y, fs = 1.0, window = None, nperseg = None, noverlap = None, nfft = None, detrend = None, axis = -1))]
#[allow(clippy::too_many_arguments)]
fn coherence<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    fs: f64,
    window: Option<&Bound<'py, PyAny>>,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    detrend: Option<&Bound<'py, PyAny>>,
    axis: i64,
) -> PyResult<RealSpectrum<'py>> {
    scipy_only(py, true, axis, "mean", true)?;
    let cfg = config(py, fs, window, nperseg, noverlap, nfft, detrend, "density")?;
    let (xa, ya) = (array1(py, x, "x")?, array1(py, y, "y")?);
    let (xs, ys) = (slice(py, &xa, "x")?, slice(py, &ya, "y")?);
    let s = compute(py, move || spectral::coherence(xs, ys, &cfg).map_err(spectral_err))?;
    Ok((PyArray1::from_vec(py, s.f), PyArray1::from_vec(py, s.p)))
}

/// transmissibility(x, y, fs, estimator="h1", window='hann', nperseg=None,
/// noverlap=None, nfft=None, detrend='constant') -> (f, H, coherence): the frequency
/// response of output `y` to input `x` by H1 (Pxy / Pxx, as MATLAB tfestimate: noise on
/// the output) or H2 (Pyy / Pyx: noise on the input), with the magnitude squared
/// coherence; f in Hz.
#[pyfunction]
#[pyo3(signature = (x, y, fs, estimator = "h1", window = None, nperseg = None, noverlap = None, nfft = None, detrend = None))]
#[allow(clippy::too_many_arguments)]
#[allow(clippy::type_complexity)]
fn transmissibility<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    fs: f64,
    estimator: &str,
    window: Option<&Bound<'py, PyAny>>,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    detrend: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<Complex64>>, Bound<'py, PyArray1<f64>>)> {
    let cfg = config(py, fs, window, nperseg, noverlap, nfft, detrend, "density")?;
    let (xa, ya) = (array1(py, x, "x")?, array1(py, y, "y")?);
    let (xs, ys) = (slice(py, &xa, "x")?, slice(py, &ya, "y")?);
    let est = estimator.to_string();
    let (f, h, c) = compute(py, move || {
        let r = spectral::frequency_response(xs, ys, &cfg).map_err(spectral_err)?;
        let h = spectrum::estimator(&r, &est)?;
        Ok((r.f.clone(), h, r.coherence()))
    })?;
    Ok((
        PyArray1::from_vec(py, f),
        PyArray1::from_vec(py, h.into_iter().map(|c| Complex64::new(c.re, c.im)).collect()),
        PyArray1::from_vec(py, c),
    ))
}

fn weighting_arg(py: Python<'_>, name: &str) -> PyResult<Weighting> {
    Weighting::from_name(name)
        .ok_or_else(|| input_err(py, format!("weighting `{name}`: expected Wk, Wd, Wb, Wc, We, Wf or Wj")))
}

/// weighting(name, f) -> complex128 array: the ISO 2631-1 / ISO 8041 frequency
/// weighting `name` (Wk, Wd, Wb, Wc, We, Wf, Wj; band limiting included) at
/// frequencies f (Hz).
#[pyfunction]
fn weighting<'py>(py: Python<'py>, name: &str, f: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
    let w = weighting_arg(py, name)?;
    let fa = array1(py, f, "f")?;
    let fs = slice(py, &fa, "f")?;
    let h = compute(py, move || {
        if let Some(v) = fs.iter().find(|v| !v.is_finite() || **v < 0.0) {
            return Err(bad(format!("f: each frequency must be a finite number >= 0 Hz, found {v}")));
        }
        Ok(fs.iter().map(|&f| w.response(f)).collect::<Vec<_>>())
    })?;
    Ok(PyArray1::from_vec(py, h.into_iter().map(|c| Complex64::new(c.re, c.im)).collect()))
}

/// comfort(a, fs, weighting="Wk", k=1.0, method="fft", tau=1.0, reference=None) ->
/// dict: the ISO 2631-1 figures of acceleration `a` (m/s^2) sampled at `fs` Hz: `aw`
/// (m/s^2), `vdv` (m/s^1.75), `msdv` (m/s^1.5), `mtvv_linear` and `mtvv_exponential`
/// (running r.m.s. over `tau` s), `peak`, `crest_factor`, the ratios of ISO 2631-1
/// 6.3.3, `comfort_reaction` (Annex C) and `k`, `k_aw` (the axis-multiplied a_w); with
/// the floor acceleration `reference`, also `seat_percent` (ISO 10326-1). `method`:
/// "fft" (exact analog weighting) or "filter" (pre-warped IIR, with its
/// `filter_error`).
#[pyfunction]
#[pyo3(signature = (a, fs, weighting = "Wk", k = 1.0, method = "fft", tau = 1.0, reference = None))]
#[allow(clippy::too_many_arguments)]
fn comfort<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    fs: f64,
    weighting: &str,
    k: f64,
    method: &str,
    tau: f64,
    reference: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let w = weighting_arg(py, weighting)?;
    if !(k.is_finite() && k > 0.0) {
        return Err(input_err(py, format!("k: the axis multiplying factor must be a finite number > 0, found {k}")));
    }
    let aa = array1(py, a, "a")?;
    let xs = slice(py, &aa, "a")?;
    let ra = reference.map(|r| array1(py, r, "reference")).transpose()?;
    let rs = ra.as_ref().map(|r| slice(py, r, "reference")).transpose()?;
    let method = method.to_string();
    let (_, mut j) = compute(py, move || comfort_job::channel_figures(xs, fs, w, &method, tau, rs))?;
    j["k"] = serde_json::json!(k);
    j["k_aw"] = serde_json::json!(k * j["aw"].as_f64().unwrap_or(f64::NAN));
    json_to_py(py, &j)
}

/// The native part of the seatdyn package; use it through `import seatdyn`.
#[pymodule]
fn _seatdyn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_class::<PyRun>()?;
    m.add_class::<PyStateSpace>()?;
    m.add_function(wrap_pyfunction!(welch, m)?)?;
    m.add_function(wrap_pyfunction!(csd, m)?)?;
    m.add_function(wrap_pyfunction!(coherence, m)?)?;
    m.add_function(wrap_pyfunction!(transmissibility, m)?)?;
    m.add_function(wrap_pyfunction!(weighting, m)?)?;
    m.add_function(wrap_pyfunction!(comfort, m)?)?;
    Ok(())
}
