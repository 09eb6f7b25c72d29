//! Standard excitations: the ISO 7096 input spectra for earth-moving machinery seats
//! (EM1-EM9, values as implemented in the HVLab toolbox) and the ISO 8608
//! road profile classes, plus a generator of random signals with a prescribed PSD.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// A Butterworth high- or low-pass of order `n` (`|H|^2 = 1 / (1 + (f/fc)^(2n))` for a
/// low-pass; a 2nd-order section with Q = 0.707 is the order-2 Butterworth).
#[derive(Debug, Clone, Copy)]
struct Butterworth {
    high: bool,
    fc: f64,
    order: i32,
}

impl Butterworth {
    fn power(self, f: f64) -> f64 {
        if f <= 0.0 {
            return if self.high { 0.0 } else { 1.0 };
        }
        let r = if self.high { self.fc / f } else { f / self.fc };
        1.0 / (1.0 + r.powi(2 * self.order))
    }
}

/// An ISO 7096 seat test input class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Iso7096(pub u8);

impl Iso7096 {
    /// `EM1` .. `EM9`.
    pub fn from_name(s: &str) -> Option<Iso7096> {
        let n: u8 = s.strip_prefix("EM").or_else(|| s.strip_prefix("em"))?.parse().ok()?;
        (1..=9).contains(&n).then_some(Iso7096(n))
    }

    pub fn name(self) -> String {
        format!("EM{}", self.0)
    }

    /// High-pass, low-pass, G0 ((m/s^2)^2/Hz) and target r.m.s. (m/s^2).
    fn spec(self) -> (Butterworth, Butterworth, f64, f64) {
        let hp = |fc, order| Butterworth { high: true, fc, order };
        let lp = |fc, order| Butterworth { high: false, fc, order };
        match self.0 {
            1 => (hp(1.5, 4), lp(2.5, 4), 2.82, 1.71),
            2 => (hp(1.5, 4), lp(3.0, 4), 2.72, 2.05),
            3 => (hp(1.5, 4), lp(3.0, 4), 1.93, 1.73),
            4 => (hp(1.5, 4), lp(3.0, 4), 0.60, 0.96),
            5 => (hp(1.5, 4), lp(3.5, 1), 1.11, 1.94),
            6 => (hp(6.5, 2), lp(9.0, 2), 0.79, 1.65),
            7 => (hp(3.0, 8), lp(3.5, 8), 9.25, 2.36),
            8 => (hp(3.0, 4), lp(3.0, 2), 1.45, 1.05),
            _ => (hp(3.5, 4), lp(4.0, 2), 2.10, 1.63),
        }
    }

    /// Target acceleration PSD `G0 |HP(f) LP(f)|^2`, (m/s^2)^2/Hz.
    pub fn psd(self, f: f64) -> f64 {
        let (hp, lp, g0, _) = self.spec();
        g0 * hp.power(f) * lp.power(f)
    }

    /// Target r.m.s. acceleration, m/s^2.
    pub fn target_rms(self) -> f64 {
        self.spec().3
    }

    /// The PSD to generate: the target, adjusted inside the tolerance band so that its
    /// integral over `f_lo..f_hi` gives the target r.m.s. For EM5, EM6 and EM7 the
    /// tabulated G0 and r.m.s. disagree (by -15 %, -10 % and +9.5 % in power); the
    /// adjustment `lambda * min(G, 0.1 max G)` with `|lambda| <= 0.9` keeps every
    /// frequency within 90 % of the +-10 % band. Returns the PSD samples' function as a
    /// closure and `lambda`.
    pub fn generation_psd(self, f_lo: f64, f_hi: f64) -> (impl Fn(f64) -> f64, f64) {
        let steps = 20_000;
        let df = (f_hi - f_lo) / steps as f64;
        let grid = (0..=steps).map(|i| f_lo + i as f64 * df);
        let max = grid.clone().map(|f| self.psd(f)).fold(0.0, f64::max);
        let band = 0.1 * max;
        let (mut int_g, mut int_a) = (0.0, 0.0);
        for (i, f) in grid.enumerate() {
            let w = if i == 0 || i == steps { 0.5 } else { 1.0 } * df;
            let g = self.psd(f);
            int_g += w * g;
            int_a += w * g.min(band);
        }
        let lambda = ((self.target_rms().powi(2) - int_g) / int_a).clamp(-0.9, 0.9);
        (
            move |f: f64| {
                let g = self.psd(f);
                g + lambda * g.min(band)
            },
            lambda,
        )
    }
}

/// ISO 8608 road class A..H; the displacement PSD at n0 = 0.1 cycles/m is the class's
/// geometric mean (A = 16e-6 m^3, ... H = 262144e-6 m^3), or with `upper` its upper
/// boundary (A = 32e-6 m^3, ...). Libraries differ on this; seatdyn says which it uses.
pub fn iso8608_gd0(class: char, upper: bool) -> Option<f64> {
    let idx = "ABCDEFGH".find(class.to_ascii_uppercase())? as i32;
    let mean = 16e-6 * 4f64.powi(idx);
    Some(if upper { mean * 2.0 } else { mean })
}

/// ISO 8608 road displacement PSD at spatial frequency `n` (cycles/m): `Gd(n0) (n/n0)^-2`,
/// m^3; at speed `v` (m/s) the temporal PSD is `G(f) = Gd(f / v) / v`, m^2/Hz.
pub fn iso8608_temporal_psd(gd0: f64, v: f64, f: f64) -> f64 {
    if f <= 0.0 {
        return 0.0;
    }
    let n = f / v;
    gd0 * (n / 0.1).powi(-2) / v
}

