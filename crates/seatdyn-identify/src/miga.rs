//! Multi-island genetic algorithm with the Isight MIGA settings and defaults: 10
//! islands of 10 individuals, 10 generations, crossover rate 1.0, mutation rate 0.01,
//! migration of half of each island every 5 generations, 1 elite, tournament selection
//! with a tournament of half the island.
//!
//! Where the public description of MIGA stops, the operators are these:
//! - every parameter is a `bits`-bit Gray-coded gene (default 20) on its unit interval
//!   (log-scaled parameters on their log interval): the gene's binary value `b` gives
//!   `b / (2^bits - 1)`; with Gray code neighbouring values differ in one bit, so
//!   mutation can fine-tune;
//! - selection: tournament of `round(tournament x island size)` members drawn without
//!   replacement, the cheapest wins (ties to the lower index);
//! - crossover: with the crossover rate, two-point crossover on the whole bit string
//!   gives two children; otherwise the parents are copied;
//! - mutation: every bit of a child flips with the mutation rate;
//! - elitism: the `elite` cheapest members pass unchanged (and are not re-evaluated);
//! - migration: on a ring, the `round(rate x island size)` cheapest members of island
//!   `i` replace the most expensive of island `i + 1`, all islands at once.
//!
//! Each generation's operators draw from a stream derived from the seed and the
//! generation number, and all children of a generation are evaluated together in
//! parallel: the result does not depend on the thread count, and a run resumed from the
//! checkpoint written after every generation ends bit for bit as an uninterrupted one.

use crate::run::{
    best_index, evaluate, limit_reached, median, rng_for, run_generations, Close, Generations, HistoryPoint, Outcome,
    Progress,
};
use crate::{IdentifyError, Objective, Space};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Settings; `Default` is Isight's MIGA (with the migration rate 0.5 of study 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MigaSettings {
    pub islands: usize,
    /// Individuals per island.
    pub island_size: usize,
    pub max_generations: usize,
    pub crossover_rate: f64,
    /// Probability that one bit flips.
    pub mutation_rate: f64,
    /// Fraction of an island that migrates.
    pub migration_rate: f64,
    /// Generations between migrations.
    pub migration_interval: usize,
    pub elite: usize,
    /// Tournament size as a fraction of the island.
    pub tournament: f64,
    /// Bits per parameter (1 to 32).
    pub bits: u32,
    pub seed: u64,
    /// Stop as soon as the best cost reaches this.
    pub target: Option<f64>,
    /// Stop when the best cost has not improved for this many generations.
    pub stall_generations: Option<usize>,
}

impl Default for MigaSettings {
    fn default() -> Self {
        MigaSettings {
            islands: 10,
            island_size: 10,
            max_generations: 10,
            crossover_rate: 1.0,
            mutation_rate: 0.01,
            migration_rate: 0.5,
            migration_interval: 5,
            elite: 1,
            tournament: 0.5,
            bits: 20,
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
    settings: MigaSettings,
    generation: usize,
    /// `islands x island_size` genomes, one gene per parameter.
    genomes: Vec<Vec<Vec<u32>>>,
    costs: Vec<Vec<f64>>,
    evaluations: u64,
    history: Vec<HistoryPoint>,
    stalled: usize,
}

/// The binary value of a Gray-coded gene.
fn from_gray(mut g: u32) -> u32 {
    let mut shift = 1;
    while shift < 32 {
        g ^= g >> shift;
        shift <<= 1;
    }
    g
}

fn decode(genome: &[u32], bits: u32) -> Vec<f64> {
    let top = ((1u64 << bits) - 1) as f64;
    genome.iter().map(|&g| from_gray(g) as f64 / top).collect()
}

fn bit(genome: &[u32], bits: u32, k: usize) -> u32 {
    (genome[k / bits as usize] >> (k % bits as usize)) & 1
}

fn flip(genome: &mut [u32], bits: u32, k: usize) {
    genome[k / bits as usize] ^= 1 << (k % bits as usize);
}

/// Tournament winner among `size` members drawn without replacement.
fn tournament(rng: &mut ChaCha8Rng, costs: &[f64], size: usize) -> usize {
    let mut pool: Vec<usize> = (0..costs.len()).collect();
    let mut winner = usize::MAX;
    for t in 0..size.min(pool.len()) {
        let k = rng.random_range(t..pool.len());
        pool.swap(t, k);
        let c = pool[t];
        if winner == usize::MAX || costs[c] < costs[winner] || (costs[c] == costs[winner] && c < winner) {
            winner = c;
        }
    }
    winner
}

/// Member indices from cheapest to most expensive (ties by index).
fn ranking(costs: &[f64]) -> Vec<usize> {
    let mut r: Vec<usize> = (0..costs.len()).collect();
    r.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)));
    r
}

