//! `seatdyn lyapunov`, `seatdyn poincare` and `seatdyn bifurcation`: the nonlinear
//! dynamics of a model forced periodically, each writing CSV, JSON and plots.

use super::work_size::{seconds_per_period, WorkSize};
use super::{bad, bad_argument, failed, load, Failure};
use crate::defaults::{DYNAMICS_ATOL, DYNAMICS_RTOL, TRANSIENT_PERIODS};
use crate::output::csv_header;
use crate::progress::{Clocked, Stage};
use crate::report::{emit, html_page, Figure, Line};
use crate::result_set::ResultSet;
use seatdyn_dynamics::classify::{classify, dominant_frequencies, Regime};
use seatdyn_dynamics::lyapunov::{spectrum, LyapunovResult, LyapunovSettings};
use seatdyn_dynamics::orbit::{orbit_diagram, OrbitPoint, Start};
use seatdyn_dynamics::poincare::{stroboscopic, Integration};
use seatdyn_dynamics::DynamicsError;
use seatdyn_model::elements::{FrictionModel, Law};
use seatdyn_model::model::ExcitationSource;
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::{Model, System};
use seatdyn_signal::Signal;
use seatdyn_solve::{integrate_switching, OdeSystem, Options, Stats};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// How a forced response is computed: the forcing period, the transient discarded
/// and the integration. What the three commands, their Python functions and sweep
/// tasks share.
#[derive(Debug, Clone)]
pub struct Forcing {
    /// Forcing period, s (default: from the model's harmonic excitation).
    pub period: Option<f64>,
    /// Forcing periods discarded before sampling.
    pub transient: usize,
    /// Integration method: dopri5, dop853 or radau5 (default: the model file's
    /// `[solver] method`; radau5 for models with stiff modes, such as a light cushion mass).
    pub method: Option<String>,
    pub rtol: f64,
    pub atol: f64,
}

impl Default for Forcing {
    fn default() -> Forcing {
        Forcing { period: None, transient: TRANSIENT_PERIODS, method: None, rtol: DYNAMICS_RTOL, atol: DYNAMICS_ATOL }
    }
}

/// Options shared by the three commands.
#[derive(Debug, Clone)]
pub struct Common {
    /// Model file (TOML).
    pub model: PathBuf,
    pub set: Vec<String>,
    pub forcing: Forcing,
    /// Output folder.
    pub out: PathBuf,
    /// Also write the plots as PNG.
    pub png: bool,
}

/// Arguments of `seatdyn lyapunov`.
#[derive(Debug)]
pub struct LyapunovArgs {
    pub common: Common,
    /// Number of exponents (default: all).
    pub exponents: Option<usize>,
    /// Averaging length, forcing periods.
    pub periods: usize,
}

/// Arguments of `seatdyn poincare`.
#[derive(Debug)]
pub struct PoincareArgs {
    pub common: Common,
    /// Node whose displacement and velocity are plotted (or a state name).
    pub channel: String,
    /// Section points (forcing periods sampled).
    pub points: usize,
    /// Phase of the section within the period, 0..1.
    pub phase: f64,
    /// Also compute the largest Lyapunov exponent for the regime label.
    pub lyapunov: bool,
}

/// Arguments of `seatdyn bifurcation`.
#[derive(Debug)]
pub struct BifurcationArgs {
    pub common: Common,
    /// Parameter path swept (e.g. `cushion.beta1`), in the file's unit for it.
    pub param: String,
    pub from: f64,
    pub to: f64,
    pub steps: usize,
    /// Node (or state) sampled at the section.
    pub channel: String,
    /// fresh (parallel), continuation, or forward-backward.
    pub start: String,
    /// Section points per parameter value.
    pub samples: usize,
    /// Also compute the largest Lyapunov exponent per value (over `samples` periods).
    pub lyapunov: bool,
}

pub fn dyn_failure(e: DynamicsError) -> Failure {
    failed(e.to_string())
}

/// The forcing period of a model: the given one, or that of its harmonic excitation(s).
pub fn forcing_period(model: &Model, given: Option<f64>) -> Result<f64, Failure> {
    if let Some(p) = given {
        return if p.is_finite() && p > 0.0 {
            Ok(p)
        } else {
            Err(bad_argument("period", format!("must be a finite time > 0 s, found {p}")))
        };
    }
    let freqs: Vec<f64> = model
        .excitations
        .iter()
        .filter_map(|x| match &x.source {
            ExcitationSource::Generated(Signal::Harmonic { frequency, .. }) => Some(*frequency),
            _ => None,
        })
        .collect();
    match freqs.as_slice() {
        [f] => Ok(1.0 / f),
        [] => Err(bad_argument("period", "the model has no harmonic excitation: give the forcing period")),
        _ if freqs.iter().all(|f| (f - freqs[0]).abs() < 1e-12 * f) => Ok(1.0 / freqs[0]),
        _ => Err(bad_argument(
            "period",
            "the model has harmonic excitations of different frequencies: give the forcing period",
        )),
    }
}