/// Inverse real FFT of `n` samples at `fs` Hz whose bin `k` holds `bin(f_k, df, rng)`
/// inside `[f_lo, f_hi]` and zero elsewhere (DC and Nyquist always zero), scaled so
/// that the one-sided coefficient `n A / 2` gives a sinusoid of amplitude `A`, and
/// normalized to `rms` if given. `bin` is called for every bin in order, so the random
/// draws, and hence the in-band bins, do not depend on the band.
pub(crate) fn synthesize(
    n: usize,
    fs: f64,
    f_lo: f64,
    f_hi: f64,
    seed: u64,
    rms: Option<f64>,
    mut bin: impl FnMut(f64, f64, &mut ChaCha8Rng) -> rustfft::num_complex::Complex64,
) -> Vec<f64> {
    use realfft::RealFftPlanner;
    use rustfft::num_complex::Complex64;
    let mut planner = RealFftPlanner::<f64>::new();
    let inv = planner.plan_fft_inverse(n);
    let mut spec = inv.make_input_vec();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let df = fs / n as f64;
    let last = spec.len() - 1;
    for (k, c) in spec.iter_mut().enumerate() {
        let f = k as f64 * df;
        let value = bin(f, df, &mut rng);
        let nyquist = n % 2 == 0 && k == last;
        *c = if k > 0 && !nyquist && f >= f_lo && f <= f_hi { value } else { Complex64::new(0.0, 0.0) };
    }
    let mut out = vec![0.0; n];
    inv.process(&mut spec, &mut out).expect("fft length");
    let scale = 1.0 / n as f64;
    out.iter_mut().for_each(|v| *v *= scale);
    if let Some(target) = rms {
        let now = (out.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        if now > 0.0 {
            out.iter_mut().for_each(|v| *v *= target / now);
        }
    }
    out
}

/// A random signal of `n = duration fs` samples, periodic over `duration`, whose
/// one-sided PSD is `psd(f)` on every FFT bin between `f_lo` and `f_hi` (amplitudes
/// exact, phases uniform random from `seed`), scaled to `rms` if given.
pub fn shaped_random(
    psd: &dyn Fn(f64) -> f64,
    f_lo: f64,
    f_hi: f64,
    rms: Option<f64>,
    duration: f64,
    fs: f64,
    seed: u64,
) -> Vec<f64> {
    let n = (duration * fs).round() as usize;
    synthesize(n, fs, f_lo, f_hi, seed, rms, |f, df, rng| {
        let phase: f64 = rng.random_range(0.0..2.0 * PI);
        // One-sided PSD G on a bin: amplitude A with A^2/2 = G df.
        let amp = (2.0 * psd(f).max(0.0) * df).sqrt();
        rustfft::num_complex::Complex64::from_polar(n as f64 * amp / 2.0, phase)
    })
}

/// A periodic multisine whose PSD is `psd(f)` on lines spaced `1 / period` from `f_lo`
/// to `f_hi`, repeated over `duration`, scaled to `rms` if given. The phases are
/// `pi k / 4` plus a random sign per line: the crest factor is that of random noise,
/// and a Welch estimate with a Hann window of one period and 50 % overlap sees no
/// interference between lines, only the window's smoothing of the target
/// (`(G_{k-1} + 4 G_k + G_{k+1}) / 6`). This is how the ISO 7096 inputs are generated.
#[allow(clippy::too_many_arguments)]
pub fn shaped_multisine(
    psd: &dyn Fn(f64) -> f64,
    f_lo: f64,
    f_hi: f64,
    rms: Option<f64>,
    period: f64,
    duration: f64,
    fs: f64,
    seed: u64,
) -> Vec<f64> {
    let m = (period * fs).round() as usize;
    let mut k = 0usize;
    let one = synthesize(m, fs, f_lo, f_hi, seed, None, |f, df, rng| {
        let sign = if rng.random::<bool>() { PI } else { 0.0 };
        let amp = (2.0 * psd(f).max(0.0) * df).sqrt();
        let c = rustfft::num_complex::Complex64::from_polar(m as f64 * amp / 2.0, PI * k as f64 / 4.0 + sign);
        k += 1;
        c
    });
    let n = (duration * fs).round() as usize;
    let mut out: Vec<f64> = (0..n).map(|i| one[i % m]).collect();
    if let Some(target) = rms {
        let now = (out.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        if now > 0.0 {
            out.iter_mut().for_each(|v| *v *= target / now);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: Parseval — the r.m.s. of a shaped signal is the square root of the
    /// PSD integrated over the bins (a flat PSD of 0.5 (m/s^2)^2/Hz over 1-9 Hz gives
    /// r.m.s. 2 m/s^2).
    #[test]
    fn shaped_random_has_the_psd_integral_as_variance() {
        let x = shaped_random(&|_| 0.5, 1.0, 9.0, None, 100.0, 64.0, 3);
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        // 801 bins of 0.01 Hz from 1 to 9 Hz inclusive: 0.5 * 8.01.
        assert!((rms - (0.5f64 * 8.01).sqrt()).abs() < 1e-9, "{rms}");
    }

    #[test]
    fn road_classes() {
        assert_eq!(iso8608_gd0('A', false), Some(16e-6));
        assert_eq!(iso8608_gd0('C', false), Some(256e-6));
        assert_eq!(iso8608_gd0('H', false), Some(262144e-6));
        assert_eq!(iso8608_gd0('A', true), Some(32e-6));
        assert_eq!(iso8608_gd0('Z', false), None);
        // At 20 m/s, f = 2 Hz is n = 0.1 cycles/m: G = Gd0 / v.
        assert!((iso8608_temporal_psd(256e-6, 20.0, 2.0) - 256e-6 / 20.0).abs() < 1e-18);
    }
}
