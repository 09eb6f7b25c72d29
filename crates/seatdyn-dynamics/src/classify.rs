//! Regime labels from Poincare points and the largest Lyapunov exponent.

/// The label of a steady response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Regime {
    /// The section repeats after `k` forcing periods.
    Periodic(usize),
    /// No repetition up to the largest period tried, largest exponent about zero.
    QuasiPeriodic,
    /// Largest exponent positive.
    Chaotic,
}

impl Regime {
    pub fn label(&self) -> String {
        match self {
            Regime::Periodic(1) => "period-1".into(),
            Regime::Periodic(k) => format!("period-{k}"),
            Regime::QuasiPeriodic => "quasi-periodic".into(),
            Regime::Chaotic => "chaotic".into(),
        }
    }
}

/// The smallest `k <= max_period` with `|x_{j+k} - x_j| <= tol` (absolute, in the
/// coordinate's unit) for every sampled point.
pub fn period_of(points: &[f64], max_period: usize, tol: f64) -> Option<usize> {
    (1..=max_period.min(points.len().saturating_sub(1)))
        .find(|&k| (0..points.len() - k).all(|j| (points[j + k] - points[j]).abs() <= tol))
}

/// Labels a response from its section points (one coordinate) and, if known, its
/// largest exponent (1/s): period k when the points repeat within `tol` (absolute; use
/// a small fraction of the response amplitude), else chaotic if the exponent exceeds
/// `chaos_threshold`, else quasi-periodic.
pub fn classify(
    points: &[f64],
    max_period: usize,
    tol: f64,
    largest_exponent: Option<f64>,
    chaos_threshold: f64,
) -> Regime {
    if let Some(k) = period_of(points, max_period, tol) {
        return Regime::Periodic(k);
    }
    match largest_exponent {
        Some(l) if l > chaos_threshold => Regime::Chaotic,
        _ => Regime::QuasiPeriodic,
    }
}

/// The `count` strongest spectral peaks `(Hz, amplitude)` of a uniformly sampled
/// signal (mean removed, Hann window, local maxima of the magnitude spectrum),
/// strongest first.
pub fn dominant_frequencies(x: &[f64], fs: f64, count: usize) -> Vec<(f64, f64)> {
    use realfft::RealFftPlanner;
    let n = x.len();
    if n < 8 {
        return vec![];
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut y: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(k, v)| (v - mean) * (0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / n as f64).cos()))
        .collect();
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(n);
    let mut spec = fft.make_output_vec();
    fft.process(&mut y, &mut spec).expect("fft length");
    // Hann coherent gain 0.5: amplitude = 2 |X| / (0.5 n).
    let mag: Vec<f64> = spec.iter().map(|c| 4.0 * c.norm() / n as f64).collect();
    let mut peaks: Vec<(f64, f64)> = (1..mag.len() - 1)
        .filter(|&i| mag[i] > mag[i - 1] && mag[i] >= mag[i + 1])
        .map(|i| (i as f64 * fs / n as f64, mag[i]))
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    peaks.truncate(count);
    peaks
}
