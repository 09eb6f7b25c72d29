//! `seatdyn spectrum` and `seatdyn transmissibility`: Welch estimates from a CSV record
//! (a `timeseries.csv` of seatdyn or any measured record with a uniform time column).

use super::{bad, bad_argument, failed, Failure};
use crate::output::{csv_header, psd_unit, ratio_unit, DIMENSIONLESS};
use crate::report::{emit, html_page, unwrap_degrees, Figure, Line};
use crate::result_set::ResultSet;
use nalgebra::Complex;
use seatdyn_model::records::load_record;
use seatdyn_signal::spectral::{
    frequency_response, welch, Detrend, FrequencyResponse, Scaling, SpectralError, WelchConfig, Window,
};
/// A complex spectrum value.
type Complex64 = Complex<f64>;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Welch settings, with scipy.signal's defaults.
#[derive(Debug, Clone)]
pub struct WelchArgs {
    /// Window: hann, hamming, blackman, boxcar, flattop (periodic, as scipy).
    pub window: String,
    /// Segment length, samples (default 256, or the record length if shorter).
    pub nperseg: Option<usize>,
    /// Overlap, samples (default nperseg / 2).
    pub noverlap: Option<usize>,
    /// FFT length, samples (default nperseg; larger zero-pads).
    pub nfft: Option<usize>,
    /// Trend removed from each segment: constant, linear or none.
    pub detrend: String,
    /// density (units^2/Hz) or spectrum (units^2).
    pub scaling: String,
    /// Name of the time column.
    pub time_column: String,
    /// Sampling rate, Hz, for a record without a time column (the time column, if
    /// any, is then not read).
    pub fs: Option<f64>,
    /// Output folder.
    pub out: PathBuf,
    /// Also write the plots as PNG.
    pub png: bool,
}

/// Arguments of `seatdyn spectrum`.
#[derive(Debug)]
pub struct SpectrumArgs {
    /// CSV record with a header row.
    pub file: PathBuf,
    /// Channel(s) to analyse.
    pub channels: Vec<String>,
    pub welch: WelchArgs,
}

/// Arguments of `seatdyn transmissibility`.
#[derive(Debug)]
pub struct TransmissibilityArgs {
    /// CSV record with a header row.
    pub file: PathBuf,
    /// Input (reference) channel, e.g. base.a.
    pub input: String,
    /// Output (response) channel, e.g. x2.a.
    pub output: String,
    /// Estimator: h1 (Pxy/Pxx, noise on the output) or h2 (Pyy/Pyx, noise on the input).
    pub estimator: String,
    /// Bins below this coherence are left out of the plots and the peak (kept in the CSV).
    pub min_coherence: f64,
    pub welch: WelchArgs,
}

fn config(a: &WelchArgs, fs: f64) -> Result<WelchConfig, Failure> {
    welch_config(fs, window(&a.window)?, a.nperseg, a.noverlap, a.nfft, &a.detrend, &a.scaling)
}

/// The window called `name` (hann, hamming, blackman, boxcar, flattop: periodic, as
/// scipy's `get_window`).
pub fn window(name: &str) -> Result<Window, Failure> {
    Window::from_name(name)
        .ok_or_else(|| bad_argument("window", format!("`{name}`: expected hann, hamming, blackman, boxcar or flattop")))
}

/// Welch settings from scipy's arguments: sampling rate `fs` (Hz), the window,
/// `nperseg`, `noverlap`, `nfft` (None: scipy's defaults), `detrend` (constant, linear
/// or none) and `scaling` (density: units^2/Hz; spectrum: units^2).
pub fn welch_config(
    fs: f64,
    window: Window,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    detrend: &str,
    scaling: &str,
) -> Result<WelchConfig, Failure> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(bad(format!("fs must be a finite rate > 0 Hz, found {fs}")));
    }
    if let Some(n) = nperseg.filter(|n| *n < 2) {
        return Err(bad_argument("nperseg", format!("must be at least 2 samples, found {n}")));
    }
    // A segment's FFT needs about six buffers of nfft values (input, window, spectra).
    let segment = nfft.or(nperseg).unwrap_or(256) as f64;
    let which = if nfft.is_some() { "nfft" } else { "nperseg" };
    seatdyn_signal::limits::check_memory(48.0 * segment, &format!("an FFT of {segment} points"))
        .map_err(|m| bad_argument(which, m))?;
    if let Window::Custom(w) = &window {
        if w.len() < 2 || w.iter().any(|v| !v.is_finite()) {
            return Err(bad("window: an array window needs at least 2 finite samples"));
        }
        if nperseg.is_some_and(|n| n != w.len()) {
            return Err(bad(format!("nperseg must equal the window's length {}", w.len())));
        }
    }
    let detrend = match detrend {
        "constant" => Detrend::Constant,
        "linear" => Detrend::Linear,
        "none" | "false" => Detrend::None,
        o => return Err(bad_argument("detrend", format!("`{o}`: expected constant, linear or none"))),
    };
    let scaling = match scaling {
        "density" => Scaling::Density,
        "spectrum" => Scaling::Spectrum,
        o => return Err(bad_argument("scaling", format!("`{o}`: expected density or spectrum"))),
    };
    Ok(WelchConfig { fs, window, nperseg, noverlap, nfft, detrend, scaling })
}

