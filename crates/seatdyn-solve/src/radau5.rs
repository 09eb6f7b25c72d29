//! Radau IIA, three stages, order 5 (Hairer and Wanner, Solving ODEs II, IV.8): L-stable,
//! for stiff models (stiff end stops and contact laws, fine viscoelastic kernels).
//!
//! The collocation system is solved by a simplified Newton iteration on the full `3n`
//! real system `(I - h A ⊗ J) ΔZ = -Z + h (A ⊗ I) F(Z)` with the Jacobian frozen per
//! step; for the small systems of lumped models this is as fast as the complex
//! transformation and simpler. The error estimate is Hairer's (as in scipy's `Radau`),
//! the dense output is the collocation polynomial.

use crate::linalg::Lu;
use crate::stepper::{error_norm, Attempt, StepState, Stepper};
use crate::{OdeSystem, Options, Stats};

const NEWTON_MAXITER: usize = 7;

fn sqrt6() -> f64 {
    6f64.sqrt()
}

/// Collocation nodes.
pub(crate) fn nodes() -> [f64; 3] {
    let s6 = sqrt6();
    [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0]
}

/// The Radau IIA Butcher matrix.
pub(crate) fn butcher() -> [[f64; 3]; 3] {
    let s6 = sqrt6();
    [
        [(88.0 - 7.0 * s6) / 360.0, (296.0 - 169.0 * s6) / 1800.0, (-2.0 + 3.0 * s6) / 225.0],
        [(296.0 + 169.0 * s6) / 1800.0, (88.0 + 7.0 * s6) / 360.0, (-2.0 - 3.0 * s6) / 225.0],
        [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
    ]
}

pub(crate) struct Radau5 {
    s: StepState,
    c: [f64; 3],
    a: [[f64; 3]; 3],
    /// Real eigenvalue of `A^-1`, and Hairer's error weights times it.
    mu_real: f64,
    e: [f64; 3],
    /// Stage increments `z_i = Y_i - y`, `z[i * n + k]`.
    z: Vec<f64>,
    /// Stage derivatives `F(Y_i)`.
    fz: Vec<f64>,
    jac: Vec<f64>,
    newton: Lu,
    err_lu: Lu,
    /// Newton right-hand side and scratch.
    rhs: Vec<f64>,
    tmp: Vec<f64>,
    tmp2: Vec<f64>,
    probe: Vec<f64>,
    h: f64,
    /// The Jacobian belongs to the current step start.
    jac_current: bool,
    /// The Newton matrix is factored for this step size.
    factored_h: f64,
    rejected: bool,
    /// Collocation values of the last accepted step (z of that step).
    z_old: Vec<f64>,
}

impl Radau5 {
    pub(crate) fn new(n: usize) -> Self {
        let s6 = sqrt6();
        let mu_real = 3.0 + 3f64.powf(2.0 / 3.0) - 3f64.powf(1.0 / 3.0);
        Radau5 {
            s: StepState::new(n),
            c: nodes(),
            a: butcher(),
            mu_real,
            e: [(-13.0 - 7.0 * s6) / 3.0, (-13.0 + 7.0 * s6) / 3.0, -1.0 / 3.0],
            z: vec![0.0; 3 * n],
            fz: vec![0.0; 3 * n],
            jac: vec![0.0; n * n],
            newton: Lu::new(3 * n),
            err_lu: Lu::new(n),
            rhs: vec![0.0; 3 * n],
            tmp: vec![0.0; n],
            tmp2: vec![0.0; n],
            probe: vec![0.0; n],
            h: 0.0,
            jac_current: false,
            factored_h: f64::NAN,
            rejected: false,
            z_old: vec![0.0; 3 * n],
        }
    }

    fn update_jacobian<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, stats: &mut Stats) {
        sys.jacobian(t, &self.s.y, &mut self.jac);
        stats.jacobian_evals += 1;
        self.jac_current = true;
        self.factored_h = f64::NAN;
    }

    /// Factors `I - h A ⊗ J` and `mu/h I - J`. Returns false if singular.
    fn factor(&mut self, h: f64, stats: &mut Stats) -> bool {
        let n = self.s.n;
        let m = 3 * n;
        {
            let mat = self.newton.matrix_mut();
            for bi in 0..3 {
                for bj in 0..3 {
                    let ha = h * self.a[bi][bj];
                    for r in 0..n {
                        for c in 0..n {
                            let mut v = -ha * self.jac[r * n + c];
                            if bi == bj && r == c {
                                v += 1.0;
                            }
                            mat[(bi * n + r) * m + bj * n + c] = v;
                        }
                    }
                }
            }
        }
        {
            let mat = self.err_lu.matrix_mut();
            for r in 0..n {
                for c in 0..n {
                    mat[r * n + c] = -self.jac[r * n + c];
                }
                mat[r * n + r] += self.mu_real / h;
            }
        }
        stats.lu_decompositions += 2;
        self.factored_h = h;
        self.newton.factor() && self.err_lu.factor()
    }

    /// Simplified Newton iteration for the stage increments. Returns true on convergence.
    fn solve_collocation<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        h: f64,
        opts: &Options,
        stats: &mut Stats,
    ) -> bool {
        let n = self.s.n;
        let tol = (10.0 * f64::EPSILON / opts.rtol).max(0.03f64.min(opts.rtol.sqrt()));
        self.z.iter_mut().for_each(|v| *v = 0.0);
        let mut dz_norm_old: Option<f64> = None;
        for iter in 0..NEWTON_MAXITER {
            for s in 0..3 {
                for i in 0..n {
                    self.tmp[i] = self.s.y[i] + self.z[s * n + i];
                }
                let (_, rest) = self.fz.split_at_mut(s * n);
                sys.rhs(t + self.c[s] * h, &self.tmp, &mut rest[..n]);
            }
            stats.rhs_evals += 3;
            if self.fz.iter().any(|v| !v.is_finite()) {
                return false;
            }
            for s in 0..3 {
                for i in 0..n {
                    let mut acc = 0.0;
                    for q in 0..3 {
                        acc += self.a[s][q] * self.fz[q * n + i];
                    }
                    self.rhs[s * n + i] = -self.z[s * n + i] + h * acc;
                }
            }
            self.newton.solve(&mut self.rhs);
            let mut s2 = 0.0;
            for s in 0..3 {
                for i in 0..n {
                    let sc = opts.atol + opts.rtol * self.s.y[i].abs();
                    s2 += (self.rhs[s * n + i] / sc).powi(2);
                }
            }
            let dz_norm = (s2 / (3 * n) as f64).sqrt();
            for (z, dz) in self.z.iter_mut().zip(&self.rhs) {
                *z += dz;
            }
            if dz_norm == 0.0 {
                return true;
            }
            if let Some(old) = dz_norm_old {
                let rate = dz_norm / old;
                if rate >= 1.0 {
                    return false;
                }
                let remaining = (NEWTON_MAXITER - iter - 1) as i32;
                if rate.powi(remaining) / (1.0 - rate) * dz_norm > tol {
                    return false;
                }
                if rate / (1.0 - rate) * dz_norm < tol {
                    return true;
                }
            } else if dz_norm < tol * 1e-3 {
                return true;
            }
            dz_norm_old = Some(dz_norm);
        }
        false
    }
}

