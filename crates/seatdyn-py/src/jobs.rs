//! `seatdyn.identify`, `validate`, `cushion` and `study`: the library jobs that write a
//! result folder, returning the figures of its main JSON file as Python objects.

use crate::convert::*;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use seatdyn::jobs::cushion::CushionArgs;
use seatdyn_fit::identify::IdentifyArgs;
use seatdyn_fit::records::Tables;
use seatdyn_fit::validate::ValidateArgs;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// `tables`: record name -> table (a dict of column -> 1-D array, or a pandas
/// DataFrame), as float64 vectors.
fn tables_arg(py: Python<'_>, tables: Option<&Bound<'_, PyDict>>) -> PyResult<Tables> {
    let mut out = Tables::new();
    for (name, table) in tables.into_iter().flat_map(|t| t.iter()) {
        let name: String = name.extract()?;
        let keys = table.call_method0("keys").map_err(|_| {
            input_err(py, format!("tables[{name:?}]: expected a dict of column -> array or a DataFrame"))
        })?;
        let mut columns = BTreeMap::new();
        for k in keys.try_iter()? {
            let k = k?;
            let col: String = k.str()?.to_string();
            let what = format!("tables[{name:?}][{col:?}]");
            let values = array1(py, &table.get_item(&k)?, &what)?;
            columns.insert(col, slice(py, &values, &what)?.to_vec());
        }
        out.insert(name, columns);
    }
    Ok(out)
}

/// identify(file, out="out/identify", resume=False, png=False, tables=None) -> dict:
/// runs the identification file `file` (as `seatdyn identify`), writing best.toml,
/// history.csv, result.json and report.html to `out`; returns result.json's figures
/// (`parameters`, `values` in SI, `objective`, ...). `tables` gives records in memory:
/// a `[[records]]` entry whose `file` is a key of `tables` reads its time, input and
/// measured columns from that dict of arrays (or DataFrame) instead of a CSV file.
#[pyfunction]
#[pyo3(signature = (file, out = PathBuf::from(seatdyn::defaults::IDENTIFY_OUT), resume = false, png = false, tables = None))]
pub(crate) fn identify<'py>(
    py: Python<'py>,
    file: PathBuf,
    out: PathBuf,
    resume: bool,
    png: bool,
    tables: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let tables = tables_arg(py, tables)?;
    let r = compute(py, move || seatdyn_fit::identify::identify(IdentifyArgs { file, out, resume, png, tables }))?;
    typed(py, "IdentifyFigures", &r.figures)
}

/// validate(file, params, out="out/validate", png=False, tables=None) -> dict: runs the
/// model with the fitted parameters `params` (a best.toml) on the identification
/// file's `[[validation]]` records (as `seatdyn validate`); returns validation.json's
/// figures (per record: time-domain r.m.s. deviation, PSD deviation in dB, r.m.s. and
/// peak differences). `tables` as for `identify`.
#[pyfunction]
#[pyo3(signature = (file, params, out = PathBuf::from(seatdyn::defaults::VALIDATE_OUT), png = false, tables = None))]
pub(crate) fn validate<'py>(
    py: Python<'py>,
    file: PathBuf,
    params: PathBuf,
    out: PathBuf,
    png: bool,
    tables: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let tables = tables_arg(py, tables)?;
    let r = compute(py, move || seatdyn_fit::validate::validate(ValidateArgs { file, params, out, png, tables }))?;
    typed(py, "ValidationFigures", &r.figures)
}

/// cushion(file, deflection_unit, force_unit, deflection="deflection", force="force",
/// time=None, frequency=None, preload=None, fit=(), monotonic=False,
/// coefficient_units=None, static_deflection=None, thickness=None, area=None,
/// out="out", png=False) -> dict: the force-deflection figures of a cushion record (as
/// `seatdyn cushion`): loading/unloading curves, hysteresis, secant/storage/loss
/// stiffness at `frequency` Hz, fits ("poly:1,3,5" or "hyperfoam:N"); returns
/// cushion.json's figures. Deflection and force are compression positive; lengths in
/// m, forces in N unless the unit arguments say otherwise.
#[pyfunction]
#[pyo3(signature = (file, deflection_unit, force_unit, deflection = seatdyn::defaults::DEFLECTION_COLUMN.to_string(), force = seatdyn::defaults::FORCE_COLUMN.to_string(), time = None, frequency = None, preload = None, fit = vec![], monotonic = false, coefficient_units = None, static_deflection = None, thickness = None, area = None, out = PathBuf::from(seatdyn::defaults::OUT), png = false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn cushion<'py>(
    py: Python<'py>,
    file: PathBuf,
    deflection_unit: String,
    force_unit: String,
    deflection: String,
    force: String,
    time: Option<String>,
    frequency: Option<f64>,
    preload: Option<f64>,
    fit: Vec<String>,
    monotonic: bool,
    coefficient_units: Option<String>,
    static_deflection: Option<f64>,
    thickness: Option<f64>,
    area: Option<f64>,
    out: PathBuf,
    png: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let a = CushionArgs {
        file,
        deflection,
        force,
        deflection_unit,
        force_unit,
        time,
        frequency,
        preload,
        fits: fit,
        monotonic,
        coefficient_units,
        static_deflection,
        thickness,
        area,
        out,
        png,
    };
    let r = compute(py, move || seatdyn::jobs::cushion::cushion(a))?;
    typed(py, "CushionFigures", &r.figures)
}

