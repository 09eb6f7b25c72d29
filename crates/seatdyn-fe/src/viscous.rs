//! Prony-series viscoelasticity applied to the whole hyperfoam stress (study 2):
//! the relaxation function is `g(t) = G(t)/G0 = 1 − Σ_n g_n (1 − exp(−t/τ_n))`, and
//!
//! `S(t) = g∞ S0(t) + Σ_n H_n(t)`,  `H_n(t) = ∫ g_n exp(−(t−s)/τ_n) dS0/ds ds`,
//!
//! with `g∞ = 1 − Σ g_n` and `S0` the elastic (instantaneous-modulus) stress. Over a
//! step of length Δt the update
//!
//! `H_n ← exp(−Δt/τ_n) H_n + g_n (1 − exp(−Δt/τ_n))/(Δt/τ_n) (S0_new − S0_old)`
//!
//! is exact when `S0` varies linearly over the step and unconditionally stable (every
//! factor lies in [0, 1]); its tangent scales the elastic one by
//! `g∞ + Σ g_n (1 − exp(−Δt/τ_n))/(Δt/τ_n)`.

/// One Prony term: relative modulus `g` (the source's `G_n / G0`) and relaxation time τ, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PronyTerm {
    pub g: f64,
    pub tau: f64,
}

/// Why a Prony series was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PronyError {
    #[error("Prony term {}: g = {value}; expected 0 < g < 1", index + 1)]
    Modulus { index: usize, value: f64 },
    #[error("Prony term {}: tau = {value} s; expected a positive finite time", index + 1)]
    Time { index: usize, value: f64 },
    #[error("the Prony moduli sum to {sum}; expected less than 1 (a positive long-term modulus)")]
    Sum { sum: f64 },
}

/// A Prony series (possibly empty: purely elastic).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Prony {
    terms: Vec<PronyTerm>,
}

impl Prony {
    pub fn new(terms: Vec<PronyTerm>) -> Result<Prony, PronyError> {
        for (index, t) in terms.iter().enumerate() {
            if !(t.g.is_finite() && t.g > 0.0 && t.g < 1.0) {
                return Err(PronyError::Modulus { index, value: t.g });
            }
            if !(t.tau.is_finite() && t.tau > 0.0) {
                return Err(PronyError::Time { index, value: t.tau });
            }
        }
        let sum: f64 = terms.iter().map(|t| t.g).sum();
        if sum >= 1.0 {
            return Err(PronyError::Sum { sum });
        }
        Ok(Prony { terms })
    }

    pub fn terms(&self) -> &[PronyTerm] {
        &self.terms
    }

    pub fn len(&self) -> usize {
        self.terms.len()
    }

    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The long-term fraction `g∞ = 1 − Σ g_n`.
    pub fn long_term(&self) -> f64 {
        1.0 - self.terms.iter().map(|t| t.g).sum::<f64>()
    }

    /// The relaxation function `g(t)` for `t ≥ 0`.
    pub fn relaxation(&self, t: f64) -> f64 {
        self.long_term() + self.terms.iter().map(|p| p.g * (-t / p.tau).exp()).sum::<f64>()
    }

    /// Per term over a step Δt: the decay `exp(−Δt/τ)` and the gain
    /// `g (1 − exp(−Δt/τ))/(Δt/τ)` (→ `g` as Δt → 0).
    pub fn step_factors(&self, dt: f64) -> Vec<(f64, f64)> {
        self.terms
            .iter()
            .map(|p| {
                let x = dt / p.tau;
                let gain = if x == 0.0 { p.g } else { p.g * (-(-x).exp_m1()) / x };
                ((-x).exp(), gain)
            })
            .collect()
    }

    /// The factor on the elastic tangent for a step Δt.
    pub fn tangent_factor(&self, dt: f64) -> f64 {
        self.long_term() + self.step_factors(dt).iter().map(|&(_, gain)| gain).sum::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recursion_is_exact_for_a_linear_ramp() {
        // Reference: the convolution integral in closed form for S0(t) = t on [0, T],
        // H(T) = g tau (1 - exp(-T/tau)), then held: H(t) = H(T) exp(-(t-T)/tau).
        let p = Prony::new(vec![PronyTerm { g: 0.3, tau: 0.2 }, PronyTerm { g: 0.2, tau: 3.0 }]).unwrap();
        let (ramp, n) = (0.5, 37);
        let dt = ramp / n as f64;
        let mut h = vec![0.0; p.len()];
        let mut s0_old = 0.0;
        for k in 1..=n {
            let s0 = k as f64 * dt;
            for (hn, (decay, gain)) in h.iter_mut().zip(p.step_factors(dt)) {
                *hn = decay * *hn + gain * (s0 - s0_old);
            }
            s0_old = s0;
        }
        for (hn, t) in h.iter().zip(p.terms()) {
            let exact = t.g * t.tau * (1.0 - (-ramp / t.tau).exp());
            assert!((hn - exact).abs() < 1e-14, "{hn} vs {exact}");
        }
    }

    #[test]
    fn bad_series_are_refused() {
        assert!(matches!(Prony::new(vec![PronyTerm { g: 0.0, tau: 1.0 }]), Err(PronyError::Modulus { .. })));
        assert!(matches!(Prony::new(vec![PronyTerm { g: 0.5, tau: -1.0 }]), Err(PronyError::Time { .. })));
        let half = PronyTerm { g: 0.5, tau: 1.0 };
        assert!(matches!(Prony::new(vec![half, half]), Err(PronyError::Sum { .. })));
        assert_eq!(Prony::new(vec![]).unwrap().relaxation(3.0), 1.0);
    }
}