/// Refuses a run of `transient + periods` forcing periods that ends beyond floating
/// point (a period near 1e308 s).
fn run_span(period: f64, transient: usize, periods: usize) -> Result<(), Failure> {
    let end = (transient as f64 + periods as f64 + 1.0) * period;
    if end.is_finite() {
        Ok(())
    } else {
        Err(bad_argument(
            "period",
            format!("{period:e} s: {transient} transient and {periods} sampled periods would end at t = {end:e} s"),
        ))
    }
}

/// The model's system at its start state (static equilibrium or `[initial]`).
pub fn setup(model: &Model, given_period: Option<f64>) -> Result<(System, Vec<f64>, f64), Failure> {
    let period = forcing_period(model, given_period)?;
    // Two output samples over one period: only the system and its start state are used.
    let opts = RunOptions { duration: Some(period), fs: Some(2.0 / period), ..RunOptions::default() };
    let prep = prepare(model, &opts)?;
    Ok((prep.system, prep.start, period))
}

pub(crate) fn reject_stick_slip(model: &Model) -> Result<(), Failure> {
    if let Some(e) =
        model.elements.iter().find(|e| matches!(e.law, Law::Friction { model: FrictionModel::StickSlip, .. }))
    {
        return Err(bad(format!(
            "element `{}` uses exact stick/slip friction, whose discontinuous law has no tangent dynamics: use model = \"regularized\" with an explicit v_eps",
            e.name
        )));
    }
    Ok(())
}

/// State indices of a channel: a mass node gives (x, v); a state name gives itself.
pub fn channel_states(sys: &System, model: &Model, ch: &str) -> Result<(usize, Option<usize>), Failure> {
    if let Some((ix, _)) = model.node(ch).and_then(|n| sys.mass_state(n)) {
        return Ok((ix, Some(ix + 1)));
    }
    let name = ch.strip_suffix(".x").unwrap_or(ch);
    if let Some((ix, _)) = model.node(name).and_then(|n| sys.mass_state(n)) {
        return Ok((ix, Some(ix + 1)));
    }
    sys.state_index(ch).map(|i| (i, None)).ok_or_else(|| {
        bad_argument(
            "channel",
            format!("`{ch}`: expected a mass node or a state (states: {})", sys.state_names().join(", ")),
        )
    })
}

/// Section points closer than this (the channel's unit) count as one point: a small
/// fraction of the response amplitude, and never finer than the integration resolves
/// (the section points of a periodic response scatter by about `rtol` times the
/// amplitude with an accuracy-limited method such as Radau IIA).
pub fn section_tolerance(amplitude: f64, rtol: f64) -> f64 {
    1e-6f64.max(20.0 * rtol) * amplitude
}

fn integration(f: &Forcing, model: &Model) -> Result<Integration, Failure> {
    if f.rtol.is_nan() || f.rtol <= 0.0 {
        return Err(bad_argument("rtol", format!("`{}`: expected a relative tolerance > 0", f.rtol)));
    }
    if f.atol.is_nan() || f.atol <= 0.0 {
        return Err(bad_argument("atol", format!("`{}`: expected an absolute tolerance > 0", f.atol)));
    }
    let method = match &f.method {
        Some(m) => crate::inputs::method_arg(m)?,
        None => model.solver.method,
    };
    Ok(Integration { method, rtol: f.rtol, atol: f.atol })
}

/// Begins the result set of a dynamics command (its model file as the input).
fn begin(c: &Common) -> Result<ResultSet, Failure> {
    let mut set = ResultSet::begin(&c.out)?;
    set.provenance.input_file(&c.model);
    Ok(set)
}

/// Writes `files` and the main JSON `summary` into `set` and publishes it.
fn publish(mut set: ResultSet, files: Vec<(&str, Vec<u8>)>, summary: (&str, &impl Serialize)) -> Result<(), Failure> {
    for (name, bytes) in files {
        set.write(name, &bytes)?;
    }
    set.summary(summary.0, summary.1);
    set.publish().map(|_| ())
}

/// Where a PNG goes in the set when `--png` is given.
fn png(c: &Common, set: &ResultSet, name: &str) -> Option<PathBuf> {
    c.png.then(|| set.dir().join(name))
}

/// Lyapunov exponents of a forced model and how their running averages converged.
pub struct Exponents {
    /// Forcing period, s.
    pub period: f64,
    /// The exponents (1/s, largest first) and their running averages.
    pub result: LyapunovResult,
    /// The figures of `lyapunov.json`.
    pub figures: LyapunovFigures,
}

