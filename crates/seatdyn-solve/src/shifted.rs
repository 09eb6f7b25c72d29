//! The Newton matrices `s I - J` of the implicit method, for one real shift and one
//! complex shift, condensed on kinematic rows.
//!
//! A mechanical model's position rows read `dx/dt = v`: their Jacobian row is a single
//! 1 in the column of the velocity. Eliminating those positions (Hairer and Wanner's
//! second-order option of RADAU5, `M1 > 0`) leaves systems of the other states only:
//! for a model of masses half the size, an eighth of the factorization work.

use crate::linalg::{ComplexLu, Lu};

/// `s I - J` for a real `s` and a complex `s`, factored on the non-kinematic states.
pub(crate) struct ShiftedJacobian {
    n: usize,
    /// For each state, the column of its single unit Jacobian entry if its row is
    /// kinematic (`dx_i/dt = y_j`, row `j` not kinematic itself).
    kinematic: Vec<Option<usize>>,
    /// Scratch for the structure found at the latest factorization.
    candidate: Vec<Option<usize>>,
    /// The other states, and each state's position among them.
    rest: Vec<usize>,
    index: Vec<usize>,
    /// `J[r][p]` for rest rows `r` and kinematic columns `p` (row-major, `rest x n`).
    coupling: Vec<f64>,
    real: Lu,
    complex: ComplexLu,
    /// The shifts factored.
    s_real: f64,
    s_complex: (f64, f64),
    /// Scratch for the reduced right-hand sides.
    br: Vec<f64>,
    bi: Vec<f64>,
}

impl ShiftedJacobian {
    pub(crate) fn new(n: usize) -> ShiftedJacobian {
        ShiftedJacobian {
            n,
            kinematic: vec![None; n],
            candidate: Vec::with_capacity(n),
            rest: (0..n).collect(),
            index: (0..n).collect(),
            coupling: vec![0.0; n * n],
            real: Lu::new(n),
            complex: ComplexLu::new(n),
            s_real: 0.0,
            s_complex: (0.0, 0.0),
            br: vec![0.0; n],
            bi: vec![0.0; n],
        }
    }

    /// Finds the kinematic rows of `jac` (row-major `n x n`); storage is resized when
    /// the structure changes.
    fn detect(&mut self, jac: &[f64]) {
        let n = self.n;
        let unit_column = |i: usize| {
            let row = &jac[i * n..(i + 1) * n];
            let mut col = None;
            for (j, &v) in row.iter().enumerate() {
                if v == 0.0 {
                    continue;
                }
                if v != 1.0 || col.is_some() || j == i {
                    return None;
                }
                col = Some(j);
            }
            col
        };
        // Into a kept buffer: this runs at every factorization.
        let mut kin = std::mem::take(&mut self.candidate);
        kin.clear();
        kin.extend((0..n).map(unit_column));
        // A kinematic row must point at a state that is eliminated last, not at another
        // kinematic one.
        for i in 0..n {
            if let Some(j) = kin[i] {
                if kin[j].is_some() {
                    kin[i] = None;
                }
            }
        }
        if kin == self.kinematic {
            self.candidate = kin;
        } else {
            self.candidate = std::mem::replace(&mut self.kinematic, kin);
            self.rest = (0..n).filter(|&i| self.kinematic[i].is_none()).collect();
            let m = self.rest.len();
            self.index = vec![usize::MAX; n];
            for (k, &r) in self.rest.iter().enumerate() {
                self.index[r] = k;
            }
            self.real = Lu::new(m);
            self.complex = ComplexLu::new(m);
            self.coupling = vec![0.0; m * n];
        }
    }

    /// Factors `s_real I - J` and `(s_complex.0 + i s_complex.1) I - J`. Returns false
    /// if either is singular.
    pub(crate) fn factor(&mut self, jac: &[f64], s_real: f64, s_complex: (f64, f64)) -> bool {
        self.detect(jac);
        let n = self.n;
        let m = self.rest.len();
        self.s_real = s_real;
        self.s_complex = s_complex;
        for (k, &r) in self.rest.iter().enumerate() {
            for p in 0..n {
                self.coupling[k * n + p] = if self.kinematic[p].is_some() { jac[r * n + p] } else { 0.0 };
            }
        }
        // 1 / s for the complex shift.
        let (sr, si) = s_complex;
        let d = sr * sr + si * si;
        let (ir, ii) = (sr / d, -si / d);
        let a = self.real.matrix_mut();
        let (cre, cim) = self.complex.matrix_mut();
        for (k, &r) in self.rest.iter().enumerate() {
            for (l, &c) in self.rest.iter().enumerate() {
                let v = -jac[r * n + c];
                a[k * m + l] = v;
                cre[k * m + l] = v;
                cim[k * m + l] = 0.0;
            }
            a[k * m + k] += s_real;
            cre[k * m + k] += sr;
            cim[k * m + k] += si;
            // Eliminated positions: x_p = (b_p + y_c) / s adds -J[r][p] / s to column c.
            for p in 0..n {
                if let Some(c) = self.kinematic[p] {
                    let j = jac[r * n + p];
                    if j != 0.0 {
                        let l = self.index[c];
                        a[k * m + l] -= j / s_real;
                        cre[k * m + l] -= j * ir;
                        cim[k * m + l] -= j * ii;
                    }
                }
            }
        }
        self.real.factor() && self.complex.factor()
    }

