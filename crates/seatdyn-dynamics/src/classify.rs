//! Regime labels from Poincare points: period k when the section repeats; otherwise
//! chaotic or quasi-periodic by the largest Lyapunov exponent when it was computed, or
//! else by the 0-1 test for chaos on the section ([`crate::zero_one`]); and
//! "unconverged" when the section is still settling (its differences change steadily,
//! as near a period doubling or a fold, where the transient evolves like
//! `|lambda|^n` with a multiplier near the unit circle) or when the 0-1 test cannot
//! decide.

use crate::zero_one::{zero_one_k, ZeroOneSettings};

/// The label of a steady response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Regime {
    /// The section repeats after `k` forcing periods.
    Periodic(usize),
    /// Not periodic up to the largest period tried; largest exponent about zero, or
    /// the 0-1 test's K near 0.
    QuasiPeriodic,
    /// Largest exponent positive, or the 0-1 test's K near 1.
    Chaotic,
    /// No firm label: why.
    Unconverged(Unsettled),
}

/// Why a section got no firm label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Unsettled {
    /// Its differences `|x_{j+k} - x_j|` still change steadily: the transient has not
    /// settled (a longer one would); k is the period it is nearest to.
    Drifting(usize),
    /// The 0-1 test's K lies between the chaotic and regular limits.
    Inconclusive(f64),
    /// Not periodic, no exponent, and too few points (under 100) for the 0-1 test.
    TooFewPoints(usize),
    /// The largest exponent is clearly negative, so the attractor is a stable periodic
    /// orbit, but its section points scatter by more than the tolerance (integration
    /// error, as at a loose rtol or across many contact events); k is the period they
    /// come nearest to repeating with.
    Scattered(usize),
}

impl Regime {
    pub fn label(&self) -> String {
        match self {
            Regime::Periodic(k) => format!("period-{k}"),
            Regime::QuasiPeriodic => "quasi-periodic".into(),
            Regime::Chaotic => "chaotic".into(),
            Regime::Unconverged(_) => "unconverged".into(),
        }
    }
    /// Why the label is "unconverged" (`None` for a firm label).
    pub fn reason(&self) -> Option<String> {
        match self {
            Regime::Unconverged(Unsettled::Drifting(k)) => Some(format!(
                "the section is still drifting steadily (nearest a period-{k} orbit): the transient has not settled, as near a bifurcation; give a longer transient"
            )),
            Regime::Unconverged(Unsettled::Inconclusive(k)) => {
                Some(format!("the 0-1 test gives K = {k:.2}, between the regular (< {K_REGULAR}) and chaotic (> {K_CHAOTIC}) limits: sample more periods, or compute the Lyapunov exponents as well"))
            }
            Regime::Unconverged(Unsettled::Scattered(k)) => Some(format!(
                "the largest exponent is clearly negative (a stable periodic orbit, nearest period {k}) but the section points scatter by more than the tolerance: integration error; tighten the relative tolerance (rtol)"
            )),
            Regime::Unconverged(Unsettled::TooFewPoints(n)) => Some(format!(
                "not periodic, and {n} section points are too few for the 0-1 test (it needs 100): sample more periods, or compute the Lyapunov exponents as well"
            )),
            _ => None,
        }
    }
}

/// The 0-1 test's K above which a non-periodic section is chaotic.
pub const K_CHAOTIC: f64 = 0.8;
/// The 0-1 test's K below which a non-periodic section is quasi-periodic.
pub const K_REGULAR: f64 = 0.2;

/// The smallest `k <= max_period` with `|x_{j+k} - x_j| <= tol` (absolute, in the
/// coordinate's unit) for every sampled point.
pub fn period_of(points: &[f64], max_period: usize, tol: f64) -> Option<usize> {
    (1..=max_period.min(points.len().saturating_sub(1)))
        .find(|&k| (0..points.len() - k).all(|j| (points[j + k] - points[j]).abs() <= tol))
}

/// How many times the chaos threshold an exponent must lie below zero to be clearly
/// negative: a quasi-periodic response has a zero exponent, whose estimate over a
/// hundred periods scatters by far more than the threshold.
pub const STABLE_MARGIN: f64 = 50.0;

/// The smallest `k <= max_period` whose largest difference `|x_{j+k} - x_j|` is within
/// ten times the smallest over all k (the multiples of the true period scatter alike).
fn nearest_period(points: &[f64], max_period: usize) -> usize {
    let spread: Vec<(usize, f64)> = (1..=max_period.min(points.len().saturating_sub(1)))
        .map(|k| (k, (0..points.len() - k).map(|j| (points[j + k] - points[j]).abs()).fold(0.0, f64::max)))
        .collect();
    let least = spread.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
    spread.iter().find(|s| s.1 <= 10.0 * least).map_or(1, |s| s.0)
}

/// A `k <= max_period` whose differences `e_j = |x_{j+k} - x_j|`, taken every k
/// points and above `tol`, change steadily: they rise or fall at 90 % or more of the
/// steps. A settled response does not do that (a chaotic one never, a quasi-periodic
/// one only with a rotation slower than the window); a transient near a bifurcation
/// does, decaying or growing by a few percent over the sampled periods (geometrically
/// like `|lambda|^n` with a multiplier near the unit circle, or like `1 / sqrt(n)` at
/// the bifurcation). Returns the k whose last difference is smallest: the period the
/// section is nearest to.
fn drifting(points: &[f64], max_period: usize, tol: f64) -> Option<usize> {
    (1..=max_period)
        .filter_map(|k| {
            let e: Vec<f64> =
                (0..points.len().saturating_sub(k)).step_by(k).map(|j| (points[j + k] - points[j]).abs()).collect();
            if e.len() < 9 || e.iter().all(|v| *v <= tol) {
                return None;
            }
            let falling = e.windows(2).filter(|w| w[1] < w[0]).count() as f64;
            let rising = e.windows(2).filter(|w| w[1] > w[0]).count() as f64;
            let steps = (e.len() - 1) as f64;
            (falling >= 0.9 * steps || rising >= 0.9 * steps).then_some((k, e[e.len() - 1]))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|f| f.0)
}

/// Labels a response from its section points (one coordinate) and, if known, its
/// largest exponent (1/s): period k when the points repeat within `tol` (absolute; use
/// a small fraction of the response amplitude); "unconverged" when they are still
/// drifting steadily; else chaotic if the exponent exceeds
/// `chaos_threshold`, unconverged (scattered) if it is below `-STABLE_MARGIN` times it,
/// else quasi-periodic; without an exponent the 0-1 test decides
/// (K above [`K_CHAOTIC`] chaotic, below [`K_REGULAR`] quasi-periodic, unconverged
/// between).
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
    if let Some(k) = drifting(points, max_period, tol) {
        return Regime::Unconverged(Unsettled::Drifting(k));
    }
    match largest_exponent {
        Some(l) if l > chaos_threshold => Regime::Chaotic,
        Some(l) if l < -STABLE_MARGIN * chaos_threshold.abs() && chaos_threshold != 0.0 => {
            Regime::Unconverged(Unsettled::Scattered(nearest_period(points, max_period)))
        }
        Some(_) => Regime::QuasiPeriodic,
        None => match zero_one_k(points, &ZeroOneSettings::default()) {
            None => Regime::Unconverged(Unsettled::TooFewPoints(points.len())),
            Some(k) if k > K_CHAOTIC => Regime::Chaotic,
            Some(k) if k < K_REGULAR => Regime::QuasiPeriodic,
            Some(k) => Regime::Unconverged(Unsettled::Inconclusive(k)),
        },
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
