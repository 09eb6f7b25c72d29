//! Dense LU factorization with partial pivoting for the small matrices of lumped models
//! (at most a few dozen states), real and complex. Written here rather than taken from a
//! crate so that the implicit solver factors in place, in preallocated storage, with no
//! allocation per step.

/// The row `i >= k` of largest `magnitude(i)` (partial pivoting), or `None` if the
/// column is zero or not finite.
fn pivot(k: usize, n: usize, magnitude: impl Fn(usize) -> f64) -> Option<usize> {
    let (mut p, mut best) = (k, magnitude(k));
    for i in (k + 1)..n {
        let v = magnitude(i);
        if v > best {
            best = v;
            p = i;
        }
    }
    (best != 0.0 && best.is_finite()).then_some(p)
}

/// An LU factorization `P A = L U` stored in place (unit lower triangle implied).
#[derive(Debug, Clone)]
pub struct Lu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
    /// Reciprocals of U's diagonal (the substitutions multiply instead of divide).
    inv_diag: Vec<f64>,
}

impl Lu {
    /// Storage for an `n` by `n` factorization.
    pub fn new(n: usize) -> Lu {
        Lu { n, a: vec![0.0; n * n], piv: vec![0; n], inv_diag: vec![0.0; n] }
    }

    /// The matrix to be factored, row-major; fill it, then call [`Lu::factor`].
    pub fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.a
    }

    /// Factors the matrix in place. Returns false if it is singular to working precision.
    pub fn factor(&mut self) -> bool {
        let n = self.n;
        let a = &mut self.a;
        for k in 0..n {
            let Some(p) = pivot(k, n, |i| a[i * n + k].abs()) else { return false };
            self.piv[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
            }
            let inv = 1.0 / a[k * n + k];
            self.inv_diag[k] = inv;
            for i in (k + 1)..n {
                let l = a[i * n + k] * inv;
                a[i * n + k] = l;
                if l != 0.0 {
                    for j in (k + 1)..n {
                        a[i * n + j] -= l * a[k * n + j];
                    }
                }
            }
        }
        true
    }

    /// Solves `A x = b` in place (`b` becomes `x`) with the stored factors.
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            b.swap(k, self.piv[k]);
        }
        // Column-oriented (axpy) substitutions: the updates of different rows are
        // independent, so the dependency chain is n operations long, not n^2 / 2.
        for j in 0..n {
            let bj = b[j];
            if bj != 0.0 {
                for i in (j + 1)..n {
                    b[i] -= a[i * n + j] * bj;
                }
            }
        }
        for j in (0..n).rev() {
            let bj = b[j] * self.inv_diag[j];
            b[j] = bj;
            if bj != 0.0 {
                for i in 0..j {
                    b[i] -= a[i * n + j] * bj;
                }
            }
        }
    }
}

/// A complex LU factorization `P A = L U` in place, real and imaginary parts stored
/// apart (the Radau IIA complex stage system `(mu/h I - J) x = b`).
#[derive(Debug, Clone)]
pub struct ComplexLu {
    n: usize,
    re: Vec<f64>,
    im: Vec<f64>,
    piv: Vec<usize>,
    /// Reciprocals of U's diagonal, (real, imaginary).
    inv_diag: Vec<(f64, f64)>,
}

impl ComplexLu {
    /// Storage for an `n` by `n` factorization.
    pub fn new(n: usize) -> ComplexLu {
        ComplexLu { n, re: vec![0.0; n * n], im: vec![0.0; n * n], piv: vec![0; n], inv_diag: vec![(0.0, 0.0); n] }
    }

    /// The matrix to be factored, row-major, as (real, imaginary) parts.
    pub fn matrix_mut(&mut self) -> (&mut [f64], &mut [f64]) {
        (&mut self.re, &mut self.im)
    }

