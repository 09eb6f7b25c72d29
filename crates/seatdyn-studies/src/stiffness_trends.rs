//! Study 2's trends: how the dynamic stiffness modulus changes from one vibration
//! magnitude to the next at each preload, and from one preload to the next at each
//! magnitude, at a few frequencies; what the source reports (its Figure 3: the
//! stiffness falls as the magnitude rises and rises with preload).

use std::fmt::Write;

/// Frequencies the trends are read at, Hz (the 4, 8 and 16 Hz).
pub const TREND_FREQUENCIES: [f64; 3] = [4.0, 8.0, 16.0];

/// Half-width of the band averaged around each trend frequency, Hz: five bins at the
/// study's 0.25 Hz resolution, so that one bin's random error does not decide a trend.
pub const TREND_HALF_WIDTH: f64 = 0.5;

/// One case's modulus curve: preload (N), magnitude (m/s² r.m.s.), frequencies (Hz)
/// and |K| (N/m).
pub struct Curve<'a> {
    pub preload: f64,
    pub magnitude: f64,
    pub f: &'a [f64],
    pub modulus: &'a [f64],
}

/// The mean of `modulus` over `centre ± half_width` Hz (NaN if no bin lies there).
pub fn band_modulus(f: &[f64], modulus: &[f64], centre: f64, half_width: f64) -> f64 {
    let (sum, n) = f
        .iter()
        .zip(modulus)
        .filter(|(&fi, _)| (fi - centre).abs() <= half_width + 1e-9)
        .fold((0.0, 0usize), |(s, n), (_, &k)| (s + k, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        sum / n as f64
    }
}

/// A step from one case to the next: what is held (a preload, N, or a magnitude,
/// m/s²), the two values of what changes, and the relative change of |K| at each
/// trend frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    pub held: f64,
    pub from: f64,
    pub to: f64,
    pub change: [f64; 3],
}

/// The magnitude steps at each preload and the preload steps at each magnitude.
#[derive(Debug, Clone, PartialEq)]
pub struct Trends {
    pub magnitude: Vec<Step>,
    pub preload: Vec<Step>,
}

fn sorted_unique(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The trends of `curves` (cases missing from the grid are skipped).
pub fn trends(curves: &[Curve]) -> Trends {
    let moduli = |p: f64, m: f64| {
        let c = curves.iter().find(|c| c.preload == p && c.magnitude == m)?;
        Some(TREND_FREQUENCIES.map(|fc| band_modulus(c.f, c.modulus, fc, TREND_HALF_WIDTH)))
    };
    let preloads = sorted_unique(curves.iter().map(|c| c.preload).collect());
    let magnitudes = sorted_unique(curves.iter().map(|c| c.magnitude).collect());
    Trends {
        magnitude: steps(&preloads, &magnitudes, moduli),
        preload: steps(&magnitudes, &preloads, |m, p| moduli(p, m)),
    }
}

/// For each held value, the steps between consecutive present values of what moves;
/// `moduli(held, moving)` gives |K| at the trend frequencies.
fn steps(held: &[f64], moving: &[f64], moduli: impl Fn(f64, f64) -> Option<[f64; 3]>) -> Vec<Step> {
    let mut out = vec![];
    for &h in held {
        let present: Vec<(f64, [f64; 3])> = moving.iter().filter_map(|&m| moduli(h, m).map(|k| (m, k))).collect();
        for w in present.windows(2) {
            let change = std::array::from_fn(|j| w[1].1[j] / w[0].1[j] - 1.0);
            out.push(Step { held: h, from: w[0].0, to: w[1].0, change });
        }
    }
    out
}

impl Trends {
    /// True if |K| falls at every trend frequency for every magnitude step at each of
    /// the `preloads` (that has at least one step).
    pub fn falls_with_magnitude_at(&self, preloads: &[f64]) -> bool {
        preloads.iter().all(|&p| {
            let steps: Vec<&Step> = self.magnitude.iter().filter(|s| s.held == p).collect();
            !steps.is_empty() && steps.iter().all(|s| s.change.iter().all(|&c| c < 0.0))
        })
    }

    /// True if |K| rises at every trend frequency for every preload step.
    pub fn rises_with_preload(&self) -> bool {
        !self.preload.is_empty() && self.preload.iter().all(|s| s.change.iter().all(|&c| c > 0.0))
    }

    /// The two tables as text.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let head = TREND_FREQUENCIES.map(|f| format!("{f:>6} Hz")).join(" ");
        writeln!(
            s,
            "Relative change of |K| (mean over ±{TREND_HALF_WIDTH} Hz), magnitude steps at each preload:\npreload N   magnitude m/s²  {head}"
        )
        .unwrap();
        for st in &self.magnitude {
            let c = st.change.map(|c| format!("{:>+8.1}%", 100.0 * c)).join(" ");
            writeln!(s, "{:>9}   {:>5} → {:<5}    {c}", st.held, st.from, st.to).unwrap();
        }
        writeln!(s, "\npreload steps at each magnitude:\nmagnitude m/s²  preload N     {head}").unwrap();
        for st in &self.preload {
            let c = st.change.map(|c| format!("{:>+8.1}%", 100.0 * c)).join(" ");
            writeln!(s, "{:>14}  {:>4} → {:<4}    {c}", st.held, st.from, st.to).unwrap();
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trends_of_a_known_grid() {
        // Reference: hand-made curves, |K| = k0 (1 + f / 100) with k0 chosen per case, so
        // each step's relative change is the ratio of the k0 at every frequency.
        let f: Vec<f64> = (0..80).map(|i| 0.5 + 0.25 * i as f64).collect();
        let curve = |k0: f64| f.iter().map(|&fi| k0 * (1.0 + fi / 100.0)).collect::<Vec<_>>();
        let grid =
            [(400.0, 0.25, 50.0), (400.0, 0.5, 45.0), (600.0, 0.25, 60.0), (600.0, 0.5, 54.0), (600.0, 1.0, 50.0)];
        let moduli: Vec<Vec<f64>> = grid.iter().map(|g| curve(g.2)).collect();
        let curves: Vec<Curve> =
            grid.iter().zip(&moduli).map(|(g, m)| Curve { preload: g.0, magnitude: g.1, f: &f, modulus: m }).collect();
        let t = trends(&curves);
        assert_eq!(t.magnitude.len(), 3);
        assert_eq!(t.preload.len(), 2);
        let step = &t.magnitude[1];
        assert_eq!((step.held, step.from, step.to), (600.0, 0.25, 0.5));
        assert!(step.change.iter().all(|&c| (c - (54.0 / 60.0 - 1.0)).abs() < 1e-12));
        assert!(t.falls_with_magnitude_at(&[400.0, 600.0]));
        assert!(!t.falls_with_magnitude_at(&[800.0]), "no steps at 800 N");
        assert!(t.rises_with_preload());
        let table = t.table();
        assert!(
            table
                .lines()
                .any(|l| l.trim_start().starts_with("600") && l.contains("0.25 → 0.5") && l.contains("-10.0%")),
            "{table}"
        );
    }

    #[test]
    fn band_modulus_averages_the_bins_in_the_band() {
        let f = [3.25, 3.5, 3.75, 4.0, 4.25, 4.5, 4.75];
        let k = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 9.0];
        assert_eq!(band_modulus(&f, &k, 4.0, 0.5), 3.0);
        assert!(band_modulus(&f, &k, 40.0, 0.5).is_nan());
    }
}
