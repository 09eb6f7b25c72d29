//! `seatdyn.Stepper`: a model advanced one communication step at a time with its
//! inputs set from Python (a co-simulation master written in Python, or a controller
//! in the loop). The numerics are the library's `seatdyn::stepper::Stepper`.

use crate::convert::*;
use numpy::PyArray1;
use pyo3::prelude::*;

/// Stepper(model): the model at its static equilibrium at t = 0, every input 0.
///
/// `inputs` names the model's `signal = "input"` excitations (`units` their SI
/// units), `channels` the outputs. `set_input(name, value, derivative=None)` sets an
/// input for the next `step(h)` (held over the step, or linear with the derivative);
/// `outputs()` gives the channels at `t` as a numpy array, `run[channel]` one value;
/// `snapshot()` and `restore(s)` roll a step back.
#[pyclass(name = "Stepper", module = "seatdyn")]
pub(crate) struct PyStepper {
    inner: seatdyn::stepper::Stepper,
}

/// A state of a `Stepper`, from `Stepper.snapshot()`.
#[pyclass(name = "Snapshot", module = "seatdyn")]
pub(crate) struct PySnapshot {
    inner: seatdyn::stepper::Snapshot,
}

impl PyStepper {
    fn port(&self, py: Python<'_>, name: &str) -> PyResult<usize> {
        let ports = self.inner.ports();
        ports.iter().position(|p| p.name == name).ok_or_else(|| {
            let names: Vec<String> = ports.iter().map(|p| p.name.clone()).collect();
            unknown_name(py, "input", name, &names)
        })
    }
}

#[pymethods]
impl PyStepper {
    #[new]
    fn new(py: Python<'_>, model: PyRef<'_, crate::model::PyModel>) -> PyResult<PyStepper> {
        let m = model.inner.clone();
        let inner = compute(py, move || seatdyn::stepper::Stepper::new(&m))?;
        Ok(PyStepper { inner })
    }

    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.inner.ports().iter().map(|p| p.name.clone()).collect()
    }

    /// The SI unit of each input and output channel, by name.
    #[getter]
    fn units(&self) -> std::collections::BTreeMap<String, String> {
        let (names, units) = self.inner.channels();
        let mut out: std::collections::BTreeMap<String, String> =
            names.iter().zip(units).map(|(n, u)| (n.clone(), u.to_string())).collect();
        out.extend(self.inner.ports().iter().map(|p| (p.name.clone(), p.unit().to_string())));
        out
    }

    #[getter]
    fn channels(&self) -> Vec<String> {
        self.inner.channels().0.to_vec()
    }

    /// The current time, s.
    #[getter]
    fn t(&self) -> f64 {
        self.inner.time()
    }

    #[pyo3(signature = (name, value, derivative = None))]
    fn set_input(&mut self, py: Python<'_>, name: &str, value: f64, derivative: Option<f64>) -> PyResult<()> {
        let k = self.port(py, name)?;
        self.inner.set_input(k, value, derivative.as_slice()).map_err(|e| to_py_err(py, e))
    }

    /// Advances by `h` s with the inputs as set (the GIL released meanwhile).
    fn step(&mut self, py: Python<'_>, h: f64) -> PyResult<()> {
        let inner = &mut self.inner;
        compute_inline(py, move || inner.step(h))
    }

    fn outputs<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.outputs())
    }

    fn __getitem__(&mut self, py: Python<'_>, channel: &str) -> PyResult<f64> {
        let i = self
            .inner
            .channels()
            .0
            .iter()
            .position(|c| c == channel)
            .ok_or_else(|| unknown_name(py, "channel", channel, self.inner.channels().0))?;
        Ok(self.inner.outputs()[i])
    }

    fn snapshot(&self) -> PySnapshot {
        PySnapshot { inner: self.inner.snapshot() }
    }

    fn restore(&mut self, py: Python<'_>, snapshot: PyRef<'_, PySnapshot>) -> PyResult<()> {
        self.inner.restore(&snapshot.inner).map_err(|e| to_py_err(py, e))
    }
}