/// The figures of `lyapunov.json` (and of `seatdyn.lyapunov`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LyapunovFigures {
    pub model: String,
    /// Forcing period, s.
    pub period_s: f64,
    /// The exponents, 1/s, largest first.
    pub exponents_per_s: Vec<f64>,
    /// The exponents times the forcing period (per period, dimensionless).
    pub exponents_per_period: Vec<f64>,
    /// Averaging time, s, after a transient of `transient_s`.
    pub averaged_s: f64,
    pub transient_s: f64,
    /// The state names, in the order of the state vector.
    pub states: Vec<String>,
    /// The sum of the exponents computed.
    #[serde(flatten)]
    pub sum: ExponentSum,
}

/// The sum of the exponents computed, 1/s. Of the whole spectrum it is the mean
/// divergence of the flow (key `sum_per_s`); of only the `count` largest it is that
/// partial sum, and its key says so (`sum_of_{count}_largest_per_s`), so that nobody
/// reads it as the divergence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentSum {
    pub per_s: f64,
    /// How many exponents are summed; `None` when all of them are.
    pub count: Option<usize>,
}

impl ExponentSum {
    fn key(&self) -> String {
        match self.count {
            None => "sum_per_s".into(),
            Some(k) => format!("sum_of_{k}_largest_per_s"),
        }
    }
}

impl Serialize for ExponentSum {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(1))?;
        m.serialize_entry(&self.key(), &self.per_s)?;
        m.end()
    }
}

impl<'de> Deserialize<'de> for ExponentSum {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let entries = std::collections::BTreeMap::<String, f64>::deserialize(d)?;
        for (key, per_s) in entries {
            if key == "sum_per_s" {
                return Ok(ExponentSum { per_s, count: None });
            }
            let count = key.strip_prefix("sum_of_").and_then(|k| k.strip_suffix("_largest_per_s"));
            if let Some(count) = count.and_then(|k| k.parse().ok()) {
                return Ok(ExponentSum { per_s, count: Some(count) });
            }
        }
        Err(serde::de::Error::missing_field("sum_per_s"))
    }
}

/// The `count` largest Lyapunov exponents (all when `None`) of `model` forced
/// periodically, averaged over `periods` forcing periods after the transient, with
/// renormalization once a period.
pub fn exponents(model: &Model, f: &Forcing, count: Option<usize>, periods: usize) -> Result<Exponents, Failure> {
    reject_stick_slip(model)?;
    let (mut sys, y0, period) = setup(model, f.period)?;
    let n = sys.dim();
    let int = integration(f, model)?;
    let count = count.unwrap_or(n);
    if count == 0 || count > n {
        return Err(bad_argument("exponents", format!("`{count}`: expected 1 to {n} (the state dimension)")));
    }
    if periods == 0 {
        return Err(bad_argument("periods", "0: expected at least 1 forcing period to average over"));
    }
    run_span(period, f.transient, periods)?;
    // The tangent dynamics integrate `count` more copies of the state.
    let work = WorkSize { periods: f.transient as f64 + periods as f64, stored: 100.0 * (count as f64 + 1.0) };
    work.check(&format!("lyapunov: periods = {periods}, transient = {}", f.transient), || {
        seconds_per_period(&sys, &y0, period, &int).map(|s| s * (count as f64 + 1.0))
    })?;
    let s = LyapunovSettings {
        exponents: count,
        transient: f.transient as f64 * period,
        duration: periods as f64 * period,
        renormalize: period,
        history_points: 100,
        method: int.method,
        rtol: int.rtol,
        atol: int.atol,
    };
    let stage = Stage::new("lyapunov", (f.transient + periods) as u64, "forcing periods");
    let r = spectrum(&mut Clocked::new(&mut sys, &stage, 0, period), 0.0, &y0, &s).map_err(dyn_failure)?;
    stage.finish("");
    let figures = LyapunovFigures {
        model: model.name.clone(),
        period_s: period,
        exponents_per_s: r.exponents.clone(),
        exponents_per_period: r.per_period(period),
        averaged_s: s.duration,
        transient_s: s.transient,
        states: sys.state_names(),
        sum: ExponentSum { per_s: r.sum(), count: (count < n).then_some(count) },
    };
    Ok(Exponents { period, result: r, figures })
}

