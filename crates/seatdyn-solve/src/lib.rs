//! Time integration for seatdyn: Dormand–Prince 5(4) (the `ode45` method), DOP853 and
//! the three-stage Radau IIA method of order 5 for stiff models, all with dense output,
//! event location on the dense output, and solver statistics.
//!
//! This crate knows nothing of seats, models or excitations: it integrates any
//! [`OdeSystem`] `dy/dt = f(t, y)`. The caller owns the state and decides what an event
//! means (a stick/slip transition, a contact opening); [`integrate`] stops at the event
//! and the caller restarts it.

// Numerical kernels index several arrays in step; index loops read best there.
#![allow(clippy::needless_range_loop)]

pub mod cancel;
mod dop853;
mod dopri5;
mod integrate;
pub mod linalg;
mod radau5;
mod shifted;
mod stepper;
mod system;

pub use integrate::{integrate, integrate_switching, Dense, Stop, Switching};
pub use system::{Direction, OdeSystem};

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Dormand–Prince 5(4), 4th-order dense output (MATLAB `ode45`, scipy `RK45`).
    Dopri5,
    /// Dormand–Prince 8(5,3), 7th-order dense output (scipy `DOP853`).
    Dop853,
    /// Radau IIA, 3 stages, order 5, L-stable, collocation dense output (scipy `Radau`).
    Radau5,
}

impl Method {
    /// Parses the names users know: `dopri5`/`rk45`/`ode45`, `dop853`, `radau`/`radau5`.
    pub fn from_name(name: &str) -> Option<Method> {
        match name.to_ascii_lowercase().as_str() {
            "dopri5" | "rk45" | "ode45" => Some(Method::Dopri5),
            "dop853" => Some(Method::Dop853),
            "radau" | "radau5" | "radauiia" => Some(Method::Radau5),
            _ => None,
        }
    }

    /// The canonical name, as accepted by [`Method::from_name`] and `str::parse`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Dopri5 => "dopri5",
            Method::Dop853 => "dop853",
            Method::Radau5 => "radau5",
        }
    }
}

/// A name that is none of [`Method`]'s.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownMethod(pub String);

impl std::fmt::Display for UnknownMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}`: expected dopri5, dop853 or radau5", self.0)
    }
}

impl std::error::Error for UnknownMethod {}

impl std::str::FromStr for Method {
    type Err = UnknownMethod;
    fn from_str(s: &str) -> Result<Method, UnknownMethod> {
        Method::from_name(s).ok_or_else(|| UnknownMethod(s.to_string()))
    }
}

/// Tolerances and step limits. The local error of each component is kept below
/// `atol + rtol * |y_i|` in the root-mean-square sense (as scipy and MATLAB do).
#[derive(Debug, Clone)]
pub struct Options {
    pub rtol: f64,
    pub atol: f64,
    /// Largest step, s (`f64::INFINITY` for none).
    pub max_step: f64,
    /// First step, s; chosen automatically when `None`.
    pub first_step: Option<f64>,
    /// The run fails after this many attempted steps.
    pub max_steps: u64,
    /// Prepare the dense output of every step for the `on_step` callback. With `false`
    /// the callback must not evaluate it (it is still prepared when an event is
    /// located); DOP853 then saves three stages a step.
    pub dense_output: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rtol: 1e-6,
            atol: 1e-9,
            max_step: f64::INFINITY,
            first_step: None,
            max_steps: 50_000_000,
            dense_output: true,
        }
    }
}

/// Counts of the work done, accumulated over calls to [`integrate`].
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Stats {
    pub rhs_evals: u64,
    pub jacobian_evals: u64,
    pub lu_decompositions: u64,
    pub steps_accepted: u64,
    pub steps_rejected: u64,
    pub newton_failures: u64,
    pub events: u64,
}

/// Why an integration failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SolveError {
    #[error("step size {h:e} s at t = {t} s is below the floating-point resolution of t; the model may be discontinuous or unstable there")]
    StepTooSmall { t: f64, h: f64 },
    #[error("more than {max_steps} steps before t = {t} s: the step size collapsed (a stiff or diverging model; raise [solver] max_steps, try method = \"radau5\", or check the parameters)")]
    TooManySteps { t: f64, max_steps: u64 },
    #[error("the state became non-finite at t = {t} s (the model diverged)")]
    NonFinite { t: f64 },
    #[error("the Newton iteration matrix is singular at t = {t} s")]
    Singular { t: f64 },
    /// A stop was requested ([`cancel::request`]).
    #[error("interrupted at t = {t} s")]
    Cancelled { t: f64 },
}
