//! `seatdyn.Model`, `seatdyn.Run` and `seatdyn.StateSpace`.

use crate::convert::*;
use numpy::{Complex64, PyArray1, PyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use seatdyn::jobs::inspect;
use seatdyn::model::records::Record;
use seatdyn::model::simulate::RunOptions;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A seat, cushion and occupant model (a seatdyn model file).
///
/// Units are SI throughout: displacements in m (positive up, from the unloaded
/// geometry), velocities in m/s, accelerations in m/s^2, forces in N (connector forces
/// tension positive), frequencies in Hz, times in s.
#[pyclass(name = "Model", module = "seatdyn")]
#[derive(Clone)]
pub(crate) struct PyModel {
    pub(crate) inner: seatdyn::model::Model,
    /// The file text, its name and folder, and every change since, in order: what a
    /// pickled model (a Dask task) is rebuilt from.
    text: String,
    file: String,
    dir: PathBuf,
    edits: Vec<Edit>,
}

/// A change made to a model since it was read. They are replayed in order, since a
/// `set` after a `reseed` may override a seed-derived value and a `reseed` after a
/// `set` overrides a seed that was set.
#[derive(Clone)]
enum Edit {
    Set { path: String, value: f64, unit: Option<String> },
    Reseed(u64),
}

impl PyModel {
    fn parse(py: Python<'_>, file: String, text: String, dir: PathBuf) -> PyResult<PyModel> {
        let (f, t, d) = (file.clone(), text.clone(), dir.clone());
        let inner = compute(py, move || Ok(seatdyn::model::Model::parse(&f, &t, &d)?))?;
        Ok(PyModel { inner, text, file, dir, edits: vec![] })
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
        edits: Vec<Bound<'_, PyTuple>>,
    ) -> PyResult<PyModel> {
        let mut m = PyModel::parse(py, file, text, dir)?;
        for e in edits {
            match e.get_item(0)?.extract::<String>()?.as_str() {
                "reseed" => {
                    m.reseed(e.get_item(1)?.extract()?);
                }
                _ => {
                    let (_, path, value, unit): (String, String, f64, Option<String>) = e.extract()?;
                    m.set(py, &path, value, unit)?;
                }
            }
        }
        Ok(m)
    }

    /// model.reseed(seed) -> int: gives every random excitation (random, ISO 7096, road
    /// profile) its own seed drawn from `seed`, in file order; returns how many.
    fn reseed(&mut self, seed: u64) -> usize {
        self.edits.push(Edit::Reseed(seed));
        seatdyn::sweep::reseed(&mut self.inner, seed)
    }

    /// model._point(point, index, seed) -> Model: the model of sweep point `index`
    /// (random seeds from `seatdyn.point_seed(seed, index)`, then the point's values set).
    fn _point(&self, py: Python<'_>, point: Vec<(String, f64)>, index: u64, seed: u64) -> PyResult<PyModel> {
        let (inner, s) = seatdyn::sweep::point_model(&self.inner, &point, index, seed).map_err(|f| to_py_err(py, f))?;
        let mut m = self.clone();
        m.inner = inner;
        m.edits.push(Edit::Reseed(s));
        m.edits.extend(point.into_iter().map(|(path, value)| Edit::Set { path, value, unit: None }));
        Ok(m)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let m = slf.borrow();
        let restore = slf.getattr("_restore")?;
        let edits = PyList::empty(py);
        for e in &m.edits {
            match e {
                Edit::Set { path, value, unit } => edits.append(("set", path, *value, unit.clone()))?,
                Edit::Reseed(seed) => edits.append(("reseed", *seed))?,
            }
        }
        let args = (m.text.clone(), m.file.clone(), m.dir.clone(), edits).into_pyobject(py)?;
        PyTuple::new(py, [restore.into_any(), args.into_any()])
    }

    /// model.set(path, value, unit=None) -> float: changes a parameter (`cushion.k3`);
    /// the value is in `unit` when given (its dimension is checked), else in the unit
    /// the file used for that field (SI if none). Returns the SI value.
    #[pyo3(signature = (path, value, unit = None))]
    fn set(&mut self, py: Python<'_>, path: &str, value: f64, unit: Option<String>) -> PyResult<f64> {
        let v = self.inner.set(path, value, unit.as_deref()).map_err(|e| to_py_err(py, e.into()))?;
        self.edits.push(Edit::Set { path: path.to_string(), value, unit });
        Ok(v)
    }

    /// model.set_params(path) -> dict: applies a parameters file of `"PATH" = VALUE`
    /// lines (an identification's best.toml; each value in the model file's unit for
    /// that path, as `set`), as `simulate --params`; returns the values applied.
    fn set_params(&mut self, py: Python<'_>, path: PathBuf) -> PyResult<std::collections::BTreeMap<String, f64>> {
        let applied = seatdyn::jobs::apply_params(&mut self.inner, &path).map_err(|e| to_py_err(py, e))?;
        for (p, v) in &applied {
            self.edits.push(Edit::Set { path: p.clone(), value: *v, unit: None });
        }
        Ok(applied.into_iter().collect())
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
    /// "dop853" or "radau5"; `max_steps` the step budget (default: the model's
    /// `[solver] max_steps`, else 1e6 plus 200 per output sample).
    #[pyo3(signature = (duration = None, fs = None, inputs = None, method = None, rtol = None, atol = None, max_steps = None))]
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
        max_steps: Option<u64>,
    ) -> PyResult<PyRun> {
        let method = match method {
            None => None,
            Some(m) => Some(seatdyn::inputs::method_arg(m).map_err(|f| to_py_err(py, f))?),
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
        let opts = RunOptions { duration, fs, method, rtol, atol, max_steps, records, ..RunOptions::default() };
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
    #[pyo3(signature = (input, output = None, kind = seatdyn::defaults::FRF_KIND.to_string(), frequencies = None, reference = None))]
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
            None => seatdyn::linear::default_frequencies(),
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
/// `run.units` (channel -> SI unit, `m/s^2`), `run.summary` (the dict of summary.json).
#[pyclass(name = "Run", module = "seatdyn")]
pub(crate) struct PyRun {
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    #[pyo3(get)]
    channels: Vec<String>,
    #[pyo3(get)]
    units: std::collections::BTreeMap<String, String>,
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
        let units = out.names.iter().zip(&out.units).map(|(n, u)| (n.clone(), u.to_string())).collect();
        let summary = typed(py, "RunSummary", &run.summary)?.unbind();
        Ok(PyRun { t, channels: out.names.clone(), units, columns, summary })
    }
}

#[pymethods]
impl PyRun {
    fn __getitem__(&self, py: Python<'_>, channel: &str) -> PyResult<Py<PyArray1<f64>>> {
        match self.channels.iter().position(|c| c == channel) {
            Some(i) => Ok(self.columns[i].clone_ref(py)),
            None => Err(unknown_name(py, "channel", channel, &self.channels)),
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
pub(crate) struct PyStateSpace {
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
