//! Co-simulation of two subsystems that exchange coupling variables only at
//! communication points `t_k = k H` (study 2's ADAMS ⇄ MARC coupling through ACIS).
//!
//! Between communication points a subsystem sees its inputs as a polynomial in time:
//! *extrapolated* from the other side's past outputs (constant, linear or quadratic:
//! the last 1, 2 or 3 communicated values), or, for the second subsystem of a
//! Gauss–Seidel step, *interpolated* through the first side's outputs including the
//! new one at `t + H`. At every step the master logs the coupling error: the
//! difference between the output of the second subsystem predicted by extrapolation
//! and the one it then computed (`|f_p − f_c|` in the source). Each subsystem keeps its
//! own internal step size (asynchronous stepping), and the communication step can be
//! adapted from the coupling error.
//!
//! The master is generic over [`Subsystem`]; it knows nothing of what the subsystems
//! model (seatdyn models, the FE cushion, imported FMI 2.0 units). [`run`] couples two
//! units output-to-input; [`network::run_network`] any number through named links.

pub mod network;
pub mod ode;

pub use network::{input_rates, run_network, Link, NetworkRecord};

use std::collections::VecDeque;

/// A unit that advances in time with inputs given as functions of time.
pub trait Subsystem {
    fn n_inputs(&self) -> usize;
    fn n_outputs(&self) -> usize;
    /// The current time, s.
    fn time(&self) -> f64;
    /// Writes the outputs at the current time (after the last `advance`, with its
    /// inputs at the end of the step for direct feed-through).
    fn outputs(&self, out: &mut [f64]);
    /// Advances from `time()` to `time() + h`; `inputs(t, u)` writes the inputs at any
    /// `t` in that interval.
    fn advance(&mut self, h: f64, inputs: &dyn Fn(f64, &mut [f64])) -> Result<(), String>;
    /// Saves everything a step changes, so that the master can reject the step and take
    /// it again shorter; `None` if the unit cannot (then no step is rejected).
    fn save(&mut self) -> Option<Box<dyn std::any::Any>> {
        None
    }
    /// Returns to a state [`Subsystem::save`] gave.
    fn restore(&mut self, _saved: &dyn std::any::Any) -> Result<(), String> {
        Err("this unit cannot roll a step back".into())
    }
}

/// The order in which the two subsystems advance over a communication step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    /// Both advance at once with extrapolated inputs.
    Jacobi,
    /// The first advances with extrapolated inputs, then the second with the first's
    /// outputs interpolated over the step (the source's Figure 8).
    GaussSeidel,
}

impl Scheme {
    /// The name files and reports use: `gauss-seidel` or `jacobi`.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::GaussSeidel => "gauss-seidel",
            Scheme::Jacobi => "jacobi",
        }
    }

    /// The scheme of that name, if any.
    pub fn parse(name: &str) -> Option<Scheme> {
        [Scheme::GaussSeidel, Scheme::Jacobi].into_iter().find(|s| s.name() == name)
    }
}

/// Master settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub scheme: Scheme,
    /// Polynomial degree of the extrapolation: 0 constant, 1 linear, 2 quadratic.
    pub extrapolation: usize,
    /// Communication step, s (the first step when adaptive).
    pub step: f64,
    /// Adapt the communication step to keep the coupling error near this value (in the
    /// units of the second subsystem's outputs); `None` for a fixed step.
    pub error_target: Option<f64>,
    pub min_step: f64,
    pub max_step: f64,
    /// With `error_target`: a step whose coupling error exceeds this many times the
    /// target is rejected and taken again shorter, when every unit can roll back
    /// ([`Subsystem::save`]); `None` never rejects.
    pub reject_above: Option<f64>,
    /// Both subsystems start from rest (a static equilibrium): the extrapolation may
    /// treat their outputs as constant before the start instead of falling back to
    /// lower degrees over the first steps. Without it the start-up steps limit the
    /// global error to O(H^2).
    pub start_at_rest: bool,
}

impl Settings {
    pub fn fixed(scheme: Scheme, extrapolation: usize, step: f64) -> Settings {
        Settings {
            scheme,
            extrapolation,
            step,
            error_target: None,
            min_step: step,
            max_step: step,
            reject_above: None,
            start_at_rest: false,
        }
    }
}

