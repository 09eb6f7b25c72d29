//! Spectral estimation with the conventions of `scipy.signal`:
//! Welch's averaged periodogram (`welch`), cross spectral density (`csd`), magnitude
//! squared coherence (`coherence`) and the H1/H2 frequency-response estimators.
//!
//! Matching scipy: periodic windows (`get_window` with `fftbins=True`), `nperseg`
//! default 256 shortened to the signal length, `noverlap = nperseg / 2`, `nfft =
//! nperseg`, segments `(N - noverlap) / (nperseg - noverlap)` with the tail dropped,
//! per-segment detrending before windowing, density scaling `1 / (fs sum w^2)` or
//! spectrum scaling `1 / (sum w)^2`, one-sided spectra doubled except at DC (and at
//! Nyquist for even `nfft`), mean over segments. `csd(x, y)` is the mean of
//! `conj(X) Y`, so H1 = `csd(x, y) / welch(x)` as MATLAB `tfestimate`.

use realfft::RealFftPlanner;
use rustfft::num_complex::Complex64;

/// Window functions (periodic, as scipy's `get_window` returns for spectral analysis).
#[derive(Debug, Clone, PartialEq)]
pub enum Window {
    Hann,
    Hamming,
    Blackman,
    Boxcar,
    Flattop,
    /// Explicit samples; their count sets `nperseg`.
    Custom(Vec<f64>),
}

impl Window {
    pub fn from_name(s: &str) -> Option<Window> {
        match s {
            "hann" | "hanning" => Some(Window::Hann),
            "hamming" => Some(Window::Hamming),
            "blackman" => Some(Window::Blackman),
            "boxcar" | "rectangular" | "none" => Some(Window::Boxcar),
            "flattop" => Some(Window::Flattop),
            _ => None,
        }
    }

    /// The `n` window samples (periodic, as scipy's `get_window`); a window of one
    /// sample is 1, as scipy gives it (the cosine windows would be 0 there).
    pub fn samples(&self, n: usize) -> Vec<f64> {
        if n == 1 && !matches!(self, Window::Custom(_)) {
            return vec![1.0];
        }
        let cosine = |coef: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|k| {
                    let x = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                    coef.iter().enumerate().map(|(j, &c)| if j % 2 == 0 { c } else { -c } * (j as f64 * x).cos()).sum()
                })
                .collect()
        };
        match self {
            Window::Hann => cosine(&[0.5, 0.5]),
            Window::Hamming => cosine(&[0.54, 0.46]),
            Window::Blackman => cosine(&[0.42, 0.5, 0.08]),
            Window::Flattop => cosine(&[0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368]),
            Window::Boxcar => vec![1.0; n],
            Window::Custom(w) => w.clone(),
        }
    }
}

/// What is removed from each segment before windowing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detrend {
    None,
    /// The segment mean (scipy's default).
    Constant,
    /// The least-squares straight line.
    Linear,
}

/// Density (units²/Hz) or power spectrum (units²) scaling.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scaling {
    Density,
    Spectrum,
}

/// Settings of a Welch estimate; `None` fields take scipy's defaults.
#[derive(Debug, Clone)]
pub struct WelchConfig {
    /// Sampling rate, Hz.
    pub fs: f64,
    pub window: Window,
    pub nperseg: Option<usize>,
    pub noverlap: Option<usize>,
    pub nfft: Option<usize>,
    pub detrend: Detrend,
    pub scaling: Scaling,
}

impl WelchConfig {
    /// scipy's defaults at sampling rate `fs`.
    pub fn new(fs: f64) -> WelchConfig {
        WelchConfig {
            fs,
            window: Window::Hann,
            nperseg: None,
            noverlap: None,
            nfft: None,
            detrend: Detrend::Constant,
            scaling: Scaling::Density,
        }
    }
}

