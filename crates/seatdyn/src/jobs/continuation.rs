//! `seatdyn orbit` and `seatdyn continue`: periodic orbits of a periodically forced
//! model by shooting, with their Floquet multipliers, and their pseudo-arclength
//! continuation in a model parameter with the fold, period-doubling and
//! Neimark-Sacker points located (`seatdyn_dynamics::shooting`,
//! `seatdyn_dynamics::continuation`).

use super::dynamics::{channel_states, dyn_failure, orbits, reject_stick_slip, setup, Forcing};
use super::work_size::{seconds_per_period, WorkSize};
use super::{bad, bad_argument, failed, load, Failure};
use crate::defaults::{CONTINUATION_DOUBLINGS, CONTINUATION_MAX_POINTS};
use crate::output::csv_header;
use crate::report::{emit, html_page, Figure, Line, LineStyle};
use crate::result_set::ResultSet;
use seatdyn_dynamics::continuation::{
    continue_orbit, Bifurcation, BifurcationKind, BranchEnd, Continuation, ContinuationSettings,
};
use seatdyn_dynamics::poincare::{stroboscopic, Integration};
use seatdyn_dynamics::shooting::{orbit_amplitude, shoot, Multiplier, PeriodicOrbit, ShootingSettings};
use seatdyn_dynamics::DynamicsError;
use seatdyn_model::{Model, System};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Options shared by `seatdyn orbit` and `seatdyn continue`.
#[derive(Debug, Clone)]
pub struct OrbitCommon {
    /// Model file (TOML).
    pub model: PathBuf,
    pub set: Vec<String>,
    /// Orbit period in forcing periods: K of a period-K orbit.
    pub period: usize,
    /// Start guess: the orbit.json of `seatdyn orbit`, or a CSV whose header names the
    /// states (its last row is used, e.g. a poincare.csv). Default: the model's start
    /// state settled over --transient forcing periods.
    pub guess: Option<PathBuf>,
    /// Forcing period, s (default: from the model's harmonic excitation).
    pub forcing_period: Option<f64>,
    /// Forcing periods integrated to settle the default guess.
    pub transient: usize,
    /// Integration method of the flows: dopri5, dop853 or radau5 (default dop853: the
    /// flows carry the n x n variational system, which an explicit method integrates
    /// without an n(n+1)-square Newton matrix).
    pub method: Option<String>,
    /// Relative tolerance of the flows (state and monodromy matrix).
    pub rtol: f64,
    pub atol: f64,
    /// Output folder.
    pub out: PathBuf,
    /// Also write the plots as PNG.
    pub png: bool,
}

/// Refuses a given forcing period that is not a finite time > 0, naming the option.
fn check_forcing_period(f: &Forcing) -> Result<(), Failure> {
    match f.period {
        Some(p) if !(p.is_finite() && p > 0.0) => {
            Err(bad_argument("forcing_period", format!("`{p}`: expected a finite time > 0 s")))
        }
        _ => Ok(()),
    }
}

impl OrbitCommon {
    fn forcing(&self) -> Forcing {
        Forcing {
            period: self.forcing_period,
            transient: self.transient,
            method: self.method.clone(),
            rtol: self.rtol,
            atol: self.atol,
        }
    }
}

/// Arguments of `seatdyn orbit`.
#[derive(Debug)]
pub struct OrbitArgs {
    pub common: OrbitCommon,
}

/// Arguments of `seatdyn continue`.
#[derive(Debug)]
pub struct ContinueArgs {
    pub common: OrbitCommon,
    /// Parameter path followed (e.g. `cushion.beta1`), in the file's unit for it.
    pub param: String,
    pub from: f64,
    pub to: f64,
    pub steps: Steps,
    /// Node (or state) whose section value the plot shows (default: the first state).
    pub channel: Option<String>,
    /// Also draw the brute-force orbit diagram under the branches, at this many steps
    /// (fresh starts, --transient periods, 100 sampled).
    pub brute_force: Option<usize>,
}

/// Step control of a continuation.
#[derive(Debug, Clone)]
pub struct Steps {
    /// First arclength step in (state, parameter) units (default: 1/50 of the interval).
    pub ds: Option<f64>,
    /// Largest arclength step (default: 1/10 of the interval).
    pub ds_max: Option<f64>,
    /// Points per branch at most.
    pub max_points: usize,
    /// Period doublings whose doubled branch is followed (the cascade): 0 for none.
    pub doublings: usize,
}

