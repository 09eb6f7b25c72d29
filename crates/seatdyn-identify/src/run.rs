//! Bookkeeping shared by the optimizers: per-generation random streams, parallel
//! evaluation, progress and history, atomic checkpoints.

use crate::{IdentifyError, Objective, Space};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Reported after every generation.
#[derive(Debug, Clone)]
pub struct Progress {
    pub generation: usize,
    pub best: f64,
    pub median: f64,
    pub evaluations: u64,
    pub seconds: f64,
}

/// One line of the convergence history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryPoint {
    pub generation: usize,
    pub best: f64,
    pub median: f64,
    pub evaluations: u64,
}

/// The outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Physical values of the best member.
    pub x: Vec<f64>,
    pub cost: f64,
    pub generations: usize,
    pub evaluations: u64,
    /// Why it stopped: "converged", "target", "stalled" or "max_generations".
    pub reason: String,
    pub history: Vec<HistoryPoint>,
}

pub(crate) fn rng_for(seed: u64, generation: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(generation as u64))
}

pub(crate) fn evaluate<O: Objective>(obj: &O, space: &Space, pop: &[Vec<f64>]) -> Vec<f64> {
    pop.par_iter()
        .map(|u| {
            let c = obj.cost(&space.from_unit(u));
            if c.is_nan() {
                f64::INFINITY
            } else {
                c
            }
        })
        .collect()
}

pub(crate) fn best_index(costs: &[f64]) -> usize {
    (0..costs.len()).min_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b))).unwrap_or(0)
}

pub(crate) fn median(costs: &[f64]) -> f64 {
    let mut v = costs.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub(crate) fn write_checkpoint<S: Serialize>(path: &Path, state: &S) -> Result<(), IdentifyError> {
    let err = |m: String| IdentifyError::Checkpoint { path: path.display().to_string(), message: m };
    let text = serde_json::to_string(state).map_err(|e| err(e.to_string()))?;
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| err(e.to_string()))?;
    std::fs::rename(&tmp, path).map_err(|e| err(e.to_string()))
}
