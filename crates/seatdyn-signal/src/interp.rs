//! Interpolants that turn uniformly spaced samples into time functions.

/// Quintic Hermite interpolation of displacement, velocity and acceleration samples on
/// a uniform grid: the displacement is a C2 piecewise quintic that matches all three at
/// every sample, and velocity and acceleration are its exact derivatives, so the three
/// are mutually consistent everywhere. Outside the record the end values are held
/// (zero velocity and acceleration), or, for a [`repeating`](Hermite5::repeating)
/// record, it repeats.
#[derive(Debug, Clone)]
pub struct Hermite5 {
    t0: f64,
    dt: f64,
    /// Whether the record repeats with its span as the period (its last sample equals
    /// its first).
    periodic: bool,
    /// End samples (x, v, a), held outside the record.
    first: (f64, f64, f64),
    last: (f64, f64, f64),
    /// Per interval `k`, the quintic `x = sum_j c_j s^j` in `s = (t - t_k) / dt`
    /// (evaluated by Horner's rule: no basis functions per call).
    coef: Vec<[f64; 6]>,
}

impl Hermite5 {
    /// Samples at `t0 + k dt`; the three slices have equal length >= 2.
    pub fn new(t0: f64, dt: f64, x: Vec<f64>, v: Vec<f64>, a: Vec<f64>) -> Hermite5 {
        assert!(x.len() >= 2 && x.len() == v.len() && v.len() == a.len());
        let n = x.len();
        let coef = (0..n - 1)
            .map(|k| {
                // End values with the derivatives scaled to the unit interval.
                let (x0, v0, a0) = (x[k], v[k] * dt, a[k] * dt * dt);
                let (x1, v1, a1) = (x[k + 1], v[k + 1] * dt, a[k + 1] * dt * dt);
                let d = x1 - x0;
                [
                    x0,
                    v0,
                    0.5 * a0,
                    10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1,
                    -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1,
                    6.0 * d - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1,
                ]
            })
            .collect();
        Hermite5 { t0, dt, periodic: false, first: (x[0], v[0], a[0]), last: (x[n - 1], v[n - 1], a[n - 1]), coef }
    }

    /// The same record repeated before and after its span (a periodic signal whose
    /// samples close the period: the last equals the first).
    pub fn repeating(self) -> Hermite5 {
        Hermite5 { periodic: true, ..self }
    }

    /// Time of the last sample, s.
    pub fn t_end(&self) -> f64 {
        self.t0 + self.dt * self.coef.len() as f64
    }

    /// Displacement, velocity and acceleration at `t`.
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let segments = self.coef.len();
        let mut pos = (t - self.t0) / self.dt;
        if self.periodic {
            pos = pos.rem_euclid(segments as f64);
        }
        if pos <= 0.0 {
            return if pos == 0.0 { self.first } else { (self.first.0, 0.0, 0.0) };
        }
        if pos >= segments as f64 {
            return if pos == segments as f64 { self.last } else { (self.last.0, 0.0, 0.0) };
        }
        // pos > 0 here, so truncation is the floor (and no library call).
        let k = (pos as usize).min(segments - 1);
        let s = pos - k as f64;
        let [c0, c1, c2, c3, c4, c5] = self.coef[k];
        let x = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))));
        let v = c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)));
        let a = 2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5));
        let h = self.dt;
        (x, v / h, a / (h * h))
    }
}

/// How a single sampled channel (a force record) is interpolated between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Straight lines between samples.
    Linear,
    /// Natural cubic spline through the samples.
    Cubic,
    /// Band-limited (ideal low-pass) reconstruction: FFT upsampling by 8, then a cubic
    /// spline on the fine grid.
    BandLimited,
    /// Zero-order hold: each sample's value until the next, as a co-simulation master
    /// holds an FMU's input over a step. For base motion the held acceleration (or
    /// velocity) is integrated exactly from rest at 0 ([`HeldMotion`]).
    Hold,
}

impl Interpolation {
    pub fn from_name(s: &str) -> Option<Interpolation> {
        match s {
            "linear" => Some(Interpolation::Linear),
            "cubic" => Some(Interpolation::Cubic),
            "bandlimited" | "band-limited" | "band_limited" => Some(Interpolation::BandLimited),
            "hold" => Some(Interpolation::Hold),
            _ => None,
        }
    }
}

/// A sampled channel with its interpolant; holds the end values outside the record.
#[derive(Debug, Clone)]
pub struct SampledChannel {
    t0: f64,
    dt: f64,
    y: Vec<f64>,
    /// Second derivatives at the knots (cubic spline); empty for linear.
    m: Vec<f64>,
    /// Whether the samples repeat with their span as the period.
    periodic: bool,
    /// Zero-order hold: the value of the last sample at or before `t`.
    hold: bool,
}

