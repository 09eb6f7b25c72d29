//! Orbit (bifurcation) diagrams: for each value of a parameter, the stroboscopic
//! section of the steady response, from fresh initial conditions (points in parallel)
//! or by continuation from the previous value's final state (forward, or forward then
//! backward to expose coexisting attractors and hysteresis).

use crate::poincare::{stroboscopic, Integration};
use crate::DynamicsError;
use rayon::prelude::*;
use seatdyn_solve::Switching;

/// How each parameter value starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// From the system's own initial state at every value (runs in parallel).
    Fresh,
    /// From the final state of the previous value, in increasing order.
    Continuation,
    /// Continuation up, then down again.
    ForwardBackward,
}

/// One value of the diagram.
#[derive(Debug, Clone)]
pub struct OrbitPoint {
    pub parameter: f64,
    /// `false` for the backward leg of a forward-backward sweep.
    pub forward: bool,
    /// Section states, one per sampled period.
    pub section: Vec<Vec<f64>>,
}

/// A system ready to run at one parameter value: the system, its start state, and the
/// forcing period, s.
pub type Setup<S> = (S, Vec<f64>, f64);

/// Computes the diagram. `build(p)` returns the system at parameter `p` with its fresh
/// start state and forcing period.
pub fn orbit_diagram<S, B>(
    params: &[f64],
    build: B,
    start: Start,
    transient: usize,
    samples: usize,
    int: &Integration,
) -> Result<Vec<OrbitPoint>, DynamicsError>
where
    S: Switching + Send,
    B: Fn(f64) -> Result<Setup<S>, DynamicsError> + Sync,
{
    match start {
        Start::Fresh => params
            .par_iter()
            .map(|&p| {
                let (mut sys, y0, period) = build(p)?;
                let s = stroboscopic(&mut sys, 0.0, &y0, period, transient, samples, 0.0, int)?;
                Ok(OrbitPoint { parameter: p, forward: true, section: s.points })
            })
            .collect(),
        Start::Continuation | Start::ForwardBackward => {
            let mut out = vec![];
            let mut legs: Vec<(Vec<f64>, bool)> = vec![(params.to_vec(), true)];
            if start == Start::ForwardBackward {
                legs.push((params.iter().rev().cloned().collect(), false));
            }
            let mut carry: Option<Vec<f64>> = None;
            for (values, forward) in legs {
                for p in values {
                    let (mut sys, fresh, period) = build(p)?;
                    // The previous leg ended after a whole number of periods, so restarting
                    // the clock at 0 keeps the forcing phase.
                    let y0 = carry.take().unwrap_or(fresh);
                    let s = stroboscopic(&mut sys, 0.0, &y0, period, transient, samples, 0.0, int)?;
                    carry = Some(s.final_state);
                    out.push(OrbitPoint { parameter: p, forward, section: s.points });
                }
            }
            Ok(out)
        }
    }
}
