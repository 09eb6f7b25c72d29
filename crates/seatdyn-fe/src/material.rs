//! Ogden–Storåkers hyperfoam (the Abaqus/CalculiX `HYPERFOAM` form):
//!
//! `U = Σ_i 2 μ_i / α_i² [λ1^α_i + λ2^α_i + λ3^α_i − 3 + (J^(−α_i β_i) − 1) / β_i]`,
//!
//! with the exact `β_i → 0` limit `−α_i ln J` of the volumetric term (the Poisson effect
//! neglected, as in study 2). In terms of the right Cauchy–Green tensor `C = FᵀF`,
//!
//! `S = 2 ∂U/∂C = Σ_i (2 μ_i / α_i) [C^(α_i/2 − 1) − J^(−α_i β_i) C⁻¹]`,
//!
//! which is free of the principal directions, so the consistent tangent has no
//! special case at equal principal stretches: the derivative of the matrix power is
//! taken in the eigenbasis with divided differences `(c_a^q − c_b^q)/(c_a − c_b)` that
//! pass continuously into `q c^(q−1)` (evaluated through `expm1`, never by subtracting
//! nearly equal powers). Stresses in Pa when μ is in Pa; small-strain Young's modulus
//! `E0 = 2 Σ μ_i`.

use nalgebra::{Matrix3, Matrix6, SymmetricEigen};

/// One term of the energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OgdenTerm {
    /// μ_i, Pa (Abaqus scaling: the initial shear modulus is Σ μ_i).
    pub mu: f64,
    /// α_i, dimensionless, nonzero.
    pub alpha: f64,
    /// β_i ≥ 0: the compressibility; the lateral Poisson ratio of the term is β/(1+2β).
    pub beta: f64,
}

/// Why a material definition was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MaterialError {
    #[error("hyperfoam needs at least one term")]
    NoTerms,
    #[error("hyperfoam term {index}: mu = {value} Pa; expected a positive finite shear coefficient")]
    Mu { index: usize, value: f64 },
    #[error("hyperfoam term {index}: alpha = {value}; expected a finite nonzero exponent")]
    Alpha { index: usize, value: f64 },
    #[error("hyperfoam term {index}: beta = {value}; expected a finite value >= 0")]
    Beta { index: usize, value: f64 },
}

/// The hyperfoam strain energy of any order N.
#[derive(Debug, Clone, PartialEq)]
pub struct Hyperfoam {
    terms: Vec<OgdenTerm>,
}

/// Second Piola–Kirchhoff stress and the material tangent `dS/dE` in Voigt form
/// (order 11, 22, 33, 12, 23, 13; engineering shear strains), Pa.
#[derive(Debug, Clone, Copy)]
pub struct StressTangent {
    pub stress: Matrix3<f64>,
    pub tangent: Matrix6<f64>,
}

const VOIGT: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2)];

/// Voigt vector of a symmetric tensor (stress-like: no factor 2).
pub fn to_voigt(s: &Matrix3<f64>) -> [f64; 6] {
    VOIGT.map(|(i, j)| s[(i, j)])
}

/// Symmetric tensor from a Voigt vector (stress-like).
pub fn from_voigt(v: &[f64; 6]) -> Matrix3<f64> {
    let mut s = Matrix3::zeros();
    for (k, &(i, j)) in VOIGT.iter().enumerate() {
        s[(i, j)] = v[k];
        s[(j, i)] = v[k];
    }
    s
}

impl Hyperfoam {
    /// Checks every term: μ > 0, α ≠ 0, β ≥ 0, all finite.
    pub fn new(terms: Vec<OgdenTerm>) -> Result<Hyperfoam, MaterialError> {
        if terms.is_empty() {
            return Err(MaterialError::NoTerms);
        }
        for (index, t) in terms.iter().enumerate() {
            if !(t.mu.is_finite() && t.mu > 0.0) {
                return Err(MaterialError::Mu { index, value: t.mu });
            }
            if !(t.alpha.is_finite() && t.alpha != 0.0) {
                return Err(MaterialError::Alpha { index, value: t.alpha });
            }
            if !(t.beta.is_finite() && t.beta >= 0.0) {
                return Err(MaterialError::Beta { index, value: t.beta });
            }
        }
        Ok(Hyperfoam { terms })
    }

    pub fn terms(&self) -> &[OgdenTerm] {
        &self.terms
    }