/// Why an estimate cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectralError {
    #[error("the record has {len} samples, fewer than the segment length nperseg = {nperseg}")]
    TooShort { len: usize, nperseg: usize },
    #[error("noverlap ({noverlap}) must be less than nperseg ({nperseg})")]
    Overlap { noverlap: usize, nperseg: usize },
    #[error("nfft ({nfft}) must be at least nperseg ({nperseg})")]
    Nfft { nfft: usize, nperseg: usize },
    #[error("the two signals differ in length ({0} and {1} samples)")]
    Lengths(usize, usize),
    #[error("sample {0} is not a finite number")]
    NonFinite(usize),
    #[error("the spectrum overflows: the samples are too large to square (beyond about 1e154), or the sampling rate is too low")]
    Overflow,
    /// A signal whose PSD is zero at every frequency: its coherence is 0/0.
    #[error("the {0} signal carries no vibration (its PSD is zero at every frequency): the coherence is undefined")]
    NoPower(&'static str),
    #[error("{0}")]
    Invalid(String),
}

/// One-sided frequencies (Hz) and a real spectrum.
#[derive(Debug, Clone)]
pub struct Spectrum {
    pub f: Vec<f64>,
    pub p: Vec<f64>,
    /// Segments averaged.
    pub segments: usize,
}

/// One-sided frequencies (Hz) and a complex cross spectrum.
#[derive(Debug, Clone)]
pub struct CrossSpectrum {
    pub f: Vec<f64>,
    pub p: Vec<Complex64>,
    pub segments: usize,
}

/// Auto and cross spectra of an input/output pair and the estimators built on them.
#[derive(Debug, Clone)]
pub struct FrequencyResponse {
    pub f: Vec<f64>,
    pub pxx: Vec<f64>,
    pub pyy: Vec<f64>,
    pub pxy: Vec<Complex64>,
    pub segments: usize,
}

impl FrequencyResponse {
    /// H1 = Pxy / Pxx (noise on the output averages out).
    pub fn h1(&self) -> Vec<Complex64> {
        self.pxy.iter().zip(&self.pxx).map(|(c, a)| c / a).collect()
    }
    /// H2 = Pyy / Pyx (noise on the input averages out).
    pub fn h2(&self) -> Vec<Complex64> {
        self.pxy.iter().zip(&self.pyy).map(|(c, b)| Complex64::new(*b, 0.0) / c.conj()).collect()
    }
    /// Magnitude squared coherence |Pxy|^2 / (Pxx Pyy).
    pub fn coherence(&self) -> Vec<f64> {
        self.pxy.iter().zip(self.pxx.iter().zip(&self.pyy)).map(|(c, (a, b))| c.norm_sqr() / (a * b)).collect()
    }
    /// [`Self::coherence`], refused when a signal carries no vibration (0/0) or the
    /// spectra are too large to multiply (beyond about 1e154: a sampling rate near
    /// 1e-300 Hz).
    pub fn checked_coherence(&self) -> Result<Vec<f64>, SpectralError> {
        for (which, p) in [("first", &self.pxx), ("second", &self.pyy)] {
            if p.iter().all(|v| *v == 0.0) {
                return Err(SpectralError::NoPower(which));
            }
        }
        let c = self.coherence();
        check_no_overflow(c.iter().copied())?;
        Ok(c)
    }
}

/// The resolved segment plan shared by all estimates.
struct Plan {
    win: Vec<f64>,
    nperseg: usize,
    step: usize,
    nfft: usize,
    segments: usize,
    scale: f64,
    detrend: Detrend,
}