fn flat_best(costs: &[Vec<f64>]) -> (usize, usize) {
    let flat: Vec<f64> = costs.iter().flatten().copied().collect();
    let b = best_index(&flat);
    let size = costs[0].len();
    (b / size, b % size)
}

fn check(space: &Space, s: &MigaSettings) -> Result<(), IdentifyError> {
    let bad = |m: &str| Err(IdentifyError::Invalid(m.to_string()));
    if s.islands == 0 || s.island_size < 2 {
        return bad("MIGA needs at least 1 island of at least 2 individuals");
    }
    if s.elite >= s.island_size {
        return bad("the elite must be smaller than an island");
    }
    if !(1..=32).contains(&s.bits) {
        return bad("bits per parameter must be 1 to 32");
    }
    let rates = [s.crossover_rate, s.mutation_rate, s.migration_rate, s.tournament];
    if rates.iter().any(|r| !(0.0..=1.0).contains(r)) {
        return bad("crossover, mutation and migration rates and the tournament fraction must be in [0, 1]");
    }
    if space.dim() == 0 {
        return bad("no parameters to fit");
    }
    Ok(())
}

/// Minimizes `obj` over `space`. With `checkpoint`, the state is written there after
/// every generation; with `resume`, a run starts from it (same space and settings).
pub fn minimize<O: Objective>(
    obj: &O,
    space: &Space,
    s: &MigaSettings,
    checkpoint: Option<&Path>,
    resume: bool,
    progress: &mut dyn FnMut(&Progress),
) -> Result<Outcome, IdentifyError> {
    check(space, s)?;
    run_generations(&Islands { obj, space, s }, checkpoint, resume, progress)
}

/// A run of the multi-island genetic algorithm.
struct Islands<'a, O> {
    obj: &'a O,
    space: &'a Space,
    s: &'a MigaSettings,
}

impl<O: Objective> Islands<'_, O> {
    /// The decoded unit-cube points of every island's genomes, island after island.
    fn points(&self, genomes: &[Vec<Vec<u32>>]) -> Vec<Vec<f64>> {
        genomes.iter().flatten().map(|x| decode(x, self.s.bits)).collect()
    }
}

