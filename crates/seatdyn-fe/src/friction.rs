//! Rate-independent friction networks in parallel with the hyperfoam and its Prony
//! series: the amplitude-dependent softening (Payne / Fletcher–Gent effect) of filled
//! elastomers and flexible foams. Each network is an elastic-perfectly-plastic
//! (Jenkins) element on the whole Green–Lagrange strain, with the zero Poisson ratio
//! of the β = 0 foam it sits beside:
//!
//! `S_f = E_f (E − E_p)`,  `|S_f| ≤ σ_y`,
//!
//! with `|·|` the Frobenius norm, `E_f` the network's Young's modulus, Pa (shear
//! modulus `E_f / 2`), `σ_y` its yield stress in uniaxial stress (or strain), Pa, and
//! `E_p` its slip strain, the history kept per Gauss point. The yield surface bounds
//! the volumetric stress as well as the deviatoric one, as foams crush under
//! hydrostatic load. Several networks with different yield stresses make an Iwan
//! series: the stiffness falls in steps as the amplitude rises.
//!
//! The step update is the radial return, exact for perfect plasticity: with the trial
//! `S* = E_f (E − E_p,old)`, either `|S*| ≤ σ_y` (stick: `S_f = S*`) or
//! `S_f = σ_y n`, `n = S*/|S*|`, and `E_p` moves by `(|S*| − σ_y)/E_f n`. The
//! consistent tangent is `E_f I` when sticking and `E_f (σ_y/|S*|)(I − n ⊗ n)` when
//! slipping.
//!
//! A glued block strained uniaxially (`E = E_zz e_z ⊗ e_z`) keeps zero lateral stress,
//! so it deforms homogeneously and each network is the 1-D Jenkins element
//! `S_zz = E_f (E_zz − p)`, `|S_zz| ≤ σ_y`: the lumped foam column's friction term
//! (seatdyn-model) is that element.

use crate::material::{from_voigt, VOIGT};
use nalgebra::{Matrix3, Matrix6};

/// One network: Young's modulus `E_f`, Pa, and uniaxial yield stress `σ_y`, Pa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionTerm {
    pub modulus: f64,
    pub yield_stress: f64,
}

/// Why a friction network was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrictionError {
    #[error("friction network {}: modulus = {value} Pa; expected a positive finite Young's modulus", index + 1)]
    Modulus { index: usize, value: f64 },
    #[error("friction network {}: yield stress = {value} Pa; expected a positive finite stress", index + 1)]
    Yield { index: usize, value: f64 },
}

/// The friction networks of a foam (possibly none).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Friction {
    terms: Vec<FrictionTerm>,
}

/// A symmetric tensor in Voigt order (tensor components, no factor 2 on shears).
pub type Voigt = [f64; 6];

impl Friction {
    pub fn new(terms: Vec<FrictionTerm>) -> Result<Friction, FrictionError> {
        for (index, t) in terms.iter().enumerate() {
            if !(t.modulus.is_finite() && t.modulus > 0.0) {
                return Err(FrictionError::Modulus { index, value: t.modulus });
            }
            if !(t.yield_stress.is_finite() && t.yield_stress > 0.0) {
                return Err(FrictionError::Yield { index, value: t.yield_stress });
            }
        }
        Ok(Friction { terms })
    }

    pub fn terms(&self) -> &[FrictionTerm] {
        &self.terms
    }

