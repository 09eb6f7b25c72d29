//! Nonlinear dynamics of forced mechanical systems: stroboscopic and hyperplane
//! Poincare sections, orbit (bifurcation) diagrams over a parameter, Lyapunov exponents
//! of flows (Benettin's method on the exact tangent dynamics) and of maps, and regime
//! labels (period k, quasi-periodic, chaotic).
//!
//! This crate knows nothing of model files: it works on any [`seatdyn_solve::Switching`]
//! system (a seatdyn model, or a hand-written ODE such as Lorenz's).

// Numerical kernels index several arrays in step; index loops read best there.
#![allow(clippy::needless_range_loop)]

pub mod classify;
pub mod lyapunov;
pub mod map;
pub mod orbit;
pub mod poincare;
pub mod reference;

/// Why an analysis failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DynamicsError {
    #[error("integration failed: {0}")]
    Solve(#[from] seatdyn_solve::SolveError),
    #[error("{0}")]
    Invalid(String),
}
