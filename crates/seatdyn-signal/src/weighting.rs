//! Frequency weightings of ISO 8041-1:2017 (used by ISO 2631-1 and -4), in the frequency
//! domain and as time-domain IIR filters:
//!
//! `W(s) = Hh Hl Ht Hs` with band-limiting high- and low-pass `Hh = 1 / (1 + w1/(Q1 s) +
//! (w1/s)^2)`, `Hl = 1 / (1 + s/(Q2 w2) + (s/w2)^2)`, `Q1 = Q2 = 1/sqrt 2`, the
//! acceleration-velocity transition `Ht = K (1 + s/w3) / (1 + s/(Q4 w4) + (s/w4)^2)`
//! and the upward step `Hs = (w5/w6)^2 (1 + s/(Q5 w5) + (s/w5)^2) / (1 + s/(Q6 w6) +
//! (s/w6)^2)`; a corner at infinity turns its stage into 1.

use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// The weightings of ISO 2631-1 (Wk, Wd, Wf, Wc, We, Wj) and ISO 2631-4 / BS 6841 (Wb).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weighting {
    /// Vertical, seated/standing/recumbent (z), health, comfort, perception.
    Wk,
    /// Horizontal (x, y).
    Wd,
    /// Vertical, rail vehicles (ISO 2631-4).
    Wb,
    /// Seat back (x).
    Wc,
    /// Rotational.
    We,
    /// Motion sickness (z).
    Wf,
    /// Vertical, head of recumbent persons.
    Wj,
}

/// Corner frequencies (Hz), quality factors and gain of one weighting; `None` is a
/// corner at infinity.
struct Params {
    f1: f64,
    f2: f64,
    f3: Option<f64>,
    f4: Option<f64>,
    q4: f64,
    f5: Option<f64>,
    q5: f64,
    f6: Option<f64>,
    q6: f64,
    k: f64,
}

/// A name that is none of [`Weighting`]'s.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownWeighting(pub String);