/// Runs `seatdyn lyapunov`.
pub fn lyapunov(a: LyapunovArgs) -> Result<String, Failure> {
    let c = &a.common;
    let model = load(&c.model, &c.set)?;
    let set = begin(c)?;
    let Exponents { period, result: r, figures } = exponents(&model, &c.forcing, a.exponents, a.periods)?;
    let count = r.exponents.len();
    let lambdas: Vec<String> = (1..=count).map(|i| format!("lambda{i}")).collect();
    let mut csv = csv_header(std::iter::once(("t_averaged", "s")).chain(lambdas.iter().map(|l| (l.as_str(), "1/s"))));
    for (t, l) in &r.history {
        let _ = write!(csv, "{t:e}");
        for v in l {
            let _ = write!(csv, ",{v:e}");
        }
        csv.push('\n');
    }
    let ts: Vec<f64> = r.history.iter().map(|h| h.0).collect();
    let curves: Vec<Vec<f64>> = (0..count.min(6)).map(|i| r.history.iter().map(|h| h.1[i]).collect()).collect();
    let labels: Vec<String> = (0..curves.len()).map(|i| format!("lambda{}", i + 1)).collect();
    let lines = curves.iter().zip(&labels).map(|(y, l)| Line { label: l, x: &ts, y }).collect();
    let title = format!("{}: Lyapunov exponents, convergence", model.name);
    let fig = Figure::new(&title, "averaging time (s)", "exponent (1/s)", lines);
    let svg = emit(&fig, png(c, &set, "lyapunov.png").as_deref())?;
    let n = r.state.len();
    let sum = if count == n {
        format!("sum {:.8} 1/s (the full spectrum: the mean divergence of the flow)", r.sum())
    } else {
        format!("sum of the {count} largest {:.8} 1/s (not the flow's divergence: that needs all {n})", r.sum())
    };
    let text = format!(
        "{}: forcing period {period:.6} s\nexponents (1/s): {}\nper period: {}\n{sum}\n",
        model.name,
        r.exponents.iter().map(|v| format!("{v:.5}")).collect::<Vec<_>>().join(", "),
        r.per_period(period).iter().map(|v| format!("{v:.5}")).collect::<Vec<_>>().join(", "),
    );
    publish(
        set,
        vec![
            ("lyapunov.csv", csv.into_bytes()),
            ("lyapunov.svg", svg.clone().into_bytes()),
            ("lyapunov.html", html_page("seatdyn lyapunov", &text, &[svg]).into_bytes()),
        ],
        ("lyapunov.json", &figures),
    )?;
    Ok(text)
}

/// The steady response of a forced system: its stroboscopic section and what it shows.
pub struct Diagnosis {
    pub sections: Vec<Vec<f64>>,
    /// Displacement and velocity of the channel over the sampled periods (64 a period).
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    /// Sampling rate of `x` and `v`, Hz.
    pub fs: f64,
    pub sec_x: Vec<f64>,
    pub sec_v: Vec<f64>,
    pub regime: Regime,
    pub exponent: Option<f64>,
    /// Strongest spectral peaks of `x`: (Hz, amplitude).
    pub peaks: Vec<(f64, f64)>,
}

/// Section, time history, regime and spectrum of `sys` from `y0` (state indices `ix`
/// and optionally `iv` of the channel observed).
#[allow(clippy::too_many_arguments)]
pub fn diagnose(
    sys: &mut System,
    y0: &[f64],
    period: f64,
    (ix, iv): (usize, Option<usize>),
    transient: usize,
    points: usize,
    phase: f64,
    lyapunov: bool,
    int: &Integration,
) -> Result<Diagnosis, Failure> {
    // Progress in forcing periods: the transient and the section, the time history over
    // the sampled periods, and the exponent's average over them.
    let total = transient + points + (points - 1) + if lyapunov { points } else { 0 };
    let stage = Stage::new("poincare", total as u64, "forcing periods");
    let sections =
        stroboscopic(&mut Clocked::new(sys, &stage, 0, period), 0.0, y0, period, transient, points, phase, int)
            .map_err(dyn_failure)?
            .points;
    // Time history over the sampled periods, 64 samples a period, from the first section.
    let spp = 64usize;
    let fs = spp as f64 / period;
    let mut th = vec![];
    let (mut t, mut y, mut h, mut stats) = (0.0, sections[0].clone(), 0.0, Stats::default());
    let opts = Options { rtol: int.rtol, atol: int.atol, ..Options::default() };
    let n_samples = spp * (points - 1);
    let mut k = 0usize;
    let mut buf = vec![0.0; y.len()];
    integrate_switching(
        &mut Clocked::new(sys, &stage, (transient + points) as u64, period),
        int.method,
        &mut t,
        &mut y,
        (points - 1) as f64 * period,
        &opts,
        &mut h,
        &mut stats,
        |_, d| {
            while k < n_samples && k as f64 / fs <= d.t1() {
                d.eval(k as f64 / fs, &mut buf);
                th.push(buf.clone());
                k += 1;
            }
        },
    )
    .map_err(|e| dyn_failure(e.into()))?;
    let x: Vec<f64> = th.iter().map(|s| s[ix]).collect();
    let v: Vec<f64> = iv.map(|i| th.iter().map(|s| s[i]).collect()).unwrap_or_default();
    let amplitude = x.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let sec_x: Vec<f64> = sections.iter().map(|p| p[ix]).collect();
    let sec_v: Vec<f64> = iv.map(|i| sections.iter().map(|p| p[i]).collect()).unwrap_or_default();
    let exponent = if lyapunov {
        let s = LyapunovSettings {
            exponents: 1,
            transient: 0.0,
            duration: points as f64 * period,
            renormalize: period,
            rtol: int.rtol,
            atol: int.atol,
            ..LyapunovSettings::default()
        };
        let base = (transient + 2 * points - 1) as u64;
        Some(
            spectrum(&mut Clocked::new(sys, &stage, base, period), 0.0, &sections[0], &s)
                .map_err(dyn_failure)?
                .exponents[0],
        )
    } else {
        None
    };
    stage.finish("");
    let regime = classify(&sec_x, 16, section_tolerance(amplitude, int.rtol), exponent, 1e-3 / period);
    let peaks = dominant_frequencies(&x, fs, 5);
    Ok(Diagnosis { sections, x, v, fs, sec_x, sec_v, regime, exponent, peaks })
}

