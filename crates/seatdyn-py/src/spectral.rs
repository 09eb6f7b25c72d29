//! `seatdyn.welch`, `csd`, `coherence`, `transmissibility`, `weighting` and `comfort`:
//! scipy.signal's signatures over the library's spectral and ISO 2631-1 functions.

use crate::convert::*;
use numpy::{Complex64, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use seatdyn::comfort as comfort_job;
use seatdyn::jobs::spectrum;
use seatdyn::signal::spectral::{self, Window};
use seatdyn::signal::weighting::Weighting;
use seatdyn::{bad, Failure};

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
pub(crate) fn welch<'py>(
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
pub(crate) fn csd<'py>(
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
pub(crate) fn coherence<'py>(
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
#[pyo3(signature = (x, y, fs, estimator = seatdyn::defaults::ESTIMATOR, window = None, nperseg = None, noverlap = None, nfft = None, detrend = None))]
#[allow(clippy::too_many_arguments)]
#[allow(clippy::type_complexity)]
pub(crate) fn transmissibility<'py>(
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
        let h = spectrum::estimator(&r, &est, ("x", "y"))?;
        let coherence = r.checked_coherence().map_err(spectral_err)?;
        Ok((r.f.clone(), h, coherence))
    })?;
    Ok((
        PyArray1::from_vec(py, f),
        PyArray1::from_vec(py, h.into_iter().map(|c| Complex64::new(c.re, c.im)).collect()),
        PyArray1::from_vec(py, c),
    ))
}

pub(crate) fn weighting_arg(py: Python<'_>, name: &str) -> PyResult<Weighting> {
    seatdyn::inputs::weighting_arg(name).map_err(|f| to_py_err(py, f))
}

/// weighting(name, f) -> complex128 array: the ISO 2631-1 / ISO 8041 frequency
/// weighting `name` (Wk, Wd, Wb, Wc, We, Wf, Wj; band limiting included) at
/// frequencies f (Hz).
#[pyfunction]
pub(crate) fn weighting<'py>(
    py: Python<'py>,
    name: &str,
    f: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
    let w = weighting_arg(py, name)?;
    let fa = array1(py, f, "f")?;
    let fs = slice(py, &fa, "f")?;
    let h = compute(py, move || {
        if let Some(v) = fs.iter().find(|v| !v.is_finite() || **v < 0.0) {
            return Err(bad(format!("f: each frequency must be a finite number >= 0 Hz, found {v}")));
        }
        let h: Vec<_> = fs.iter().map(|&f| w.response(f)).collect();
        match h.iter().zip(fs).find(|(c, _)| !(c.re.is_finite() && c.im.is_finite())) {
            Some((_, f)) => Err(bad(format!(
                "f: the weighting overflows at {f} Hz (its filters' powers of f); give frequencies of a vibration"
            ))),
            None => Ok(h),
        }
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
#[pyo3(signature = (a, fs, weighting = seatdyn::defaults::WEIGHTING, k = 1.0, method = seatdyn::defaults::WEIGHTING_METHOD, tau = seatdyn::defaults::RUNNING_RMS_TAU_S, reference = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn comfort<'py>(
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
    comfort_job::axis_factor(k).map_err(|f| to_py_err(py, f))?;
    let aa = array1(py, a, "a")?;
    let xs = slice(py, &aa, "a")?;
    let ra = reference.map(|r| array1(py, r, "reference")).transpose()?;
    let rs = ra.as_ref().map(|r| slice(py, r, "reference")).transpose()?;
    let method = method.to_string();
    let (_, figures) = compute(py, move || comfort_job::channel_figures(xs, fs, w, &method, tau, rs))?;
    let d = typed(py, "ComfortFigures", &figures)?;
    d.set_item("k", k)?;
    d.set_item("k_aw", k * figures.aw)?;
    Ok(d)
}
