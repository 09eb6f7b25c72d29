//! CMA-ES with pycma's default strategy parameters (Hansen, *The CMA evolution
//! strategy: a tutorial*, 2016, table 1, with negative ("active") weights as pycma
//! uses by default): population `4 + floor(3 ln n)`, recombination weights
//! `ln((lambda + 1) / 2) - ln i`, cumulation and learning rates of the tutorial,
//! cumulative step-size adaptation. The search runs in the unit cube of the
//! [`Space`]; points outside it are mapped back by pycma's smooth boundary transform
//! ([`bound_transform`]: the identity inside, quadratic shoulders near the bounds,
//! periodic beyond), so the strategy sees a smooth function.
//!
//! Each generation's samples come from a random stream of the seed and the
//! generation alone and are evaluated in parallel: results are identical on any thread
//! count, and a run resumed from the checkpoint finishes bit for bit as an
//! uninterrupted one.

use crate::run::{
    best_index, evaluate, limit_reached, rng_for, run_generations, Close, Generations, HistoryPoint, Outcome, Progress,
};
use crate::{IdentifyError, Objective, Space};
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Settings; `Default` is pycma's (with `sigma0` 0.3 of every parameter's range).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CmaSettings {
    /// Initial step size in unit-cube coordinates.
    pub sigma0: f64,
    /// Population size (`None`: `4 + floor(3 ln n)`).
    pub popsize: Option<usize>,
    /// `None`: pycma's `100 + 150 (n + 3)^2 / sqrt(popsize)`.
    pub max_generations: Option<usize>,
    /// Stop when the best costs of the last `10 + 30 n / popsize` generations and the
    /// current population's costs all lie within `tolfun`.
    pub tolfun: f64,
    /// Stop when `sigma max(sqrt(C_ii), |p_c|_i)` falls below this (unit cube).
    pub tolx: f64,
    pub seed: u64,
    pub target: Option<f64>,
    pub stall_generations: Option<usize>,
}

impl Default for CmaSettings {
    fn default() -> Self {
        CmaSettings {
            sigma0: 0.3,
            popsize: None,
            max_generations: None,
            tolfun: 1e-11,
            tolx: 1e-11,
            seed: 1,
            target: None,
            stall_generations: None,
        }
    }
}

/// pycma's `BoundTransform` for `[lo, hi]`: the identity on `[lo + a, hi - a]`,
/// quadratic shoulders `lo + (x - (lo - a))^2 / (4a)` (and mirrored) within `a` of the
/// bounds, continued periodically outside. `a = min((hi - lo) / 2, (1 + |lo|) / 20)`
/// as pycma chooses (0.05 for the unit interval).
pub fn bound_transform(x: f64, lo: f64, hi: f64) -> f64 {
    let a = ((hi - lo) / 2.0).min((1.0 + lo.abs()) / 20.0);
    let (l, u) = (lo - a, hi + a);
    let period = 2.0 * (u - l);
    let mut y = (x - l).rem_euclid(period) + l;
    if y > u {
        y = 2.0 * u - y;
    }
    if y < lo + a {
        lo + (y - l).powi(2) / (4.0 * a)
    } else if y > hi - a {
        hi - (y - u).powi(2) / (4.0 * a)
    } else {
        y
    }
}

/// The strategy parameters of the tutorial for dimension `n` and population `lambda`.
struct Strategy {
    mu: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
}

impl Strategy {
    fn new(n: usize, lambda: usize) -> Strategy {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=lambda).map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln()).collect();
        let pos: f64 = raw.iter().filter(|w| **w > 0.0).sum();
        let neg: f64 = raw.iter().filter(|w| **w < 0.0).map(|w| -w).sum();
        let mu_eff = pos * pos / raw.iter().filter(|w| **w > 0.0).map(|w| w * w).sum::<f64>();
        let mu_eff_neg =
            neg * neg / raw.iter().filter(|w| **w < 0.0).map(|w| w * w).sum::<f64>().max(f64::MIN_POSITIVE);
        let alpha_cov = 2.0;
        let c_1 = alpha_cov / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu = (1.0 - c_1)
            .min(alpha_cov * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + alpha_cov * mu_eff / 2.0));
        let alpha_mu_neg = 1.0 + c_1 / c_mu;
        let alpha_mu_eff_neg = 1.0 + 2.0 * mu_eff_neg / (mu_eff + 2.0);
        let alpha_posdef_neg = (1.0 - c_1 - c_mu) / (nf * c_mu);
        let neg_scale = alpha_mu_neg.min(alpha_mu_eff_neg).min(alpha_posdef_neg) / neg.max(f64::MIN_POSITIVE);
        let weights = raw.iter().map(|w| if *w >= 0.0 { w / pos } else { w * neg_scale }).collect();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Strategy { mu, weights, mu_eff, c_sigma, d_sigma, c_c, c_1, c_mu, chi_n }
    }
}