impl Default for Steps {
    fn default() -> Steps {
        Steps { ds: None, ds_max: None, max_points: CONTINUATION_MAX_POINTS, doublings: CONTINUATION_DOUBLINGS }
    }
}

fn shooting_settings(f: &Forcing) -> Result<ShootingSettings, Failure> {
    if !(f.rtol > 0.0 && f.rtol < 1.0) {
        return Err(bad_argument("rtol", format!("`{}`: expected a relative tolerance in (0, 1)", f.rtol)));
    }
    if !(f.atol > 0.0 && f.atol.is_finite()) {
        return Err(bad_argument("atol", format!("`{}`: expected a finite absolute tolerance > 0", f.atol)));
    }
    // The flows carry the n x n variational system with the state: an explicit method
    // integrates it without factoring the n(n+1)-square Newton matrix an implicit one
    // needs, which is faster even for a moderately stiff model such as study 4's pilot
    // (8300 1/s): DOP853 unless --method says otherwise.
    let method = match &f.method {
        Some(m) => crate::inputs::method_arg(m)?,
        None => seatdyn_solve::Method::Dop853,
    };
    // Newton stops where the flow's own error would dominate.
    Ok(ShootingSettings {
        tol: (10.0 * f.rtol).max(1e-12),
        int: Integration { method, rtol: f.rtol, atol: f.atol },
        ..ShootingSettings::default()
    })
}

/// Where the first orbit's start guess comes from.
#[derive(Debug, Clone, Default)]
pub enum Guess {
    /// The model's start state settled over the transient.
    #[default]
    Settled,
    /// orbit.json of `seatdyn orbit`, or a CSV naming the states ([`read_guess`]).
    File(PathBuf),
    /// A state vector, in the model's state order (`System::state_names`).
    State(Vec<f64>),
}

impl Guess {
    /// `--guess FILE` or none.
    pub fn from_option(file: Option<&Path>) -> Guess {
        file.map_or(Guess::Settled, |p| Guess::File(p.to_path_buf()))
    }
}

/// The start guess of the first orbit.
fn start_guess(
    sys: &mut System,
    y0: &[f64],
    period: f64,
    f: &Forcing,
    guess: &Guess,
    int: &Integration,
) -> Result<Vec<f64>, Failure> {
    let names = sys.state_names();
    match guess {
        Guess::File(p) => read_guess(p, &names),
        Guess::State(x) if x.len() != names.len() || x.iter().any(|v| !v.is_finite()) => Err(bad(format!(
            "guess: expected {} finite values, one per state ({}), found {}",
            names.len(),
            names.join(", "),
            x.len()
        ))),
        Guess::State(x) => Ok(x.clone()),
        Guess::Settled => {
            let work = WorkSize { periods: f.transient as f64 + 1.0, stored: 0.0 };
            work.check(&format!("the settled start guess: transient = {}", f.transient), || {
                seconds_per_period(sys, y0, period, int)
            })?;
            Ok(stroboscopic(sys, 0.0, y0, period, f.transient, 1, 0.0, int).map_err(dyn_failure)?.final_state)
        }
    }
}

