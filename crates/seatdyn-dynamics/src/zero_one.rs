//! The 0-1 test for chaos (Gottwald and Melbourne, 2004; the correlation method of
//! their 2009 paper): from a scalar series φ(j), sampled once per forcing period, the
//! translation variables `p_c(n) = Σ_{j<n} φ(j) cos(j c)`, `q_c(n) = Σ φ(j) sin(j c)`
//! grow diffusively (like sqrt n) for chaotic dynamics and stay bounded for regular
//! ones. K_c is the correlation of the modified mean-square displacement
//! `D_c(n) = M_c(n) − (E φ)² (1 − cos n c) / (1 − cos c)` with n, for n up to N/10;
//! K is the median of K_c over frequencies c drawn in (π/5, 4π/5). K near 1: chaos;
//! near 0: periodic or quasi-periodic. No Lyapunov run is needed.

/// Settings of the test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZeroOneSettings {
    /// Number of frequencies c (each gives one K_c).
    pub frequencies: usize,
    /// Seed of the frequencies' draw (the same seed, the same K).
    pub seed: u64,
}

impl Default for ZeroOneSettings {
    fn default() -> Self {
        ZeroOneSettings { frequencies: 100, seed: 1 }
    }
}

/// The median K over the drawn frequencies; `None` for fewer than 100 samples or a
/// series that is not finite.
pub fn zero_one_k(phi: &[f64], s: &ZeroOneSettings) -> Option<f64> {
    let n = phi.len();
    if n < 100 || s.frequencies == 0 || phi.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mean = phi.iter().sum::<f64>() / n as f64;
    let n_cut = n / 10;
    // A small deterministic generator (splitmix64) for the frequencies.
    let mut state = s.seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut uniform = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64
    };
    let xi: Vec<f64> = (1..=n_cut).map(|k| k as f64).collect();
    let mut ks = Vec::with_capacity(s.frequencies);
    for _ in 0..s.frequencies {
        let c = std::f64::consts::PI * (0.2 + 0.6 * uniform());
        let (mut p, mut q) = (vec![0.0; n + 1], vec![0.0; n + 1]);
        for j in 0..n {
            let (sn, cs) = (j as f64 * c).sin_cos();
            p[j + 1] = p[j] + phi[j] * cs;
            q[j + 1] = q[j] + phi[j] * sn;
        }
        // M_c(k) over the first N - n_cut points, so every k averages as many terms.
        let m = n - n_cut;
        let d: Vec<f64> = (1..=n_cut)
            .map(|k| {
                let msd = (0..m)
                    .map(|j| {
                        let (dp, dq) = (p[j + k] - p[j], q[j + k] - q[j]);
                        dp * dp + dq * dq
                    })
                    .sum::<f64>()
                    / m as f64;
                let kf = k as f64;
                msd - mean * mean * (1.0 - (kf * c).cos()) / (1.0 - c.cos())
            })
            .collect();
        ks.push(correlation(&xi, &d));
    }
    ks.sort_by(f64::total_cmp);
    Some(ks[ks.len() / 2])
}

/// Pearson correlation of two equally long series (0 when either is constant).
fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (da, db) = (a - mx, b - my);
        sxy += da * db;
        sxx += da * da;
        syy += db * db;
    }
    if sxx <= 0.0 || syy <= 0.0 {
        0.0
    } else {
        sxy / (sxx * syy).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn logistic(r: f64, n: usize) -> Vec<f64> {
        let mut x = 0.3;
        for _ in 0..1000 {
            x = r * x * (1.0 - x);
        }
        (0..n)
            .map(|_| {
                x = r * x * (1.0 - x);
                x
            })
            .collect()
    }

    /// Gottwald and Melbourne's own examples: the logistic map is chaotic at r = 3.97
    /// (K near 1) and period-4 at r = 3.5 (K near 0); a quasi-periodic series of two
    /// incommensurate frequencies gives K near 0.
    #[test]
    fn chaos_gives_one_and_regular_motion_zero() {
        let s = ZeroOneSettings::default();
        let chaotic = zero_one_k(&logistic(3.97, 2000), &s).unwrap();
        assert!(chaotic > 0.9, "logistic r = 3.97: K = {chaotic}");
        let period4 = zero_one_k(&logistic(3.5, 2000), &s).unwrap();
        assert!(period4.abs() < 0.1, "logistic r = 3.5: K = {period4}");
        let golden = (5f64.sqrt() - 1.0) / 2.0;
        let quasi: Vec<f64> = (0..2000).map(|j| (j as f64 * 0.7).sin() + (j as f64 * 0.7 * golden).cos()).collect();
        let k = zero_one_k(&quasi, &s).unwrap();
        assert!(k.abs() < 0.15, "quasi-periodic: K = {k}");
        let constant = vec![0.5; 500];
        assert!(zero_one_k(&constant, &s).unwrap().abs() < 0.1);
        assert_eq!(zero_one_k(&logistic(3.97, 50), &s), None);
        assert_eq!(zero_one_k(&[f64::NAN; 200], &s), None);
        // The same seed, the same K.
        assert_eq!(zero_one_k(&logistic(3.97, 2000), &s), Some(chaotic));
    }
}
