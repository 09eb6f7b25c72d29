//! Nonlinear dynamics of forced mechanical systems: stroboscopic and hyperplane
//! Poincare sections, orbit (bifurcation) diagrams over a parameter, Lyapunov exponents
//! of flows (Benettin's method on the exact tangent dynamics) and of maps, and regime
//! labels (period k, quasi-periodic, chaotic); periodic orbits by shooting with their
//! Floquet multipliers, and their pseudo-arclength continuation in a parameter with
//! fold, period-doubling and Neimark-Sacker points located.
//!
//! This crate knows nothing of model files: it works on any [`seatdyn_solve::Switching`]
//! system (a seatdyn model, or a hand-written ODE such as Lorenz's).

// Numerical kernels index several arrays in step; index loops read best there.
#![allow(clippy::needless_range_loop)]

pub mod classify;
pub mod continuation;
pub mod lyapunov;
pub mod map;
pub mod orbit;
pub mod poincare;
pub mod reference;
pub mod saltation;
pub mod shooting;
pub mod zero_one;

/// Why an analysis failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DynamicsError {
    #[error("integration failed: {0}")]
    Solve(#[from] seatdyn_solve::SolveError),
    #[error("{0}")]
    Invalid(String),
}

/// The step budget of a forced integration: this many attempted steps per forcing
/// period. A forced seat model needs tens to hundreds a period; a run that needs more
/// has a collapsing step size (a diverging or far too stiff model, or a forcing period
/// far longer than the model's time scales) and stops with `TooManySteps`.
pub const STEPS_PER_PERIOD: u64 = 100_000;

/// The step budget of an integration over `periods` forcing periods.
pub(crate) fn step_budget(periods: f64) -> u64 {
    (STEPS_PER_PERIOD as f64 * periods.max(1.0)).min(1e15) as u64
}