/// A state vector from `path`: a JSON object with `"state": {name: value}` (what
/// `seatdyn orbit` writes), or a CSV whose header names every state (a name may carry
/// its unit, `mass.x [m]`), whose last row is used.
pub fn read_guess(path: &Path, names: &[String]) -> Result<Vec<f64>, Failure> {
    let text =
        std::fs::read_to_string(path).map_err(|e| bad_argument("guess", format!("`{}`: {e}", path.display())))?;
    let at = |what: String| bad_argument("guess", format!("`{}`: {what}", path.display()));
    let by_name: Vec<(String, f64)> = if text.trim_start().starts_with('{') {
        let v: Value = serde_json::from_str(&text).map_err(|e| at(format!("line {}: {e}", e.line())))?;
        let obj =
            v["state"].as_object().ok_or_else(|| at("expected an object `state` of state names and values".into()))?;
        obj.iter()
            .map(|(k, v)| {
                v.as_f64().map(|x| (k.clone(), x)).ok_or_else(|| at(format!("state `{k}`: expected a number")))
            })
            .collect::<Result<_, _>>()?
    } else {
        let mut r = csv::ReaderBuilder::new().flexible(false).from_reader(text.as_bytes());
        let header: Vec<String> = r
            .headers()
            .map_err(|e| at(e.to_string()))?
            .iter()
            .map(|h| h.split(" [").next().unwrap_or(h).trim().to_string())
            .collect();
        let mut last = None;
        for (i, rec) in r.records().enumerate() {
            last = Some((i + 2, rec.map_err(|e| at(e.to_string()))?));
        }
        let (line, rec) = last.ok_or_else(|| at("no data row".into()))?;
        header
            .iter()
            .zip(rec.iter())
            .map(|(h, c)| {
                c.trim()
                    .parse::<f64>()
                    .map(|x| (h.clone(), x))
                    .map_err(|_| at(format!("line {line}, column `{h}`: `{c}` is not a number")))
            })
            .collect::<Result<_, _>>()?
    };
    names
        .iter()
        .map(|n| {
            let v = by_name
                .iter()
                .find(|(k, _)| k == n)
                .map(|p| p.1)
                .ok_or_else(|| at(format!("no value for state `{n}` (states: {})", names.join(", "))))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(at(format!("state `{n}`: expected a finite number, found {v}")))
            }
        })
        .collect()
}

/// A Floquet multiplier of a periodic orbit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MultiplierFigures {
    pub re: f64,
    pub im: f64,
    pub modulus: f64,
    /// Its argument, rad, in (-pi, pi].
    pub angle_rad: f64,
}

impl From<&Multiplier> for MultiplierFigures {
    fn from(m: &Multiplier) -> Self {
        MultiplierFigures { re: m.re, im: m.im, modulus: m.modulus(), angle_rad: m.angle() }
    }
}

fn multipliers(ms: &[Multiplier]) -> Vec<MultiplierFigures> {
    ms.iter().map(MultiplierFigures::from).collect()
}

/// A state vector by state name (SI units of each state).
pub type NamedState = BTreeMap<String, f64>;

fn named(names: &[String], v: &[f64]) -> NamedState {
    names.iter().cloned().zip(v.iter().copied()).collect()
}

/// The figures of `orbit.json` (and of `seatdyn.periodic_orbit`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitFigures {
    pub model: String,
    /// The orbit's period in forcing periods, and the forcing period, s.
    pub period_k: usize,
    pub forcing_period_s: f64,
    /// The state at the section (phase 0), and at each of the k sections.
    pub state: NamedState,
    pub sections: Vec<NamedState>,
    /// Half the peak-to-peak excursion of each state over the orbit.
    pub amplitude: NamedState,
    /// Its Floquet multipliers, and whether all lie inside the unit circle.
    pub multipliers: Vec<MultiplierFigures>,
    pub stable: bool,
    /// Newton's final residual (SI, max norm) and iterations.
    pub residual: f64,
    pub newton_iterations: usize,
}

/// A periodic orbit of a model with what `orbit.json` says of it.
pub struct OrbitResult {
    pub orbit: PeriodicOrbit,
    /// Half the peak-to-peak excursion of every state over the orbit.
    pub amplitude: Vec<f64>,
    pub states: Vec<String>,
    pub figures: OrbitFigures,
}

/// The period-`k` orbit of `model` forced periodically, from `guess`.
pub fn periodic_orbit(model: &Model, f: &Forcing, k: usize, guess: &Guess) -> Result<OrbitResult, Failure> {
    if k == 0 || k > 1024 {
        return Err(bad_argument("period", format!("`{k}`: expected an orbit of 1 to 1024 forcing periods")));
    }
    reject_stick_slip(model)?;
    check_forcing_period(f)?;
    let s = shooting_settings(f)?;
    let (mut sys, y0, period) = setup(model, f.period)?;
    let x0 = start_guess(&mut sys, &y0, period, f, guess, &s.int)?;
    let orbit = shoot(&mut sys, &x0, period, k, &s).map_err(dyn_failure)?;
    let amplitude = orbit_amplitude(&mut sys, &orbit.state, period, k, 64, &s.int).map_err(dyn_failure)?;
    let states = sys.state_names();
    let figures = OrbitFigures {
        model: model.name.clone(),
        period_k: k,
        forcing_period_s: period,
        state: named(&states, &orbit.state),
        sections: orbit.sections.iter().map(|x| named(&states, x)).collect(),
        amplitude: named(&states, &amplitude),
        multipliers: multipliers(&orbit.multipliers),
        stable: orbit.stable(),
        residual: orbit.residual,
        newton_iterations: orbit.iterations,
    };
    Ok(OrbitResult { orbit, amplitude, states, figures })
}