impl Stepper for Radau5 {
    fn error_exponent(&self) -> f64 {
        0.25
    }
    fn state(&self) -> &StepState {
        &self.s
    }
    fn f_trial(&self) -> &[f64] {
        &self.fz[2 * self.s.n..3 * self.s.n]
    }
    fn start<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, y: &[f64], stats: &mut Stats) {
        self.s.start(sys, t, y, stats);
        self.jac_current = false;
        self.factored_h = f64::NAN;
        self.rejected = false;
    }
    fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        h: f64,
        opts: &Options,
        stats: &mut Stats,
    ) -> Attempt {
        let n = self.s.n;
        self.h = h;
        if !self.jac_current {
            self.update_jacobian(sys, t, stats);
        }
        if self.factored_h != h && !self.factor(h, stats) {
            self.rejected = true;
            return Attempt::Failed;
        }
        if !self.solve_collocation(sys, t, h, opts, stats) {
            stats.newton_failures += 1;
            self.rejected = true;
            return Attempt::Failed;
        }
        for i in 0..n {
            self.s.y_new[i] = self.s.y[i] + self.z[2 * n + i];
        }
        // err = (mu/h I - J)^-1 (f0 + Z^T e / h)
        for i in 0..n {
            let mut ze = 0.0;
            for s in 0..3 {
                ze += self.e[s] * self.z[s * n + i];
            }
            self.tmp2[i] = ze / h;
            self.tmp[i] = self.s.f[i] + self.tmp2[i];
        }
        self.err_lu.solve(&mut self.tmp);
        let mut err = error_norm(&self.tmp, &self.s.y, &self.s.y_new, opts);
        if self.rejected && err > 1.0 {
            for i in 0..n {
                self.probe[i] = self.s.y[i] + self.tmp[i];
            }
            sys.rhs(t, &self.probe, &mut self.tmp);
            stats.rhs_evals += 1;
            for i in 0..n {
                self.tmp[i] += self.tmp2[i];
            }
            self.err_lu.solve(&mut self.tmp);
            err = error_norm(&self.tmp, &self.s.y, &self.s.y_new, opts);
        }
        if !err.is_finite() {
            err = f64::INFINITY;
        }
        self.rejected = err > 1.0;
        Attempt::Error(err)
    }
    fn accept<S: OdeSystem + ?Sized>(&mut self, _sys: &S, _stats: &mut Stats) {
        let n = self.s.n;
        self.s.commit(&self.fz[2 * n..3 * n]);
        self.z_old.copy_from_slice(&self.z);
        self.jac_current = false;
    }
    fn prepare_dense<S: OdeSystem + ?Sized>(&mut self, _sys: &S, _stats: &mut Stats) {}
    fn dense(&self, theta: f64, out: &mut [f64]) {
        // Lagrange interpolation through (0, 0), (c_i, z_i) of the increments.
        let n = self.s.n;
        let c = self.c;
        let mut w = [0.0; 3];
        for i in 0..3 {
            let mut l = theta / c[i];
            for j in 0..3 {
                if j != i {
                    l *= (theta - c[j]) / (c[i] - c[j]);
                }
            }
            w[i] = l;
        }
        for k in 0..n {
            out[k] = self.s.y_old[k] + w[0] * self.z_old[k] + w[1] * self.z_old[n + k] + w[2] * self.z_old[2 * n + k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the defining simplifying conditions of a collocation method, B(5) and
    /// C(3): rows of A sum to c, and `sum_j a_ij c_j^(k-1) = c_i^k / k` for k <= 3.
    #[test]
    fn butcher_matrix_satisfies_collocation_conditions() {
        let a = butcher();
        let c = nodes();
        for i in 0..3 {
            for k in 1..=3 {
                let lhs: f64 = (0..3).map(|j| a[i][j] * c[j].powi(k - 1)).sum();
                assert!((lhs - c[i].powi(k) / k as f64).abs() < 1e-15);
            }
        }
    }
}
