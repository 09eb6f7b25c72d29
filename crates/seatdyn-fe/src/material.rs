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

use nalgebra::{Matrix3, Matrix6, Vector3};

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
    #[error("hyperfoam term {}: mu = {value} Pa; expected a positive finite shear coefficient", index + 1)]
    /// `index` counts from 0; messages count terms from 1.
    Mu { index: usize, value: f64 },
    #[error("hyperfoam term {}: alpha = {value}; expected a finite nonzero exponent", index + 1)]
    Alpha { index: usize, value: f64 },
    #[error("hyperfoam term {}: beta = {value}; expected a finite value >= 0", index + 1)]
    Beta { index: usize, value: f64 },
}

/// The hyperfoam strain energy of any order N.
#[derive(Debug, Clone, PartialEq)]
pub struct Hyperfoam {
    terms: Vec<OgdenTerm>,
    /// Every term has β = 0 and a whole `α/2 − 1` of at most 4 in magnitude: the stress
    /// alone needs no eigenbasis ([`Hyperfoam::stress`]).
    whole: bool,
}

/// Second Piola–Kirchhoff stress and the material tangent `dS/dE` in Voigt form
/// (order 11, 22, 33, 12, 23, 13; engineering shear strains), Pa.
#[derive(Debug, Clone, Copy)]
pub struct StressTangent {
    pub stress: Matrix3<f64>,
    pub tangent: Matrix6<f64>,
}

/// Voigt order of the symmetric tensor components.
pub(crate) const VOIGT: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2)];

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
        let whole = terms.iter().all(|t| {
            let q = t.alpha / 2.0 - 1.0;
            t.beta == 0.0 && q == q.trunc() && q.abs() <= 4.0
        });
        Ok(Hyperfoam { terms, whole })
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
        let (lam, _) = symmetric_eigen3(c);
        let j = lam.iter().product::<f64>().sqrt();
        self.terms
            .iter()
            .map(|t| {
                let a = t.alpha;
                let sum: f64 = lam.iter().map(|&ci| ci.powf(a / 2.0)).sum();
                let vol = if t.beta == 0.0 { -a * j.ln() } else { (j.powf(-a * t.beta) - 1.0) / t.beta };
                2.0 * t.mu / (a * a) * (sum - 3.0 + vol)
            })
            .sum()
    }

    /// The stress `S` alone, Pa.
    pub fn stress(&self, c: &Matrix3<f64>) -> Matrix3<f64> {
        if self.whole {
            if let Some(s) = self.stress_by_products(c) {
                return s;
            }
        }
        self.evaluate(c, false).stress
    }

    /// The stress of a foam whose exponents `α/2 − 1` are whole and whose β are 0 (as
    /// α = 2, 4, −2 give) from products of `C` and `C⁻¹`, without the eigenbasis:
    /// `S = Σ a (C^q − C⁻¹)`. `None` if `C` is singular.
    fn stress_by_products(&self, c: &Matrix3<f64>) -> Option<Matrix3<f64>> {
        let inv = c.try_inverse()?;
        let mut s = Matrix3::zeros();
        for t in &self.terms {
            let a = 2.0 * t.mu / t.alpha;
            let q = (t.alpha / 2.0 - 1.0) as i32;
            let (base, n) = if q >= 0 { (c, q) } else { (&inv, -q) };
            let mut p = Matrix3::identity();
            for _ in 0..n {
                p *= base;
            }
            s += a * (p - inv);
        }
        Some(0.5 * (s + s.transpose()))
    }

    /// The stress and the consistent tangent at `C`.
    pub fn stress_tangent(&self, c: &Matrix3<f64>) -> StressTangent {
        self.evaluate(c, true)
    }

    fn evaluate(&self, c: &Matrix3<f64>, with_tangent: bool) -> StressTangent {
        // Everything is diagonal or elementwise in the eigenbasis of C: with c_i the
        // eigenvalues, S = Q diag(s) Qᵀ, s_i = Σ a (c_i^q − J^(−αβ)/c_i), a = 2μ/α.
        let (lam, q_basis) = symmetric_eigen3(c);
        let ln_c = lam.map(f64::ln);
        let ln_j = 0.5 * ln_c.sum();
        let mut s_diag = Vector3::zeros();
        // Tangent in the eigenbasis: dS_local = Φ ∘ dC_local + ψ tr(dC_local ./ c) diag(1/c).
        let mut phi = Matrix3::zeros();
        let mut psi = 0.0;
        for t in &self.terms {
            let a = 2.0 * t.mu / t.alpha;
            let q = t.alpha / 2.0 - 1.0;
            let jb = if t.beta == 0.0 { 1.0 } else { (-t.alpha * t.beta * ln_j).exp() };
            // c_i^q once per eigenvalue (whole exponents, as α = 2 or 4 give, by
            // multiplication).
            let pw = if q == q.trunc() && q.abs() <= 8.0 {
                lam.map(|c| c.powi(q as i32))
            } else {
                ln_c.map(|l| (q * l).exp())
            };
            for i in 0..3 {
                s_diag[i] += a * (pw[i] - jb / lam[i]);
            }
            if with_tangent {
                // Φ is symmetric: the upper triangle, mirrored.
                for i in 0..3 {
                    for k in i..3 {
                        let theta = divided_difference(lam[i], lam[k], pw[i], pw[k], ln_c[i], ln_c[k], q);
                        let v = a * (theta + jb / (lam[i] * lam[k]));
                        phi[(i, k)] += v;
                        if k != i {
                            phi[(k, i)] += v;
                        }
                    }
                }
                psi += a * jb * 0.5 * t.alpha * t.beta;
            }
        }
        let stress = q_basis * Matrix3::from_diagonal(&s_diag) * q_basis.transpose();
        let mut tangent = Matrix6::zeros();
        if with_tangent {
            for (col, &(m, n)) in VOIGT.iter().enumerate() {
                // dE with a unit Voigt component (engineering shear), dC = 2 dE:
                // dC_local = Qᵀ dC Q from the rows m, n of Q.
                let mut local = Matrix3::zeros();
                for i in 0..3 {
                    for k in 0..3 {
                        local[(i, k)] = if m == n {
                            2.0 * q_basis[(m, i)] * q_basis[(m, k)]
                        } else {
                            q_basis[(m, i)] * q_basis[(n, k)] + q_basis[(n, i)] * q_basis[(m, k)]
                        };
                    }
                }
                let trace = (0..3).map(|i| local[(i, i)] / lam[i]).sum::<f64>();
                let mut ds_local = local.component_mul(&phi);
                for i in 0..3 {
                    ds_local[(i, i)] += psi * trace / lam[i];
                }
                let ds = q_basis * ds_local * q_basis.transpose();
                for (row, &(i, k)) in VOIGT.iter().enumerate() {
                    tangent[(row, col)] = ds[(i, k)];
                }
            }
        }
        StressTangent { stress, tangent }
    }
}

