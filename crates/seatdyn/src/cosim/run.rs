//! A [`Plan`] run by the network master: the output channels at every communication
//! point and the coupling error of every connection.

use super::file::Plan;
use crate::failure::{failed, Failure};
use seatdyn_cosim::{run_network, Subsystem};

/// Coupling-error statistics of one connection, in its input's unit, over the steps
/// where its input was extrapolated.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CouplingStats {
    pub max: f64,
    pub rms: f64,
    /// The time of the largest error, s.
    pub t_max: f64,
    /// Steps where the input was extrapolated (0: always interpolated, Gauss–Seidel).
    pub steps: usize,
}

/// What a co-simulation produced.
#[derive(Debug, Clone)]
pub struct CosimRun {
    /// Communication points, s (the start included).
    pub t: Vec<f64>,
    /// Channel labels (`unit.variable`) and units of measure.
    pub names: Vec<String>,
    pub units: Vec<String>,
    /// Row-major: `data[k * names.len() + c]`.
    pub data: Vec<f64>,
    /// Per connection, the coupling error at every step (0 where interpolated).
    pub errors: Vec<Vec<f64>>,
    pub stats: Vec<CouplingStats>,
    pub steps: usize,
    /// Steps rejected and taken again shorter (error control with rollback).
    pub rejected: u64,
    pub min_step: f64,
    pub max_step: f64,
    pub wall_s: f64,
}

impl CosimRun {
    /// One channel's samples.
    pub fn channel(&self, name: &str) -> Option<Vec<f64>> {
        let w = self.names.len();
        let c = self.names.iter().position(|n| n == name)?;
        Some((0..self.t.len()).map(|k| self.data[k * w + c]).collect())
    }
}

/// Runs `plan` to its duration; `progress(t, t_end)` after each step.
pub fn run(plan: &mut Plan, progress: &mut dyn FnMut(f64, f64)) -> Result<CosimRun, Failure> {
    let start = std::time::Instant::now();
    let names: Vec<String> = plan.channels.iter().map(|c| c.2.clone()).collect();
    let units: Vec<String> = plan.channels.iter().map(|c| c.3.clone()).collect();
    let n_links = plan.links.len();
    let mut out = CosimRun {
        t: vec![],
        names,
        units,
        data: vec![],
        errors: vec![vec![]; n_links],
        stats: vec![CouplingStats::default(); n_links],
        steps: 0,
        rejected: 0,
        min_step: f64::INFINITY,
        max_step: 0.0,
        wall_s: 0.0,
    };
    let mut subsystems: Vec<&mut dyn Subsystem> = plan.units.iter_mut().map(|u| u.as_subsystem()).collect();
    // The start: every unit's initial outputs.
    out.t.push(subsystems.first().map_or(0.0, |s| s.time()));
    for &(u, o, _, _) in &plan.channels {
        let mut y = vec![0.0; subsystems[u].n_outputs()];
        subsystems[u].outputs(&mut y);
        out.data.push(y[o]);
    }
    for e in &mut out.errors {
        e.push(0.0);
    }
    let duration = plan.duration;
    let mut sums = vec![0.0; n_links];
    let rejected = run_network(&mut subsystems, &plan.links, &plan.order, &plan.settings, duration, |r| {
        out.t.push(r.t);
        for &(u, o, _, _) in &plan.channels {
            out.data.push(r.outputs[u][o]);
        }
        for (k, e) in r.errors.iter().enumerate() {
            let v = e.unwrap_or(0.0);
            out.errors[k].push(v);
            if e.is_some() {
                let s = &mut out.stats[k];
                s.steps += 1;
                sums[k] += v * v;
                if v > s.max {
                    s.max = v;
                    s.t_max = r.t;
                }
            }
        }
        out.steps += 1;
        out.min_step = out.min_step.min(r.step);
        out.max_step = out.max_step.max(r.step);
        progress(r.t, duration);
    })
    .map_err(|e| {
        let message = match &e {
            seatdyn_cosim::CosimError::Subsystem { side, t, message } => {
                format!("unit `{}` failed at t = {t} s: {message}", plan.info[side - 1].name)
            }
            other => other.to_string(),
        };
        failed(format!("{}: {message}", plan.name))
    })?;
    out.rejected = rejected;
    for (s, sum) in out.stats.iter_mut().zip(sums) {
        if s.steps > 0 {
            s.rms = (sum / s.steps as f64).sqrt();
        }
    }
    if !out.data.iter().all(|v| v.is_finite()) {
        return Err(failed(format!("{}: an output became non-finite", plan.name)));
    }
    out.wall_s = start.elapsed().as_secs_f64();
    Ok(out)
}