/// Runs `seatdyn orbit`.
pub fn orbit(a: OrbitArgs) -> Result<String, Failure> {
    let c = &a.common;
    let model = load(&c.model, &c.set)?;
    let mut set = ResultSet::begin(&c.out)?;
    set.provenance.input_file(&c.model);
    let r = periodic_orbit(&model, &c.forcing(), c.period, &Guess::from_option(c.guess.as_deref()))?;
    let o = &r.orbit;
    let mut text = format!(
        "{}: period-{} orbit (forcing period {:.6} s), {} after {} Newton iterations (residual {:.2e})\n",
        model.name,
        o.k,
        o.forcing_period,
        if o.stable() { "stable" } else { "unstable" },
        o.iterations,
        o.residual
    );
    let _ = writeln!(text, "{:<24} {:>14} {:>14}", "state", "section", "amplitude");
    for ((n, x), a) in r.states.iter().zip(&o.state).zip(&r.amplitude) {
        let _ = writeln!(text, "{n:<24} {x:>14.6e} {a:>14.6e}");
    }
    let _ = writeln!(text, "Floquet multipliers (|lambda|, angle):");
    for m in &o.multipliers {
        let _ = writeln!(text, "  {:+.8} {:+.8}i   |{:.8}|  {:+.5} rad", m.re, m.im, m.modulus(), m.angle());
    }
    set.write("orbit.html", html_page("seatdyn orbit", &text, &[]).as_bytes())?;
    set.summary("orbit.json", &r.figures);
    set.publish()?;
    Ok(text)
}

/// A continuation of a model's periodic orbit, with what `bifurcations.json` says.
pub struct ContinuationResult {
    pub result: Continuation,
    pub states: Vec<String>,
    /// Wall time, s.
    pub seconds: f64,
    pub figures: ContinuationFigures,
}

/// The figures of `bifurcations.json` (and of `seatdyn.continuation`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContinuationFigures {
    pub model: String,
    /// The parameter followed (a model path) over `from` to `to` (the file's unit).
    pub parameter: String,
    pub from: f64,
    pub to: f64,
    /// The channel of the diagram (`seatdyn continue` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel: Option<String>,
    pub bifurcations: Vec<BifurcationPoint>,
    pub branches: Vec<BranchFigures>,
    /// Ratios of successive period-doubling intervals (the limit is 4.6692...).
    pub feigenbaum_ratios: Vec<f64>,
    /// Orbit integrations of the shooting, and the wall time, s.
    pub shooting_evaluations: usize,
    pub seconds: f64,
}

/// A bifurcation found on a branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BifurcationPoint {
    /// fold, period-doubling or Neimark-Sacker.
    pub kind: String,
    /// Where it is (the file's unit), on which branch, of which orbit period.
    pub parameter: f64,
    pub branch: usize,
    pub period_k: usize,
    /// The multiplier that crossed the unit circle, and all of them there.
    pub multiplier: MultiplierFigures,
    pub multipliers: Vec<MultiplierFigures>,
    pub state: NamedState,
}

/// A branch of periodic orbits followed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchFigures {
    pub period_k: usize,
    pub points: usize,
    /// Why it ended: "reached the interval's end", "max points" or "stopped: ...".
    pub end: String,
    /// The smallest and largest parameter value on it.
    pub parameter_range: [f64; 2],
    /// The bifurcation (index into `bifurcations`) it was switched to from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from_bifurcation: Option<usize>,
}

/// The model at parameter value `p` (the file's unit), ready to run.
fn model_at(model: &Model, param: &str, p: f64, f: &Forcing) -> Result<(System, Vec<f64>, f64), DynamicsError> {
    let mut m = model.clone();
    m.set(param, p, None).map_err(|e| DynamicsError::Invalid(e.to_string()))?;
    setup(&m, f.period).map_err(|e| DynamicsError::Invalid(e.message))
}