/// The four diagnostic figures (time history of the first 10 periods, phase portrait,
/// Poincare map, spectrum), PNG too when `png` gives a folder and a name prefix.
pub fn diagnosis_figures(
    d: &Diagnosis,
    ch: &str,
    title: &str,
    png: Option<(&Path, &str)>,
) -> Result<Vec<String>, Failure> {
    let path = |n: &str| png.map(|(dir, pre)| dir.join(format!("{pre}{n}.png")));
    let tt: Vec<f64> = (0..d.x.len()).map(|i| i as f64 / d.fs).collect();
    let show = (10 * 64).min(d.x.len());
    let (pf, pa) = spectrum_line(&d.x, d.fs);
    let mut figs = vec![emit(
        &Figure::new(
            &format!("{title}: time history of {ch}"),
            "t (s, from the first section)",
            "displacement (m)",
            vec![Line { label: ch, x: &tt[..show], y: &d.x[..show] }],
        ),
        path("time_history").as_deref(),
    )?];
    if !d.v.is_empty() {
        let portrait_title = format!("{title}: phase portrait");
        let portrait = Figure::new(
            &portrait_title,
            "displacement (m)",
            "velocity (m/s)",
            vec![Line { label: ch, x: &d.x, y: &d.v }],
        );
        figs.push(emit(&portrait, path("phase_portrait").as_deref())?);
        let map_title = format!("{title}: stroboscopic Poincare map");
        let map = Figure::new(
            &map_title,
            "displacement (m)",
            "velocity (m/s)",
            vec![Line { label: ch, x: &d.sec_x, y: &d.sec_v }],
        )
        .points();
        figs.push(emit(&map, path("poincare").as_deref())?);
    }
    let spec_title = format!("{title}: amplitude spectrum (Hann)");
    let spec = Figure::new(&spec_title, "frequency (Hz)", "amplitude (m)", vec![Line { label: ch, x: &pf, y: &pa }])
        .log(false, true);
    figs.push(emit(&spec, path("spectrum").as_deref())?);
    Ok(figs)
}

/// A stroboscopic section with its diagnosis.
pub struct Section {
    pub diagnosis: Diagnosis,
    /// Forcing period, s.
    pub period: f64,
    /// Names of the state components of each section point.
    pub states: Vec<String>,
    /// The figures of `poincare.json`.
    pub figures: SectionFigures,
}

/// The figures of `poincare.json` (and of `seatdyn.poincare`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionFigures {
    pub model: String,
    /// Forcing period, s.
    pub period_s: f64,
    /// The regime label: `period-k`, `quasi-periodic`, `chaotic`, `unconverged`, ...
    pub regime: String,
    /// k of a period-k orbit (`null` for any other regime).
    pub period_k: Option<usize>,
    /// The largest Lyapunov exponent, 1/s, when asked for.
    pub largest_exponent_per_s: Option<f64>,
    /// The strongest lines of the channel's spectrum, Hz.
    pub dominant_frequencies_hz: Vec<f64>,
    /// Why the regime could not be told, when it could not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regime_reason: Option<String>,
}