impl std::fmt::Display for UnknownWeighting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}`: expected Wk, Wd, Wb, Wc, We, Wf or Wj", self.0)
    }
}

impl std::error::Error for UnknownWeighting {}

impl std::str::FromStr for Weighting {
    type Err = UnknownWeighting;
    /// The weighting named `s` (any case: `wk` is Wk).
    fn from_str(s: &str) -> Result<Weighting, UnknownWeighting> {
        Weighting::from_name(s).ok_or_else(|| UnknownWeighting(s.to_string()))
    }
}

impl Weighting {
    pub const ALL: [Weighting; 7] =
        [Weighting::Wk, Weighting::Wd, Weighting::Wb, Weighting::Wc, Weighting::We, Weighting::Wf, Weighting::Wj];

    pub fn from_name(s: &str) -> Option<Weighting> {
        Weighting::ALL.into_iter().find(|w| w.name().eq_ignore_ascii_case(s))
    }

    pub fn name(self) -> &'static str {
        match self {
            Weighting::Wk => "Wk",
            Weighting::Wd => "Wd",
            Weighting::Wb => "Wb",
            Weighting::Wc => "Wc",
            Weighting::We => "We",
            Weighting::Wf => "Wf",
            Weighting::Wj => "Wj",
        }
    }

    fn params(self) -> Params {
        let p = |f1, f2, f3, f4, q4, f5, q5, f6, q6, k| Params { f1, f2, f3, f4, q4, f5, q5, f6, q6, k };
        match self {
            Weighting::Wk => p(0.4, 100.0, Some(12.5), Some(12.5), 0.63, Some(2.37), 0.91, Some(3.35), 0.91, 1.0),
            Weighting::Wd => p(0.4, 100.0, Some(2.0), Some(2.0), 0.63, None, 1.0, None, 1.0, 1.0),
            Weighting::Wc => p(0.4, 100.0, Some(8.0), Some(8.0), 0.63, None, 1.0, None, 1.0, 1.0),
            Weighting::We => p(0.4, 100.0, Some(1.0), Some(1.0), 0.63, None, 1.0, None, 1.0, 1.0),
            Weighting::Wj => p(0.4, 100.0, None, None, 1.0, Some(3.75), 0.91, Some(5.32), 0.91, 1.0),
            Weighting::Wf => p(0.08, 0.63, None, Some(0.25), 0.86, Some(0.0625), 0.80, Some(0.10), 0.80, 1.0),
            Weighting::Wb => p(0.4, 100.0, Some(16.0), Some(16.0), 0.55, Some(2.5), 0.9, Some(4.0), 0.95, 1.024),
        }
    }

    /// The stages as analog biquads `(b0 + b1 s + b2 s^2) / (a0 + a1 s + a2 s^2)`, with
    /// every angular corner frequency passed through `warp` (identity for the exact
    /// analog response, bilinear pre-warping for the digital filter).
    fn stages(self, warp: &dyn Fn(f64) -> f64) -> Vec<([f64; 3], [f64; 3])> {
        let p = self.params();
        let w = |f: f64| warp(2.0 * PI * f);
        let q12 = std::f64::consts::FRAC_1_SQRT_2;
        let mut st = vec![];
        // High-pass: s^2 / (s^2 + w1/Q1 s + w1^2).
        let w1 = w(p.f1);
        st.push(([0.0, 0.0, 1.0], [w1 * w1, w1 / q12, 1.0]));
        // Low-pass: 1 / (1 + s/(Q2 w2) + (s/w2)^2).
        let w2 = w(p.f2);
        st.push(([1.0, 0.0, 0.0], [1.0, 1.0 / (q12 * w2), 1.0 / (w2 * w2)]));
        if let Some(f4) = p.f4 {
            let w4 = w(f4);
            let num = match p.f3 {
                Some(f3) => [p.k, p.k / w(f3), 0.0],
                None => [p.k, 0.0, 0.0],
            };
            st.push((num, [1.0, 1.0 / (p.q4 * w4), 1.0 / (w4 * w4)]));
        } else if p.k != 1.0 {
            st.push(([p.k, 0.0, 0.0], [1.0, 0.0, 0.0]));
        }
        if let (Some(f5), Some(f6)) = (p.f5, p.f6) {
            let (w5, w6) = (w(f5), w(f6));
            let g = (w5 / w6).powi(2);
            st.push(([g, g / (p.q5 * w5), g / (w5 * w5)], [1.0, 1.0 / (p.q6 * w6), 1.0 / (w6 * w6)]));
        }
        st
    }

    /// The exact complex response `W(i 2 pi f)`.
    pub fn response(self, f: f64) -> Complex64 {
        let s = Complex64::new(0.0, 2.0 * PI * f);
        let mut h = Complex64::new(1.0, 0.0);
        for (b, a) in self.stages(&|w| w) {
            let num = Complex64::new(b[0], 0.0) + s * b[1] + s * s * b[2];
            let den = Complex64::new(a[0], 0.0) + s * a[1] + s * s * a[2];
            h *= num / den;
        }
        h
    }

    /// |W(f)|.
    pub fn magnitude(self, f: f64) -> f64 {
        self.response(f).norm()
    }

    /// The weighting as one rational function of `s`: numerator and denominator
    /// coefficients in ascending powers (the stages multiplied out).
    fn rational(self) -> (Vec<f64>, Vec<f64>) {
        let mul = |p: &[f64], q: &[f64]| -> Vec<f64> {
            let mut r = vec![0.0; p.len() + q.len() - 1];
            for (i, a) in p.iter().enumerate() {
                for (j, b) in q.iter().enumerate() {
                    r[i + j] += a * b;
                }
            }
            r
        };
        let (mut num, mut den) = (vec![1.0], vec![1.0]);
        for (b, a) in self.stages(&|w| w) {
            num = mul(&num, &b);
            den = mul(&den, &a);
        }
        (num, den)
    }

    /// Weights a signal sampled at `fs` in the frequency domain: exact magnitude and
    /// phase of the analog weighting on every FFT bin of the record, zero-padded by 20 s
    /// (longer than the weightings' memory, so the circular wrap is negligible) to a
    /// length with small prime factors.
    pub fn apply_fft(self, x: &[f64], fs: f64) -> Vec<f64> {
        use realfft::RealFftPlanner;
        let n = x.len();
        if n == 0 {
            return vec![];
        }
        let pad = if self == Weighting::Wf { 200.0 } else { 20.0 };
        let len = next_fast_len(n + (pad * fs).ceil() as usize);
        let (num, den) = self.rational();
        let horner = |c: &[f64], s: Complex64| c.iter().rev().fold(Complex64::new(0.0, 0.0), |acc, v| acc * s + v);
        let mut planner = RealFftPlanner::<f64>::new();
        let fwd = planner.plan_fft_forward(len);
        let inv = planner.plan_fft_inverse(len);
        let mut buf = vec![0.0; len];
        buf[..n].copy_from_slice(x);
        let mut spec = fwd.make_output_vec();
        fwd.process(&mut buf, &mut spec).expect("fft length");
        for (k, c) in spec.iter_mut().enumerate() {
            let s = Complex64::new(0.0, 2.0 * PI * k as f64 * fs / len as f64);
            *c *= horner(&num, s) / horner(&den, s);
        }
        // The Nyquist bin of a real signal must stay real.
        if let Some(last) = spec.last_mut() {
            last.im = 0.0;
        }
        spec[0].im = 0.0;
        inv.process(&mut spec, &mut buf).expect("fft length");
        buf.truncate(n);
        let scale = 1.0 / len as f64;
        buf.iter_mut().for_each(|v| *v *= scale);
        buf
    }

    /// The time-domain filter at sampling rate `fs`: the analog stages through the
    /// bilinear transform with every corner pre-warped. `None` if a corner lies at or
    /// above the Nyquist frequency.
    pub fn filter(self, fs: f64) -> Option<WeightingFilter> {
        let p = self.params();
        let corners = [Some(p.f1), Some(p.f2), p.f3, p.f4, p.f5, p.f6];
        if corners.iter().flatten().any(|&f| f >= 0.5 * fs) {
            return None;
        }
        let c = 2.0 * fs;
        let warp = |w: f64| c * (w / c).tan();
        let sections = self
            .stages(&warp)
            .into_iter()
            .map(|(b, a)| {
                let z = |q: [f64; 3]| {
                    [q[0] + q[1] * c + q[2] * c * c, 2.0 * q[0] - 2.0 * q[2] * c * c, q[0] - q[1] * c + q[2] * c * c]
                };
                let (bz, az) = (z(b), z(a));
                Biquad { b: [bz[0] / az[0], bz[1] / az[0], bz[2] / az[0]], a: [az[1] / az[0], az[2] / az[0]] }
            })
            .collect();
        Some(WeightingFilter { sections, fs })
    }
}

/// The smallest `2^a 3^b 5^c` at least `n` (fast FFT sizes).
fn next_fast_len(n: usize) -> usize {
    let mut best = n.next_power_of_two();
    let mut p5 = 1usize;
    while p5 < best {
        let mut p35 = p5;
        while p35 < best {
            let mut v = p35;
            while v < n {
                v *= 2;
            }
            best = best.min(v);
            p35 *= 3;
        }
        p5 *= 5;
    }
    best
}

/// One digital second-order section, `y = b0 x + b1 x1 + b2 x2 - a1 y1 - a2 y2`.
#[derive(Debug, Clone)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

/// A weighting as a cascade of digital biquads (direct form II transposed).
#[derive(Debug, Clone)]
pub struct WeightingFilter {
    sections: Vec<Biquad>,
    fs: f64,
}

impl WeightingFilter {
    /// Filters `x` from rest.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        for s in &self.sections {
            let (mut z1, mut z2) = (0.0, 0.0);
            for v in y.iter_mut() {
                let u = *v;
                let out = s.b[0] * u + z1;
                z1 = s.b[1] * u - s.a[0] * out + z2;
                z2 = s.b[2] * u - s.a[1] * out;
                *v = out;
            }
        }
        y
    }

    /// The digital filter's complex response at `f` Hz.
    pub fn response(&self, f: f64) -> Complex64 {
        let z1 = Complex64::from_polar(1.0, -2.0 * PI * f / self.fs);
        let z2 = z1 * z1;
        let mut h = Complex64::new(1.0, 0.0);
        for s in &self.sections {
            h *= (s.b[0] + z1 * s.b[1] + z2 * s.b[2]) / (1.0 + z1 * s.a[0] + z2 * s.a[1]);
        }
        h
    }
}

/// The largest relative magnitude error of the digital filter against the analog
/// weighting over the one-third-octave band centres from `f_lo` to `f_hi` Hz (only
/// centres below 0.45 fs count).
pub fn filter_error(w: Weighting, fs: f64, f_lo: f64, f_hi: f64) -> Option<f64> {
    let filt = w.filter(fs)?;
    let mut worst: f64 = 0.0;
    for n in -30..=30 {
        let f = 10f64.powf(n as f64 / 10.0);
        if f < f_lo || f > f_hi || f > 0.45 * fs {
            continue;
        }
        let exact = w.magnitude(f);
        worst = worst.max((filt.response(f).norm() - exact).abs() / exact);
    }
    Some(worst)
}
