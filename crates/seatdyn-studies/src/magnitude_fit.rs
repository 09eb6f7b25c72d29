//! Study 2's calibration at the test magnitudes: the foam (hyperfoam, Prony series,
//! friction networks) fitted to the dynamic stiffness of every case at once, each case
//! simulated with the glued block reduced to one dimension ([`super::glued_block`]) on
//! the platform record of that case, so that the amplitude dependence (the hyperfoam's
//! stiffening, the friction networks' softening) is in the model and not a bias of it.
//!
//! The friction networks are fitted as an Iwan series of a given number of networks
//! with equal moduli and slip strains `σ_y/E_f` log-spaced between two bounds: three
//! parameters (total modulus, smallest and largest slip strain), or two for a single
//! network (modulus, slip strain).

use super::glued_block::{run, Block, Material, Schedule};
use nalgebra::Complex;
use seatdyn_fe::{Friction, FrictionTerm, Hyperfoam, OgdenTerm, Prony, PronyTerm};
use seatdyn_signal::spectral::{frequency_response, WelchConfig};

/// What is fitted: the hyperfoam's terms (their β kept), the number of Prony terms and
/// of friction networks.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    pub betas: Vec<f64>,
    pub n_prony: usize,
    pub networks: usize,
}

impl Shape {
    fn friction_dim(&self) -> usize {
        match self.networks {
            0 => 0,
            1 => 2,
            _ => 3,
        }
    }

    /// Number of parameters.
    pub fn dim(&self) -> usize {
        2 * self.betas.len() + 2 * self.n_prony + self.friction_dim()
    }

    /// Parameter names with units, in vector order.
    pub fn names(&self) -> Vec<String> {
        let mut v: Vec<String> =
            (1..=self.betas.len()).flat_map(|i| [format!("mu{i} (Pa)"), format!("alpha{i}")]).collect();
        v.extend((1..=self.n_prony).flat_map(|i| [format!("g{i}"), format!("tau{i} (s)")]));
        match self.networks {
            0 => {}
            1 => v.extend(["E_f (Pa)".to_string(), "slip strain".to_string()]),
            _ => v.extend(["sum E_f (Pa)".to_string(), "slip strain min".to_string(), "slip strain max".to_string()]),
        }
        v
    }

    /// The material of a parameter vector, or `None` when it is not admissible.
    pub fn material(&self, x: &[f64]) -> Option<Material> {
        if x.len() != self.dim() {
            return None;
        }
        let n = self.betas.len();
        let terms = (0..n).map(|i| OgdenTerm { mu: x[2 * i], alpha: x[2 * i + 1], beta: self.betas[i] }).collect();
        let p0 = 2 * n;
        let prony = (0..self.n_prony).map(|i| PronyTerm { g: x[p0 + 2 * i], tau: x[p0 + 2 * i + 1] }).collect();
        let f = &x[p0 + 2 * self.n_prony..];
        let friction = match self.networks {
            0 => vec![],
            1 => vec![FrictionTerm { modulus: f[0], yield_stress: f[0] * f[1] }],
            m => {
                let each = f[0] / m as f64;
                let ratio = (f[2] / f[1]).powf(1.0 / (m - 1) as f64);
                (0..m)
                    .map(|k| FrictionTerm { modulus: each, yield_stress: each * f[1] * ratio.powi(k as i32) })
                    .collect()
            }
        };
        Some(Material {
            foam: Hyperfoam::new(terms).ok()?,
            prony: Prony::new(prony).ok()?,
            friction: Friction::new(friction).ok()?,
        })
    }

    /// The parameter vector that describes `m` (for the friction networks: their total
    /// modulus and the smallest and largest slip strain, which [`Shape::material`] turns
    /// back into `m`'s networks when they form such a series).
    pub fn vector(&self, m: &Material) -> Vec<f64> {
        let mut x: Vec<f64> = m.foam.terms().iter().flat_map(|t| [t.mu, t.alpha]).collect();
        x.extend(m.prony.terms().iter().flat_map(|p| [p.g, p.tau]));
        let terms = m.friction.terms();
        let slip = terms.iter().map(|t| t.yield_stress / t.modulus);
        let total: f64 = terms.iter().map(|t| t.modulus).sum();
        match self.networks {
            0 => {}
            1 => x.extend([total, slip.clone().fold(0.0, f64::max)]),
            _ => x.extend([total, slip.clone().fold(f64::INFINITY, f64::min), slip.fold(0.0, f64::max)]),
        }
        x
    }
}