/// Eigenvalues and orthonormal eigenvectors (columns) of a symmetric 3×3 matrix by
/// cyclic Jacobi rotations: eigenvalues to high relative accuracy also when two or
/// three coincide (a glued or homogeneous foam's usual state), and several times
/// faster than a general symmetric QR for this size. Written here because the
/// general-purpose solvers are the hot spot of the element loop.
pub fn symmetric_eigen3(m: &Matrix3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    let mut a = *m;
    let mut v = Matrix3::identity();
    let scale = a.norm();
    for _ in 0..32 {
        let off = a[(0, 1)] * a[(0, 1)] + a[(0, 2)] * a[(0, 2)] + a[(1, 2)] * a[(1, 2)];
        if off <= (f64::EPSILON * scale) * (f64::EPSILON * scale) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            let apq = a[(p, q)];
            if apq == 0.0 {
                continue;
            }
            let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
            let t = if theta.abs() > 1e150 {
                0.5 / theta
            } else {
                theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
            };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            let tau = s / (1.0 + c);
            a[(p, p)] -= t * apq;
            a[(q, q)] += t * apq;
            a[(p, q)] = 0.0;
            a[(q, p)] = 0.0;
            let r = 3 - p - q;
            let (g, h) = (a[(r, p)], a[(r, q)]);
            a[(r, p)] = g - s * (h + g * tau);
            a[(p, r)] = a[(r, p)];
            a[(r, q)] = h + s * (g - h * tau);
            a[(q, r)] = a[(r, q)];
            for k in 0..3 {
                let (g, h) = (v[(k, p)], v[(k, q)]);
                v[(k, p)] = g - s * (h + g * tau);
                v[(k, q)] = h + s * (g - h * tau);
            }
        }
    }
    (Vector3::new(a[(0, 0)], a[(1, 1)], a[(2, 2)]), v)
}

/// `x^q` for `x > 0`, by repeated multiplication when `q` is a whole number of at
/// most 8 in magnitude (the common foam exponents: α = 2 or 4 give `λ^0` and `λ^2`,
/// β = 0 gives `λ^-2`), by `powf` otherwise; the same value to a few ulps.
#[inline]
pub fn power(x: f64, q: f64) -> f64 {
    if q == q.trunc() && q.abs() <= 8.0 {
        x.powi(q as i32)
    } else {
        x.powf(q)
    }
}

/// Logarithms of two eigenvalues closer than this use [`power_divided_difference`]:
/// the quotient of the differences of the powers would lose about
/// `ε / |ln x − ln y|` of its digits (1e-13 here).
const CLOSE: f64 = 1e-3;

/// `(x^q − y^q)/(x − y)` from the powers `px = x^q`, `py = y^q` when `x` and `y` are far
/// apart, and from their logarithms (continuously into `q x^(q−1)`) when close.
#[inline]
fn divided_difference(x: f64, y: f64, px: f64, py: f64, ln_x: f64, ln_y: f64, q: f64) -> f64 {
    if (ln_x - ln_y).abs() < CLOSE {
        power_divided_difference(ln_x, ln_y, q)
    } else {
        (px - py) / (x - y)
    }
}