impl<O: Objective> Generations for Islands<'_, O> {
    type State = State;

    fn belongs(&self, st: &State) -> bool {
        st.space == *self.space && st.settings == *self.s
    }

    fn start(&self) -> Result<State, IdentifyError> {
        let s = self.s;
        let (n, islands, size) = (self.space.dim(), s.islands, s.island_size);
        let top: u64 = (1u64 << s.bits) - 1;
        let mut rng = rng_for(s.seed, 0);
        let genomes: Vec<Vec<Vec<u32>>> = (0..islands)
            .map(|_| (0..size).map(|_| (0..n).map(|_| rng.random_range(0..=top) as u32).collect()).collect())
            .collect();
        let all = evaluate(self.obj, self.space, &self.points(&genomes))?;
        let costs: Vec<Vec<f64>> = all.chunks(size).map(<[f64]>::to_vec).collect();
        let evaluations = (islands * size) as u64;
        let history =
            vec![HistoryPoint { generation: 0, best: all[best_index(&all)], median: median(&all), evaluations }];
        Ok(State {
            space: self.space.clone(),
            settings: s.clone(),
            generation: 0,
            genomes,
            costs,
            evaluations,
            history,
            stalled: 0,
        })
    }

    fn generation(st: &State) -> usize {
        st.generation
    }

    fn stop(&self, state: &State) -> Option<&'static str> {
        let s = self.s;
        let (bi, bj) = flat_best(&state.costs);
        limit_reached(
            state.costs[bi][bj],
            s.target,
            state.stalled,
            s.stall_generations,
            state.generation,
            s.max_generations,
        )
    }

    fn step(&self, state: &mut State, close: &mut Close<'_>) -> Result<(), IdentifyError> {
        let s = self.s;
        let (islands, size, bits) = (s.islands, s.island_size, s.bits);
        let t_size = ((s.tournament * size as f64).round() as usize).clamp(1, size);
        let migrants = (s.migration_rate * size as f64).round() as usize;
        let length = self.space.dim() * bits as usize;
        let (bi, bj) = flat_best(&state.costs);
        let best = state.costs[bi][bj];
        let g = state.generation + 1;
        let mut rng = rng_for(s.seed, g);
        // Breed every island, then evaluate all children together.
        let mut next: Vec<Vec<Vec<u32>>> = Vec::with_capacity(islands);
        let mut next_costs: Vec<Vec<f64>> = Vec::with_capacity(islands);
        for (genomes, costs) in state.genomes.iter().zip(&state.costs) {
            let rank = ranking(costs);
            let mut children: Vec<Vec<u32>> = rank[..s.elite].iter().map(|&k| genomes[k].clone()).collect();
            let mut child_costs: Vec<f64> = rank[..s.elite].iter().map(|&k| costs[k]).collect();
            while children.len() < size {
                let (p1, p2) = (tournament(&mut rng, costs, t_size), tournament(&mut rng, costs, t_size));
                let (mut c1, mut c2) = (genomes[p1].clone(), genomes[p2].clone());
                if rng.random::<f64>() < s.crossover_rate {
                    let a = rng.random_range(0..=length);
                    let b = rng.random_range(0..=length);
                    for k in a.min(b)..a.max(b) {
                        if bit(&c1, bits, k) != bit(&c2, bits, k) {
                            flip(&mut c1, bits, k);
                            flip(&mut c2, bits, k);
                        }
                    }
                }
                for c in [&mut c1, &mut c2] {
                    for k in 0..length {
                        if rng.random::<f64>() < s.mutation_rate {
                            flip(c, bits, k);
                        }
                    }
                }
                for c in [c1, c2] {
                    if children.len() < size {
                        children.push(c);
                        child_costs.push(f64::NAN);
                    }
                }
            }
            next.push(children);
            next_costs.push(child_costs);
        }
        let fresh: Vec<Vec<f64>> = next.iter().flat_map(|isl| isl[s.elite..].iter().map(|x| decode(x, bits))).collect();
        let fresh_costs = evaluate(self.obj, self.space, &fresh)?;
        for (i, chunk) in fresh_costs.chunks(size - s.elite).enumerate() {
            next_costs[i][s.elite..].copy_from_slice(chunk);
        }
        state.evaluations += fresh.len() as u64;
        // Migration on the ring: the cheapest of island i replace the dearest of i + 1.
        if islands > 1 && migrants > 0 && s.migration_interval > 0 && g % s.migration_interval == 0 {
            let moving: Vec<Vec<(Vec<u32>, f64)>> = (0..islands)
                .map(|i| {
                    ranking(&next_costs[i])[..migrants]
                        .iter()
                        .map(|&k| (next[i][k].clone(), next_costs[i][k]))
                        .collect()
                })
                .collect();
            for (i, group) in moving.into_iter().enumerate() {
                let to = (i + 1) % islands;
                let worst: Vec<usize> = ranking(&next_costs[to]).into_iter().rev().take(group.len()).collect();
                for (slot, (genome, cost)) in worst.into_iter().zip(group) {
                    next[to][slot] = genome;
                    next_costs[to][slot] = cost;
                }
            }
        }
        state.genomes = next;
        state.costs = next_costs;
        state.generation = g;
        let all: Vec<f64> = state.costs.iter().flatten().copied().collect();
        let nb = all[best_index(&all)];
        state.stalled = if nb < best { 0 } else { state.stalled + 1 };
        state.history.push(close(g, &all, state.evaluations));
        Ok(())
    }

    fn outcome(&self, state: State, reason: &str) -> Outcome {
        let (bi, bj) = flat_best(&state.costs);
        Outcome {
            x: self.space.from_unit(&decode(&state.genomes[bi][bj], self.s.bits)),
            cost: state.costs[bi][bj],
            generations: state.generation,
            evaluations: state.evaluations,
            reason: reason.to_string(),
            history: state.history,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::from_gray;

    /// Reference: the Gray code of `b` is `b ^ (b >> 1)`; decoding inverts it.
    #[test]
    fn gray_decoding_inverts_the_gray_code() {
        for b in (0..=u32::MAX).step_by(65_521).chain([0, 1, 2, u32::MAX]) {
            assert_eq!(from_gray(b ^ (b >> 1)), b);
        }
    }
}
