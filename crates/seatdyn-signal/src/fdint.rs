//! Integration and differentiation in the frequency domain (double integration of
//! measured acceleration): remove the mean, FFT (optionally
//! zero-padded), multiply bin k by `(i w_k)^p`, zero DC and every bin outside the pass
//! band, inverse FFT, truncate.

use realfft::RealFftPlanner;
use rustfft::num_complex::Complex;

/// Pass band and padding of a frequency-domain operation.
#[derive(Debug, Clone, Copy)]
pub struct Band {
    /// Lowest frequency kept, Hz (bins below are zeroed; DC always is).
    pub f_lo: f64,
    /// Highest frequency kept, Hz (`f64::INFINITY` for Nyquist).
    pub f_hi: f64,
    /// Zero-pad to at least twice the length (a power of two) before transforming, so
    /// that the record is not treated as periodic. Without padding a whole number of
    /// cycles integrates exactly.
    pub pad: bool,
}

/// Returns `x` multiplied by `(i w)^power` in the frequency domain: `power = -1`
/// integrates once, `-2` twice, `1` differentiates. `fs` is the sampling rate, Hz.
pub fn apply_power(x: &[f64], fs: f64, power: i32, band: Band) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return vec![];
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let len = if band.pad { (2 * n).next_power_of_two() } else { n };
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(len);
    let inv = planner.plan_fft_inverse(len);
    let mut buf = vec![0.0; len];
    for (b, v) in buf.iter_mut().zip(x) {
        *b = v - mean;
    }
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut buf, &mut spec).expect("fft length");
    let df = fs / len as f64;
    let nyq_bin = if len % 2 == 0 { Some(len / 2) } else { None };
    for (k, c) in spec.iter_mut().enumerate() {
        let f = k as f64 * df;
        if k == 0 || f < band.f_lo || f > band.f_hi || Some(k) == nyq_bin && power % 2 != 0 {
            *c = Complex::new(0.0, 0.0);
            continue;
        }
        let iw = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        *c *= iw.powi(power);
    }
    // The DC and Nyquist bins of a real signal's spectrum are real; make them exactly so,
    // so that a non-finite spectrum (an overflowing input) cannot fail the inverse.
    spec[0].im = 0.0;
    if let (0, Some(last)) = (len % 2, spec.last_mut()) {
        last.im = 0.0;
    }
    inv.process(&mut spec, &mut buf).expect("fft length");
    let scale = 1.0 / len as f64;
    buf.truncate(n);
    buf.iter_mut().for_each(|v| *v *= scale);
    buf
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Reference, a closed form: a whole number of cycles of -(2 pi f)^2 sin(2 pi f t)
    /// integrates twice to sin(2 pi f t).
    #[test]
    fn double_integration_of_whole_cycles_is_exact() {
        let fs = 400.0;
        let f = 5.0;
        let n = 4000; // 10 s = 50 cycles
        let a: Vec<f64> = (0..n).map(|k| -(2.0 * PI * f).powi(2) * (2.0 * PI * f * k as f64 / fs).sin()).collect();
        let band = Band { f_lo: 0.5, f_hi: 100.0, pad: false };
        let d = apply_power(&a, fs, -2, band);
        for (k, v) in d.iter().enumerate() {
            let exact = (2.0 * PI * f * k as f64 / fs).sin();
            assert!((v - exact).abs() < 1e-12, "{k}: {v} vs {exact}");
        }
    }

    /// Reference: d/dt sin = w cos, exactly for whole cycles; padding leaves the interior
    /// within 2 % of the amplitude away from the ends.
    #[test]
    fn differentiation_and_padding() {
        let fs = 256.0;
        let f = 3.0;
        let n = 2560;
        let x: Vec<f64> = (0..n).map(|k| (2.0 * PI * f * k as f64 / fs).sin()).collect();
        let inf = f64::INFINITY;
        let v = apply_power(&x, fs, 1, Band { f_lo: 0.0, f_hi: inf, pad: false });
        let w = 2.0 * PI * f;
        for (k, val) in v.iter().enumerate() {
            assert!((val - w * (w * k as f64 / fs).cos()).abs() < 1e-9 * w);
        }
        let v = apply_power(&x, fs, 1, Band { f_lo: 0.0, f_hi: inf, pad: true });
        for k in n / 4..3 * n / 4 {
            assert!((v[k] - w * (w * k as f64 / fs).cos()).abs() < 0.02 * w, "{k}");
        }
    }
}