/// Follows the period-`k` orbit of `model` in `param` (the file's unit) from `from` to
/// `to`, from `guess` (settled: the start state at `from` settled over the transient).
pub fn continuation(
    model: &Model,
    f: &Forcing,
    param: &str,
    (from, to): (f64, f64),
    k: usize,
    guess: &Guess,
    steps: &Steps,
) -> Result<ContinuationResult, Failure> {
    if !(from.is_finite() && to.is_finite()) || from == to {
        return Err(bad_argument("from", format!("{from} (to {to}): expected two different finite values")));
    }
    if k == 0 || k > 1024 {
        return Err(bad_argument("period", format!("`{k}`: expected an orbit of 1 to 1024 forcing periods")));
    }
    let span = (to - from).abs();
    let ds = steps.ds.unwrap_or(span / 50.0);
    let ds_max = steps.ds_max.unwrap_or(span / 10.0).max(ds);
    if !(ds > 0.0 && ds.is_finite()) {
        return Err(bad_argument("ds", format!("`{ds}`: expected a finite arclength step > 0")));
    }
    if !ds_max.is_finite() {
        return Err(bad_argument("ds_max", format!("`{ds_max}`: expected a finite largest step")));
    }
    if !(2..=1_000_000).contains(&steps.max_points) {
        return Err(bad_argument("max_points", format!("`{}`: expected 2 to 1e6 points", steps.max_points)));
    }
    if steps.doublings > 8 {
        return Err(bad_argument("doublings", format!("`{}`: at most 8 (period 256)", steps.doublings)));
    }
    reject_stick_slip(model)?;
    check_forcing_period(f)?;
    let shooting = shooting_settings(f)?;
    let mut probe = model.clone();
    probe.set(param, from, None)?;
    let (mut sys, y0, period) = setup(&probe, f.period)?;
    let x0 = start_guess(&mut sys, &y0, period, f, guess, &shooting.int)?;
    let states = sys.state_names();
    let s = ContinuationSettings {
        shooting,
        ds,
        ds_min: (ds * 1e-6).max(1e-300),
        ds_max,
        max_points: steps.max_points,
        doublings: steps.doublings,
        ..ContinuationSettings::default()
    };
    let started = std::time::Instant::now();
    let build = |p: f64| model_at(model, param, p, f);
    let result = continue_orbit(&build, &x0, k, from, to, &s).map_err(dyn_failure)?;
    let seconds = started.elapsed().as_secs_f64();
    let figures = continuation_figures(model, param, (from, to), &result, &states, seconds);
    Ok(ContinuationResult { result, states, seconds, figures })
}

/// Feigenbaum ratios `(p_{i+1} - p_i) / (p_{i+2} - p_{i+1})` of the period doublings of
/// a cascade (each on the branch born at the one before).
pub fn feigenbaum_ratios(c: &Continuation) -> Vec<f64> {
    // The chain: the first doubling on the first branch, then each on the branch
    // switched to from the previous one.
    let mut chain: Vec<&Bifurcation> = vec![];
    let mut branch = 0;
    while let Some((index, b)) =
        c.bifurcations.iter().enumerate().find(|(_, b)| b.branch == branch && b.kind == BifurcationKind::PeriodDoubling)
    {
        chain.push(b);
        match c.branches.iter().position(|br| br.from == Some(index)) {
            Some(next) => branch = next,
            None => break,
        }
    }
    chain.windows(3).map(|w| (w[1].parameter - w[0].parameter) / (w[2].parameter - w[1].parameter)).collect()
}

fn continuation_figures(
    model: &Model,
    param: &str,
    (from, to): (f64, f64),
    c: &Continuation,
    states: &[String],
    seconds: f64,
) -> ContinuationFigures {
    let bifurcations = c
        .bifurcations
        .iter()
        .map(|b| BifurcationPoint {
            kind: b.kind.label().to_string(),
            parameter: b.parameter,
            branch: b.branch,
            period_k: b.orbit.k,
            multiplier: (&b.multiplier).into(),
            multipliers: multipliers(&b.orbit.multipliers),
            state: named(states, &b.orbit.state),
        })
        .collect();
    let branches = c
        .branches
        .iter()
        .map(|br| BranchFigures {
            period_k: br.k,
            points: br.points.len(),
            end: match &br.end {
                BranchEnd::Boundary => "reached the interval's end".to_string(),
                BranchEnd::MaxPoints => "max points".into(),
                BranchEnd::Failed(why) => format!("stopped: {why}"),
            },
            parameter_range: [
                br.points.iter().map(|p| p.parameter).fold(f64::INFINITY, f64::min),
                br.points.iter().map(|p| p.parameter).fold(f64::NEG_INFINITY, f64::max),
            ],
            from_bifurcation: br.from,
        })
        .collect();
    ContinuationFigures {
        model: model.name.clone(),
        parameter: param.to_string(),
        from,
        to,
        channel: None,
        bifurcations,
        branches,
        feigenbaum_ratios: feigenbaum_ratios(c),
        shooting_evaluations: c.evaluations,
        seconds,
    }
}