fn plan(len: usize, cfg: &WelchConfig) -> Result<Plan, SpectralError> {
    if !cfg.fs.is_finite() || cfg.fs <= 0.0 {
        return Err(SpectralError::Invalid(format!("sampling rate must be a finite rate > 0 Hz, found {}", cfg.fs)));
    }
    let nperseg = match (&cfg.window, cfg.nperseg) {
        (Window::Custom(w), Some(n)) if n != w.len() => {
            return Err(SpectralError::Invalid(format!("nperseg {n} differs from the window length {}", w.len())))
        }
        (Window::Custom(w), _) => w.len(),
        (_, Some(n)) => n,
        // scipy: default 256, shortened to the signal length.
        (_, None) => 256.min(len),
    };
    if nperseg == 0 {
        return Err(SpectralError::Invalid("nperseg must be > 0".into()));
    }
    if len < nperseg {
        return Err(SpectralError::TooShort { len, nperseg });
    }
    let nfft = cfg.nfft.unwrap_or(nperseg);
    if nfft < nperseg {
        return Err(SpectralError::Nfft { nfft, nperseg });
    }
    let noverlap = cfg.noverlap.unwrap_or(nperseg / 2);
    if noverlap >= nperseg {
        return Err(SpectralError::Overlap { noverlap, nperseg });
    }
    let step = nperseg - noverlap;
    let segments = (len - noverlap) / step;
    let win = cfg.window.samples(nperseg);
    let scale = match cfg.scaling {
        Scaling::Density => 1.0 / (cfg.fs * win.iter().map(|w| w * w).sum::<f64>()),
        Scaling::Spectrum => 1.0 / win.iter().sum::<f64>().powi(2),
    };
    if !scale.is_finite() || scale == 0.0 {
        return Err(SpectralError::Invalid(format!(
            "the sampling rate {} Hz and this window give a scale factor of {scale:e}: no spectrum can be expressed in doubles",
            cfg.fs
        )));
    }
    Ok(Plan { win, nperseg, step, nfft, segments, scale, detrend: cfg.detrend })
}

/// Refuses a spectrum that overflowed: samples too large to square (beyond about
/// 1e154), or a sampling rate so low that the density scale overflows.
fn check_no_overflow(values: impl Iterator<Item = f64>) -> Result<(), SpectralError> {
    let mut values = values;
    if values.all(f64::is_finite) {
        Ok(())
    } else {
        Err(SpectralError::Overflow)
    }
}

fn check_finite(x: &[f64]) -> Result<(), SpectralError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(SpectralError::NonFinite(i)),
        None => Ok(()),
    }
}

/// Removes the trend from a segment in place.
fn detrend(seg: &mut [f64], how: Detrend) {
    let n = seg.len() as f64;
    match how {
        Detrend::None => {}
        Detrend::Constant => {
            let m = seg.iter().sum::<f64>() / n;
            seg.iter_mut().for_each(|v| *v -= m);
        }
        Detrend::Linear => {
            // Least-squares line a + b k, k = 0..n-1.
            let km = (n - 1.0) / 2.0;
            let ym = seg.iter().sum::<f64>() / n;
            let (mut sky, mut skk) = (0.0, 0.0);
            for (k, v) in seg.iter().enumerate() {
                let d = k as f64 - km;
                sky += d * (v - ym);
                skk += d * d;
            }
            let b = if skk > 0.0 { sky / skk } else { 0.0 };
            for (k, v) in seg.iter_mut().enumerate() {
                *v -= ym + b * (k as f64 - km);
            }
        }
    }
}

