//! Fitting the foam to a dynamic stiffness (study 2's calibration step). The reduced
//! model is the glued block at small amplitude about its relaxed preload: with β = 0
//! (or uniaxial strain) the block deforms homogeneously, so
//!
//! `K(ω) = (A/h) [g∞ S0(λ0) + λ0 S0'(λ0) G*(ω)]`,  `G*(ω) = g∞ + Σ g_n iωτ_n/(1 + iωτ_n)`,
//!
//! with `S0(λ) = Σ (2μ/α)(λ^(α−2) − λ^(−αβ−2))` the elastic second Piola–Kirchhoff
//! stress of uniaxial strain (the `hyperfoam` column element's) and λ0 the stretch that carries the preload once the foam
//! has relaxed, `P = −A λ0 g∞ S0(λ0)`. The FE co-simulation reproduces it within its
//! random-estimation error at small magnitudes (tests/cushion_stiffness.rs), and it
//! costs microseconds, so the optimizers of seatdyn-identify can search the foam
//! parameters over several preloads at once; the FE run then validates the result.

use nalgebra::Complex;
use seatdyn_fe::{Hyperfoam, OgdenTerm, Prony, PronyTerm};
use seatdyn_model::elements::FoamColumn;

/// A glued block: loaded area, m², and free thickness, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Block {
    pub area: f64,
    pub thickness: f64,
}

/// The column element with the same foam (its `S0` is the uniaxial-strain stress): the
/// reduced model, built once per parameter set.
pub fn column(foam: &Hyperfoam, prony: &Prony, block: Block) -> FoamColumn {
    FoamColumn {
        area: block.area,
        thickness: block.thickness,
        mu: foam.terms().iter().map(|t| t.mu).collect(),
        alpha: foam.terms().iter().map(|t| t.alpha).collect(),
        beta: foam.terms().iter().map(|t| t.beta).collect(),
        g: prony.terms().iter().map(|p| p.g).collect(),
        tau: prony.terms().iter().map(|p| p.tau).collect(),
    }
}