/// The stroboscopic section of `model` (`points` forcing periods after the transient,
/// at `phase` in [0, 1) of the period), observed on `channel` (a mass node or a state),
/// with its regime label (and the largest Lyapunov exponent when `lyapunov`).
pub fn section(
    model: &Model,
    f: &Forcing,
    channel: &str,
    points: usize,
    phase: f64,
    lyapunov: bool,
) -> Result<Section, Failure> {
    let (mut sys, y0, period) = setup(model, f.period)?;
    let states = channel_states(&sys, model, channel)?;
    let int = integration(f, model)?;
    if !(0.0..1.0).contains(&phase) {
        return Err(bad_argument("phase", format!("`{phase}`: expected a fraction of the forcing period in [0, 1)")));
    }
    if points < 2 {
        return Err(bad_argument("points", format!("`{points}`: expected at least 2 section points")));
    }
    run_span(period, f.transient, points)?;
    if lyapunov {
        reject_stick_slip(model)?;
    }
    // The transient and the section, a time history of 64 samples a period over the
    // sampled periods, and the exponent's average over them; the sections of every
    // state and the time history kept.
    let (t, n) = (f.transient as f64, points as f64);
    let work = WorkSize {
        periods: t + n + (n - 1.0) + if lyapunov { n } else { 0.0 },
        stored: n * sys.dim() as f64 + 64.0 * (n - 1.0),
    };
    work.check(&format!("Poincare section: points = {points}, transient = {}", f.transient), || {
        seconds_per_period(&sys, &y0, period, &int)
    })?;
    let d = diagnose(&mut sys, &y0, period, states, f.transient, points, phase, lyapunov, &int)?;
    let figures = SectionFigures {
        model: model.name.clone(),
        period_s: period,
        regime: d.regime.label(),
        period_k: match d.regime {
            Regime::Periodic(k) => Some(k),
            _ => None,
        },
        largest_exponent_per_s: d.exponent,
        dominant_frequencies_hz: d.peaks.iter().map(|p| p.0).collect(),
        regime_reason: d.regime.reason(),
    };
    Ok(Section { diagnosis: d, period, states: sys.state_names(), figures })
}

/// Runs `seatdyn poincare`: the stroboscopic section with the four diagnostics (time
/// history, phase portrait, Poincare map, spectrum) and a regime label.
pub fn poincare(a: PoincareArgs) -> Result<String, Failure> {
    let c = &a.common;
    let model = load(&c.model, &c.set)?;
    let set = begin(c)?;
    let r = section(&model, &c.forcing, &a.channel, a.points, a.phase, a.lyapunov)?;
    let (d, period) = (&r.diagnosis, r.period);
    let units = r.states.iter().map(|n| model.channel_unit(n).unwrap_or_default());
    let mut csv = csv_header(std::iter::once(("period", "")).chain(r.states.iter().map(String::as_str).zip(units)));
    for (j, p) in d.sections.iter().enumerate() {
        let _ = writeln!(csv, "{j},{}", p.iter().map(|v| format!("{v:e}")).collect::<Vec<_>>().join(","));
    }
    let figs = diagnosis_figures(d, &a.channel, &model.name, c.png.then_some((set.dir(), "")))?;
    let mut text = format!(
        "{}: forcing period {period:.6} s, {} sections after {} transient periods\nregime: {}",
        model.name,
        a.points,
        c.forcing.transient,
        d.regime.label()
    );
    if let Some(l) = d.exponent {
        let _ = write!(text, " (largest exponent {l:.5} 1/s)");
    }
    if let Some(why) = d.regime.reason() {
        let _ = write!(text, ": {why}");
    }
    let _ = writeln!(
        text,
        "\ndominant frequencies of {}: {}",
        a.channel,
        d.peaks.iter().map(|(f, a)| format!("{f:.4} Hz ({a:.3e})")).collect::<Vec<_>>().join(", ")
    );
    publish(
        set,
        vec![
            ("poincare.csv", csv.into_bytes()),
            ("poincare.html", html_page("seatdyn poincare", &text, &figs).into_bytes()),
        ],
        ("poincare.json", &r.figures),
    )?;
    Ok(text)
}

/// One-sided amplitude spectrum (Hann) of `x`, without the DC bin.
fn spectrum_line(x: &[f64], fs: f64) -> (Vec<f64>, Vec<f64>) {
    let all = dominant_frequencies(x, fs, usize::MAX);
    let mut v: Vec<(f64, f64)> = all;
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v.into_iter().unzip()
}

/// A brute-force orbit diagram: the section of the channel at each parameter value.
pub struct OrbitDiagram {
    pub orbit: Vec<OrbitPoint>,
    /// Largest Lyapunov exponent per point, 1/s, when asked for.
    pub exponents: Vec<Option<f64>>,
    /// State index of the channel observed.
    pub index: usize,
    /// Wall time of the sweep, s.
    pub seconds: f64,
    /// The figures of `bifurcation.json`.
    pub figures: BifurcationFigures,
}

/// The figures of `bifurcation.json` (and of `seatdyn.bifurcation`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BifurcationFigures {
    pub model: String,
    /// The parameter swept (a model path) and the channel observed.
    pub parameter: String,
    pub channel: String,
    /// Forcing period, s.
    pub period_s: f64,
    /// The regime at each parameter value, in the order run.
    pub regimes: Vec<OrbitRegime>,
    /// Wall time of the sweep, s.
    pub seconds: f64,
}

/// The regime of the orbit at one parameter value of an orbit diagram.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitRegime {
    /// The parameter value, in the model file's unit for it.
    pub parameter: f64,
    /// False on the backward leg of a forward-backward sweep.
    pub forward: bool,
    /// The regime label, as [`SectionFigures::regime`].
    pub regime: String,
    /// The largest Lyapunov exponent, 1/s, when asked for.
    pub largest_exponent_per_s: Option<f64>,
    /// Why the regime could not be told, when it could not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// The orbit diagram of `model` over parameter `param` (in the file's unit for it) at
