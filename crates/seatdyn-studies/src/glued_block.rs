//! Study 2's indenter test on the glued block reduced to one dimension, in the FE
//! model's own time discretization: the reduced model the calibration fits at the test
//! magnitudes. A glued block whose foam (β = 0) and friction networks have no Poisson
//! effect deforms homogeneously, so its FE model is this scalar problem exactly:
//! stretch `λ = 1 + w/h` (plate displacement relative to the platform `w`, thickness
//! `h`), Green–Lagrange strain `E = (λ² − 1)/2`, stress
//!
//! `S = g∞ S0(λ) + Σ H_n + Σ τ_i`,  `S0(λ) = Σ (2μ/α)(λ^(α−2) − λ^(−αβ−2))`,
//!
//! with the Prony histories `H_n` advanced by seatdyn-fe's step recursion and each
//! friction network `τ_i = E_f,i (E − p_i)` by its radial return (in one dimension, the
//! play operator `p_i ← clamp(p_i, E − σ_y,i/E_f,i, E + σ_y,i/E_f,i)`), and indenter
//! force `F = −A λ S` (N, positive in compression). The preload is applied in the FE
//! run's force-controlled load steps and holds, then the indenter is held while the
//! platform follows its record, one step per sample. The FE co-simulation with the
//! held indenter reproduces this to its Newton tolerance (tests/glued_block.rs); it
//! costs milliseconds where the FE costs seconds, which is what lets the calibration
//! fit all eight cases at their own magnitudes.

use seatdyn_fe::material::power;
use seatdyn_fe::{Friction, Hyperfoam, Prony};

/// A glued block: loaded area, m², and free thickness, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Block {
    pub area: f64,
    pub thickness: f64,
}

/// The foam of the block: hyperfoam, Prony series and friction networks.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub foam: Hyperfoam,
    pub prony: Prony,
    pub friction: Friction,
}

/// How the test runs: the preload's load steps (each `preload_step_time` s, then two
/// holds as long) and the record's sampling rate, Hz (one step per sample).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    pub preload_steps: usize,
    pub preload_step_time: f64,
    pub fs: f64,
}

/// The block's state between steps.
struct State<'a> {
    material: &'a Material,
    block: Block,
    g_inf: f64,
    /// Prony histories H_n, Pa, and the last elastic stress S0, Pa.
    h: Vec<f64>,
    s0: f64,
    /// Friction slip strains p_i.
    slip: Vec<f64>,
    /// Per Prony term, (decay, gain) for the current step length.
    factors: Vec<(f64, f64)>,
}

impl State<'_> {
    fn elastic(&self, lam: f64) -> f64 {
        self.material
            .foam
            .terms()
            .iter()
            .map(|t| 2.0 * t.mu / t.alpha * (power(lam, t.alpha - 2.0) - power(lam, -t.alpha * t.beta - 2.0)))
            .sum()
    }

    /// Indenter force at stretch `lam` at the end of the current step, N; with
    /// `commit` the step is taken.
    fn force(&mut self, lam: f64, commit: bool) -> f64 {
        let s0 = self.elastic(lam);
        let mut s = self.g_inf * s0;
        for (k, &(decay, gain)) in self.factors.iter().enumerate() {
            let h = decay * self.h[k] + gain * (s0 - self.s0);
            s += h;
            if commit {
                self.h[k] = h;
            }
        }
        let e = 0.5 * (lam * lam - 1.0);
        for (k, t) in self.material.friction.terms().iter().enumerate() {
            let reach = t.yield_stress / t.modulus;
            let p = self.slip[k].clamp(e - reach, e + reach);
            s += t.modulus * (e - p);
            if commit {
                self.slip[k] = p;
            }
        }
        if commit {
            self.s0 = s0;
        }
        -self.block.area * lam * s
    }

    /// The stretch at which the step ends with indenter force `target` (N), by
    /// bisection (the force rises monotonically as the block is compressed).
    fn stretch_for(&mut self, target: f64) -> Option<f64> {
        let (mut lo, mut hi) = (1e-3, 1.0);
        if self.force(lo, false) < target {
            return None;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.force(mid, false) > target {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-15 {
                break;
            }
        }
        Some(0.5 * (lo + hi))
    }
}

/// Runs the test: the preload `preload` (N), then the platform through `platform`
/// (m, positive up, one sample per step). Returns the static deflection (m, positive
/// down) and the indenter force at every sample (N); `None` if the block cannot carry
/// the preload before crushing to 0.1 % of its thickness.
pub fn run(
    material: &Material,
    block: Block,
    schedule: &Schedule,
    preload: f64,
    platform: &[f64],
) -> Option<(f64, Vec<f64>)> {
    let mut st = State {
        material,
        block,
        g_inf: material.prony.long_term(),
        h: vec![0.0; material.prony.len()],
        s0: 0.0,
        slip: vec![0.0; material.friction.len()],
        factors: material.prony.step_factors(schedule.preload_step_time),
    };
    let n = schedule.preload_steps.max(1);
    let mut lam = 1.0;
    for k in 1..=n + 2 {
        lam = st.stretch_for(preload * k.min(n) as f64 / n as f64)?;
        st.force(lam, true);
    }
    let w0 = block.thickness * (lam - 1.0);
    st.factors = material.prony.step_factors(1.0 / schedule.fs);
    let force = platform.iter().map(|&b| st.force((1.0 + (w0 - b) / block.thickness).max(1e-3), true)).collect();
    Some((-w0, force))
}