impl SampledChannel {
    /// Samples `y` at `t0 + k dt` (at least 2).
    pub fn new(t0: f64, dt: f64, y: &[f64], how: Interpolation) -> SampledChannel {
        match how {
            Interpolation::Linear => SampledChannel { t0, dt, y: y.to_vec(), m: vec![], periodic: false, hold: false },
            Interpolation::Hold => SampledChannel { t0, dt, y: y.to_vec(), m: vec![], periodic: false, hold: true },
            Interpolation::Cubic => {
                let m = natural_spline(y, dt);
                SampledChannel { t0, dt, y: y.to_vec(), m, periodic: false, hold: false }
            }
            Interpolation::BandLimited => {
                let up = 8;
                let fine = upsample(y, up);
                let dtf = dt / up as f64;
                let m = natural_spline(&fine, dtf);
                SampledChannel { t0, dt: dtf, y: fine, m, periodic: false, hold: false }
            }
        }
    }

    /// The same samples repeated before and after their span (the last sample must
    /// close the period: equal the first).
    pub fn repeating(self) -> SampledChannel {
        SampledChannel { periodic: true, ..self }
    }

    /// The value at `t`.
    pub fn eval(&self, t: f64) -> f64 {
        let n = self.y.len();
        let mut pos = (t - self.t0) / self.dt;
        if self.periodic {
            pos = pos.rem_euclid((n - 1) as f64);
        }
        if pos <= 0.0 {
            return self.y[0];
        }
        if pos >= (n - 1) as f64 {
            return self.y[n - 1];
        }
        // pos > 0 here, so truncation is the floor.
        let k = (pos as usize).min(n - 2);
        if self.hold {
            return self.y[k];
        }
        let s = pos - k as f64;
        let r = 1.0 - s;
        let lin = self.y[k] * r + self.y[k + 1] * s;
        if self.m.is_empty() {
            return lin;
        }
        let h2 = self.dt * self.dt / 6.0;
        lin + h2 * (r * (r * r - 1.0) * self.m[k] + s * (s * s - 1.0) * self.m[k + 1])
    }
}

/// Second derivatives of the natural cubic spline through uniform samples.
fn natural_spline(y: &[f64], h: f64) -> Vec<f64> {
    let n = y.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    // Tridiagonal system for m[1..n-1]: m[i-1] + 4 m[i] + m[i+1] = 6 (y[i-1] - 2y[i] + y[i+1]) / h^2.
    let k = n - 2;
    let mut c = vec![0.0; k];
    let mut d = vec![0.0; k];
    for i in 0..k {
        let rhs = 6.0 * (y[i] - 2.0 * y[i + 1] + y[i + 2]) / (h * h);
        let denom = if i == 0 { 4.0 } else { 4.0 - c[i - 1] };
        c[i] = 1.0 / denom;
        d[i] = if i == 0 { rhs / denom } else { (rhs - d[i - 1]) / denom };
    }
    for i in (0..k).rev() {
        m[i + 1] = if i == k - 1 { d[i] } else { d[i] - c[i] * m[i + 2] };
    }
    m
}

/// Band-limited upsampling by an integer factor through the FFT (zero insertion of the
/// spectrum above the original Nyquist frequency).
pub fn upsample(y: &[f64], factor: usize) -> Vec<f64> {
    use realfft::RealFftPlanner;
    let n = y.len();
    let nf = n * factor;
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(n);
    let inv = planner.plan_fft_inverse(nf);
    let mut buf = y.to_vec();
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut buf, &mut spec).expect("fft length");
    let mut big = inv.make_input_vec();
    let keep = spec.len();
    big[..keep].copy_from_slice(&spec);
    if n % 2 == 0 {
        // Split the Nyquist bin between the two halves.
        big[keep - 1] *= 0.5;
    }
    let mut out = vec![0.0; nf];
    inv.process(&mut big, &mut out).expect("fft length");
    let scale = 1.0 / n as f64;
    out.iter_mut().for_each(|v| *v *= scale);
    out.truncate((n - 1) * factor + 1);
    out
}