/// The H1 (`Pxy / Pxx`, noise on the output) or H2 (`Pyy / Pyx`, noise on the input)
/// estimate named `name` of the response of `channels.1` to `channels.0`. Refused when
/// either channel carries no vibration (a PSD zero at every frequency: all zero, or
/// constant after detrending), which leaves the estimate or its coherence 0/0.
pub fn estimator(r: &FrequencyResponse, name: &str, channels: (&str, &str)) -> Result<Vec<Complex64>, Failure> {
    for (channel, psd) in [(channels.0, &r.pxx), (channels.1, &r.pyy)] {
        if psd.iter().all(|p| *p == 0.0) {
            return Err(bad(format!(
                "`{channel}` carries no vibration (its PSD is zero at every frequency): the {} estimate and its coherence are undefined",
                name.to_uppercase()
            )));
        }
    }
    match name {
        "h1" | "H1" => Ok(r.h1()),
        "h2" | "H2" => Ok(r.h2()),
        o => Err(bad_argument("estimator", format!("`{o}`: expected h1 or h2"))),
    }
}

fn spectral_failure(file: &Path, e: SpectralError) -> Failure {
    let hint = match e {
        SpectralError::TooShort { .. } => " (lower nperseg)",
        _ => "",
    };
    bad(format!("{}: {e}{hint}", file.display()))
}

/// Fails (exit 1) when a channel's PSD is not finite: its samples are too large for
/// their squares (about 1e154 and beyond).
fn finite_psd(file: &std::path::Path, channel: &str, p: &[f64]) -> Result<(), Failure> {
    if p.iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    Err(failed(format!("{}: the PSD of `{channel}` overflows: its values are too large to square", file.display())))
}

/// Runs `seatdyn spectrum`: writes `spectrum.csv` (f, one PSD column per channel),
/// `spectrum.svg` and `spectrum.html`.
pub fn spectrum(a: SpectrumArgs) -> Result<String, Failure> {
    let names: Vec<&str> = a.channels.iter().map(String::as_str).collect();
    let table = load_record(&a.file, &a.welch.time_column, a.welch.fs, &names).map_err(Failure::from)?;
    let cfg = config(&a.welch, 1.0 / table.dt)?;
    let mut spectra = vec![];
    for (col, name) in table.columns.iter().zip(&names) {
        let s = welch(col, &cfg).map_err(|e| spectral_failure(&a.file, e))?;
        finite_psd(&a.file, name, &s.p)?;
        spectra.push(s);
    }
    let f = &spectra[0].f;
    // Each PSD in the square of its channel's unit (from the record's header or units
    // row; `unit` where the record gives none).
    let density = cfg.scaling == Scaling::Density;
    let psd_units: Vec<String> =
        table.units.iter().map(|u| psd_unit(u.as_deref().unwrap_or("unit"), density)).collect();
    let mut csv =
        csv_header(std::iter::once(("f", "Hz")).chain(names.iter().copied().zip(psd_units.iter().map(String::as_str))));
    for (i, fi) in f.iter().enumerate() {
        let _ = write!(csv, "{fi:e}");
        for s in &spectra {
            let _ = write!(csv, ",{:e}", s.p[i]);
        }
        csv.push('\n');
    }
    let unit = if cfg.scaling == Scaling::Density { "units^2/Hz" } else { "units^2" };
    let lines = names.iter().zip(&spectra).map(|(n, s)| Line { label: n, x: &s.f[1..], y: &s.p[1..] }).collect();
    let title = format!("PSD — {}", a.file.display());
    let mut set = ResultSet::begin(&a.welch.out)?;
    set.provenance.input_file(&a.file);
    let png = a.welch.png.then(|| set.dir().join("spectrum.png"));
    let fig = Figure::new(&title, "frequency (Hz)", unit, lines).log(true, true);
    let svg = emit(&fig, png.as_deref())?;
    let nfft = (f.len() - 1) * 2;
    let nperseg = cfg.nperseg.unwrap_or(nfft);
    let mut text = format!(
        "{}: fs {} Hz, {} samples, window {}, nperseg {nperseg}, nfft {nfft}, {} segments, resolution {:.4} Hz\n",
        a.file.display(),
        super::rate(cfg.fs),
        table.columns[0].len(),
        a.welch.window,
        spectra[0].segments,
        f[1] - f[0]
    );
    let mut channels = BTreeMap::new();
    for ((n, s), (unit, psd)) in names.iter().zip(&spectra).zip(table.units.iter().zip(&psd_units)) {
        let mut ch = SpectrumChannel { psd_unit: psd.clone(), unit: unit.clone(), rms_from_psd: None };
        if density {
            let rms = (s.p.iter().sum::<f64>() * (f[1] - f[0])).sqrt();
            let _ = writeln!(text, "{n}: r.m.s. from the PSD {rms:.6e} {}", unit.as_deref().unwrap_or_default());
            ch.rms_from_psd = Some(rms);
        }
        channels.insert(n.to_string(), ch);
    }
    set.write("spectrum.csv", csv.as_bytes())?;
    set.write("spectrum.svg", svg.as_bytes())?;
    set.write("spectrum.html", html_page("seatdyn spectrum", &text, &[svg]).as_bytes())?;
    set.summary(
        "summary.json",
        &SpectrumFigures {
            fs: cfg.fs,
            samples: table.columns[0].len(),
            window: a.welch.window.clone(),
            nperseg,
            nfft,
            segments: spectra[0].segments,
            resolution_hz: f[1] - f[0],
            channels,
        },
    );
    let out = set.publish()?;
    crate::progress::note(&format!("wrote {}", out.display()));
    Ok(text)
}

