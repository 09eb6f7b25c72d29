//! Differential evolution with scipy's `best1bin` defaults (`differential_evolution`):
//! population 15 x N, Latin hypercube start, mutation dithered uniformly in [0.5, 1) per
//! generation, recombination 0.7 with one forced mutant coordinate, out-of-bounds
//! coordinates redrawn uniformly, greedy selection, and scipy's stopping rule
//! `std(costs) <= atol + tol |mean(costs)|`.
//!
//! The population of a generation is evaluated in parallel after all its trials are
//! drawn (scipy's `updating='deferred'`), from a random stream derived from the seed and
//! the generation number alone: results are identical on any thread count, and a run
//! resumed from the checkpoint written after every generation finishes bit for bit as
//! an uninterrupted one.

use crate::run::{
    best_index, evaluate, limit_reached, median, rng_for, run_generations, Close, Generations, HistoryPoint, Outcome,
    Progress,
};
use crate::{IdentifyError, Objective, Space};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Settings; `Default` is scipy's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeSettings {
    /// Population size per parameter (population = popsize x N).
    pub popsize: usize,
    /// Mutation factor drawn uniformly in `[lo, hi)` each generation.
    pub mutation: (f64, f64),
    pub recombination: f64,
    pub max_generations: usize,
    pub tol: f64,
    pub atol: f64,
    pub seed: u64,
    /// Stop as soon as the best cost reaches this.
    pub target: Option<f64>,
    /// Stop when the best cost has not improved for this many generations.
    pub stall_generations: Option<usize>,
}

impl Default for DeSettings {
    fn default() -> Self {
        DeSettings {
            popsize: 15,
            mutation: (0.5, 1.0),
            recombination: 0.7,
            max_generations: 1000,
            tol: 0.01,
            atol: 0.0,
            seed: 1,
            target: None,
            stall_generations: None,
        }
    }
}

/// The state written to the checkpoint after every generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct State {
    space: Space,
    settings: DeSettings,
    generation: usize,
    /// Unit-cube coordinates.
    population: Vec<Vec<f64>>,
    costs: Vec<f64>,
    evaluations: u64,
    history: Vec<HistoryPoint>,
    stalled: usize,
}

/// Minimizes `obj` over `space`. With `checkpoint`, the state is written there after
/// every generation; with `resume`, a run starts from it (it must belong to the same
/// space and settings). `progress` is called after every generation.
pub fn minimize<O: Objective>(
    obj: &O,
    space: &Space,
    s: &DeSettings,
    checkpoint: Option<&Path>,
    resume: bool,
    progress: &mut dyn FnMut(&Progress),
) -> Result<Outcome, IdentifyError> {
    let valid = (0.0..=1.0).contains(&s.recombination) && s.mutation.0 >= 0.0 && s.mutation.0 <= s.mutation.1;
    if !valid {
        return Err(IdentifyError::Invalid("recombination must be in [0, 1] and mutation a range lo <= hi".into()));
    }
    let np = (s.popsize * space.dim()).max(5);
    run_generations(&Evolution { obj, space, s, np }, checkpoint, resume, progress)
}

/// A run of differential evolution with a population of `np`.
struct Evolution<'a, O> {
    obj: &'a O,
    space: &'a Space,
    s: &'a DeSettings,
    np: usize,
}

impl<O: Objective> Generations for Evolution<'_, O> {
    type State = State;

    fn belongs(&self, st: &State) -> bool {
        st.space == *self.space && st.settings == *self.s
    }

    fn start(&self) -> Result<State, IdentifyError> {
        let (n, np) = (self.space.dim(), self.np);
        // Latin hypercube: one point in each of np strata per coordinate.
        let mut rng = rng_for(self.s.seed, 0);
        let mut population = vec![vec![0.0; n]; np];
        for j in 0..n {
            let mut strata: Vec<usize> = (0..np).collect();
            for i in (1..np).rev() {
                let k = rng.random_range(0..=i);
                strata.swap(i, k);
            }
            for i in 0..np {
                population[i][j] = (strata[i] as f64 + rng.random::<f64>()) / np as f64;
            }
        }
        let costs = evaluate(self.obj, self.space, &population)?;
        let b = best_index(&costs);
        let history =
            vec![HistoryPoint { generation: 0, best: costs[b], median: median(&costs), evaluations: np as u64 }];
        Ok(State {
            space: self.space.clone(),
            settings: self.s.clone(),
            generation: 0,
            population,
            costs,
            evaluations: np as u64,
            history,
            stalled: 0,
        })
    }

    fn generation(st: &State) -> usize {
        st.generation
    }

    fn stop(&self, state: &State) -> Option<&'static str> {
        let s = self.s;
        let np = self.np as f64;
        let best = state.costs[best_index(&state.costs)];
        let mean = state.costs.iter().sum::<f64>() / np;
        let std = (state.costs.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / np).sqrt();
        if std.is_finite() && std <= s.atol + s.tol * mean.abs() {
            return Some("converged");
        }
        limit_reached(best, s.target, state.stalled, s.stall_generations, state.generation, s.max_generations)
    }

    fn step(&self, state: &mut State, close: &mut Close<'_>) -> Result<(), IdentifyError> {
        let (s, n, np) = (self.s, self.space.dim(), self.np);
        let b = best_index(&state.costs);
        let best = state.costs[b];
        // Draw every trial of the generation from its own stream, then evaluate.
        let g = state.generation + 1;
        let mut rng = rng_for(s.seed, g);
        let f = if s.mutation.1 > s.mutation.0 { rng.random_range(s.mutation.0..s.mutation.1) } else { s.mutation.0 };
        let trials: Vec<Vec<f64>> = (0..np)
            .map(|i| {
                let pick = |rng: &mut ChaCha8Rng, not: &[usize]| loop {
                    let r = rng.random_range(0..np);
                    if !not.contains(&r) {
                        break r;
                    }
                };
                let r1 = pick(&mut rng, &[i]);
                let r2 = pick(&mut rng, &[i, r1]);
                let j_rand = rng.random_range(0..n);
                (0..n)
                    .map(|j| {
                        let cross = j == j_rand || rng.random::<f64>() < s.recombination;
                        let v = if cross {
                            state.population[b][j] + f * (state.population[r1][j] - state.population[r2][j])
                        } else {
                            state.population[i][j]
                        };
                        if (0.0..=1.0).contains(&v) {
                            v
                        } else {
                            rng.random::<f64>()
                        }
                    })
                    .collect()
            })
            .collect();
        let trial_costs = evaluate(self.obj, self.space, &trials)?;
        for (i, (t, c)) in trials.into_iter().zip(trial_costs).enumerate() {
            if c <= state.costs[i] {
                state.population[i] = t;
                state.costs[i] = c;
            }
        }
        state.evaluations += np as u64;
        state.generation = g;
        let nb = best_index(&state.costs);
        state.stalled = if state.costs[nb] < best { 0 } else { state.stalled + 1 };
        let point = close(g, &state.costs, state.evaluations);
        state.history.push(point);
        Ok(())
    }

    fn outcome(&self, state: State, reason: &str) -> Outcome {
        let b = best_index(&state.costs);
        Outcome {
            x: self.space.from_unit(&state.population[b]),
            cost: state.costs[b],
            generations: state.generation,
            evaluations: state.evaluations,
            reason: reason.to_string(),
            history: state.history,
        }
    }
}