    /// Small-strain Young's modulus `2 Σ μ_i`, Pa (β = 0: uniaxial strain equals uniaxial stress).
    pub fn initial_modulus(&self) -> f64 {
        2.0 * self.terms.iter().map(|t| t.mu).sum::<f64>()
    }

    /// Strain energy per reference volume, J/m³, at `C` (positive definite).
    pub fn energy(&self, c: &Matrix3<f64>) -> f64 {
        let eig = SymmetricEigen::new(*c);
        let j = eig.eigenvalues.iter().product::<f64>().sqrt();
        self.terms
            .iter()
            .map(|t| {
                let a = t.alpha;
                let sum: f64 = eig.eigenvalues.iter().map(|&ci| ci.powf(a / 2.0)).sum();
                let vol = if t.beta == 0.0 { -a * j.ln() } else { (j.powf(-a * t.beta) - 1.0) / t.beta };
                2.0 * t.mu / (a * a) * (sum - 3.0 + vol)
            })
            .sum()
    }

    /// The stress `S` alone, Pa.
    pub fn stress(&self, c: &Matrix3<f64>) -> Matrix3<f64> {
        self.evaluate(c, false).stress
    }

    /// The stress and the consistent tangent at `C`.
    pub fn stress_tangent(&self, c: &Matrix3<f64>) -> StressTangent {
        self.evaluate(c, true)
    }

    fn evaluate(&self, c: &Matrix3<f64>, with_tangent: bool) -> StressTangent {
        let eig = SymmetricEigen::new(*c);
        let q_basis = eig.eigenvectors;
        let lam = eig.eigenvalues;
        let j = (lam[0] * lam[1] * lam[2]).sqrt();
        let c_inv = q_basis * Matrix3::from_diagonal(&lam.map(|x| 1.0 / x)) * q_basis.transpose();
        let mut stress = Matrix3::zeros();
        let mut tangent = Matrix6::zeros();
        for t in &self.terms {
            let a = 2.0 * t.mu / t.alpha;
            let q = t.alpha / 2.0 - 1.0;
            let jb = j.powf(-t.alpha * t.beta);
            let power = q_basis * Matrix3::from_diagonal(&lam.map(|x| x.powf(q))) * q_basis.transpose();
            stress += a * (power - jb * c_inv);
            if !with_tangent {
                continue;
            }
            // Divided differences of c^q in the eigenbasis (Daleckii–Krein).
            let mut theta = Matrix3::zeros();
            for i in 0..3 {
                for k in 0..3 {
                    theta[(i, k)] = power_divided_difference(lam[i], lam[k], q);
                }
            }
            for (col, &(m, n)) in VOIGT.iter().enumerate() {
                // dE with a unit Voigt component (engineering shear), dC = 2 dE.
                let mut dc = Matrix3::zeros();
                if m == n {
                    dc[(m, m)] = 2.0;
                } else {
                    dc[(m, n)] = 1.0;
                    dc[(n, m)] = 1.0;
                }
                let local = q_basis.transpose() * dc * q_basis;
                let d_power = q_basis * local.component_mul(&theta) * q_basis.transpose();
                let trace = (c_inv * dc).trace();
                let d_vol = jb * (0.5 * t.alpha * t.beta * trace * c_inv + c_inv * dc * c_inv);
                let ds = a * (d_power + d_vol);
                for (row, &(i, k)) in VOIGT.iter().enumerate() {
                    tangent[(row, col)] += ds[(i, k)];
                }
            }
        }
        StressTangent { stress, tangent }
    }
}