    /// Solves `(s_real I - J) x = b` in place.
    pub(crate) fn solve_real(&mut self, b: &mut [f64]) {
        let n = self.n;
        let inv = 1.0 / self.s_real;
        for (k, &r) in self.rest.iter().enumerate() {
            let mut v = 0.0;
            for (&j, &bp) in self.coupling[k * n..(k + 1) * n].iter().zip(&b[..n]) {
                v += j * bp;
            }
            self.br[k] = b[r] + v * inv;
        }
        let m = self.rest.len();
        self.real.solve(&mut self.br[..m]);
        for (k, &r) in self.rest.iter().enumerate() {
            b[r] = self.br[k];
        }
        for p in 0..n {
            if let Some(c) = self.kinematic[p] {
                b[p] = (b[p] + b[c]) * inv;
            }
        }
    }

    /// Solves `(s_complex I - J) x = b` in place, `b = br + i bi`.
    pub(crate) fn solve_complex(&mut self, br: &mut [f64], bi: &mut [f64]) {
        let n = self.n;
        let (sr, si) = self.s_complex;
        let d = sr * sr + si * si;
        let (ir, ii) = (sr / d, -si / d);
        for (k, &r) in self.rest.iter().enumerate() {
            // + sum_p J[r][p] b_p / s
            let (mut qr, mut qi) = (0.0, 0.0);
            for ((&j, &pr), &pi) in self.coupling[k * n..(k + 1) * n].iter().zip(&br[..n]).zip(&bi[..n]) {
                qr += j * pr;
                qi += j * pi;
            }
            self.br[k] = br[r] + qr * ir - qi * ii;
            self.bi[k] = bi[r] + qr * ii + qi * ir;
        }
        let m = self.rest.len();
        self.complex.solve(&mut self.br[..m], &mut self.bi[..m]);
        for (k, &r) in self.rest.iter().enumerate() {
            br[r] = self.br[k];
            bi[r] = self.bi[k];
        }
        for p in 0..n {
            if let Some(c) = self.kinematic[p] {
                let (xr, xi) = (br[p] + br[c], bi[p] + bi[c]);
                br[p] = xr * ir - xi * ii;
                bi[p] = xr * ii + xi * ir;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: direct products. For a Jacobian with kinematic rows (a two-mass
    /// chain plus one internal state) and for one without, `(s I - J) x` of the solution
    /// returns the right-hand side, for the real and the complex shift.
    #[test]
    fn condensed_solves_match_the_full_system() {
        // States: x1, x2, v1, v2, r (an internal state).
        let full = [
            0.0, 0.0, 1.0, 0.0, 0.0, //
            0.0, 0.0, 0.0, 1.0, 0.0, //
            -3.0, 2.0, -0.4, 0.3, 1.5, //
            2.0, -5.0, 0.3, -0.9, 0.0, //
            0.7, 0.0, -2.0, 0.0, -8.0,
        ];
        let dense: Vec<f64> = (0..25).map(|k| ((k * 7 % 11) as f64 - 5.0) * 0.3).collect();
        for jac in [&full[..], &dense[..]] {
            let n = 5;
            let mut sj = ShiftedJacobian::new(n);
            let (s_real, s_c) = (3.6, (2.7, -3.05));
            assert!(sj.factor(jac, s_real, s_c));
            let b: Vec<f64> = (0..n).map(|k| 1.0 + k as f64 * 0.5).collect();
            let mut x = b.clone();
            sj.solve_real(&mut x);
            for i in 0..n {
                let ax: f64 = (0..n).map(|j| (if i == j { s_real } else { 0.0 } - jac[i * n + j]) * x[j]).sum();
                assert!((ax - b[i]).abs() < 1e-12, "real row {i}: {ax} vs {}", b[i]);
            }
            let bi: Vec<f64> = (0..n).map(|k| 0.25 - k as f64 * 0.1).collect();
            let (mut xr, mut xi) = (b.clone(), bi.clone());
            sj.solve_complex(&mut xr, &mut xi);
            for i in 0..n {
                let (mut ar, mut ai) = (0.0, 0.0);
                for j in 0..n {
                    let (mr, mi) =
                        (if i == j { s_c.0 } else { 0.0 } - jac[i * n + j], if i == j { s_c.1 } else { 0.0 });
                    ar += mr * xr[j] - mi * xi[j];
                    ai += mr * xi[j] + mi * xr[j];
                }
                assert!((ar - b[i]).abs() < 1e-12 && (ai - bi[i]).abs() < 1e-12, "complex row {i}");
            }
        }
        let mut sj = ShiftedJacobian::new(5);
        sj.detect(&full);
        assert_eq!(sj.rest, vec![2, 3, 4], "x1 and x2 are eliminated");
    }
}
