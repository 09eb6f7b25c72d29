//! Frequency responses of any model (linear or not) by simulation.
//!
//! Stepped sine: at each frequency the named excitation becomes a harmonic of the given
//! amplitude, the run continues until the response's fundamental settles, and the
//! steady-state gain, phase and harmonic content of an output channel over an input
//! channel are reported. Random input: H1 and coherence of runs at several excitation
//! magnitudes (the studies' magnitude-dependent transmissibility). Runs execute in
//! parallel; each is independent, so results do not depend on the thread count.

use crate::error::ModelError;
use crate::model::Model;
use crate::simulate::{prepare, RunOptions};
use nalgebra::Complex;
use rayon::prelude::*;
use seatdyn_signal::spectral::{frequency_response, WelchConfig};
use seatdyn_signal::Signal;

type C64 = Complex<f64>;

/// Settling and analysis settings.
#[derive(Debug, Clone)]
pub struct SineSettings {
    /// Cycles simulated first; doubled until settled or `cycles_max`.
    pub cycles_min: usize,
    pub cycles_max: usize,
    /// Settled when the fundamental of three successive cycles changes by less than
    /// this fraction.
    pub tolerance: f64,
    /// Output samples per cycle.
    pub samples_per_cycle: usize,
    /// Harmonics analysed for the distortion figure (2..=harmonics).
    pub harmonics: usize,
}

impl Default for SineSettings {
    fn default() -> Self {
        SineSettings { cycles_min: 16, cycles_max: 1024, tolerance: 1e-5, samples_per_cycle: 64, harmonics: 5 }
    }
}

/// The steady response at one frequency.
#[derive(Debug, Clone)]
pub struct SinePoint {
    /// Hz.
    pub f: f64,
    /// Output fundamental over input fundamental (complex: modulus and phase).
    pub gain: C64,
    /// The input channel's fundamental, `2/N sum x e^(-i w t)` over the last cycle (a
    /// sine of amplitude A is -i A).
    pub input: C64,
    /// Total harmonic distortion of the output, sqrt(sum_h>=2 |Y_h|^2) / |Y_1|.
    pub thd: f64,
    /// Whether the settling criterion was met within `cycles_max`.
    pub settled: bool,
    /// Cycles simulated.
    pub cycles: usize,
}

/// Fourier coefficient of harmonic `h` over one cycle `c` of `x` (`m` samples a cycle).
fn coefficient(x: &[f64], c: usize, m: usize, h: usize) -> C64 {
    let mut s = C64::new(0.0, 0.0);
    for k in 0..m {
        let ph = -2.0 * std::f64::consts::PI * (h * k) as f64 / m as f64;
        s += C64::from_polar(x[c * m + k], ph);
    }
    s * (2.0 / m as f64)
}

/// Runs the stepped sine. `excitation` names the excitation that becomes
/// `amplitude * sin(2 pi f t)` (in its own quantity); `input` and `output` are channel
/// names (e.g. `base.a`, `x2.a`).
pub fn stepped_sine(
    model: &Model,
    excitation: &str,
    amplitude: f64,
    input: &str,
    output: &str,
    freqs: &[f64],
    s: &SineSettings,
) -> Result<Vec<SinePoint>, ModelError> {
    if !amplitude.is_finite() || amplitude == 0.0 {
        return Err(ModelError::new(
            &model.file,
            None,
            Some("amplitude"),
            format!(
                "{amplitude}: a stepped sine needs a finite, non-zero amplitude (the gain is the response over the input)"
            ),
        ));
    }
    freqs
        .par_iter()
        .map(|&f| {
            let mut m = model.clone();
            m.replace_signal(excitation, Signal::Harmonic { amplitude, frequency: f, phase: 0.0, offset: 0.0 })?;
            let spc = s.samples_per_cycle;
            let mut cycles = s.cycles_min;
            loop {
                let opts =
                    RunOptions { duration: Some(cycles as f64 / f), fs: Some(f * spc as f64), ..RunOptions::default() };
                let mut prep = prepare(&m, &opts)?;
                let out = prep.run(&mut |_| {})?;
                let missing = |c: &str| ModelError::new(&m.file, None, Some(c), "no such channel");
                let x = out.channel(input).ok_or_else(|| missing(input))?;
                let y = out.channel(output).ok_or_else(|| missing(output))?;
                let n_cyc = y.len() / spc;
                let fund: Vec<C64> = (0..n_cyc).map(|c| coefficient(&y, c, spc, 1)).collect();
                let settled = n_cyc >= 4
                    && (n_cyc - 3..n_cyc)
                        .all(|c| (fund[c] - fund[c - 1]).norm() <= s.tolerance * fund[c].norm().max(1e-300));
                if settled || cycles >= s.cycles_max {
                    let c = n_cyc - 1;
                    let y1 = fund[c];
                    let x1 = coefficient(&x, c, spc, 1);
                    let distortion: f64 = (2..=s.harmonics).map(|h| coefficient(&y, c, spc, h).norm_sqr()).sum();
                    return Ok(SinePoint {
                        f,
                        gain: y1 / x1,
                        input: x1,
                        thd: distortion.sqrt() / y1.norm(),
                        settled,
                        cycles,
                    });
                }
                cycles = (cycles * 2).min(s.cycles_max);
            }
        })
        .collect()
}

/// H1 and coherence of one random run.
#[derive(Debug, Clone)]
pub struct RandomFrf {
    /// The value the magnitude parameter was set to.
    pub magnitude: f64,
    pub f: Vec<f64>,
    pub h1: Vec<C64>,
    pub coherence: Vec<f64>,
}

/// Runs the model once per magnitude, with parameter `magnitude_path` (e.g. `floor.rms`)
/// set to it, and estimates H1 of `output` over `input` with `cfg` (its `fs` is
/// replaced by the run's output rate).
pub fn random_frf(
    model: &Model,
    magnitude_path: &str,
    magnitudes: &[f64],
    input: &str,
    output: &str,
    cfg: &WelchConfig,
) -> Result<Vec<RandomFrf>, ModelError> {
    magnitudes
        .par_iter()
        .map(|&mag| {
            let mut m = model.clone();
            m.set(magnitude_path, mag, None)?;
            let mut prep = prepare(&m, &RunOptions::default())?;
            let out = prep.run(&mut |_| {})?;
            let missing = |c: &str| ModelError::new(&m.file, None, Some(c), "no such channel");
            let x = out.channel(input).ok_or_else(|| missing(input))?;
            let y = out.channel(output).ok_or_else(|| missing(output))?;
            let r = frequency_response(&x, &y, &WelchConfig { fs: out.fs, ..cfg.clone() })
                .map_err(|e| ModelError::new(&m.file, None, None, e.to_string()))?;
            let h1 = r.h1().into_iter().map(|c| C64::new(c.re, c.im)).collect();
            Ok(RandomFrf { magnitude: mag, coherence: r.coherence(), f: r.f, h1 })
        })
        .collect()
}