/// `(x^q − y^q)/(x − y)` for `x, y > 0`, continuous into `q x^(q−1)` at `x = y`.
fn power_divided_difference(x: f64, y: f64, q: f64) -> f64 {
    let r = (x / y).ln();
    if r == 0.0 {
        return q * y.powf(q - 1.0);
    }
    y.powf(q - 1.0) * (q * r).exp_m1() / r.exp_m1()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn foam() -> Hyperfoam {
        Hyperfoam::new(vec![
            OgdenTerm { mu: 1.6e4, alpha: 8.0, beta: 0.0 },
            OgdenTerm { mu: 2.0e3, alpha: -2.5, beta: 0.0 },
        ])
        .unwrap()
    }

    #[test]
    fn divided_difference_is_continuous() {
        let q = 2.7;
        let exact = q * 1.3f64.powf(q - 1.0);
        assert_eq!(power_divided_difference(1.3, 1.3, q), exact);
        let near = power_divided_difference(1.3 * (1.0 + 1e-12), 1.3, q);
        assert!((near - exact).abs() < 1e-10 * exact);
        let far = power_divided_difference(2.0, 1.3, q);
        assert!((far - (2f64.powf(q) - 1.3f64.powf(q)) / 0.7).abs() < 1e-13);
    }

    #[test]
    fn stress_is_the_derivative_of_the_energy() {
        // Reference: central differences of U at a general C, S = 2 dU/dC.
        for beta in [0.0, 0.15] {
            let m = Hyperfoam::new(vec![
                OgdenTerm { mu: 1.6e4, alpha: 8.0, beta },
                OgdenTerm { mu: 2.0e3, alpha: -2.5, beta },
            ])
            .unwrap();
            let f = Matrix3::new(0.8, 0.1, -0.05, 0.02, 1.1, 0.07, 0.03, -0.04, 0.7);
            let c = f.transpose() * f;
            let s = m.stress(&c);
            let h = 1e-6;
            for (i, k) in VOIGT {
                let mut dc = Matrix3::zeros();
                dc[(i, k)] = h;
                dc[(k, i)] = h;
                let du = (m.energy(&(c + dc)) - m.energy(&(c - dc))) / (2.0 * h);
                let expect = if i == k { 2.0 * du } else { du };
                assert!((s[(i, k)] - expect).abs() < 1e-6 * s.norm(), "beta {beta} S{i}{k}");
            }
        }
    }

    #[test]
    fn tangent_matches_differences_including_equal_stretches() {
        // Reference: central differences of S; at C = I and at an axisymmetric C the
        // tangent must come out of the same formula (the equal-eigenvalue limit).
        let m = foam();
        let cases = [Matrix3::identity(), Matrix3::from_diagonal(&nalgebra::Vector3::new(0.49, 1.0, 1.0)), {
            let f = Matrix3::new(0.8, 0.1, -0.05, 0.02, 1.1, 0.07, 0.03, -0.04, 0.7);
            f.transpose() * f
        }];
        for c in cases {
            let st = m.stress_tangent(&c);
            let h = 1e-7;
            for (col, &(i, k)) in VOIGT.iter().enumerate() {
                let mut de = Matrix3::zeros();
                if i == k {
                    de[(i, i)] = h;
                } else {
                    de[(i, k)] = h / 2.0;
                    de[(k, i)] = h / 2.0;
                }
                let sp = to_voigt(&m.stress(&(c + 2.0 * de)));
                let sm = to_voigt(&m.stress(&(c - 2.0 * de)));
                for row in 0..6 {
                    let fd = (sp[row] - sm[row]) / (2.0 * h);
                    let scale = st.tangent.norm();
                    assert!((st.tangent[(row, col)] - fd).abs() < 1e-6 * scale, "{c} ({row},{col})");
                }
            }
        }
    }

    #[test]
    fn small_strain_limit() {
        // Linear elasticity with E0 = 2 sum mu and, for beta = 0, zero Poisson ratio:
        // the tangent at C = I is diag(E0, E0, E0, E0/2, E0/2, E0/2).
        let m = foam();
        let d = m.stress_tangent(&Matrix3::identity()).tangent;
        let e0 = m.initial_modulus();
        for i in 0..6 {
            let expect = if i < 3 { e0 } else { e0 / 2.0 };
            assert!((d[(i, i)] - expect).abs() < 1e-9 * e0);
        }
        assert!(m.stress(&Matrix3::identity()).norm() < 1e-9 * e0);
    }

    #[test]
    fn bad_terms_are_refused() {
        let ok = OgdenTerm { mu: 1.0, alpha: 2.0, beta: 0.0 };
        assert_eq!(Hyperfoam::new(vec![]), Err(MaterialError::NoTerms));
        assert!(matches!(
            Hyperfoam::new(vec![ok, OgdenTerm { alpha: 0.0, ..ok }]),
            Err(MaterialError::Alpha { index: 1, .. })
        ));
        assert!(matches!(Hyperfoam::new(vec![OgdenTerm { mu: -3.0, ..ok }]), Err(MaterialError::Mu { index: 0, .. })));
        assert!(matches!(Hyperfoam::new(vec![OgdenTerm { beta: f64::NAN, ..ok }]), Err(MaterialError::Beta { .. })));
    }
}
