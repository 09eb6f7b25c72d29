//! `seatdyn._seatdyn`: the Python module's native part. It converts between Python /
//! numpy and the `seatdyn` library and holds no numerics: every function here parses
//! its arguments, releases the GIL, calls one library function, and converts the
//! result back. Errors become the exceptions of `seatdyn.errors` (a located input-file
//! problem `ModelError` with `.file`, `.line`, `.field`; other bad input `InputError`;
//! a failed run `RunError`), and a Rust panic becomes `InternalError`, never an abort.

mod continuation;
mod convert;
mod dynamics;
mod jobs;
mod model;
mod observe;
mod spectral;
mod stepper;
mod sweep;

use model::{PyModel, PyRun, PyStateSpace};
use pyo3::prelude::*;

/// The native part of the seatdyn package; use it through `import seatdyn`.
#[pymodule]
fn _seatdyn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    observe::install();
    m.add_class::<PyModel>()?;
    m.add_class::<PyRun>()?;
    m.add_class::<PyStateSpace>()?;
    m.add_class::<stepper::PyStepper>()?;
    m.add_class::<stepper::PySnapshot>()?;
    m.add_function(wrap_pyfunction!(convert::_request_stop, m)?)?;
    m.add_function(wrap_pyfunction!(convert::_clear_stop, m)?)?;
    m.add_function(wrap_pyfunction!(spectral::welch, m)?)?;
    m.add_function(wrap_pyfunction!(spectral::csd, m)?)?;
    m.add_function(wrap_pyfunction!(spectral::coherence, m)?)?;
    m.add_function(wrap_pyfunction!(spectral::transmissibility, m)?)?;
    m.add_function(wrap_pyfunction!(spectral::weighting, m)?)?;
    m.add_function(wrap_pyfunction!(spectral::comfort, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::lyapunov, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::poincare, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::bifurcation, m)?)?;
    m.add_function(wrap_pyfunction!(continuation::periodic_orbit, m)?)?;
    m.add_function(wrap_pyfunction!(continuation::continuation, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::identify, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::validate, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::cushion, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::study, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::cosim, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::fmu, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::cushion_case, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::grid, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::latin_hypercube, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::point_seed, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_check_task, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_evaluate, m)?)?;
    Ok(())
}