    pub fn len(&self) -> usize {
        self.terms.len()
    }

    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The networks' stress at Green–Lagrange strain `e` from the slip strains `slip`
    /// of the last converged state (one per network); writes the returned slip
    /// strains to `slip_new` and adds the stress (Pa) to `stress` and, when given,
    /// the consistent tangent `dS/dE` (Voigt, engineering shears) to `tangent`.
    pub fn evaluate(
        &self,
        e: &Matrix3<f64>,
        slip: &[Voigt],
        slip_new: &mut [Voigt],
        stress: &mut Matrix3<f64>,
        mut tangent: Option<&mut Matrix6<f64>>,
    ) {
        let strain = VOIGT.map(|(i, j)| e[(i, j)]);
        let mut total = [0.0; 6];
        for (k, t) in self.terms.iter().enumerate() {
            let trial: Voigt = std::array::from_fn(|q| t.modulus * (strain[q] - slip[k][q]));
            let norm = frobenius(&trial);
            let limit = t.yield_stress;
            let ratio = if norm <= limit {
                slip_new[k] = slip[k];
                1.0
            } else {
                // Onto the yield surface along n = S*/|S*|; the slip moves by (|S*| − σ_y)/E_f n.
                let ratio = limit / norm;
                let moved = (1.0 - ratio) / t.modulus;
                for q in 0..6 {
                    slip_new[k][q] = slip[k][q] + moved * trial[q];
                }
                ratio
            };
            for q in 0..6 {
                total[q] += ratio * trial[q];
            }
            if let Some(d) = tangent.as_deref_mut() {
                // I in Voigt form with engineering shears: 1 on the normal, 1/2 on the shears.
                let scale = t.modulus * ratio;
                for row in 0..6 {
                    d[(row, row)] += if row < 3 { scale } else { 0.5 * scale };
                }
                if ratio < 1.0 {
                    // − E_f (σ_y/|S*|) n ⊗ n, n = S*/|S*|.
                    let w = scale / (norm * norm);
                    for row in 0..6 {
                        for col in 0..6 {
                            d[(row, col)] -= w * trial[row] * trial[col];
                        }
                    }
                }
            }
        }
        *stress += from_voigt(&total);
    }
}