/// Why a co-simulation stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CosimError {
    #[error("extrapolation degree {0}; expected 0, 1 or 2")]
    Degree(usize),
    #[error("communication step {0} s; expected a positive finite step")]
    Step(f64),
    #[error("subsystem {side} has {outputs} outputs but its partner takes {inputs} inputs")]
    Mismatch { side: usize, outputs: usize, inputs: usize },
    #[error("subsystem {side} failed at t = {t} s: {message}")]
    Subsystem { side: usize, t: f64, message: String },
    #[error("link {link}: {message}")]
    Link { link: usize, message: String },
    #[error("Gauss-Seidel order {0:?}: expected every unit once")]
    Order(Vec<usize>),
    /// A stop was requested (`seatdyn_solve::cancel`).
    #[error("interrupted at t = {t} s")]
    Cancelled { t: f64 },
}

/// One logged communication step.
#[derive(Debug, Clone, PartialEq)]
pub struct CouplingRecord {
    /// Time at the end of the step, s.
    pub t: f64,
    pub step: f64,
    /// Outputs of subsystem 1 and 2 at `t`.
    pub outputs_1: Vec<f64>,
    pub outputs_2: Vec<f64>,
    /// The second subsystem's outputs predicted by extrapolation to `t`.
    pub predicted_2: Vec<f64>,
    /// `max_i |predicted_2 − outputs_2|`: the local coupling error of this step.
    pub error: f64,
    /// The running sum of `error` over the steps so far: a conservative bound on the
    /// accumulated (global) coupling error of the second subsystem's outputs for a
    /// stable coupled system, where each local defect is carried forward at most
    /// undiminished.
    pub accumulated: f64,
}

/// Communicated samples of one side: (time, outputs), newest last.
#[derive(Debug, Clone, Default)]
struct History {
    samples: VecDeque<(f64, Vec<f64>)>,
}

impl History {
    /// The number of values per sample.
    fn width(&self) -> usize {
        self.samples.back().map_or(0, |s| s.1.len())
    }

    /// The newest sample's values.
    fn newest(&self) -> &[f64] {
        self.samples.back().map_or(&[], |s| &s.1)
    }

    fn push(&mut self, t: f64, y: Vec<f64>) {
        self.samples.push_back((t, y));
        while self.samples.len() > 3 {
            self.samples.pop_front();
        }
    }

    /// The Lagrange polynomial through the newest `degree + 1` samples (fewer at the
    /// start), evaluated at `t`.
    fn eval(&self, degree: usize, t: f64, out: &mut [f64]) {
        let n = self.samples.len().min(degree + 1);
        let pts: Vec<&(f64, Vec<f64>)> = self.samples.iter().skip(self.samples.len() - n).collect();
        out.iter_mut().for_each(|v| *v = 0.0);
        for (i, (ti, yi)) in pts.iter().enumerate() {
            let mut w = 1.0;
            for (j, (tj, _)) in pts.iter().enumerate() {
                if i != j {
                    w *= (t - tj) / (ti - tj);
                }
            }
            for (o, y) in out.iter_mut().zip(yi) {
                *o += w * y;
            }
        }
    }
}

/// Runs the coupled pair from their common current time to `t_end`, calling
/// `on_step` after every communication step. Subsystem 1's outputs are subsystem 2's
/// inputs and vice versa (a [`run_network`] of two units in that order; the logged
/// coupling error is that of subsystem 2's outputs).
pub fn run<A: Subsystem, B: Subsystem>(
    a: &mut A,
    b: &mut B,
    settings: &Settings,
    t_end: f64,
    mut on_step: impl FnMut(&CouplingRecord),
) -> Result<Vec<CouplingRecord>, CosimError> {
    if a.n_outputs() != b.n_inputs() {
        return Err(CosimError::Mismatch { side: 1, outputs: a.n_outputs(), inputs: b.n_inputs() });
    }
    if b.n_outputs() != a.n_inputs() {
        return Err(CosimError::Mismatch { side: 2, outputs: b.n_outputs(), inputs: a.n_inputs() });
    }
    let links: Vec<Link> = (0..a.n_outputs())
        .map(|i| Link { from: (0, i), to: (1, i), gain: 1.0 })
        .chain((0..b.n_outputs()).map(|i| Link { from: (1, i), to: (0, i), gain: 1.0 }))
        .collect();
    let mut log: Vec<CouplingRecord> = Vec::new();
    let mut units: [&mut dyn Subsystem; 2] = [a, b];
    run_network(&mut units, &links, &[0, 1], settings, t_end, |r| {
        let error = r.outputs[1].iter().zip(&r.predicted[1]).map(|(c, p)| (p - c).abs()).fold(0.0, f64::max);
        let record = CouplingRecord {
            accumulated: log.last().map_or(0.0, |l| l.accumulated) + error,
            t: r.t,
            step: r.step,
            outputs_1: r.outputs[0].clone(),
            outputs_2: r.outputs[1].clone(),
            predicted_2: r.predicted[1].clone(),
            error,
        };
        on_step(&record);
        log.push(record);
    })?;
    Ok(log)
}
