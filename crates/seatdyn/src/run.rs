//! A dynamic run with its summary figures: what `seatdyn simulate` computes before it
//! writes `timeseries.csv`, `summary.json` and `report.html`, and what the Python
//! module's `Model.simulate` returns.
//!
//! Channels are SI: displacements in m (positive up, from the unloaded geometry),
//! velocities in m/s, accelerations in m/s^2, forces in N (tension positive).

use crate::comfort::ComfortFigures;
use crate::failure::{failed, Failure};
use crate::output::channel_stats;
use seatdyn_model::model::NodeKind;
use seatdyn_model::simulate::{prepare, Output, RunOptions};
use seatdyn_model::Model;
use seatdyn_signal::comfort::{comfort_reaction, figures};
use seatdyn_signal::weighting::Weighting;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The figures of one channel of a run, in its unit (`unit`: `m`, `m/s`, `m/s^2`, `N`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelSummary {
    pub unit: String,
    pub rms: f64,
    /// Largest absolute value.
    pub peak: f64,
    /// Peak over r.m.s. (0 for a channel at rest).
    pub crest_factor: f64,
}

/// How the integration went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverSummary {
    /// `dopri5`, `dop853` or `radau5`.
    pub method: String,
    pub rtol: f64,
    pub atol: f64,
    pub steps_accepted: u64,
    pub steps_rejected: u64,
    pub rhs_evals: u64,
    pub jacobian_evals: u64,
    pub lu_decompositions: u64,
    pub events: u64,
    /// Wall time of the integration, s.
    pub wall_time_s: f64,
}

/// The static solve a run started from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EquilibriumSummary {
    pub iterations: usize,
    /// Largest residual force at the solution, N.
    pub residual_n: f64,
}

/// `summary.json` of `seatdyn simulate`: the run, every channel's r.m.s. and peak, and
/// the ISO 2631-1 Wk figures of every mass node's acceleration (`NODE.a`; SEAT % against
/// the first base node's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    pub model: String,
    pub model_file: String,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Output sampling rate, Hz.
    pub fs_hz: f64,
    pub samples: usize,
    pub solver: SolverSummary,
    /// `None` when the run started from the model's `[initial]` state.
    pub equilibrium: Option<EquilibriumSummary>,
    pub channels: BTreeMap<String, ChannelSummary>,
    pub comfort: BTreeMap<String, ComfortFigures>,
}

/// A finished run: the sampled channels at `t = k / fs` and the figures of
/// `summary.json`.
pub struct Run {
    pub output: Output,
    /// What `seatdyn simulate` writes as `summary.json`.
    pub summary: RunSummary,
    /// One line per channel and per comfort figure, as the report shows them.
    pub lines: Vec<String>,
}

impl Run {
    /// The output times, s.
    pub fn times(&self) -> Vec<f64> {
        (0..self.output.n_samples()).map(|k| k as f64 / self.output.fs).collect()
    }
}

/// Fails, naming the channel and the time, when a channel's samples or its r.m.s. are
/// not finite numbers: a run never reports NaN, infinity or an overflowed figure.
fn finite_channel(name: &str, x: &[f64], rms: f64, fs: f64) -> Result<(), Failure> {
    if let Some(k) = x.iter().position(|v| !v.is_finite()) {
        return Err(failed(format!(
            "channel `{name}` is {} at t = {} s: the response diverges or an input is too large",
            x[k],
            k as f64 / fs
        )));
    }
    if !rms.is_finite() {
        let (k, top) = x.iter().enumerate().fold((0, 0.0f64), |a, (i, v)| if v.abs() > a.1 { (i, v.abs()) } else { a });
        return Err(failed(format!(
            "channel `{name}` reaches {top:e} at t = {} s and its r.m.s. overflows: the response diverges or an input is too large",
            k as f64 / fs
        )));
    }
    Ok(())
}