/// The state written to the checkpoint after every generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct State {
    space: Space,
    settings: CmaSettings,
    generation: usize,
    /// Distribution mean (internal coordinates: the unit cube, unbounded), step size,
    /// covariance (row-major), evolution paths.
    mean: Vec<f64>,
    sigma: f64,
    cov: Vec<f64>,
    p_sigma: Vec<f64>,
    p_c: Vec<f64>,
    /// Best point seen (unit cube, after the transform) and its cost.
    best_u: Vec<f64>,
    best_cost: f64,
    /// The last generation's costs.
    costs: Vec<f64>,
    evaluations: u64,
    history: Vec<HistoryPoint>,
    stalled: usize,
}

/// Standard normal samples from the generation's stream.
fn normals(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| StandardNormal.sample(rng)).collect()
}

impl CmaSettings {
    /// The population size and the generation limit for `n` parameters: the given
    /// ones, else pycma's defaults (4 + floor(3 ln n) and 100 + 150 (n + 3)^2 / sqrt(lambda)).
    pub fn sizes(&self, n: usize) -> (usize, usize) {
        let lambda = self.popsize.unwrap_or(4 + (3.0 * (n as f64).ln()).floor() as usize).max(2);
        let generations = self
            .max_generations
            .unwrap_or((100.0 + 150.0 * ((n + 3) as f64).powi(2) / (lambda as f64).sqrt()) as usize);
        (lambda, generations)
    }
}

/// Minimizes `obj` over `space` from `x0` (physical values). Checkpoint, resume and
/// progress as in [`crate::de::minimize`].
pub fn minimize<O: Objective>(
    obj: &O,
    space: &Space,
    x0: &[f64],
    s: &CmaSettings,
    checkpoint: Option<&Path>,
    resume: bool,
    progress: &mut dyn FnMut(&Progress),
) -> Result<Outcome, IdentifyError> {
    let n = space.dim();
    if x0.len() != n || s.sigma0.is_nan() || s.sigma0 <= 0.0 {
        return Err(IdentifyError::Invalid("CMA-ES needs one start value per parameter and sigma0 > 0".into()));
    }
    let (lambda, max_generations) = s.sizes(n);
    let strategy = Strategy::new(n, lambda);
    let flat_span = 10 + (30 * n).div_ceil(lambda);
    let run = Search { obj, space, x0, s, lambda, max_generations, strategy, flat_span };
    run_generations(&run, checkpoint, resume, progress)
}

/// A run of CMA-ES: `lambda` samples a generation, at most `max_generations`, converged
/// when the best costs of the last `flat_span` generations lie within `tolfun`.
struct Search<'a, O> {
    obj: &'a O,
    space: &'a Space,
    x0: &'a [f64],
    s: &'a CmaSettings,
    lambda: usize,
    max_generations: usize,
    strategy: Strategy,
    flat_span: usize,
}

/// Internal coordinates to the unit cube (the boundary transform per coordinate).
fn to_unit(x: &[f64]) -> Vec<f64> {
    x.iter().map(|v| bound_transform(*v, 0.0, 1.0)).collect()
}