/// One target case: its preload (N) and magnitude (m/s² r.m.s.), the platform record it
/// ran on (m, one sample per step), its static deflection (m) and its dynamic stiffness
/// at the fitted frequencies (Hz; complex, N/m).
#[derive(Debug, Clone)]
pub struct FitCase {
    pub preload: f64,
    pub magnitude: f64,
    pub platform: Vec<f64>,
    pub deflection: f64,
    pub f: Vec<f64>,
    pub k: Vec<Complex<f64>>,
    /// Where the frequencies `f` are on the spectral estimate's grid (the same for the
    /// reduced model, which runs on the same record with the same estimate).
    pub bins: Vec<usize>,
}

impl FitCase {
    /// The case of a test record: platform displacement and indenter force (N) at each
    /// sample, the H1 stiffness of the two estimated with `welch` and kept over `band`
    /// (Hz). `None` if the record is too short for one segment.
    pub fn new(
        preload: f64,
        magnitude: f64,
        deflection: f64,
        platform: &[f64],
        force: &[f64],
        welch: &WelchConfig,
        band: (f64, f64),
    ) -> Option<FitCase> {
        let fr = frequency_response(platform, force, welch).ok()?;
        let h1 = fr.h1();
        let keep: Vec<usize> = (0..fr.f.len()).filter(|&i| fr.f[i] >= band.0 && fr.f[i] <= band.1).collect();
        Some(FitCase {
            preload,
            magnitude,
            platform: platform.to_vec(),
            deflection,
            f: keep.iter().map(|&i| fr.f[i]).collect(),
            k: keep.iter().map(|&i| h1[i]).collect(),
            bins: keep,
        })
    }
}

/// The fitting problem: what is fitted, the block, the test schedule, the spectral
/// estimate (the FE cases' own) and the cases.
pub struct Problem<'a> {
    pub shape: &'a Shape,
    pub block: Block,
    pub schedule: Schedule,
    pub welch: WelchConfig,
    pub cases: &'a [FitCase],
}

impl Problem<'_> {
    /// The reduced model's static deflection (m) and dynamic stiffness at the case's
    /// frequencies for material `m`.
    pub fn model(&self, m: &Material, case: &FitCase) -> Option<(f64, Vec<Complex<f64>>)> {
        let (deflection, force) = run(m, self.block, &self.schedule, case.preload, &case.platform)?;
        let fr = frequency_response(&case.platform, &force, &self.welch).ok()?;
        let h1 = fr.h1();
        let k = case.bins.iter().map(|&i| h1.get(i).copied()).collect::<Option<Vec<_>>>()?;
        Some((deflection, k))
    }

    /// Residuals: per case, the real and imaginary parts of `ln(K_model/K_target)` at
    /// each frequency over the square root of their count, and the log error of the
    /// static deflection; all over the square root of the number of cases. Their sum of
    /// squares is the mean over the cases of the mean squared complex log error plus
    /// the squared log error of the deflection.
    pub fn residuals(&self, x: &[f64]) -> Option<Vec<f64>> {
        let m = self.shape.material(x)?;
        let norm = 1.0 / (self.cases.len().max(1) as f64).sqrt();
        let mut r = Vec::new();
        for case in self.cases {
            let (deflection, k) = self.model(&m, case)?;
            let per = norm / (k.len().max(1) as f64).sqrt();
            for (km, kt) in k.iter().zip(&case.k) {
                let e = (km / kt).ln();
                r.push(per * e.re);
                r.push(per * e.im);
            }
            r.push(norm * (deflection / case.deflection).ln());
        }
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    /// The sum of squared residuals, or a large constant where the model cannot run.
    pub fn misfit(&self, x: &[f64]) -> f64 {
        self.residuals(x).map_or(1e6, |r| r.iter().map(|v| v * v).sum())
    }
}
