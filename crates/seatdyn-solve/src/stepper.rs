//! What every one-step method provides to the shared step-size controller.

use crate::{OdeSystem, Options, Stats};

/// The outcome of one trial step.
pub(crate) enum Attempt {
    /// The step was computed; the weighted RMS error norm (accept when <= 1).
    Error(f64),
    /// The step could not be computed (Newton failure); retry with a smaller step.
    Failed,
}

/// What every method keeps: the current state and its derivative, the start of the
/// last accepted step (for dense output) and the end of the last attempt.
pub(crate) struct StepState {
    pub n: usize,
    pub y: Vec<f64>,
    pub y_old: Vec<f64>,
    pub y_new: Vec<f64>,
    pub f: Vec<f64>,
}

impl StepState {
    pub fn new(n: usize) -> StepState {
        StepState { n, y: vec![0.0; n], y_old: vec![0.0; n], y_new: vec![0.0; n], f: vec![0.0; n] }
    }

    /// Sets the current state and evaluates its derivative.
    pub fn start<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, y: &[f64], stats: &mut Stats) {
        self.y.copy_from_slice(y);
        sys.rhs(t, &self.y, &mut self.f);
        stats.rhs_evals += 1;
    }

    /// Commits the last attempt: the step start is kept for dense output, the current
    /// state becomes the attempt's end with derivative `f_new`.
    pub fn commit(&mut self, f_new: &[f64]) {
        std::mem::swap(&mut self.y_old, &mut self.y);
        self.y.copy_from_slice(&self.y_new);
        self.f.copy_from_slice(f_new);
    }
}

/// A one-step method. It owns the current state; [`Stepper::attempt`] computes a
/// candidate without committing it, [`Stepper::accept`] commits it, and the dense
/// output then covers the last accepted step.
pub(crate) trait Stepper {
    /// `1 / (q + 1)`, `q` the order of the local error estimate.
    fn error_exponent(&self) -> f64;
    /// The states the method keeps.
    fn state(&self) -> &StepState;
    /// Current state.
    fn y(&self) -> &[f64] {
        &self.state().y
    }
    /// Derivative at the current state.
    fn f(&self) -> &[f64] {
        &self.state().f
    }
    /// End state of the last attempt (valid after [`Attempt::Error`]).
    fn y_trial(&self) -> &[f64] {
        &self.state().y_new
    }
    /// Derivative at the end state of the last attempt.
    fn f_trial(&self) -> &[f64];
    /// Resets the method at `(t, y)` (start, or restart after an event).
    fn start<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, y: &[f64], stats: &mut Stats);
    /// Tries a step of size `h` from the current `(t, y)`.
    fn attempt<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, h: f64, opts: &Options, stats: &mut Stats)
        -> Attempt;
    /// Commits the last attempt: the current state becomes its end state.
    fn accept<S: OdeSystem + ?Sized>(&mut self, sys: &S, stats: &mut Stats);
    /// The step-size factor after an accepted step, given the controller's (called
    /// after [`Stepper::accept`]); implicit methods keep the step to reuse a
    /// factorization.
    fn accepted_factor(&self, factor: f64) -> f64 {
        factor
    }
    /// Prepares the dense output of the last accepted step (extra stages if needed).
    fn prepare_dense<S: OdeSystem + ?Sized>(&mut self, sys: &S, stats: &mut Stats);
    /// Dense output at `theta = (t - t_old) / h` in `[0, 1]` of the last accepted step.
    fn dense(&self, theta: f64, out: &mut [f64]);
}

/// Weighted RMS norm used by scipy and MATLAB: `sqrt(mean((e_i / sc_i)^2))` with
/// `sc_i = atol + rtol * max(|y_i|, |y_new_i|)`.
pub(crate) fn error_norm(err: &[f64], y: &[f64], y_new: &[f64], opts: &Options) -> f64 {
    let n = err.len();
    if n == 0 {
        return 0.0;
    }
    let mut s = 0.0;
    for i in 0..n {
        let sc = opts.atol + opts.rtol * y[i].abs().max(y_new[i].abs());
        let e = err[i] / sc;
        s += e * e;
    }
    (s / n as f64).sqrt()
}
