//! The assembled tangent: a compressed-column pattern built once from the element
//! connectivity, a scatter table from element entries to matrix values, and a direct
//! solver (faer's supernodal Cholesky; LU when the tangent is not positive definite)
//! whose symbolic factorization is computed once and reused for every solve.

use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Llt, Lu, SymbolicLlt, SymbolicLu};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, Side};

/// A square sparse matrix with a fixed pattern.
pub struct Pattern {
    pub n: usize,
    matrix: SparseColMat<usize, f64>,
    llt: Option<SymbolicLlt<usize>>,
    lu: Option<SymbolicLu<usize>>,
    factor: Option<Factor>,
}

/// The numeric factorization of the values at the last [`Pattern::factorize`].
// One factorization is held at a time; boxing the larger LU would buy nothing.
#[allow(clippy::large_enum_variant)]
enum Factor {
    Llt(Llt<usize, f64>),
    Lu(Lu<usize, f64>),
}

/// Why a linear solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveFailure {
    #[error(
        "the tangent stiffness is singular (the cushion is not held against rigid motion, or an element collapsed)"
    )]
    Singular,
}

impl Pattern {
    /// The pattern of all `(row, col)` pairs given (duplicates allowed).
    pub fn new(n: usize, mut pairs: Vec<(usize, usize)>) -> Pattern {
        // Column-major order.
        pairs.sort_unstable_by_key(|&(r, c)| (c, r));
        pairs.dedup();
        let mut col_ptr = vec![0usize; n + 1];
        let mut rows = Vec::with_capacity(pairs.len());
        for &(r, c) in &pairs {
            col_ptr[c + 1] += 1;
            rows.push(r);
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, rows);
        let nnz = pairs.len();
        Pattern { n, matrix: SparseColMat::new(symbolic, vec![0.0; nnz]), llt: None, lu: None, factor: None }
    }

    /// Position of entry `(row, col)` in the value array, if it is in the pattern.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let sym = self.matrix.symbolic();
        let start = sym.col_ptr()[col];
        let rows = &sym.row_idx()[start..sym.col_ptr()[col + 1]];
        rows.binary_search(&row).ok().map(|k| start + k)
    }

    pub fn nnz(&self) -> usize {
        self.matrix.symbolic().row_idx().len()
    }

    pub fn values(&self) -> &[f64] {
        self.matrix.val()
    }

    pub fn values_mut(&mut self) -> &mut [f64] {
        self.matrix.val_mut()
    }

    /// Factorizes the current values (Cholesky; LU from then on if they are not
    /// positive definite).
    pub fn factorize(&mut self) -> Result<(), SolveFailure> {
        self.factor = None;
        if self.lu.is_none() {
            if self.llt.is_none() {
                self.llt = Some(
                    SymbolicLlt::try_new(self.matrix.symbolic(), Side::Lower).map_err(|_| SolveFailure::Singular)?,
                );
            }
            let symbolic = self.llt.clone().expect("set above");
            if let Ok(f) = Llt::try_new_with_symbolic(symbolic, self.matrix.as_ref(), Side::Lower) {
                self.factor = Some(Factor::Llt(f));
                return Ok(());
            }
            // Not positive definite (a buckling foam): LU for the rest of the run.
            self.lu = Some(SymbolicLu::try_new(self.matrix.symbolic()).map_err(|_| SolveFailure::Singular)?);
        }
        let symbolic = self.lu.clone().expect("set above");
        let f = Lu::try_new_with_symbolic(symbolic, self.matrix.as_ref()).map_err(|_| SolveFailure::Singular)?;
        self.factor = Some(Factor::Lu(f));
        Ok(())
    }

    /// Solves with the last factorization, `b` becoming `x`.
    pub fn solve(&self, b: &mut [f64]) -> Result<(), SolveFailure> {
        let n = b.len();
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        match &self.factor {
            Some(Factor::Llt(f)) => f.solve_in_place_with_conj(Conj::No, rhs),
            Some(Factor::Lu(f)) => f.solve_in_place_with_conj(Conj::No, rhs),
            None => return Err(SolveFailure::Singular),
        }
        finite(b)
    }
}

fn finite(b: &[f64]) -> Result<(), SolveFailure> {
    if b.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(SolveFailure::Singular)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_spd_and_indefinite_systems() {
        // Reference: the tridiagonal (2, -1) system with b = 1 has x_i = i (n + 1 - i) / 2.
        let n: usize = 6;
        let mut pairs = Vec::new();
        for i in 0..n {
            for j in i.saturating_sub(1)..(i + 2).min(n) {
                pairs.push((i, j));
            }
        }
        let mut p = Pattern::new(n, pairs.clone());
        for i in 0..n {
            for j in i.saturating_sub(1)..(i + 2).min(n) {
                let k = p.position(i, j).unwrap();
                p.values_mut()[k] = if i == j { 2.0 } else { -1.0 };
            }
        }
        let mut b = vec![1.0; n];
        p.factorize().unwrap();
        p.solve(&mut b).unwrap();
        for (i, x) in b.iter().enumerate() {
            let k = (i + 1) as f64;
            assert!((x - k * (n as f64 + 1.0 - k) / 2.0).abs() < 1e-12);
        }
        // Negate one diagonal: indefinite, LU path; check the residual.
        let k = p.position(0, 0).unwrap();
        p.values_mut()[k] = -2.0;
        let mut x = vec![1.0; n];
        p.factorize().unwrap();
        p.solve(&mut x).unwrap();
        let r0 = -2.0 * x[0] - x[1];
        assert!((r0 - 1.0).abs() < 1e-12);
        assert!(p.position(0, 3).is_none());
    }
}