/// Solves the static equilibrium (unless the model gives `[initial]`), integrates the
/// model over the run with the options' overrides, and computes the summary: r.m.s.,
/// peak and crest factor of every channel, and the ISO 2631-1 Wk figures of every
/// mass node's acceleration (with SEAT % against the first base node's).
/// `progress(t, t_end)` is called after every integration step with the time reached
/// and the end of the run, s.
pub fn simulate(model: &Model, opts: &RunOptions, progress: &mut dyn FnMut(f64, f64)) -> Result<Run, Failure> {
    let mut prep = prepare(model, opts)?;
    let t_end = (prep.n_samples - 1) as f64 / prep.fs;
    let started = std::time::Instant::now();
    let output = prep.run(&mut |t| progress(t, t_end)).map_err(|e| failed(e.to_string()))?;
    let wall = started.elapsed().as_secs_f64();

    let mut channels = BTreeMap::new();
    let mut lines = vec![];
    for (name, unit) in output.names.iter().zip(&output.units) {
        let x = output.channel(name).unwrap_or_default();
        let (rms, peak, crest) = channel_stats(&x);
        finite_channel(name, &x, rms, output.fs)?;
        // r.m.s. and peak in the channel's unit; the crest factor is a ratio.
        channels.insert(name.clone(), ChannelSummary { unit: unit.to_string(), rms, peak, crest_factor: crest });
        lines.push(format!("{name:<28} rms {rms:12.5e}  peak {peak:12.5e} {unit:<6} crest {crest:6.2}"));
    }
    let mut comfort = BTreeMap::new();
    let wk = Weighting::Wk;
    let base_aw = model
        .nodes
        .iter()
        .find(|n| n.kind == NodeKind::Base)
        .and_then(|n| output.channel(&format!("{}.a", n.name)))
        .map(|a| figures(&wk.apply_fft(&a, output.fs), output.fs, 1.0).aw);
    for n in model.nodes.iter().filter(|n| matches!(n.kind, NodeKind::Mass(_))) {
        let name = format!("{}.a", n.name);
        if let Some(a) = output.channel(&name) {
            let g = figures(&wk.apply_fft(&a, output.fs), output.fs, 1.0);
            if ![g.aw, g.vdv, g.msdv, g.mtvv_linear].iter().all(|v| v.is_finite()) {
                return Err(failed(format!(
                    "channel `{name}`: its ISO 2631-1 figures overflow (VDV {:e}): the response diverges",
                    g.vdv
                )));
            }
            let mut j = ComfortFigures::new(wk, &g);
            j.seat_percent = base_aw.filter(|b| *b > 0.0).map(|b| 100.0 * g.aw / b);
            lines.push(format!(
                "{name:<28} Wk: a_w {:.4} m/s^2, VDV {:.4} m/s^1.75, MTVV {:.4} m/s^2, {}",
                g.aw,
                g.vdv,
                g.mtvv_linear,
                comfort_reaction(g.aw)
            ));
            comfort.insert(name, j);
        }
    }
    let st = &output.stats;
    let summary = RunSummary {
        model: model.name.clone(),
        model_file: model.file.clone(),
        duration_s: t_end,
        fs_hz: output.fs,
        samples: output.n_samples(),
        solver: SolverSummary {
            method: output.method.name().to_string(),
            rtol: prep.options.rtol,
            atol: prep.options.atol,
            steps_accepted: st.steps_accepted,
            steps_rejected: st.steps_rejected,
            rhs_evals: st.rhs_evals,
            jacobian_evals: st.jacobian_evals,
            lu_decompositions: st.lu_decompositions,
            events: st.events,
            wall_time_s: wall,
        },
        equilibrium: prep
            .equilibrium
            .as_ref()
            .map(|e| EquilibriumSummary { iterations: e.iterations, residual_n: e.residual }),
        channels,
        comfort,
    };
    Ok(Run { output, summary, lines })
}