/// `branch.csv`: a row per branch point with its stability, section state, amplitude
/// per state and multipliers.
pub fn branch_csv(param: &str, c: &Continuation, states: &[String]) -> String {
    let n = states.len();
    let mut cols: Vec<(String, &str)> = vec![
        ("branch".into(), ""),
        ("period_k".into(), ""),
        (param.to_string(), ""),
        ("stable".into(), ""),
        ("max_multiplier_modulus".into(), ""),
    ];
    cols.extend(states.iter().map(|s| (s.clone(), "")));
    cols.extend(states.iter().map(|s| (format!("amplitude {s}"), "")));
    for i in 1..=n {
        cols.push((format!("multiplier{i}_re"), ""));
        cols.push((format!("multiplier{i}_im"), ""));
    }
    let mut csv = csv_header(cols);
    for (b, br) in c.branches.iter().enumerate() {
        for p in &br.points {
            let o = &p.orbit;
            let _ = write!(csv, "{b},{},{:e},{},{:e}", br.k, p.parameter, o.stable(), o.multipliers[0].modulus());
            for v in o.state.iter().chain(&p.amplitude) {
                let _ = write!(csv, ",{v:e}");
            }
            for m in &o.multipliers {
                let _ = write!(csv, ",{:e},{:e}", m.re, m.im);
            }
            csv.push('\n');
        }
    }
    csv
}

/// Runs `seatdyn continue`.
pub fn continue_command(a: ContinueArgs) -> Result<String, Failure> {
    let c = &a.common;
    let model = load(&c.model, &c.set)?;
    let mut set = ResultSet::begin(&c.out)?;
    set.provenance.input_file(&c.model);
    let f = c.forcing();
    let r = continuation(
        &model,
        &f,
        &a.param,
        (a.from, a.to),
        c.period,
        &Guess::from_option(c.guess.as_deref()),
        &a.steps,
    )?;
    // The plotted channel.
    let (sys, _, _) = {
        let mut probe = model.clone();
        probe.set(&a.param, a.from, None)?;
        setup(&probe, f.period)?
    };
    let channel = a.channel.clone().unwrap_or_else(|| r.states[0].clone());
    let (ix, _) = channel_states(&sys, &model, &channel)?;
    let brute = match a.brute_force {
        Some(steps) if (1..=100_000).contains(&steps) => {
            let values: Vec<f64> = (0..=steps).map(|i| a.from + (a.to - a.from) * i as f64 / steps as f64).collect();
            let bf_forcing = Forcing { rtol: 1e-9, atol: 1e-12, ..f.clone() };
            Some(orbits(&model, &bf_forcing, &a.param, &values, &channel, "fresh", 100, false)?)
        }
        Some(steps) => return Err(bad_argument("brute_force", format!("`{steps}`: expected 1 to 100000 steps"))),
        None => None,
    };
    let mut text = format!(
        "{}: period-{} orbit continued in {} from {} to {}: {} branch(es), {} points, {} shooting evaluations, {:.2} s\n",
        model.name,
        c.period,
        a.param,
        a.from,
        a.to,
        r.result.branches.len(),
        r.result.branches.iter().map(|b| b.points.len()).sum::<usize>(),
        r.result.evaluations,
        r.seconds
    );
    for (i, br) in r.result.branches.iter().enumerate() {
        let _ =
            writeln!(text, "  branch {i}: period {}, {} points, {}", br.k, br.points.len(), r.figures.branches[i].end);
    }
    if r.result.bifurcations.is_empty() {
        let _ = writeln!(text, "no bifurcation between {} and {}", a.from, a.to);
    }
    for b in &r.result.bifurcations {
        let m = b.multiplier;
        let _ = writeln!(
            text,
            "{:<16} {} = {:.10} on branch {} (period {}): multiplier {:+.8} {:+.8}i, |{:.8}|, angle {:+.6} rad",
            b.kind.label(),
            a.param,
            b.parameter,
            b.branch,
            b.orbit.k,
            m.re,
            m.im,
            m.modulus(),
            m.angle()
        );
    }
    for (i, ratio) in feigenbaum_ratios(&r.result).iter().enumerate() {
        let _ = writeln!(
            text,
            "Feigenbaum ratio of doubling intervals {} and {}: {ratio:.4} (the limit is 4.6692)",
            i + 1,
            i + 2
        );
    }
    let svg = diagram(
        &model.name,
        &a.param,
        &channel,
        ix,
        &r.result,
        brute.as_ref(),
        c.png.then(|| set.dir().join("continuation.png")).as_deref(),
    )?;
    let figures = ContinuationFigures { channel: Some(channel.clone()), ..r.figures.clone() };
    set.write("branch.csv", branch_csv(&a.param, &r.result, &r.states).as_bytes())?;
    set.write("continuation.svg", svg.as_bytes())?;
    set.write("continuation.html", html_page("seatdyn continue", &text, &[svg]).as_bytes())?;
    set.summary("bifurcations.json", &figures);
    set.publish()?;
    Ok(text)
}