/// Frobenius norm of a symmetric tensor from its Voigt components (each shear twice).
fn frobenius(v: &Voigt) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + 2.0 * (v[3] * v[3] + v[4] * v[4] + v[5] * v[5])).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::to_voigt;

    fn network(modulus: f64, yield_stress: f64) -> Friction {
        Friction::new(vec![FrictionTerm { modulus, yield_stress }]).unwrap()
    }

    /// A triangle wave between -a and a in steps of a / n, starting at 0 going up,
    /// for `cycles` cycles.
    fn triangle(a: f64, n: usize, cycles: usize) -> Vec<f64> {
        let mut x = vec![];
        for c in 0..4 * n * cycles + 1 {
            let k = (c + n) % (4 * n);
            let up = if k < 2 * n { k as f64 } else { (4 * n - k) as f64 };
            x.push(a * (up / n as f64 - 1.0));
        }
        x
    }

    #[test]
    fn simple_shear_loop_is_the_jenkins_loop() {
        // Reference: in simple shear E = (gamma/2)(e1 e2 + e2 e1), |S| = sqrt(2) |S12|,
        // so S12 is a Jenkins element in gamma with stiffness E_f/2 and slip stress
        // sigma_y/sqrt(2); its steady loop area is 4 tau_y (A - tau_y/k). The triangle
        // wave puts every kink on a sample, so the trapezoidal area is exact.
        let (ef, sy) = (4.0e3, 300.0);
        let f = network(ef, sy);
        let (k, tau_y) = (ef / 2.0, sy / 2f64.sqrt());
        let n = 64;
        // 2 tau_y / k (the elastic stretch after a reversal) is 16 steps of a / n.
        let a = 2.0 * tau_y / k * n as f64 / 16.0;
        let gamma = triangle(a, n, 3);
        let exact = crate::testing::play(k, tau_y, &gamma);
        let (mut slip, mut next) = ([[0.0; 6]], [[0.0; 6]]);
        let mut s12 = vec![];
        for (g, want) in gamma.iter().zip(&exact) {
            let mut e = Matrix3::zeros();
            e[(0, 1)] = g / 2.0;
            e[(1, 0)] = g / 2.0;
            let mut s = Matrix3::zeros();
            f.evaluate(&e, &slip, &mut next, &mut s, None);
            slip = next;
            assert!((s[(0, 1)] - want).abs() < 1e-9 * tau_y, "{} vs {want}", s[(0, 1)]);
            assert!(s[(0, 0)].abs() < 1e-12 * tau_y && s[(2, 2)].abs() < 1e-12 * tau_y);
            s12.push(s[(0, 1)]);
        }
        // The last full cycle (after the first quarter and one cycle).
        let start = gamma.len() - 1 - 4 * n;
        let area: f64 = (start..gamma.len() - 1)
            .map(|i| 0.5 * (s12[i] + s12[i + 1]) * (gamma[i + 1] - gamma[i]))
            .sum::<f64>()
            .abs();
        let closed = 4.0 * tau_y * (a - tau_y / k);
        assert!((area - closed).abs() < 1e-9 * closed, "area {area} vs {closed}");
    }

    #[test]
    fn tangent_matches_differences_sticking_and_slipping() {
        // Reference: central differences of the returned stress in each strain
        // component (engineering shears), from a general slip history, at a strain
        // inside the yield surface and at one beyond it.
        let f = Friction::new(vec![
            FrictionTerm { modulus: 5.0e3, yield_stress: 150.0 },
            FrictionTerm { modulus: 2.0e3, yield_stress: 400.0 },
        ])
        .unwrap();
        let slip = [[0.004, -0.01, 0.02, 0.003, -0.002, 0.001], [0.0, 0.01, -0.005, 0.0, 0.004, 0.0]];
        let base = Matrix3::new(0.01, 0.004, -0.003, 0.004, -0.02, 0.006, -0.003, 0.006, 0.03);
        for (scale, slipping) in [(0.5, [false, false]), (1.0, [true, false]), (6.0, [true, true])] {
            let e = base * scale + crate::material::from_voigt(&slip[0]);
            let mut next = [[0.0; 6]; 2];
            let mut s = Matrix3::zeros();
            let mut d = Matrix6::zeros();
            f.evaluate(&e, &slip, &mut next, &mut s, Some(&mut d));
            for k in 0..2 {
                assert_eq!(next[k] != slip[k], slipping[k], "scale {scale} network {k}");
            }
            let h = 1e-8;
            for (col, &(i, j)) in VOIGT.iter().enumerate() {
                let mut de = Matrix3::zeros();
                de[(i, j)] = if i == j { h } else { h / 2.0 };
                de[(j, i)] = de[(i, j)];
                let stress = |e: Matrix3<f64>| {
                    let (mut s, mut next) = (Matrix3::zeros(), [[0.0; 6]; 2]);
                    f.evaluate(&e, &slip, &mut next, &mut s, None);
                    to_voigt(&s)
                };
                let (sp, sm) = (stress(e + de), stress(e - de));
                for row in 0..6 {
                    let fd = (sp[row] - sm[row]) / (2.0 * h);
                    assert!((d[(row, col)] - fd).abs() < 1e-6 * d.norm(), "scale {scale} D({row},{col})");
                }
            }
        }
    }

    #[test]
    fn the_return_lands_on_the_yield_surface() {
        // Reference: the definition of the return: |S_f| = sigma_y after slip, and the
        // slip strain moves along S_f (associated flow).
        let f = network(1.0e4, 200.0);
        let e = Matrix3::new(0.03, 0.01, 0.0, 0.01, -0.05, 0.02, 0.0, 0.02, 0.04);
        let (mut s, mut next) = (Matrix3::zeros(), [[0.0; 6]]);
        f.evaluate(&e, &[[0.0; 6]], &mut next, &mut s, None);
        assert!((s.norm() - 200.0).abs() < 1e-10);
        let moved = crate::material::from_voigt(&next[0]);
        assert!((moved.normalize() - s.normalize()).norm() < 1e-12);
    }

    #[test]
    fn bad_networks_are_refused() {
        let ok = FrictionTerm { modulus: 1.0e3, yield_stress: 50.0 };
        assert!(matches!(
            Friction::new(vec![ok, FrictionTerm { modulus: 0.0, ..ok }]),
            Err(FrictionError::Modulus { index: 1, .. })
        ));
        assert!(matches!(
            Friction::new(vec![FrictionTerm { yield_stress: f64::NAN, ..ok }]),
            Err(FrictionError::Yield { index: 0, .. })
        ));
        assert!(Friction::new(vec![]).unwrap().is_empty());
    }
}