impl<O: Objective> Generations for Search<'_, O> {
    type State = State;

    fn belongs(&self, q: &State) -> bool {
        q.space == *self.space && q.settings == *self.s
    }

    fn start(&self) -> Result<State, IdentifyError> {
        let n = self.space.dim();
        let mean = self.space.to_unit(self.x0);
        let c0 = self.obj.cost(&self.space.from_unit(&to_unit(&mean)));
        let c0 = if c0.is_nan() { f64::INFINITY } else { c0 };
        let mut cov = vec![0.0; n * n];
        for i in 0..n {
            cov[i * n + i] = 1.0;
        }
        Ok(State {
            space: self.space.clone(),
            settings: self.s.clone(),
            generation: 0,
            best_u: to_unit(&mean),
            mean,
            sigma: self.s.sigma0,
            cov,
            p_sigma: vec![0.0; n],
            p_c: vec![0.0; n],
            best_cost: c0,
            costs: vec![c0],
            evaluations: 1,
            history: vec![HistoryPoint { generation: 0, best: c0, median: c0, evaluations: 1 }],
            stalled: 0,
        })
    }

    fn generation(st: &State) -> usize {
        st.generation
    }

    fn stop(&self, state: &State) -> Option<&'static str> {
        let (s, n, flat_span) = (self.s, self.space.dim(), self.flat_span);
        if let Some(why) = limit_reached(
            state.best_cost,
            s.target,
            state.stalled,
            s.stall_generations,
            state.generation,
            self.max_generations,
        ) {
            return Some(why);
        }
        if state.generation >= flat_span {
            let recent = &state.history[state.history.len() - flat_span..];
            let (lo, hi) = recent
                .iter()
                .map(|h| h.best)
                .chain(state.costs.iter().copied())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            if hi - lo <= s.tolfun {
                return Some("converged");
            }
        }
        let spread = (0..n).map(|i| state.cov[i * n + i].sqrt().max(state.p_c[i].abs())).fold(0.0, f64::max);
        if state.sigma * spread <= s.tolx {
            return Some("converged");
        }
        None
    }

    fn step(&self, state: &mut State, close: &mut Close<'_>) -> Result<(), IdentifyError> {
        let (s, n, lambda, st) = (self.s, self.space.dim(), self.lambda, &self.strategy);
        // B D from the covariance.
        let c = DMatrix::from_row_slice(n, n, &state.cov);
        let eig = SymmetricEigen::new(c);
        let d: Vec<f64> = eig.eigenvalues.iter().map(|v| v.max(0.0).sqrt()).collect();
        let b = eig.eigenvectors;
        let g = state.generation + 1;
        let mut rng = rng_for(s.seed, g);
        let mut ys: Vec<DVector<f64>> = Vec::with_capacity(lambda);
        for _ in 0..lambda {
            let z = DVector::from_vec(normals(&mut rng, n));
            let dz = DVector::from_iterator(n, (0..n).map(|i| d[i] * z[i]));
            ys.push(&b * dz);
        }
        let xs: Vec<Vec<f64>> =
            ys.iter().map(|y| (0..n).map(|i| state.mean[i] + state.sigma * y[i]).collect()).collect();
        let points: Vec<Vec<f64>> = xs.iter().map(|x| to_unit(x)).collect();
        let costs = evaluate(self.obj, self.space, &points)?;
        let mut order: Vec<usize> = (0..lambda).collect();
        order.sort_by(|&p, &q| costs[p].total_cmp(&costs[q]).then(p.cmp(&q)));
        // Mean.
        let mut y_w = DVector::zeros(n);
        for (r, &k) in order.iter().take(st.mu).enumerate() {
            y_w += &ys[k] * st.weights[r];
        }
        for i in 0..n {
            state.mean[i] += state.sigma * y_w[i];
        }
        // C^(-1/2) y = B z-part: B D^-1 B^T y.
        let inv_sqrt = |y: &DVector<f64>| -> DVector<f64> {
            let t = b.transpose() * y;
            let t = DVector::from_iterator(n, (0..n).map(|i| if d[i] > 0.0 { t[i] / d[i] } else { 0.0 }));
            &b * t
        };
        let cs = st.c_sigma;
        let w_y = inv_sqrt(&y_w);
        let k_sigma = (cs * (2.0 - cs) * st.mu_eff).sqrt();
        for i in 0..n {
            state.p_sigma[i] = (1.0 - cs) * state.p_sigma[i] + k_sigma * w_y[i];
        }
        let ps_norm = state.p_sigma.iter().map(|v| v * v).sum::<f64>().sqrt();
        state.sigma *= ((cs / st.d_sigma) * (ps_norm / st.chi_n - 1.0)).exp();
        let h_sigma =
            ps_norm / (1.0 - (1.0 - cs).powi(2 * g as i32)).sqrt() < (1.4 + 2.0 / (n as f64 + 1.0)) * st.chi_n;
        let hs = if h_sigma { 1.0 } else { 0.0 };
        let cc = st.c_c;
        let k_c = hs * (cc * (2.0 - cc) * st.mu_eff).sqrt();
        for i in 0..n {
            state.p_c[i] = (1.0 - cc) * state.p_c[i] + k_c * y_w[i];
        }
        // Covariance: rank one and rank mu, negative weights rescaled (tutorial eq. 46-47).
        let delta = (1.0 - hs) * cc * (2.0 - cc);
        let sum_w: f64 = st.weights.iter().sum();
        let keep = 1.0 + st.c_1 * delta - st.c_1 - st.c_mu * sum_w;
        let mut cov = DMatrix::from_row_slice(n, n, &state.cov) * keep;
        let pc = DVector::from_column_slice(&state.p_c);
        cov += &pc * pc.transpose() * st.c_1;
        for (r, &k) in order.iter().enumerate() {
            let w = st.weights[r];
            let w = if w >= 0.0 { w } else { w * n as f64 / inv_sqrt(&ys[k]).norm_squared().max(f64::MIN_POSITIVE) };
            cov += &ys[k] * ys[k].transpose() * (st.c_mu * w);
        }
        // Keep it exactly symmetric.
        for i in 0..n {
            for j in 0..i {
                let v = 0.5 * (cov[(i, j)] + cov[(j, i)]);
                state.cov[i * n + j] = v;
                state.cov[j * n + i] = v;
            }
            state.cov[i * n + i] = cov[(i, i)];
        }
        let bi = best_index(&costs);
        if costs[bi] < state.best_cost {
            state.best_cost = costs[bi];
            state.best_u = points[bi].clone();
            state.stalled = 0;
        } else {
            state.stalled += 1;
        }
        state.evaluations += lambda as u64;
        state.generation = g;
        let mut point = close(g, &costs, state.evaluations);
        point.best = point.best.min(state.best_cost);
        state.costs = costs;
        state.history.push(point);
        Ok(())
    }

    fn outcome(&self, state: State, reason: &str) -> Outcome {
        Outcome {
            x: self.space.from_unit(&state.best_u),
            cost: state.best_cost,
            generations: state.generation,
            evaluations: state.evaluations,
            reason: reason.to_string(),
            history: state.history,
        }
    }
}
