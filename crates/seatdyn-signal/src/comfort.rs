//! Ride-comfort and health figures of ISO 2631-1 from a frequency-weighted acceleration
//! (m/s^2): r.m.s. `a_w`, running r.m.s. (linear and exponential, tau = 1 s) and its
//! maximum MTVV, vibration dose value VDV (m/s^1.75), motion sickness dose value MSDV
//! (m/s^1.5), crest factor, the axis sum `a_v = sqrt(sum k^2 a_w^2)`, the comfort
//! reactions of Annex C, and SEAT (ISO 10326-1).

/// The figures of one weighted channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Figures {
    /// Overall weighted r.m.s., m/s^2.
    pub aw: f64,
    /// Peak of |a_w|, m/s^2.
    pub peak: f64,
    /// peak / a_w.
    pub crest_factor: f64,
    /// Vibration dose value, m/s^1.75.
    pub vdv: f64,
    /// Motion sickness dose value (integral of a_w^2)^(1/2), m/s^1.5.
    pub msdv: f64,
    /// Maximum transient vibration value from the linear running r.m.s., m/s^2.
    pub mtvv_linear: f64,
    /// Maximum transient vibration value from the exponential running r.m.s., m/s^2.
    pub mtvv_exponential: f64,
    /// MTVV (linear) / a_w, compared with 1.5 by ISO 2631-1 6.3.3.
    pub mtvv_ratio: f64,
    /// VDV / (a_w T^(1/4)), compared with 1.75 by ISO 2631-1 6.3.3.
    pub vdv_ratio: f64,
    /// Duration, s.
    pub duration: f64,
}

/// Linear running r.m.s.: `sqrt(1/tau * integral of a^2 over the last tau s)` at every
/// sample (over the samples available while `t < tau`, still divided by tau).
pub fn running_rms_linear(a: &[f64], fs: f64, tau: f64) -> Vec<f64> {
    let w = ((tau * fs).round() as usize).max(1);
    let dt = 1.0 / fs;
    let mut out = Vec::with_capacity(a.len());
    let mut sum = 0.0;
    for k in 0..a.len() {
        sum += a[k] * a[k];
        if k >= w {
            sum -= a[k - w] * a[k - w];
        }
        out.push((sum.max(0.0) * dt / tau).sqrt());
    }
    out
}

/// Exponential running r.m.s. (ISO 2631-1 eq. 2): the mean square with memory
/// `exp(-(t0 - t) / tau)`, updated exactly for samples held over each interval.
pub fn running_rms_exponential(a: &[f64], fs: f64, tau: f64) -> Vec<f64> {
    let decay = (-1.0 / (fs * tau)).exp();
    let mut ms = 0.0;
    a.iter()
        .map(|v| {
            ms = ms * decay + v * v * (1.0 - decay);
            ms.sqrt()
        })
        .collect()
}

/// All figures of a weighted acceleration sampled at `fs`, with running r.m.s.
/// integration time `tau` (ISO 2631-1: 1 s).
pub fn figures(aw: &[f64], fs: f64, tau: f64) -> Figures {
    let n = aw.len().max(1) as f64;
    let dt = 1.0 / fs;
    let duration = aw.len() as f64 * dt;
    let ms = aw.iter().map(|v| v * v).sum::<f64>() / n;
    let rms = ms.sqrt();
    let peak = aw.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let vdv = (aw.iter().map(|v| v.powi(4)).sum::<f64>() * dt).powf(0.25);
    let msdv = (aw.iter().map(|v| v * v).sum::<f64>() * dt).sqrt();
    let mtvv_linear = running_rms_linear(aw, fs, tau).into_iter().fold(0.0, f64::max);
    let mtvv_exponential = running_rms_exponential(aw, fs, tau).into_iter().fold(0.0, f64::max);
    let safe = |num: f64, den: f64| if den > 0.0 { num / den } else { 0.0 };
    Figures {
        aw: rms,
        peak,
        crest_factor: safe(peak, rms),
        vdv,
        msdv,
        mtvv_linear,
        mtvv_exponential,
        mtvv_ratio: safe(mtvv_linear, rms),
        vdv_ratio: safe(vdv, rms * duration.powf(0.25)),
        duration,
    }
}

