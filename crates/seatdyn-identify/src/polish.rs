//! Nelder–Mead polish of a global optimizer's best point, with scipy's
//! `minimize(method="Nelder-Mead")` defaults: reflection 1, expansion 2, contraction
//! 0.5, shrink 0.5, a start simplex stretched 5 % along each coordinate (0.00025 for a
//! zero coordinate), and the stopping rule "every vertex within `xatol` of the best in
//! every coordinate and every cost within `fatol` of the best".
//!
//! It works on the unit-cube coordinates of the [`Space`] (so log-scaled parameters are
//! polished in log), and vertices are clipped to the bounds as scipy does with bounds.
//! The search is sequential and deterministic: no thread-count dependence.

use crate::{Objective, Space};

/// Settings; `Default` is scipy's (with `maxiter` = 200 x N).
#[derive(Debug, Clone, PartialEq)]
pub struct PolishSettings {
    /// Tolerance on the vertices, unit-cube coordinates.
    pub xatol: f64,
    /// Tolerance on the costs.
    pub fatol: f64,
    /// Iterations at most; `None` for 200 x N.
    pub max_iterations: Option<usize>,
}

impl Default for PolishSettings {
    fn default() -> Self {
        PolishSettings { xatol: 1e-4, fatol: 1e-4, max_iterations: None }
    }
}

/// The polished point.
#[derive(Debug, Clone, PartialEq)]
pub struct Polished {
    /// Physical values.
    pub x: Vec<f64>,
    pub cost: f64,
    pub iterations: usize,
    pub evaluations: u64,
    /// True when the tolerances were met (false: iteration limit).
    pub converged: bool,
}

fn clip(u: &mut [f64]) {
    for v in u {
        *v = v.clamp(0.0, 1.0);
    }
}

/// Polishes `x0` (physical values) by Nelder–Mead.
pub fn nelder_mead<O: Objective>(obj: &O, space: &Space, x0: &[f64], s: &PolishSettings) -> Polished {
    let n = space.dim();
    let mut evaluations = 0u64;
    let mut f = |u: &[f64]| {
        evaluations += 1;
        let c = obj.cost(&space.from_unit(u));
        if c.is_nan() {
            f64::INFINITY
        } else {
            c
        }
    };
    let start = space.to_unit(x0);
    let mut simplex = vec![start.clone()];
    for j in 0..n {
        let mut v = start.clone();
        v[j] = if v[j] != 0.0 { v[j] * 1.05 } else { 0.00025 };
        clip(&mut v);
        simplex.push(v);
    }
    let mut costs: Vec<f64> = simplex.iter().map(|v| f(v)).collect();
    let max_iterations = s.max_iterations.unwrap_or(200 * n);
    let mut iterations = 0;
    let mut converged = false;
    let order = |simplex: &mut Vec<Vec<f64>>, costs: &mut Vec<f64>| {
        let mut idx: Vec<usize> = (0..costs.len()).collect();
        idx.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
        *simplex = idx.iter().map(|&k| simplex[k].clone()).collect();
        *costs = idx.iter().map(|&k| costs[k]).collect();
    };
    order(&mut simplex, &mut costs);
    // A requested stop ends the search; its caller refuses the result.
    while iterations < max_iterations && !seatdyn_solve::cancel::requested() {
        let x_spread =
            simplex[1..].iter().flat_map(|v| v.iter().zip(&simplex[0]).map(|(a, b)| (a - b).abs())).fold(0.0, f64::max);
        let f_spread = costs[1..].iter().map(|c| (c - costs[0]).abs()).fold(0.0, f64::max);
        if x_spread <= s.xatol && f_spread <= s.fatol {
            converged = true;
            break;
        }
        iterations += 1;
        let centroid: Vec<f64> = (0..n).map(|j| simplex[..n].iter().map(|v| v[j]).sum::<f64>() / n as f64).collect();
        let along = |t: f64| -> Vec<f64> {
            let mut v: Vec<f64> = centroid.iter().zip(&simplex[n]).map(|(c, w)| c + t * (c - w)).collect();
            clip(&mut v);
            v
        };
        let xr = along(1.0);
        let fr = f(&xr);
        let mut shrink = false;
        if fr < costs[0] {
            let xe = along(2.0);
            let fe = f(&xe);
            (simplex[n], costs[n]) = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < costs[n - 1] {
            (simplex[n], costs[n]) = (xr, fr);
        } else if fr < costs[n] {
            let xc = along(0.5);
            let fc = f(&xc);
            if fc <= fr {
                (simplex[n], costs[n]) = (xc, fc);
            } else {
                shrink = true;
            }
        } else {
            let xcc = along(-0.5);
            let fcc = f(&xcc);
            if fcc < costs[n] {
                (simplex[n], costs[n]) = (xcc, fcc);
            } else {
                shrink = true;
            }
        }
        if shrink {
            for k in 1..=n {
                let v: Vec<f64> = simplex[0].iter().zip(&simplex[k]).map(|(b, w)| b + 0.5 * (w - b)).collect();
                costs[k] = f(&v);
                simplex[k] = v;
            }
        }
        order(&mut simplex, &mut costs);
    }
    Polished { x: space.from_unit(&simplex[0]), cost: costs[0], iterations, evaluations, converged }
}
