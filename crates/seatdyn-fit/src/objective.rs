//! Identification objectives: how far a simulated output is from a measured one, in
//! the time domain and in the power spectral density (study 3 fits both together).

use seatdyn_signal::spectral::{frequency_response, welch, WelchConfig};

/// Time-domain misfit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Metric {
    /// Mean absolute error (study 1's eq. 11), in the channel's unit.
    Mae,
    /// Root mean square error, in the channel's unit.
    Rms,
    /// RMS error over the RMS of the measured signal (dimensionless).
    Nrms,
    /// Force-deflection loop misfit: the RMS force difference at the same deflection
    /// samples (the loops traced by the same input) over the measured force range
    /// (peak to peak), dimensionless: 0.01 is a loop that strays 1 % of its height.
    Loop,
}

impl Metric {
    pub fn from_name(s: &str) -> Option<Metric> {
        match s {
            "mae" => Some(Metric::Mae),
            "rms" => Some(Metric::Rms),
            "nrms" => Some(Metric::Nrms),
            "loop" => Some(Metric::Loop),
            _ => None,
        }
    }

    /// The residual vector whose sum of squares is the square of this misfit (the
    /// least-squares form), or `None` for MAE (not a sum of squares).
    pub fn residuals(self, sim: &[f64], meas: &[f64]) -> Option<Vec<f64>> {
        let n = sim.len().min(meas.len()).max(1) as f64;
        let scale = match self {
            Metric::Mae => return None,
            Metric::Rms => n.sqrt(),
            Metric::Nrms => (meas.iter().map(|v| v * v).sum::<f64>()).sqrt().max(1e-300),
            Metric::Loop => n.sqrt() * range(meas),
        };
        Some(sim.iter().zip(meas).map(|(a, b)| (a - b) / scale).collect())
    }

    /// The misfit of `sim` against `meas` (sample by sample).
    pub fn misfit(self, sim: &[f64], meas: &[f64]) -> f64 {
        let n = sim.len().min(meas.len()).max(1) as f64;
        let mean_sq = |v: &mut dyn Iterator<Item = f64>| v.sum::<f64>() / n;
        match self {
            Metric::Mae => mean_sq(&mut sim.iter().zip(meas).map(|(a, b)| (a - b).abs())),
            Metric::Rms => mean_sq(&mut sim.iter().zip(meas).map(|(a, b)| (a - b).powi(2))).sqrt(),
            Metric::Nrms => {
                let r = mean_sq(&mut sim.iter().zip(meas).map(|(a, b)| (a - b).powi(2))).sqrt();
                r / mean_sq(&mut meas.iter().map(|v| v * v)).sqrt().max(1e-300)
            }
            Metric::Loop => mean_sq(&mut sim.iter().zip(meas).map(|(a, b)| (a - b).powi(2))).sqrt() / range(meas),
        }
    }
}

/// Peak-to-peak range of `x` (at least the smallest positive number).
fn range(x: &[f64]) -> f64 {
    let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    (hi - lo).max(1e-300)
}

/// PSD misfit over a band: Welch estimates (Hann, given segment length and overlap) of
/// the simulated and measured outputs compared bin by bin.
#[derive(Debug, Clone)]
pub struct PsdMisfit {
    pub config: WelchConfig,
    /// Band compared, Hz (inclusive).
    pub band: (f64, f64),
    /// `true`: RMS of log10(P_sim / P_meas) over the bins (decades); `false`: RMS of
    /// the difference over the RMS of the measured PSD (dimensionless).
    pub log: bool,
}

impl PsdMisfit {
    /// The PSD of `x` over the band (for the measured output: once per record).
    pub fn reference(&self, x: &[f64]) -> Result<Vec<f64>, String> {
        let s = welch(x, &self.config).map_err(|e| e.to_string())?;
        let v: Vec<f64> =
            s.f.iter().zip(&s.p).filter(|(f, _)| **f >= self.band.0 && **f <= self.band.1).map(|(_, p)| *p).collect();
        if v.is_empty() {
            return Err(format!("no PSD bin in the band {}-{} Hz", self.band.0, self.band.1));
        }
        Ok(v)
    }