/// The figures of `seatdyn spectrum`'s summary.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpectrumFigures {
    /// The record's sampling rate, Hz, and its length, samples.
    pub fs: f64,
    pub samples: usize,
    /// The window, the segment length and the FFT length (samples).
    pub window: String,
    pub nperseg: usize,
    pub nfft: usize,
    /// Segments averaged, and the bin spacing, Hz.
    pub segments: usize,
    pub resolution_hz: f64,
    /// Column -> its units and (for a density) its r.m.s. from the PSD.
    pub channels: BTreeMap<String, SpectrumChannel>,
}

/// One column of a spectrum. A unit the record does not give is left out of the JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpectrumChannel {
    /// The PSD's unit (the column's unit squared per Hz, or squared).
    pub psd_unit: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// r.m.s. from the integrated density, in `unit` (a density only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms_from_psd: Option<f64>,
}

/// The figures of `seatdyn transmissibility`'s summary.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransmissibilityFigures {
    /// H1, H2 or HV.
    pub estimator: String,
    /// Sampling rate, Hz; segments averaged; bin spacing, Hz.
    pub fs: f64,
    pub segments: usize,
    pub resolution_hz: f64,
    /// The coherence a bin needs to count for the peak.
    pub min_coherence: f64,
    /// The modulus's unit (output unit / input unit); left out when dimensionless.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modulus_unit: Option<String>,
    /// The largest modulus among the trusted bins, and where it is, Hz (left out when
    /// no bin reaches `min_coherence`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_modulus: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_frequency_hz: Option<f64>,
}

/// The Welch segment length when none is given: the longest power of two (at least 8
/// samples) that still averages 8 half-overlapping segments of the `n` samples, and
/// lasts at most `longest` s at `fs` Hz (a resolution of 1 / `longest` Hz).
pub fn averaging_segment(n: usize, fs: f64, longest: f64) -> usize {
    let mut seg = 8usize;
    while (seg * 2) * 9 / 2 <= n && (seg * 2) as f64 <= longest * fs {
        seg *= 2;
    }
    seg
}

