//! Levenberg–Marquardt for bounded nonlinear least squares: minimizes the sum of
//! squared residuals `r(x)` over the box of a [`Space`], working in its unit-cube
//! coordinates (so log-scaled parameters are searched in log).
//!
//! The damping follows Nielsen's update (Madsen, Nielsen and Tingleff, *Methods for
//! non-linear least squares problems*, 2004, algorithm 3.16): the gain ratio of actual
//! to predicted decrease scales the damping `mu` smoothly. A trial point outside the
//! box is projected onto it. The Jacobian is by forward differences (stepping inward at
//! an upper bound), its columns evaluated in parallel, in a fixed order, so the result
//! does not depend on the thread count.

use crate::{IdentifyError, Space};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// Residuals of a model against data; `None` if the model cannot be run at `x`
/// (physical parameter values). Must be safe to call from several threads at once.
pub trait Residuals: Sync {
    fn residuals(&self, x: &[f64]) -> Option<Vec<f64>>;
}

impl<F: Fn(&[f64]) -> Option<Vec<f64>> + Sync> Residuals for F {
    fn residuals(&self, x: &[f64]) -> Option<Vec<f64>> {
        self(x)
    }
}

/// Settings (scipy `least_squares` names where they exist).
#[derive(Debug, Clone)]
pub struct LmSettings {
    /// Iterations (Jacobian evaluations) at most.
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than `ftol` times the cost.
    pub ftol: f64,
    /// Stop when the step is below `xtol (|u| + xtol)` in unit-cube coordinates.
    pub xtol: f64,
    /// Stop when the largest gradient component (unit-cube coordinates) is below this.
    pub gtol: f64,
    /// Forward-difference step in unit-cube coordinates. Larger than for a smooth
    /// function: an adaptive integration's output moves by about its tolerance when a
    /// parameter moves, and the difference must stand above that.
    pub diff_step: f64,
}

impl Default for LmSettings {
    fn default() -> Self {
        LmSettings { max_iterations: 100, ftol: 1e-10, xtol: 1e-10, gtol: 1e-12, diff_step: 1e-6 }
    }
}

/// The result of a fit.
#[derive(Debug, Clone)]
pub struct LmResult {
    /// Best parameters (physical values).
    pub x: Vec<f64>,
    /// Sum of squared residuals at `x`.
    pub cost: f64,
    pub residuals: Vec<f64>,
    /// `dr_i / dx_j` at `x` (physical parameters), row-major `residuals x parameters`.
    pub jacobian: Vec<f64>,
    pub iterations: usize,
    /// Residual evaluations, Jacobian columns included.
    pub evaluations: u64,
    /// Why it stopped.
    pub reason: &'static str,
    pub converged: bool,
}

/// Forward-difference Jacobian in unit-cube coordinates, row-major `m x n`.
fn jacobian<R: Residuals>(res: &R, space: &Space, u: &[f64], r: &[f64], h: f64) -> Result<Vec<f64>, IdentifyError> {
    let n = u.len();
    let m = r.len();
    let cols: Vec<Option<(f64, Vec<f64>)>> = (0..n)
        .into_par_iter()
        .map(|j| {
            let mut up = u.to_vec();
            let step = if u[j] + h > 1.0 { -h } else { h };
            up[j] += step;
            res.residuals(&space.from_unit(&up)).map(|rj| (step, rj))
        })
        .collect();
    let mut jac = vec![0.0; m * n];
    for (j, c) in cols.into_iter().enumerate() {
        let (step, rj) = c.ok_or_else(|| {
            IdentifyError::Invalid(format!(
                "the model cannot be run near the point (parameter {})",
                space.params[j].path
            ))
        })?;
        if rj.len() != m {
            return Err(IdentifyError::Invalid("the number of residuals changed with the parameters".into()));
        }
        for i in 0..m {
            jac[i * n + j] = (rj[i] - r[i]) / step;
        }
    }
    Ok(jac)
}