/// `values`, sampling `channel` (a mass node or a state) at `samples` sections per
/// value; `start` is "fresh" (each value from the equilibrium, in parallel),
/// "continuation" or "forward-backward".
#[allow(clippy::too_many_arguments)]
pub fn orbits(
    model: &Model,
    f: &Forcing,
    param: &str,
    values: &[f64],
    channel: &str,
    start: &str,
    samples: usize,
    lyapunov: bool,
) -> Result<OrbitDiagram, Failure> {
    if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
        return Err(bad_argument("values", "expected at least one parameter value, every one finite"));
    }
    if samples < 2 {
        return Err(bad_argument("samples", format!("`{samples}`: expected at least 2 sections per value")));
    }
    let start_kind = match start {
        "fresh" => Start::Fresh,
        "continuation" => Start::Continuation,
        "forward-backward" => Start::ForwardBackward,
        o => return Err(bad_argument("start", format!("`{o}`: expected fresh, continuation or forward-backward"))),
    };
    if lyapunov {
        reject_stick_slip(model)?;
    }
    orbit_work(model, f, values.len() as f64, &format!("{} parameter values", values.len()), start, samples, lyapunov)?;
    // Check the path and channel once, with clear messages, before the sweep.
    let mut probe = model.clone();
    probe.set(param, values[0], None)?;
    let (sys0, _, _) = setup(&probe, f.period)?;
    let (ix, _) = channel_states(&sys0, model, channel)?;
    let int = integration(f, model)?;
    let build = |p: f64| -> Result<(System, Vec<f64>, f64), DynamicsError> {
        let mut m = model.clone();
        m.set(param, p, None).map_err(|e| DynamicsError::Invalid(e.to_string()))?;
        setup(&m, f.period).map_err(|f| DynamicsError::Invalid(f.message))
    };
    let started = std::time::Instant::now();
    // Progress counts the values begun (each is built once when its run starts).
    let legs = if start_kind == Start::ForwardBackward { 2 } else { 1 };
    let stage = Stage::new("bifurcation", (legs * values.len()) as u64, "parameter values");
    let begun = std::sync::atomic::AtomicU64::new(0);
    let counted = |p: f64| {
        let k = begun.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        stage.set(k, &format!("{param} = {p}"));
        build(p)
    };
    let orbit = orbit_diagram(values, counted, start_kind, f.transient, samples, &int).map_err(dyn_failure)?;
    stage.finish("");
    // Largest exponents from each point's final section state, in parallel.
    let exponents: Vec<Option<f64>> = if lyapunov {
        use rayon::prelude::*;
        orbit
            .par_iter()
            .map(|o| -> Result<Option<f64>, DynamicsError> {
                let (mut sys, _, period) = build(o.parameter)?;
                let s = LyapunovSettings {
                    exponents: 1,
                    transient: 0.0,
                    duration: samples as f64 * period,
                    renormalize: period,
                    rtol: int.rtol,
                    atol: int.atol,
                    ..LyapunovSettings::default()
                };
                Ok(Some(spectrum(&mut sys, 0.0, o.section.last().expect("samples"), &s)?.exponents[0]))
            })
            .collect::<Result<_, _>>()
            .map_err(dyn_failure)?
    } else {
        vec![None; orbit.len()]
    };
    let seconds = started.elapsed().as_secs_f64();
    let amplitude = orbit.iter().flat_map(|o| o.section.iter().map(|s| s[ix].abs())).fold(0.0, f64::max).max(1e-300);
    let period = forcing_period(model, f.period)?;
    let regimes: Vec<OrbitRegime> = orbit
        .iter()
        .zip(&exponents)
        .map(|(o, l)| {
            let xs: Vec<f64> = o.section.iter().map(|s| s[ix]).collect();
            let regime = classify(&xs, 16, section_tolerance(amplitude, int.rtol), *l, 1e-3 / period);
            OrbitRegime {
                parameter: o.parameter,
                forward: o.forward,
                regime: regime.label(),
                largest_exponent_per_s: *l,
                reason: regime.reason(),
            }
        })
        .collect();
    let figures = BifurcationFigures {
        model: model.name.clone(),
        parameter: param.to_string(),
        channel: channel.to_string(),
        period_s: period,
        regimes,
        seconds,
    };
    Ok(OrbitDiagram { orbit, exponents, index: ix, seconds, figures })
}