/// Runs `seatdyn transmissibility`: writes `transmissibility.csv` (f, modulus, phase in
/// degrees, real, imaginary, coherence), plots of modulus, phase and coherence, and an
/// HTML page.
pub fn transmissibility(a: TransmissibilityArgs) -> Result<String, Failure> {
    if !(0.0..=1.0).contains(&a.min_coherence) {
        return Err(bad_argument("min_coherence", format!("`{}`: expected a coherence in [0, 1]", a.min_coherence)));
    }
    let table = load_record(&a.file, &a.welch.time_column, a.welch.fs, &[a.input.as_str(), a.output.as_str()])
        .map_err(Failure::from)?;
    // Without --nperseg the segment suits the record: 8 averages, at most 8 s (0.125 Hz,
    // fine enough for a seat's 1-5 Hz resonances), instead of scipy's fixed 256.
    let mut welch = a.welch.clone();
    let chosen = welch.nperseg.is_none().then(|| averaging_segment(table.columns[0].len(), 1.0 / table.dt, 8.0));
    welch.nperseg = welch.nperseg.or(chosen);
    let cfg = config(&welch, 1.0 / table.dt)?;
    let r = frequency_response(&table.columns[0], &table.columns[1], &cfg).map_err(|e| spectral_failure(&a.file, e))?;
    finite_psd(&a.file, &a.input, &r.pxx)?;
    finite_psd(&a.file, &a.output, &r.pyy)?;
    let h = estimator(&r, &a.estimator, (&a.input, &a.output))
        .map_err(|e| Failure { message: format!("{}: channel {}", a.file.display(), e.message), ..e })?;
    let coh = r.checked_coherence().map_err(|e| spectral_failure(&a.file, e))?;
    let modulus: Vec<f64> = h.iter().map(|c| c.norm()).collect();
    let phase: Vec<f64> = h.iter().map(|c| c.arg().to_degrees()).collect();
    // In the ratio of the channels' units where the record gives both.
    let h_unit = match (&table.units[1], &table.units[0]) {
        (Some(o), Some(i)) => ratio_unit(o, i),
        _ => String::new(),
    };
    let mut csv = csv_header([
        ("f", "Hz"),
        ("modulus", &*h_unit),
        ("phase", "deg"),
        ("re", &h_unit),
        ("im", &h_unit),
        ("coherence", DIMENSIONLESS),
    ]);
    for i in 0..r.f.len() {
        let _ = writeln!(csv, "{:e},{:e},{:e},{:e},{:e},{:e}", r.f[i], modulus[i], phase[i], h[i].re, h[i].im, coh[i]);
    }
    let label = format!("{} / {}", a.output, a.input);
    let f = &r.f[1..];
    let keep = |y: &[f64]| -> Vec<f64> {
        y.iter().zip(&coh).map(|(v, c)| if *c >= a.min_coherence { *v } else { f64::NAN }).collect()
    };
    let (modulus_kept, phase_kept) = (keep(&modulus), keep(&phase));
    let peak =
        (1..r.f.len()).filter(|&i| modulus_kept[i].is_finite()).max_by(|&i, &j| modulus[i].total_cmp(&modulus[j]));
    let mut set = ResultSet::begin(&a.welch.out)?;
    set.provenance.input_file(&a.file);
    let mk = |name: &str, title: &str, y_label: &str, y: &[f64], y_log: bool| {
        let png = a.welch.png.then(|| set.dir().join(format!("{name}.png")));
        emit(
            &Figure::new(title, "frequency (Hz)", y_label, vec![Line { label: &label, x: f, y: &y[1..] }])
                .log(true, y_log),
            png.as_deref(),
        )
    };
    let est = a.estimator.to_uppercase();
    let figs = vec![
        mk(
            "transmissibility_modulus",
            &format!("transmissibility modulus ({est}) — {label}"),
            "modulus",
            &modulus_kept,
            true,
        )?,
        mk("transmissibility_phase", "phase (unwrapped)", "phase (degrees)", &unwrap_degrees(&phase_kept), false)?,
        mk("coherence", "coherence", "coherence", &coh, false)?,
    ];
    let segment = match chosen {
        Some(n) => format!("nperseg {n} (chosen: 8 averages, at most 8 s; give nperseg to set it)"),
        None => format!("nperseg {}", welch.nperseg.unwrap_or_default()),
    };
    let mut text = format!(
        "{}: {label}, estimator {est}, fs {} Hz, {segment}, {} segments, resolution {:.4} Hz\n",
        a.file.display(),
        super::rate(cfg.fs),
        r.segments,
        r.f[1] - r.f[0],
    );
    let mut figures = TransmissibilityFigures {
        estimator: est.clone(),
        fs: cfg.fs,
        segments: r.segments,
        resolution_hz: r.f[1] - r.f[0],
        min_coherence: a.min_coherence,
        modulus_unit: (!h_unit.is_empty()).then(|| h_unit.clone()),
        peak_modulus: None,
        peak_frequency_hz: None,
    };
    match peak {
        Some(i) => {
            let _ = writeln!(
                text,
                "peak modulus {:.4} at {:.3} Hz (bins with coherence >= {})",
                modulus[i], r.f[i], a.min_coherence
            );
            figures.peak_modulus = Some(modulus[i]);
            figures.peak_frequency_hz = Some(r.f[i]);
        }
        None => {
            let _ = writeln!(text, "no bin reaches coherence {}", a.min_coherence);
        }
    }
    set.write("transmissibility.csv", csv.as_bytes())?;
    for (name, svg) in ["transmissibility_modulus.svg", "transmissibility_phase.svg", "coherence.svg"].iter().zip(&figs)
    {
        set.write(name, svg.as_bytes())?;
    }
    set.write("transmissibility.html", html_page("seatdyn transmissibility", &text, &figs).as_bytes())?;
    set.summary("summary.json", &figures);
    let out = set.publish()?;
    crate::progress::note(&format!("wrote {}", out.display()));
    Ok(text)
}