    /// Factors the matrix in place. Returns false if it is singular to working precision.
    pub fn factor(&mut self) -> bool {
        let n = self.n;
        let (re, im) = (&mut self.re, &mut self.im);
        for k in 0..n {
            let Some(p) = pivot(k, n, |i| re[i * n + k].powi(2) + im[i * n + k].powi(2)) else { return false };
            self.piv[k] = p;
            if p != k {
                for j in 0..n {
                    re.swap(k * n + j, p * n + j);
                    im.swap(k * n + j, p * n + j);
                }
            }
            // 1 / pivot
            let (pr, pi) = (re[k * n + k], im[k * n + k]);
            let d = pr * pr + pi * pi;
            let (ir, ii) = (pr / d, -pi / d);
            self.inv_diag[k] = (ir, ii);
            for i in (k + 1)..n {
                let (ar, ai) = (re[i * n + k], im[i * n + k]);
                let (lr, li) = (ar * ir - ai * ii, ar * ii + ai * ir);
                re[i * n + k] = lr;
                im[i * n + k] = li;
                if lr != 0.0 || li != 0.0 {
                    for j in (k + 1)..n {
                        let (ur, ui) = (re[k * n + j], im[k * n + j]);
                        re[i * n + j] -= lr * ur - li * ui;
                        im[i * n + j] -= lr * ui + li * ur;
                    }
                }
            }
        }
        true
    }

    /// Solves `A x = b` in place (`b = br + i bi` becomes `x`) with the stored factors.
    pub fn solve(&self, br: &mut [f64], bi: &mut [f64]) {
        let n = self.n;
        let (re, im) = (&self.re, &self.im);
        for k in 0..n {
            br.swap(k, self.piv[k]);
            bi.swap(k, self.piv[k]);
        }
        // Column-oriented substitutions, as in [`Lu::solve`].
        for j in 0..n {
            let (xr, xi) = (br[j], bi[j]);
            for i in (j + 1)..n {
                let (lr, li) = (re[i * n + j], im[i * n + j]);
                br[i] -= lr * xr - li * xi;
                bi[i] -= lr * xi + li * xr;
            }
        }
        for j in (0..n).rev() {
            let (ir, ii) = self.inv_diag[j];
            let (sr, si) = (br[j], bi[j]);
            let (xr, xi) = (sr * ir - si * ii, sr * ii + si * ir);
            br[j] = xr;
            bi[j] = xi;
            for i in 0..j {
                let (ur, ui) = (re[i * n + j], im[i * n + j]);
                br[i] -= ur * xr - ui * xi;
                bi[i] -= ur * xi + ui * xr;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: a hand-checkable 3x3 system needing a row swap, solution (1, -2, 3).
    #[test]
    fn solves_pivoted_system() {
        let m = [0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 4.0, -1.0, 2.0];
        let x = [1.0, -2.0, 3.0];
        let mut b = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                b[i] += m[i * 3 + j] * x[j];
            }
        }
        let mut lu = Lu::new(3);
        lu.matrix_mut().copy_from_slice(&m);
        assert!(lu.factor());
        lu.solve(&mut b);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
    }

    /// Reference: a complex 3x3 system needing a row swap, built from a chosen solution;
    /// the product is formed by hand-written complex arithmetic independent of the solver.
    #[test]
    fn solves_pivoted_complex_system() {
        let mr = [0.0, 2.0, 1.0, 1.0, 1.0, -1.0, 4.0, -1.0, 2.0];
        let mi = [0.0, -1.0, 0.5, 3.0, 0.0, 1.0, -2.0, 0.0, 1.0];
        let (xr, xi) = ([1.0, -2.0, 3.0], [0.5, 0.0, -1.5]);
        let (mut br, mut bi) = ([0.0; 3], [0.0; 3]);
        for i in 0..3 {
            for j in 0..3 {
                br[i] += mr[i * 3 + j] * xr[j] - mi[i * 3 + j] * xi[j];
                bi[i] += mr[i * 3 + j] * xi[j] + mi[i * 3 + j] * xr[j];
            }
        }
        let mut lu = ComplexLu::new(3);
        let (a, b) = lu.matrix_mut();
        a.copy_from_slice(&mr);
        b.copy_from_slice(&mi);
        assert!(lu.factor());
        lu.solve(&mut br, &mut bi);
        for i in 0..3 {
            assert!((br[i] - xr[i]).abs() < 1e-14 && (bi[i] - xi[i]).abs() < 1e-14, "{i}");
        }
    }

    #[test]
    fn reports_singular() {
        let mut lu = Lu::new(2);
        lu.matrix_mut().copy_from_slice(&[1.0, 2.0, 2.0, 4.0]);
        assert!(!lu.factor());
    }
}