    /// The residual vector (one per bin) whose sum of squares is the square of
    /// [`PsdMisfit::misfit`]; `None` if the PSD cannot be formed.
    pub fn residuals(&self, sim: &[f64], reference: &[f64]) -> Option<Vec<f64>> {
        let p = self.reference(sim).ok()?;
        let n = (p.len() as f64).sqrt();
        let tiny = 1e-300;
        if self.log {
            Some(p.iter().zip(reference).map(|(a, b)| (a.max(tiny) / b.max(tiny)).log10() / n).collect())
        } else {
            let r = (reference.iter().map(|b| b * b).sum::<f64>()).sqrt().max(tiny);
            Some(p.iter().zip(reference).map(|(a, b)| (a - b) / r).collect())
        }
    }

    /// The misfit of `sim` against the measured band PSD `reference`.
    pub fn misfit(&self, sim: &[f64], reference: &[f64]) -> f64 {
        let Ok(p) = self.reference(sim) else { return f64::INFINITY };
        let n = p.len() as f64;
        if self.log {
            let tiny = 1e-300;
            (p.iter().zip(reference).map(|(a, b)| (a.max(tiny) / b.max(tiny)).log10().powi(2)).sum::<f64>() / n).sqrt()
        } else {
            let d = p.iter().zip(reference).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n;
            let r = reference.iter().map(|b| b * b).sum::<f64>() / n;
            (d / r.max(1e-300)).sqrt()
        }
    }
}

/// `log10(t / reference) / sqrt(bins)` bin by bin.
fn log_residuals(t: &[f64], reference: &[f64]) -> Vec<f64> {
    let n = (t.len() as f64).sqrt();
    let tiny = 1e-300;
    t.iter().zip(reference).map(|(a, b)| (a.max(tiny) / b.max(tiny)).log10() / n).collect()
}

/// Transmissibility-modulus misfit over a band: the H1 estimate `|P_xy / P_xx|` of the
/// record's input `x` to the simulated output against the same estimate for the
/// measured output (H1: noise on the output averages out), compared bin by bin as the
/// RMS of `log10(|T_sim| / |T_meas|)` (decades). Study 1 fits its linear model to
/// transmissibilities this way.
#[derive(Debug, Clone)]
pub struct TransmissibilityMisfit {
    pub config: WelchConfig,
    /// Band compared, Hz (inclusive).
    pub band: (f64, f64),
}

impl TransmissibilityMisfit {
    /// `|T|` of input `x` to output `y` over the band.
    pub fn modulus(&self, x: &[f64], y: &[f64]) -> Result<Vec<f64>, String> {
        let fr = frequency_response(x, y, &self.config).map_err(|e| e.to_string())?;
        let h = fr.h1();
        let v: Vec<f64> =
            fr.f.iter()
                .zip(&h)
                .filter(|(f, _)| **f >= self.band.0 && **f <= self.band.1)
                .map(|(_, h)| h.norm())
                .collect();
        if v.is_empty() {
            return Err(format!("no transmissibility bin in the band {}-{} Hz", self.band.0, self.band.1));
        }
        Ok(v)
    }

    /// One residual per bin, `log10(|T_sim| / |T_meas|) / sqrt(bins)`; `None` if the
    /// estimate cannot be formed.
    pub fn residuals(&self, x: &[f64], sim: &[f64], reference: &[f64]) -> Option<Vec<f64>> {
        Some(log_residuals(&self.modulus(x, sim).ok()?, reference))
    }

    /// The RMS log misfit (decades) of the band moduli `t` against `reference`, the
    /// form [`TransmissibilityMisfit::misfit`] takes once both estimates are made.
    pub fn of_moduli(t: &[f64], reference: &[f64]) -> f64 {
        log_residuals(t, reference).iter().map(|v| v * v).sum::<f64>().sqrt()
    }