/// Sums `conj(X) Y` (or `|X|^2` when `y` is `None`) over the segments, scaled and
/// one-sided, and divides by the segment count.
fn averaged(x: &[f64], y: Option<&[f64]>, p: &Plan) -> (Vec<f64>, Vec<Complex64>) {
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(p.nfft);
    let nf = p.nfft / 2 + 1;
    let mut bx = vec![0.0; p.nfft];
    let mut by = vec![0.0; p.nfft];
    let mut sx = fft.make_output_vec();
    let mut sy = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let mut auto = vec![0.0; nf];
    let mut cross = vec![Complex64::new(0.0, 0.0); if y.is_some() { nf } else { 0 }];
    let load = |src: &[f64], start: usize, buf: &mut [f64]| {
        buf[..p.nperseg].copy_from_slice(&src[start..start + p.nperseg]);
        detrend(&mut buf[..p.nperseg], p.detrend);
        for (b, w) in buf[..p.nperseg].iter_mut().zip(&p.win) {
            *b *= w;
        }
        buf[p.nperseg..].iter_mut().for_each(|v| *v = 0.0);
    };
    for s in 0..p.segments {
        let start = s * p.step;
        load(x, start, &mut bx);
        fft.process_with_scratch(&mut bx, &mut sx, &mut scratch).expect("fft length");
        match y {
            None => {
                for (a, c) in auto.iter_mut().zip(&sx) {
                    *a += c.norm_sqr();
                }
            }
            Some(y) => {
                load(y, start, &mut by);
                fft.process_with_scratch(&mut by, &mut sy, &mut scratch).expect("fft length");
                for ((a, c), d) in cross.iter_mut().zip(&sx).zip(&sy) {
                    *a += c.conj() * d;
                }
            }
        }
    }
    let k = p.segments as f64;
    let last = nf - 1;
    let factor = |i: usize| -> f64 {
        let doubled = i > 0 && !(p.nfft % 2 == 0 && i == last);
        p.scale / k * if doubled { 2.0 } else { 1.0 }
    };
    for (i, a) in auto.iter_mut().enumerate() {
        *a *= factor(i);
    }
    for (i, c) in cross.iter_mut().enumerate() {
        *c *= factor(i);
    }
    (auto, cross)
}

fn freqs(p: &Plan, fs: f64) -> Vec<f64> {
    let n = p.nfft as f64;
    // i fs / n as always; i (fs / n) only where i fs would overflow (fs near 1e308).
    (0..p.nfft / 2 + 1)
        .map(|i| {
            let f = i as f64 * fs / n;
            if f.is_finite() {
                f
            } else {
                i as f64 * (fs / n)
            }
        })
        .collect()
}

/// Power spectral density (or power spectrum) of `x` by Welch's method.
pub fn welch(x: &[f64], cfg: &WelchConfig) -> Result<Spectrum, SpectralError> {
    check_finite(x)?;
    let p = plan(x.len(), cfg)?;
    let (auto, _) = averaged(x, None, &p);
    check_no_overflow(auto.iter().copied())?;
    Ok(Spectrum { f: freqs(&p, cfg.fs), p: auto, segments: p.segments })
}

/// Cross spectral density of `x` and `y` (mean of `conj(X) Y`).
pub fn csd(x: &[f64], y: &[f64], cfg: &WelchConfig) -> Result<CrossSpectrum, SpectralError> {
    if x.len() != y.len() {
        return Err(SpectralError::Lengths(x.len(), y.len()));
    }
    check_finite(x)?;
    check_finite(y)?;
    let p = plan(x.len(), cfg)?;
    let (_, cross) = averaged(x, Some(y), &p);
    check_no_overflow(cross.iter().flat_map(|c| [c.re, c.im]))?;
    Ok(CrossSpectrum { f: freqs(&p, cfg.fs), p: cross, segments: p.segments })
}

/// Auto and cross spectra of input `x` and output `y`, for H1, H2 and coherence.
pub fn frequency_response(x: &[f64], y: &[f64], cfg: &WelchConfig) -> Result<FrequencyResponse, SpectralError> {
    let pxy = csd(x, y, cfg)?;
    let pxx = welch(x, cfg)?;
    let pyy = welch(y, cfg)?;
    Ok(FrequencyResponse { f: pxy.f, pxx: pxx.p, pyy: pyy.p, pxy: pxy.p, segments: pxy.segments })
}