/// The relaxed stretch that carries `preload` (N), by bisection on (0, 1]; `None` if
/// the foam cannot carry it before crushing to 1 % of its thickness.
pub fn relaxed_stretch(col: &FoamColumn, preload: f64) -> Option<f64> {
    let force = |lam: f64| -col.area * lam * col.long_term() * col.elastic(lam).0;
    let (mut lo, mut hi) = (0.01, 1.0);
    if force(lo) < preload {
        return None;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if force(mid) > preload {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// Small-amplitude dynamic stiffness at `f` (Hz) about the relaxed preload, N/m
/// (force on the indenter over platform displacement, both positive in compression).
pub fn dynamic_stiffness(col: &FoamColumn, lam0: f64, f: f64) -> Complex<f64> {
    let w = 2.0 * std::f64::consts::PI * f;
    let g_inf = col.long_term();
    let g_star = col.g.iter().zip(&col.tau).fold(Complex::new(g_inf, 0.0), |acc, (&g, &tau)| {
        let iwt = Complex::new(0.0, w * tau);
        acc + g * iwt / (1.0 + iwt)
    });
    let (s0, ds0, _) = col.elastic(lam0);
    (col.area / col.thickness) * (g_inf * s0 + lam0 * ds0 * g_star)
}

/// The parameter vector `[μ_1, α_1, …, μ_N, α_N, g_1, τ_1, …, g_M, τ_M]` (β kept) as
/// a material, or `None` when it is not admissible.
pub fn from_vector(x: &[f64], betas: &[f64], n_prony: usize) -> Option<(Hyperfoam, Prony)> {
    let n = betas.len();
    if x.len() != 2 * n + 2 * n_prony {
        return None;
    }
    let terms = (0..n).map(|i| OgdenTerm { mu: x[2 * i], alpha: x[2 * i + 1], beta: betas[i] }).collect();
    let prony = (0..n_prony).map(|i| PronyTerm { g: x[2 * n + 2 * i], tau: x[2 * n + 2 * i + 1] }).collect();
    Some((Hyperfoam::new(terms).ok()?, Prony::new(prony).ok()?))
}

/// The vector of [`from_vector`] for a material.
pub fn to_vector(foam: &Hyperfoam, prony: &Prony) -> Vec<f64> {
    let mut x: Vec<f64> = foam.terms().iter().flat_map(|t| [t.mu, t.alpha]).collect();
    x.extend(prony.terms().iter().flat_map(|p| [p.g, p.tau]));
    x
}

/// Target data per preload (N): the static deflection the rig measured when it
/// applied the preload (m), and the dynamic stiffness, frequencies (Hz) and complex
/// values (N/m).
pub struct Target {
    pub preload: f64,
    pub deflection: f64,
    pub f: Vec<f64>,
    pub k: Vec<Complex<f64>>,
}

/// Misfit: per preload, the mean squared complex log error `|ln(K_model/K_target)|²`
/// over its frequencies plus the squared log error of the static deflection (the two
/// weigh alike: the dynamic stiffness alone leaves the split between the hyperfoam
/// terms free), averaged over the preloads; a large constant when the parameters are
/// inadmissible or cannot carry a preload.
pub fn misfit(x: &[f64], betas: &[f64], n_prony: usize, block: Block, targets: &[Target]) -> f64 {
    const BAD: f64 = 1e6;
    let Some((foam, prony)) = from_vector(x, betas, n_prony) else {
        return BAD;
    };
    let col = column(&foam, &prony, block);
    let mut sum = 0.0;
    for t in targets {
        let Some(lam0) = relaxed_stretch(&col, t.preload) else {
            return BAD;
        };
        let dynamic: f64 =
            t.f.iter().zip(&t.k).map(|(&f, &k)| (dynamic_stiffness(&col, lam0, f) / k).ln().norm_sqr()).sum();
        let deflection = ((1.0 - lam0) * block.thickness / t.deflection).ln();
        sum += dynamic / t.f.len().max(1) as f64 + deflection * deflection;
    }
    if targets.is_empty() || !sum.is_finite() {
        BAD
    } else {
        sum / targets.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relaxed_stretch_carries_the_preload_and_stiffness_is_its_slope() {
        // Reference: at 0 Hz (fully relaxed) K equals the slope of the relaxed static
        // force-deflection curve, by central differences of the preload solution.
        let foam = Hyperfoam::new(vec![
            OgdenTerm { mu: 7e3, alpha: 4.0, beta: 0.0 },
            OgdenTerm { mu: 1.5e3, alpha: -2.0, beta: 0.1 },
        ])
        .unwrap();
        let prony = Prony::new(vec![PronyTerm { g: 0.3, tau: 0.05 }]).unwrap();
        let b = Block { area: 0.16, thickness: 0.08 };
        let col = column(&foam, &prony, b);
        let lam = relaxed_stretch(&col, 600.0).unwrap();
        let dp = 1.0;
        let l1 = relaxed_stretch(&col, 600.0 + dp).unwrap();
        let l0 = relaxed_stretch(&col, 600.0 - dp).unwrap();
        let slope = 2.0 * dp / ((l0 - l1) * b.thickness);
        let k0 = dynamic_stiffness(&col, lam, 0.0);
        assert!((k0.re - slope).abs() < 1e-5 * slope && k0.im == 0.0, "{k0} vs {slope}");
        // Round trip of the parameter vector.
        let x = to_vector(&foam, &prony);
        let (f2, p2) = from_vector(&x, &[0.0, 0.1], 1).unwrap();
        assert_eq!((f2, p2), (foam, prony));
        let weak = Hyperfoam::new(vec![OgdenTerm { mu: 1.0, alpha: 2.0, beta: 0.0 }]).unwrap();
        assert!(relaxed_stretch(&column(&weak, &Prony::default(), b), 600.0).is_none());
    }
}