/// Refuses an orbit diagram of `values` parameter values (`counted`: how the caller
/// gave them) too large to run: each value integrates the transient and `samples`
/// sections (twice for "forward-backward"), and `samples` periods more for its
/// exponent, and keeps every state's sections.
fn orbit_work(
    model: &Model,
    f: &Forcing,
    values: f64,
    counted: &str,
    start: &str,
    samples: usize,
    lyapunov: bool,
) -> Result<(), Failure> {
    let legs = if start == "forward-backward" { 2.0 } else { 1.0 };
    let n = samples as f64;
    let per_value = f.transient as f64 + n + if lyapunov { n } else { 0.0 };
    let states = model.nodes.len() as f64 * 2.0 + model.elements.len() as f64;
    let work = WorkSize { periods: legs * values * per_value, stored: legs * values * n * states };
    work.check(
        &format!("orbit diagram: {counted}, samples = {samples}, transient = {} (each value)", f.transient),
        || {
            let (sys, y0, period) = setup(model, f.period).ok()?;
            seconds_per_period(&sys, &y0, period, &integration(f, model).ok()?)
        },
    )
}

/// Runs `seatdyn bifurcation`.
pub fn bifurcation(a: BifurcationArgs) -> Result<String, Failure> {
    let c = &a.common;
    let model = load(&c.model, &c.set)?;
    let set = begin(c)?;
    if a.steps < 1 {
        return Err(bad_argument("steps", format!("`{}`: expected at least 1 step", a.steps)));
    }
    if a.samples < 2 {
        return Err(bad_argument("samples", format!("`{}`: expected at least 2 sections per value", a.samples)));
    }
    for (name, v) in [("from", a.from), ("to", a.to)] {
        if !v.is_finite() {
            return Err(bad_argument(name, format!("`{v}`: expected a finite parameter value")));
        }
    }
    let what = format!("steps = {} ({} parameter values)", a.steps, a.steps as f64 + 1.0);
    orbit_work(&model, &c.forcing, a.steps as f64 + 1.0, &what, &a.start, a.samples, a.lyapunov)?;
    let params: Vec<f64> = (0..=a.steps).map(|i| a.from + (a.to - a.from) * i as f64 / a.steps as f64).collect();
    if params.iter().any(|p| !p.is_finite()) {
        return Err(bad_argument(
            "from",
            format!("`{}` (to `{}`): the values between overflow; give bounds of a smaller span", a.from, a.to),
        ));
    }
    let r = orbits(&model, &c.forcing, &a.param, &params, &a.channel, &a.start, a.samples, a.lyapunov)?;
    let ix = r.index;
    // The parameter in the SI unit of its field; the value in the channel's unit.
    let value_unit =
        model.channel_unit(&a.channel).or_else(|| model.channel_unit(&format!("{}.x", a.channel))).unwrap_or_default();
    let mut csv = csv_header([("parameter", "SI"), ("forward", ""), ("value", value_unit)]);
    let (mut px, mut py) = (vec![], vec![]);
    for o in &r.orbit {
        for s in &o.section {
            let _ = writeln!(csv, "{:e},{},{:e}", o.parameter, o.forward, s[ix]);
            px.push(o.parameter);
            py.push(s[ix]);
        }
    }
    let title = format!("{}: orbit diagram of {} over {}", model.name, a.channel, a.param);
    let mut figs = vec![emit(
        &Figure::new(&title, &a.param, "section value", vec![Line { label: &a.channel, x: &px, y: &py }]).points(),
        png(c, &set, "bifurcation.png").as_deref(),
    )?];
    if a.lyapunov {
        let lx: Vec<f64> = r.orbit.iter().map(|o| o.parameter).collect();
        let ly: Vec<f64> = r.exponents.iter().map(|l| l.unwrap_or(f64::NAN)).collect();
        figs.push(emit(
            &Figure::new(
                "largest Lyapunov exponent",
                &a.param,
                "exponent (1/s)",
                vec![Line { label: "lambda1", x: &lx, y: &ly }],
            ),
            png(c, &set, "lyapunov.png").as_deref(),
        )?);
    }
    let mut text = format!(
        "{title}\n{} values from {} to {} ({} start), {} transient + {} sampled periods each, {:.2} s\n",
        params.len(),
        a.from,
        a.to,
        a.start,
        c.forcing.transient,
        a.samples,
        r.seconds
    );
    let mut last = String::new();
    for g in &r.figures.regimes {
        if g.regime != last {
            let _ = writeln!(
                text,
                "  from {} ({}): {}",
                // The shortest text that reads back as the value (as the JSON has it).
                serde_json::Value::from(g.parameter),
                if g.forward { "forward" } else { "backward" },
                g.regime
            );
            last.clone_from(&g.regime);
        }
    }
    publish(
        set,
        vec![
            ("bifurcation.csv", csv.into_bytes()),
            ("bifurcation.html", html_page("seatdyn bifurcation", &text, &figs).into_bytes()),
        ],
        ("bifurcation.json", &r.figures),
    )?;
    Ok(text)
}
