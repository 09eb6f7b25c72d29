//! Lyapunov exponents of discrete maps `x_{k+1} = F(x_k)` (per iteration), by the same
//! QR re-orthonormalization as for flows, at every iteration.

use crate::lyapunov::gram_schmidt;
use crate::DynamicsError;

/// A discrete map with its Jacobian.
pub trait Map {
    fn dim(&self) -> usize;
    /// Writes `F(x)` into `out`.
    fn step(&self, x: &[f64], out: &mut [f64]);
    /// Writes `dF/dx` at `x` into `jac`, row-major.
    fn jacobian(&self, x: &[f64], jac: &mut [f64]);
}

/// All exponents of `map` (per iteration) from `x0`, after `transient` iterations,
/// averaged over `iterations`.
pub fn map_spectrum<M: Map>(
    map: &M,
    x0: &[f64],
    transient: usize,
    iterations: usize,
) -> Result<Vec<f64>, DynamicsError> {
    let n = map.dim();
    if iterations == 0 {
        return Err(DynamicsError::Invalid("iterations must be > 0".into()));
    }
    let mut x = x0.to_vec();
    let mut next = vec![0.0; n];
    for _ in 0..transient {
        map.step(&x, &mut next);
        std::mem::swap(&mut x, &mut next);
    }
    let mut q = vec![0.0; n * n];
    for c in 0..n {
        q[c * n + c] = 1.0;
    }
    let mut jac = vec![0.0; n * n];
    let mut moved = vec![0.0; n * n];
    let mut sums = vec![0.0; n];
    for _ in 0..iterations {
        map.jacobian(&x, &mut jac);
        for c in 0..n {
            for r in 0..n {
                moved[c * n + r] = (0..n).map(|j| jac[r * n + j] * q[c * n + j]).sum();
            }
        }
        let d = gram_schmidt(&mut moved, n, n);
        std::mem::swap(&mut q, &mut moved);
        for c in 0..n {
            sums[c] += d[c].ln();
        }
        map.step(&x, &mut next);
        std::mem::swap(&mut x, &mut next);
        if x.iter().any(|v| !v.is_finite()) {
            return Err(DynamicsError::Invalid("the orbit diverged".into()));
        }
    }
    Ok(sums.into_iter().map(|s| s / iterations as f64).collect())
}