/// Sum of squares.
fn sum_sq(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Minimizes `sum r_i(x)^2` from `x0` (physical values inside the box).
pub fn levenberg_marquardt<R: Residuals>(
    res: &R,
    space: &Space,
    x0: &[f64],
    s: &LmSettings,
) -> Result<LmResult, IdentifyError> {
    let n = space.dim();
    if x0.len() != n {
        return Err(IdentifyError::Invalid(format!("{} start values for {n} parameters", x0.len())));
    }
    let mut u: Vec<f64> = space.to_unit(x0).into_iter().map(|v| v.clamp(0.0, 1.0)).collect();
    let mut r = res
        .residuals(&space.from_unit(&u))
        .ok_or_else(|| IdentifyError::Invalid("the model cannot be run at the start values".into()))?;
    if r.is_empty() || r.iter().any(|v| !v.is_finite()) {
        return Err(IdentifyError::Invalid("the residuals at the start values are empty or not finite".into()));
    }
    let mut evaluations = 1u64;
    let mut f = 0.5 * sum_sq(&r);
    let mut jac = jacobian(res, space, &u, &r, s.diff_step)?;
    evaluations += n as u64;
    let normal = |jac: &[f64], r: &[f64]| {
        let j = DMatrix::from_row_slice(r.len(), n, jac);
        let a = j.transpose() * &j;
        let g = j.transpose() * DVector::from_column_slice(r);
        (a, g)
    };
    let (mut a, mut g) = normal(&jac, &r);
    let mut mu = 1e-3 * (0..n).map(|i| a[(i, i)]).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let mut nu = 2.0;
    let mut iterations = 0;
    let mut reason = "iteration limit";
    let mut converged = false;
    while iterations < s.max_iterations {
        iterations += 1;
        if g.amax() <= s.gtol {
            (reason, converged) = ("gradient below gtol", true);
            break;
        }
        let mut damped = a.clone();
        for i in 0..n {
            damped[(i, i)] += mu;
        }
        let Some(chol) = damped.cholesky() else {
            mu *= nu;
            nu *= 2.0;
            continue;
        };
        let step = chol.solve(&(-&g));
        let u_new: Vec<f64> = (0..n).map(|i| (u[i] + step[i]).clamp(0.0, 1.0)).collect();
        let d = DVector::from_iterator(n, (0..n).map(|i| u_new[i] - u[i]));
        let u_norm = u.iter().map(|v| v * v).sum::<f64>().sqrt();
        if d.norm() <= s.xtol * (u_norm + s.xtol) {
            (reason, converged) = ("step below xtol", true);
            break;
        }
        // Predicted decrease of the linear model, L(0) - L(d) = -g.d - d.A.d / 2.
        let predicted = -g.dot(&d) - 0.5 * d.dot(&(&a * &d));
        let trial = res.residuals(&space.from_unit(&u_new));
        evaluations += 1;
        let f_new = trial.as_ref().filter(|t| t.len() == r.len()).map_or(f64::INFINITY, |t| 0.5 * sum_sq(t));
        let rho = if predicted > 0.0 && f_new.is_finite() { (f - f_new) / predicted } else { -1.0 };
        if rho > 0.0 {
            let decrease = f - f_new;
            u = u_new;
            r = trial.expect("finite cost");
            f = f_new;
            jac = jacobian(res, space, &u, &r, s.diff_step)?;
            evaluations += n as u64;
            (a, g) = normal(&jac, &r);
            mu *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
            nu = 2.0;
            if decrease <= s.ftol * (f + decrease) {
                (reason, converged) = ("cost change below ftol", true);
                break;
            }
        } else {
            mu *= nu;
            nu *= 2.0;
        }
    }
    let x = space.from_unit(&u);
    to_physical(space, &x, &mut jac);
    Ok(LmResult { x, cost: 2.0 * f, residuals: r, jacobian: jac, iterations, evaluations, reason, converged })
}

/// Turns a Jacobian in unit-cube coordinates into one in physical parameters at `x`:
/// `du/dx = 1 / (hi - lo)`, or `1 / (x ln(hi / lo))` for a log-scaled parameter.
fn to_physical(space: &Space, x: &[f64], jac: &mut [f64]) {
    let n = space.dim();
    for (j, p) in space.params.iter().enumerate() {
        let du_dx = if p.log { 1.0 / (x[j] * (p.hi / p.lo).ln()) } else { 1.0 / (p.hi - p.lo) };
        for row in jac.chunks_mut(n) {
            row[j] *= du_dx;
        }
    }
}

/// One column's difference: the span in unit-cube coordinates and the residuals at its
/// low and high ends.
type Difference = (f64, Vec<f64>, Vec<f64>);

/// Central-difference Jacobian in unit-cube coordinates: one-sided at a bound, or
/// where the model cannot be run on one side (a Bouc-Wen exponent below 1).
fn central_jacobian<R: Residuals>(
    res: &R,
    space: &Space,
    u: &[f64],
    r: &[f64],
    h: f64,
) -> Result<Vec<f64>, IdentifyError> {
    let (n, m) = (u.len(), r.len());
    let cols: Vec<Option<Difference>> = (0..n)
        .into_par_iter()
        .map(|j| {
            let (lo, hi) = ((u[j] - h).max(0.0), (u[j] + h).min(1.0));
            let at = |v: f64| {
                let mut p = u.to_vec();
                p[j] = v;
                res.residuals(&space.from_unit(&p))
            };
            match (at(lo), at(hi)) {
                (Some(a), Some(b)) => Some((hi - lo, a, b)),
                (None, Some(b)) => Some((hi - u[j], r.to_vec(), b)),
                (Some(a), None) => Some((u[j] - lo, a, r.to_vec())),
                (None, None) => None,
            }
        })
        .collect();
    let mut jac = vec![0.0; m * n];
    for (j, c) in cols.into_iter().enumerate() {
        let (span, a, b) = c.ok_or_else(|| {
            IdentifyError::Invalid(format!(
                "the model cannot be run near the point (parameter {})",
                space.params[j].path
            ))
        })?;
        if a.len() != m || b.len() != m {
            return Err(IdentifyError::Invalid("the number of residuals changed with the parameters".into()));
        }
        for i in 0..m {
            jac[i * n + j] = (b[i] - a[i]) / span;
        }
    }
    Ok(jac)
}

/// The residuals at `x` (physical values), their central-difference Jacobian in
/// physical parameters (step `diff_step` in unit-cube coordinates) and its relative
/// accuracy, estimated by comparing with the differences at half the step (the largest
/// column change over the largest column): a model integrated at a tolerance has a
/// Jacobian no better than about `rtol / diff_step`, and the identifiability report
/// must not read more into it (run the residuals at a tight tolerance for the report).
pub fn jacobian_at<R: Residuals>(
    res: &R,
    space: &Space,
    x: &[f64],
    diff_step: f64,
) -> Result<(Vec<f64>, Vec<f64>, f64), IdentifyError> {
    let u: Vec<f64> = space.to_unit(x).into_iter().map(|v| v.clamp(0.0, 1.0)).collect();
    let x = space.from_unit(&u);
    let r = res.residuals(&x).ok_or_else(|| IdentifyError::Invalid("the model cannot be run at the point".into()))?;
    let jac = central_jacobian(res, space, &u, &r, diff_step)?;
    let half = central_jacobian(res, space, &u, &r, 0.5 * diff_step)?;
    let n = u.len();
    let (mut d_max, mut a_max) = (0.0f64, 0.0f64);
    for j in 0..n {
        let (mut d, mut a) = (0.0, 0.0);
        for (row, hrow) in jac.chunks(n).zip(half.chunks(n)) {
            d += (row[j] - hrow[j]).powi(2);
            a += row[j].powi(2);
        }
        d_max = d_max.max(d.sqrt());
        a_max = a_max.max(a.sqrt());
    }
    let accuracy = if a_max > 0.0 { d_max / a_max } else { 0.0 };
    let mut jac = jac;
    to_physical(space, &x, &mut jac);
    Ok((r, jac, accuracy))
}