/// study(name, out="out", png=False) -> dict: runs a seed study end to end (as
/// `seatdyn study NAME`: "suspension-seat", "cushion-dynamic-stiffness", "bus-seat",
/// "pilot-cushion-chaos", "boucwen-benchmark", or a study file), writing its folder
/// `out`; returns the figures of its summary.json.
#[pyfunction]
#[pyo3(signature = (name, out = PathBuf::from(seatdyn::defaults::OUT), png = false))]
pub(crate) fn study<'py>(py: Python<'py>, name: String, out: PathBuf, png: bool) -> PyResult<Bound<'py, PyAny>> {
    let r = compute(py, move || seatdyn_studies::run(&name, &out, png))?;
    use seatdyn_studies::StudyFigures as S;
    let class = match &r.figures {
        S::SuspensionSeat(_) => "SuspensionSeatStudy",
        S::CushionStiffness(_) => "CushionStiffnessStudy",
        S::BusSeat(_) => "BusSeatStudy",
        S::Pilot(_) => "PilotStudy",
        S::BoucWen(_) => "BoucWenStudy",
        S::FullSeat(_) => "FullSeatStudy",
    };
    match &r.figures {
        // Without a calibration the study's summary holds only its provenance.
        S::SuspensionSeat(None) => typed(py, class, &serde_json::Map::new()),
        figures => typed(py, class, figures),
    }
}

/// fmu(model, out, inputs=(), set=(), step=1/256, library=None) -> str: exports the
/// model file `model` as an FMI 2.0 Co-Simulation FMU `out` (as `seatdyn fmu`): the
/// excitations named in `inputs` (and those declared `signal = "input"`) become its
/// inputs, `set` ("PATH=VALUE" strings) changes parameter start values, `step` is the
/// default experiment's communication step (s). `library` is the FMU binary
/// (`libseatdyn_fmu.so`, built by `cargo build --release -p seatdyn-fmu`); by default
/// `SEATDYN_FMU_LIBRARY`. Returns the summary `seatdyn fmu` prints.
#[pyfunction]
#[pyo3(signature = (model, out, inputs = Vec::new(), set = Vec::new(), step = seatdyn::defaults::FMU_STEP_S, library = None))]
pub(crate) fn fmu(
    py: Python<'_>,
    model: PathBuf,
    out: PathBuf,
    inputs: Vec<String>,
    set: Vec<String>,
    step: f64,
    library: Option<PathBuf>,
) -> PyResult<String> {
    compute(py, move || {
        seatdyn::jobs::fmu::export(seatdyn::jobs::fmu::FmuArgs { model, inputs, set, step, library, out })
    })
}

/// cosim(file, out="out/cosim", png=False) -> dict: runs the co-simulation file `file`
/// (seatdyn models and FMI 2.0 FMUs joined by connections, as `seatdyn cosim`),
/// writing timeseries.csv, coupling.csv, summary.json and report.html to `out`;
/// returns summary.json's figures plus `t` (the communication points, s, an array),
/// `timeseries` (channel -> array) and `coupling_error` (connection `from -> to` ->
/// array, 0 where the input was interpolated).
#[pyfunction]
#[pyo3(signature = (file, out = PathBuf::from(seatdyn::defaults::COSIM_OUT), png = false))]
pub(crate) fn cosim<'py>(py: Python<'py>, file: PathBuf, out: PathBuf, png: bool) -> PyResult<Bound<'py, PyAny>> {
    let f = compute(py, move || seatdyn::jobs::cosim::cosim(seatdyn::jobs::cosim::CosimArgs { file, out, png }))?;
    let d = typed(py, "CosimFigures", &f.figures)?;
    let r = &f.run;
    d.set_item("t", PyArray1::from_vec(py, r.t.clone()))?;
    let ts = PyDict::new(py);
    for name in &r.names {
        ts.set_item(name, PyArray1::from_vec(py, r.channel(name).unwrap_or_default()))?;
    }
    d.set_item("timeseries", ts)?;
    let ce = PyDict::new(py);
    for (c, e) in f.figures.connections.iter().zip(&r.errors) {
        let label = format!("{} -> {}", c.from, c.to);
        ce.set_item(label, PyArray1::from_vec(py, e.clone()))?;
    }
    d.set_item("coupling_error", ce)?;
    Ok(d)
}

/// cushion_case(study, preload, magnitude) -> dict: one case of study 2 (a study file,
/// or "cushion-dynamic-stiffness"): the indenter rig co-simulated with the FE cushion
/// at `preload` N and platform magnitude `magnitude` m/s^2 r.m.s.; the figures
/// summary.json gives each case (`frequencies_hz`, `modulus_n_per_m`, `phase_deg`,
/// `coherence`, `static_deflection_m`, ...). Minutes per case: the unit to spread over
/// a cluster with `seatdyn.sweep(None, ..., task)`.
#[pyfunction]
pub(crate) fn cushion_case<'py>(
    py: Python<'py>,
    study: String,
    preload: f64,
    magnitude: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let r = compute(py, move || {
        let file = seatdyn_studies::locate(&study)?;
        seatdyn_studies::cushion_stiffness::study_case(&file, preload, magnitude)
    })?;
    typed(py, "CaseFigures", &r)
}