/// Magnitude squared coherence of `x` and `y`.
pub fn coherence(x: &[f64], y: &[f64], cfg: &WelchConfig) -> Result<Spectrum, SpectralError> {
    let r = frequency_response(x, y, cfg)?;
    Ok(Spectrum { f: r.f.clone(), p: r.checked_coherence()?, segments: r.segments })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: scipy.signal.get_window gives a window of one sample as [1.0]
    /// (`_len_guards`); the cosine formula would give 0, and a PSD scale of 1/0.
    #[test]
    fn one_sample_windows_are_one_as_in_scipy() {
        for w in [Window::Hann, Window::Hamming, Window::Blackman, Window::Flattop, Window::Boxcar] {
            assert_eq!(w.samples(1), vec![1.0], "{w:?}");
        }
        let s = welch(&[3.0], &WelchConfig::new(100.0)).unwrap();
        // One sample, mean removed: zero power, finite (scipy gives [0.]).
        assert_eq!(s.p, vec![0.0]);
    }

    /// Hostile magnitudes are refused, not returned as inf or NaN: samples whose
    /// squares overflow, sampling rates whose scale or frequency axis cannot be held,
    /// and the coherence of a signal without power (0/0).
    #[test]
    fn overflowing_spectra_are_refused() {
        let x: Vec<f64> = (0..512).map(|k| 1e300 * ((k as f64) * 0.3).sin()).collect();
        assert!(matches!(welch(&x, &WelchConfig::new(100.0)), Err(SpectralError::Overflow)));
        let y: Vec<f64> = (0..512).map(|k| ((k as f64) * 0.3).sin()).collect();
        assert!(matches!(welch(&y, &WelchConfig::new(1e308)), Err(SpectralError::Invalid(_))));
        assert!(welch(&y, &WelchConfig::new(f64::INFINITY)).is_err());
        // fs = 1e300 is representable: the frequency axis stays finite (fs / nfft first).
        let s = welch(&y, &WelchConfig::new(1e300)).unwrap();
        assert!(s.f.iter().all(|f| f.is_finite()) && (s.f.last().unwrap() - 5e299).abs() < 1e285);
        assert!(matches!(coherence(&y, &y, &WelchConfig::new(1e-300)), Err(SpectralError::Overflow)));
        assert!(matches!(
            coherence(&vec![0.0; 512], &y, &WelchConfig::new(100.0)),
            Err(SpectralError::NoPower("first"))
        ));
    }

    /// Reference: Parseval — the density PSD of white-ish data integrates to its
    /// variance (exactly for a boxcar window and non-overlapping segments).
    #[test]
    fn boxcar_psd_integrates_to_variance() {
        let n = 4096;
        let x: Vec<f64> = (0..n).map(|k| ((k * 7919) % 1013) as f64 / 1013.0 - 0.5).collect();
        let cfg =
            WelchConfig { window: Window::Boxcar, nperseg: Some(n), noverlap: Some(0), ..WelchConfig::new(100.0) };
        let s = welch(&x, &cfg).unwrap();
        let df = s.f[1] - s.f[0];
        let integral: f64 = s.p.iter().sum::<f64>() * df;
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        assert!((integral - var).abs() < 1e-12 * var);
    }

    /// Reference: a sinusoid of amplitude A at a bin centre has power A^2/2 in the
    /// spectrum scaling (flat-top window: amplitude-accurate).
    #[test]
    fn spectrum_scaling_gives_sine_power() {
        let fs = 1024.0;
        let x: Vec<f64> = (0..8192).map(|k| 3.0 * (2.0 * std::f64::consts::PI * 64.0 * k as f64 / fs).sin()).collect();
        let cfg = WelchConfig {
            window: Window::Flattop,
            nperseg: Some(1024),
            scaling: Scaling::Spectrum,
            ..WelchConfig::new(fs)
        };
        let s = welch(&x, &cfg).unwrap();
        let peak = s.p.iter().cloned().fold(0.0, f64::max);
        assert!((peak - 4.5).abs() < 4.5 * 1e-4, "{peak}");
    }
}