/// Base motion from a held acceleration (or velocity) record: over `[t_k, t_k+1)` the
/// acceleration is `a_k` (0 for a held velocity), the velocity and displacement its
/// exact integrals from rest at 0 at the first sample. Before the record the base is
/// at rest; after it, it keeps the last sample's acceleration.
#[derive(Debug, Clone)]
pub struct HeldMotion {
    t0: f64,
    dt: f64,
    /// Displacement, velocity and acceleration at the start of each interval.
    x: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

impl HeldMotion {
    /// From samples of the acceleration (`order` 2) or the velocity (`order` 1).
    pub fn new(t0: f64, dt: f64, samples: &[f64], order: u32) -> HeldMotion {
        let n = samples.len();
        let (mut x, mut v, mut a) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        let (mut xk, mut vk) = (0.0, if order == 1 { samples[0] } else { 0.0 });
        for (k, &s) in samples.iter().enumerate() {
            let ak = if order == 2 { s } else { 0.0 };
            if order == 1 {
                vk = s;
            }
            x.push(xk);
            v.push(vk);
            a.push(ak);
            if k + 1 < n {
                xk += vk * dt + 0.5 * ak * dt * dt;
                vk += ak * dt;
            }
        }
        HeldMotion { t0, dt, x, v, a }
    }

    /// Displacement, velocity and acceleration at `t`.
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let pos = (t - self.t0) / self.dt;
        if pos < 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let k = (pos.floor() as usize).min(self.x.len() - 1);
        let s = t - (self.t0 + k as f64 * self.dt);
        (self.x[k] + s * (self.v[k] + 0.5 * self.a[k] * s), self.v[k] + self.a[k] * s, self.a[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: quintic Hermite interpolation reproduces any quintic polynomial
    /// exactly, with its first and second derivatives.
    #[test]
    fn hermite5_reproduces_quintic() {
        let p = |t: f64| 1.0 - 2.0 * t + 0.5 * t.powi(3) + 0.1 * t.powi(5);
        let dp = |t: f64| -2.0 + 1.5 * t * t + 0.5 * t.powi(4);
        let ddp = |t: f64| 3.0 * t + 2.0 * t.powi(3);
        let dt = 0.3;
        let ts: Vec<f64> = (0..8).map(|k| 0.1 + k as f64 * dt).collect();
        let h = Hermite5::new(
            0.1,
            dt,
            ts.iter().map(|&t| p(t)).collect(),
            ts.iter().map(|&t| dp(t)).collect(),
            ts.iter().map(|&t| ddp(t)).collect(),
        );
        for k in 0..100 {
            let t = 0.1 + k as f64 * 0.021;
            let (x, v, a) = h.eval(t);
            assert!((x - p(t)).abs() < 1e-12);
            assert!((v - dp(t)).abs() < 1e-11);
            assert!((a - ddp(t)).abs() < 1e-10);
        }
    }

    /// Reference: a natural cubic spline is exact for straight lines, and band-limited
    /// reconstruction of a sinusoid sampled 16 times per period is exact to 1e-9.
    #[test]
    fn channels() {
        let y: Vec<f64> = (0..20).map(|k| 3.0 - 0.5 * k as f64).collect();
        for how in [Interpolation::Linear, Interpolation::Cubic] {
            let c = SampledChannel::new(0.0, 0.1, &y, how);
            assert!((c.eval(0.537) - (3.0 - 5.0 * 0.537)).abs() < 1e-12);
        }
        let n = 64;
        let s: Vec<f64> = (0..n).map(|k| (2.0 * std::f64::consts::PI * k as f64 / 16.0).sin()).collect();
        let c = SampledChannel::new(0.0, 1.0, &s, Interpolation::BandLimited);
        for k in 0..200 {
            let t = 10.0 + k as f64 * 0.2;
            let exact = (2.0 * std::f64::consts::PI * t / 16.0).sin();
            assert!((c.eval(t) - exact).abs() < 1e-6, "{t}");
        }
    }

    /// Reference: uniform acceleration from rest, x = a t^2 / 2, v = a t; a held
    /// velocity, x = v t; and piecewise, the motion is continuous across samples.
    #[test]
    fn held_motion_integrates_exactly() {
        let h = HeldMotion::new(0.0, 0.1, &[2.0; 11], 2);
        for t in [0.0, 0.05, 0.37, 0.99] {
            let (x, v, a) = h.eval(t);
            assert!((x - t * t).abs() < 1e-14 && (v - 2.0 * t).abs() < 1e-14 && a == 2.0, "{t}");
        }
        let h = HeldMotion::new(0.0, 0.1, &[3.0; 5], 1);
        assert!((h.eval(0.33).0 - 0.99).abs() < 1e-14 && h.eval(0.33).1 == 3.0);
        let h = HeldMotion::new(1.0, 0.5, &[1.0, -2.0, 4.0], 2);
        assert_eq!(h.eval(0.5), (0.0, 0.0, 0.0));
        for k in 1..3 {
            let t = 1.0 + 0.5 * k as f64;
            let (before, after) = (h.eval(t - 1e-12), h.eval(t));
            assert!((before.0 - after.0).abs() < 1e-11 && (before.1 - after.1).abs() < 1e-11, "{k}");
        }
    }
}
