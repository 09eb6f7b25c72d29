//! Parameter identification for seatdyn: bounded parameter spaces (linear or
//! logarithmic), objectives evaluated in parallel, and optimizers that behave the same
//! on any thread count and resume from a checkpoint to exactly the result of an
//! uninterrupted run.
//!
//! This crate knows nothing of models: an [`Objective`] maps physical parameter values
//! to a cost.

// Population kernels index members and coordinates in step.
#![allow(clippy::needless_range_loop)]

pub mod cmaes;
pub mod de;
pub mod identifiability;
pub mod lm;
pub mod miga;
pub mod polish;
mod run;
pub mod space;

pub use run::{HistoryPoint, Outcome, Progress};
pub use space::{Parameter, Space};

/// A cost to minimize over physical parameter values (one per [`Space`] parameter).
/// Must be safe to call from several threads at once.
pub trait Objective: Sync {
    fn cost(&self, x: &[f64]) -> f64;
}

impl<F: Fn(&[f64]) -> f64 + Sync> Objective for F {
    fn cost(&self, x: &[f64]) -> f64 {
        self(x)
    }
}

/// Why an identification failed.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    #[error("{0}")]
    Invalid(String),
    #[error("checkpoint {path}: {message}")]
    Checkpoint { path: String, message: String },
    /// A stop was requested (`seatdyn_solve::cancel`) during a generation; the last
    /// checkpoint holds the generation before it.
    #[error("interrupted")]
    Cancelled,
}