/// The orbit diagram of the branches (section values of `ix`; stable solid, unstable
/// dashed), the bifurcation points as large dots, over the brute-force diagram's dots.
pub fn diagram(
    name: &str,
    param: &str,
    channel: &str,
    ix: usize,
    c: &Continuation,
    brute: Option<&super::dynamics::OrbitDiagram>,
    png: Option<&Path>,
) -> Result<String, Failure> {
    let mut xs: Vec<(String, Vec<f64>, Vec<f64>, LineStyle)> = vec![];
    if let Some(bf) = brute {
        let (mut px, mut py) = (vec![], vec![]);
        for o in &bf.orbit {
            for s in &o.section {
                px.push(o.parameter);
                py.push(s[bf.index]);
            }
        }
        xs.push(("brute force".into(), px, py, LineStyle::Dots(1)));
    }
    for (b, br) in c.branches.iter().enumerate() {
        // The branch's points with its bifurcation points in place: a change of
        // stability happens at one, which ends one line and starts the next.
        let mut seq: Vec<(f64, &[Vec<f64>], bool, bool)> = vec![];
        for (i, p) in br.points.iter().enumerate() {
            seq.push((p.parameter, &p.orbit.sections, p.orbit.stable(), false));
            for f in c.bifurcations.iter().filter(|f| f.branch == b && f.after == i && f.orbit.k == br.k) {
                seq.push((f.parameter, &f.orbit.sections, false, true));
            }
        }
        for stable in [true, false] {
            let (mut px, mut py) = (vec![], vec![]);
            for j in 0..br.k {
                for (i, (p, sections, st, at_bifurcation)) in seq.iter().enumerate() {
                    // A bifurcation point belongs to the lines on both sides.
                    let neighbour =
                        |d: isize| seq.get((i as isize + d) as usize).is_some_and(|q| !q.3 && q.2 == stable);
                    let keep = if *at_bifurcation { neighbour(-1) || neighbour(1) } else { *st == stable };
                    px.push(*p);
                    py.push(if keep { sections[j][ix] } else { f64::NAN });
                }
                px.push(f64::NAN);
                py.push(f64::NAN);
            }
            if py.iter().any(|v| v.is_finite()) {
                let label = format!("period {} {}", br.k, if stable { "stable" } else { "unstable" });
                xs.push((label, px, py, if stable { LineStyle::Solid } else { LineStyle::Dashed }));
            }
        }
    }
    if !c.bifurcations.is_empty() {
        let (mut px, mut py) = (vec![], vec![]);
        for b in &c.bifurcations {
            for s in &b.orbit.sections {
                px.push(b.parameter);
                py.push(s[ix]);
            }
        }
        xs.push(("bifurcations".into(), px, py, LineStyle::Dots(4)));
    }
    if xs.is_empty() {
        return Err(failed("nothing to plot"));
    }
    let styles: Vec<LineStyle> = xs.iter().map(|l| l.3).collect();
    let lines: Vec<Line> = xs.iter().map(|(l, x, y, _)| Line { label: l, x, y }).collect();
    let title = format!("{name}: periodic orbits of {channel} over {param}");
    emit(&Figure::new(&title, param, "section value", lines).styles(&styles), png)
}