/// Axis sum `a_v = sqrt(sum k_j^2 a_wj^2)` (health, seated: k = 1.4, 1.4, 1.0).
pub fn axis_sum(parts: &[(f64, f64)]) -> f64 {
    parts.iter().map(|(k, a)| (k * a).powi(2)).sum::<f64>().sqrt()
}

/// SEAT (ISO 10326-1): seat over floor weighted r.m.s., per cent.
pub fn seat_percent(aw_seat: f64, aw_floor: f64) -> f64 {
    100.0 * aw_seat / aw_floor
}

/// The likely reactions of ISO 2631-1 Annex C for a total value `a_v` (m/s^2); the
/// bands overlap, so a value may fall in two.
pub fn comfort_reaction(av: f64) -> String {
    let bands: [(f64, f64, &str); 6] = [
        (0.0, 0.315, "not uncomfortable"),
        (0.315, 0.63, "a little uncomfortable"),
        (0.5, 1.0, "fairly uncomfortable"),
        (0.8, 1.6, "uncomfortable"),
        (1.25, 2.5, "very uncomfortable"),
        (2.0, f64::INFINITY, "extremely uncomfortable"),
    ];
    let hits: Vec<&str> = bands.iter().filter(|(lo, hi, _)| av >= *lo && av < *hi).map(|b| b.2).collect();
    hits.join(" / ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Closed forms for a sinusoid of amplitude A over T (whole cycles): a_w = A/sqrt 2,
    /// crest sqrt 2, VDV = A (3T/8)^(1/4), MSDV = A sqrt(T/2); MTVV of the linear running
    /// r.m.s. over whole cycles (tau = 1 s = 5 cycles) equals a_w.
    #[test]
    fn sinusoid_closed_forms() {
        let (fs, f, a, t) = (1000.0, 5.0, 1.3, 20.0);
        let x: Vec<f64> = (0..(fs * t) as usize).map(|k| a * (2.0 * PI * f * k as f64 / fs).sin()).collect();
        let g = figures(&x, fs, 1.0);
        assert!((g.aw - a / 2f64.sqrt()).abs() < 1e-12);
        assert!((g.crest_factor - 2f64.sqrt()).abs() < 1e-6);
        assert!((g.vdv - a * (3.0 * t / 8.0).powf(0.25)).abs() < 1e-9);
        assert!((g.msdv - a * (t / 2.0).sqrt()).abs() < 1e-9);
        assert!((g.mtvv_linear - g.aw).abs() < 1e-9);
        // VDV / (a_w T^(1/4)) = sqrt 2 (3/8)^(1/4) for a sinusoid.
        assert!((g.vdv_ratio - 2f64.sqrt() * 0.375f64.powf(0.25)).abs() < 1e-9);
    }

    /// Reference: the exponential running mean square of a unit step is 1 - exp(-t/tau).
    #[test]
    fn exponential_running_rms_of_a_step() {
        let fs = 100.0;
        let r = running_rms_exponential(&vec![1.0; 500], fs, 1.0);
        for (k, v) in r.iter().enumerate() {
            let t = (k + 1) as f64 / fs;
            assert!((v * v - (1.0 - (-t).exp())).abs() < 1e-12);
        }
    }

    #[test]
    fn axis_sum_seat_and_bands() {
        assert!((axis_sum(&[(1.4, 0.3), (1.4, 0.4), (1.0, 1.0)]) - (0.1764f64 + 0.3136 + 1.0).sqrt()).abs() < 1e-12);
        assert_eq!(seat_percent(0.8, 1.0), 80.0);
        assert_eq!(comfort_reaction(0.2), "not uncomfortable");
        assert_eq!(comfort_reaction(0.55), "a little uncomfortable / fairly uncomfortable");
        assert_eq!(comfort_reaction(3.0), "extremely uncomfortable");
    }
}