/// `(x^q − y^q)/(x − y)` for `x, y > 0` given their logarithms, continuous into
/// `q x^(q−1)` at `x = y`.
fn power_divided_difference(ln_x: f64, ln_y: f64, q: f64) -> f64 {
    let r = ln_x - ln_y;
    let base = ((q - 1.0) * ln_y).exp();
    if r == 0.0 {
        return q * base;
    }
    base * (q * r).exp_m1() / r.exp_m1()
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
    fn jacobi_eigen_reconstructs_the_matrix() {
        // Reference: Q diag(l) Q^T = C and Q^T Q = I, for general, axisymmetric and
        // isotropic C; and the eigenvalues of a diagonal matrix are its entries.
        let f = Matrix3::new(0.8, 0.1, -0.05, 0.02, 1.1, 0.07, 0.03, -0.04, 0.7);
        for c in [
            f.transpose() * f,
            Matrix3::from_diagonal(&Vector3::new(0.49, 1.0, 1.0)),
            Matrix3::identity() * 0.3,
            Matrix3::new(2.0, 1e-9, 0.0, 1e-9, 2.0, 0.0, 0.0, 0.0, 5.0),
        ] {
            let (l, q) = symmetric_eigen3(&c);
            assert!((q * Matrix3::from_diagonal(&l) * q.transpose() - c).norm() < 1e-14 * c.norm());
            assert!((q.transpose() * q - Matrix3::identity()).norm() < 1e-14);
        }
        let (l, _) = symmetric_eigen3(&Matrix3::from_diagonal(&Vector3::new(0.25, 1.0, 4.0)));
        assert_eq!(l, Vector3::new(0.25, 1.0, 4.0));
    }

    #[test]
    fn divided_differences_agree_on_both_sides_of_the_switch() {
        // Reference: the expm1 form, valid everywhere, against the quotient of the
        // powers used for far-apart eigenvalues, just beyond the switch and far from it.
        for q in [1.0, -1.5, 0.7, -2.0] {
            let x = 0.8f64;
            for r in [1.0001 * CLOSE, 0.01, 0.5] {
                let y = x * r.exp();
                let (lx, ly) = (x.ln(), y.ln());
                let slow = power_divided_difference(ly, lx, q);
                let fast = divided_difference(y, x, y.powf(q), x.powf(q), ly, lx, q);
                assert!((fast - slow).abs() < 1e-12 * slow.abs(), "q {q} r {r}: {fast} vs {slow}");
            }
        }
    }

    #[test]
    fn stress_by_products_equals_the_eigenbasis_stress() {
        // Reference: the eigenbasis evaluation, for the whole exponents the shortcut
        // takes (alpha = 4, -2, 2, 10) at a general C and at C = I.
        let m = Hyperfoam::new(vec![
            OgdenTerm { mu: 7.0e3, alpha: 4.0, beta: 0.0 },
            OgdenTerm { mu: 1.5e3, alpha: -2.0, beta: 0.0 },
            OgdenTerm { mu: 5.0e2, alpha: 2.0, beta: 0.0 },
            OgdenTerm { mu: 1.0e2, alpha: 10.0, beta: 0.0 },
        ])
        .unwrap();
        assert!(m.whole);
        let f = Matrix3::new(0.8, 0.1, -0.05, 0.02, 1.1, 0.07, 0.03, -0.04, 0.7);
        for c in [f.transpose() * f, Matrix3::identity()] {
            let fast = m.stress(&c);
            let slow = m.evaluate(&c, false).stress;
            assert!((fast - slow).norm() <= 1e-12 * slow.norm().max(1.0), "{fast} vs {slow}");
        }
        assert!(!foam().whole, "alpha = 8, -2.5: not whole");
    }

    #[test]
    fn whole_powers_agree_with_powf() {
        // Reference: powf, to 4 ulps, for whole and fractional exponents.
        for x in [0.3, 0.71, 1.0, 1.9] {
            for q in [-8.0, -3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 5.0, -2.5, 0.5, 9.0] {
                let (a, b) = (power(x, q), f64::powf(x, q));
                assert!((a - b).abs() <= 4.0 * f64::EPSILON * b.abs(), "{x}^{q}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn divided_difference_is_continuous() {
        let q = 2.7;
        let exact = q * 1.3f64.powf(q - 1.0);
        let l = 1.3f64.ln();
        assert!((power_divided_difference(l, l, q) - exact).abs() < 1e-15 * exact);
        let near = power_divided_difference((1.3f64 * (1.0 + 1e-12)).ln(), l, q);
        assert!((near - exact).abs() < 1e-10 * exact);
        let far = power_divided_difference(2f64.ln(), l, q);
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
        let cases = [Matrix3::identity(), Matrix3::from_diagonal(&Vector3::new(0.49, 1.0, 1.0)), {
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