    /// The RMS log misfit (decades).
    pub fn misfit(&self, x: &[f64], sim: &[f64], reference: &[f64]) -> f64 {
        self.residuals(x, sim, reference).map_or(f64::INFINITY, |r| r.iter().map(|v| v * v).sum::<f64>().sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(n: usize) -> Vec<f64> {
        // A deterministic broadband sequence (linear congruential).
        let mut s = 12345u64;
        (0..n)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    /// Reference: scaling a signal by `a` scales its PSD by `a^2` in every bin, so the
    /// log misfit is exactly |log10(a^2)| and the linear one |a^2 - 1|.
    #[test]
    fn psd_misfit_of_a_scaled_signal() {
        let x = noise(4096);
        let m = PsdMisfit {
            config: WelchConfig { nperseg: Some(512), ..WelchConfig::new(100.0) },
            band: (1.0, 30.0),
            log: true,
        };
        let r = m.reference(&x).unwrap();
        assert!(m.misfit(&x, &r).abs() < 1e-14);
        let y: Vec<f64> = x.iter().map(|v| 2.0 * v).collect();
        assert!((m.misfit(&y, &r) - 4f64.log10()).abs() < 1e-12);
        let lin = PsdMisfit { log: false, ..m.clone() };
        assert!((lin.misfit(&y, &r) - 3.0).abs() < 1e-12);
    }

    /// Reference: the definitions; the residual forms' sums of squares equal the
    /// squared misfits.
    #[test]
    fn residual_forms_square_to_the_misfits() {
        let x = noise(4096);
        let y: Vec<f64> = x.iter().enumerate().map(|(k, v)| 1.3 * v + 0.01 * (k as f64 * 0.1).sin()).collect();
        for m in [Metric::Rms, Metric::Nrms, Metric::Loop] {
            let ss: f64 = m.residuals(&y, &x).unwrap().iter().map(|r| r * r).sum();
            assert!((ss.sqrt() / m.misfit(&y, &x) - 1.0).abs() < 1e-12, "{m:?}");
        }
        assert!(Metric::Mae.residuals(&y, &x).is_none());
        for log in [true, false] {
            let p = PsdMisfit {
                config: WelchConfig { nperseg: Some(512), ..WelchConfig::new(100.0) },
                band: (1.0, 30.0),
                log,
            };
            let r = p.reference(&x).unwrap();
            let ss: f64 = p.residuals(&y, &r).unwrap().iter().map(|v| v * v).sum();
            assert!((ss.sqrt() / p.misfit(&y, &r) - 1.0).abs() < 1e-12, "log {log}");
        }
    }

    /// Reference: the definition of H1. An output that is the input scaled by 2 has
    /// |T| = 2 in every bin, so against the input itself (|T| = 1) the misfit is exactly
    /// log10(2); an output delayed by whole samples keeps |T| (only the phase turns).
    #[test]
    fn transmissibility_misfit_of_scaled_and_delayed_outputs() {
        let x = noise(8192);
        let m = TransmissibilityMisfit {
            config: WelchConfig { nperseg: Some(512), ..WelchConfig::new(100.0) },
            band: (1.0, 30.0),
        };
        let reference = m.modulus(&x, &x).unwrap();
        assert!(reference.iter().all(|t| (t - 1.0).abs() < 1e-12));
        let y: Vec<f64> = x.iter().map(|v| 2.0 * v).collect();
        assert!((m.misfit(&x, &y, &reference) - 2f64.log10()).abs() < 1e-12);
        let ss: f64 = m.residuals(&x, &y, &reference).unwrap().iter().map(|r| r * r).sum();
        assert!((ss.sqrt() - 2f64.log10()).abs() < 1e-12);
        // A 2-sample delay: |T| stays 1 up to the segment-edge leakage (a few 1e-3).
        let d: Vec<f64> = (0..x.len()).map(|k| if k >= 2 { x[k - 2] } else { 0.0 }).collect();
        assert!(m.misfit(&x, &d, &reference) < 0.01);
    }

    /// Closed forms: a constant offset of 0.5 gives MAE and RMS 0.5; NRMS divides by
    /// the measured RMS.
    #[test]
    fn time_metrics() {
        let meas = [1.0, -1.0, 1.0, -1.0];
        let sim: Vec<f64> = meas.iter().map(|v| v + 0.5).collect();
        assert_eq!(Metric::Mae.misfit(&sim, &meas), 0.5);
        assert_eq!(Metric::Rms.misfit(&sim, &meas), 0.5);
        assert_eq!(Metric::Nrms.misfit(&sim, &meas), 0.5);
        // Loop: RMS 0.5 over the range 2.
        assert_eq!(Metric::Loop.misfit(&sim, &meas), 0.25);
        assert_eq!(Metric::from_name("l2"), None);
    }
}
