//! `seatdyn cosim FILE`: a co-simulation file run ([`crate::cosim`]) and its result
//! folder: `timeseries.csv` (the output channels at every communication point),
//! `coupling.csv` (every connection's coupling error per step), `summary.json` and
//! `report.html`.

use super::Failure;
use crate::cosim::{load, run as run_plan, CosimRun, Plan};
use crate::output::{channel_stats, csv_header};
use crate::progress::Stage;
use crate::report::{emit, escape, html_page, Figure, Line};
use crate::result_set::ResultSet;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `seatdyn cosim`.
#[derive(Debug)]
pub struct CosimArgs {
    /// Co-simulation file (TOML).
    pub file: PathBuf,
    /// Output folder.
    pub out: PathBuf,
    /// Also write the report's plots as PNG.
    pub png: bool,
}

/// A column-major CSV: `t [s]` and the given columns.
fn table_csv(t: &[f64], columns: &[(String, String, Vec<f64>)]) -> String {
    let mut s = csv_header(std::iter::once(("t", "s")).chain(columns.iter().map(|(n, u, _)| (n.as_str(), u.as_str()))));
    let mut buf = ryu::Buffer::new();
    for (k, tk) in t.iter().enumerate() {
        s.push_str(buf.format(*tk));
        for (_, _, y) in columns {
            s.push(',');
            s.push_str(buf.format(y[k]));
        }
        s.push('\n');
    }
    s
}

/// The figures of `seatdyn cosim`'s summary.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CosimFigures {
    /// The co-simulation's name and duration, s.
    pub name: String,
    pub duration_s: f64,
    pub master: MasterFigures,
    pub units: Vec<UnitFigures>,
    pub connections: Vec<ConnectionFigures>,
    /// Output channel -> its r.m.s., peak and crest factor (channel units).
    pub channels: BTreeMap<String, ChannelFigures>,
    pub wall_time_s: f64,
}

/// How the master algorithm ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MasterFigures {
    /// jacobi or gauss-seidel; the extrapolation degree of the inputs (0 to 2).
    pub scheme: String,
    pub extrapolation: usize,
    /// The communication step, s (the first, when adaptive).
    pub step_s: f64,
    pub adaptive: bool,
    /// Steps taken and rejected, the smallest and largest step, s.
    pub steps: usize,
    pub rejected_steps: u64,
    pub min_step_s: f64,
    pub max_step_s: f64,
    /// The units in the order they are stepped.
    pub order: Vec<String>,
}

/// A unit of the co-simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitFigures {
    pub name: String,
    /// seatdyn model or FMU.
    pub kind: String,
    pub file: String,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
}

/// A connection and its coupling error (the extrapolated input minus the value its
/// source then computed), in the input's unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConnectionFigures {
    /// `unit.output` -> `unit.input`.
    pub from: String,
    pub to: String,
    pub gain: f64,
    /// The unit conversion applied (`m -> mm`, or `none`).
    pub conversion: String,
    /// The input's unit, left out when it has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// Steps on which the input was extrapolated (0: interpolated throughout).
    pub extrapolated_steps: usize,
    pub coupling_error_max: f64,
    pub coupling_error_rms: f64,
    pub coupling_error_max_at_s: f64,
}

/// The statistics of an output channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelFigures {
    pub rms: f64,
    pub peak: f64,
    pub crest_factor: f64,
    /// Left out when the channel has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
}

/// `Some(u)` unless `u` is empty.
fn given(u: &str) -> Option<String> {
    (!u.is_empty()).then(|| u.to_string())
}

fn summary(plan: &Plan, r: &CosimRun) -> CosimFigures {
    let channels = r
        .names
        .iter()
        .zip(&r.units)
        .map(|(n, u)| {
            let (rms, peak, crest_factor) = channel_stats(&r.channel(n).unwrap_or_default());
            (n.clone(), ChannelFigures { rms, peak, crest_factor, unit: given(u) })
        })
        .collect();
    let connections = plan
        .connections
        .iter()
        .zip(&r.stats)
        .map(|(c, s)| ConnectionFigures {
            from: c.from.clone(),
            to: c.to.clone(),
            gain: c.gain,
            conversion: c.conversion.clone(),
            unit: given(&c.unit),
            extrapolated_steps: s.steps,
            coupling_error_max: s.max,
            coupling_error_rms: s.rms,
            coupling_error_max_at_s: s.t_max,
        })
        .collect();
    let units = plan
        .info
        .iter()
        .map(|u| UnitFigures {
            name: u.name.clone(),
            kind: u.kind.to_string(),
            file: u.file.display().to_string(),
            inputs: u.inputs.clone(),
            outputs: u.outputs.clone(),
        })
        .collect();
    CosimFigures {
        name: plan.name.clone(),
        duration_s: plan.duration,
        master: MasterFigures {
            scheme: plan.settings.scheme.name().to_string(),
            extrapolation: plan.settings.extrapolation,
            step_s: plan.settings.step,
            adaptive: plan.settings.error_target.is_some(),
            steps: r.steps,
            rejected_steps: r.rejected,
            min_step_s: r.min_step,
            max_step_s: r.max_step,
            order: plan.order.iter().map(|&i| plan.info[i].name.clone()).collect(),
        },
        units,
        connections,
        channels,
        wall_time_s: r.wall_s,
    }
}

fn report(plan: &Plan, r: &CosimRun, set: &ResultSet, png: bool) -> Result<String, Failure> {
    let mut text = format!("{}\n{}\n", plan.name, plan.description);
    let _ = writeln!(
        text,
        "{} units, {} connections; {:?} master, extrapolation degree {}, {} steps ({} rejected) of {:.3e} to {:.3e} s; {:.3} s wall",
        plan.units.len(),
        plan.connections.len(),
        plan.settings.scheme,
        plan.settings.extrapolation,
        r.steps,
        r.rejected,
        r.min_step,
        r.max_step,
        r.wall_s
    );
    for u in &plan.info {
        let _ = writeln!(text, "  unit {} ({}, {})", u.name, u.kind, u.file.display());
    }
    let _ = writeln!(text, "\ncoupling error (extrapolated input minus the value its source then computed):");
    for (c, s) in plan.connections.iter().zip(&r.stats) {
        let unit = if c.unit.is_empty() { "" } else { c.unit.as_str() };
        if s.steps == 0 {
            let _ = writeln!(text, "  {} -> {}: interpolated (Gauss-Seidel), no extrapolation error", c.from, c.to);
        } else {
            let _ = writeln!(
                text,
                "  {} -> {}: max {:.3e} {unit} at t = {:.3} s, r.m.s. {:.3e} {unit}; gain {} ({})",
                c.from, c.to, s.max, s.t_max, s.rms, c.gain, c.conversion
            );
        }
    }
    let mut figs = Vec::new();
    let data: Vec<Vec<f64>> = r.names.iter().map(|n| r.channel(n).unwrap_or_default()).collect();
    let title = format!("{}: output channels", plan.name);
    let fig = Figure::new(
        &title,
        "t (s)",
        "value (channel units)",
        r.names.iter().zip(&data).take(8).map(|(n, y)| Line { label: n, x: &r.t, y }).collect(),
    );
    figs.push(emit(&fig, png.then(|| set.dir().join("channels.png")).as_deref())?);
    // Coupling errors on a log axis (zeros, where interpolated or exact, left out).
    let labels: Vec<String> = plan.connections.iter().map(|c| format!("{} -> {}", c.from, c.to)).collect();
    let series: Vec<(Vec<f64>, Vec<f64>)> =
        r.errors.iter().map(|e| r.t.iter().zip(e).filter(|(_, v)| **v > 0.0).map(|(t, v)| (*t, *v)).unzip()).collect();
    let lines: Vec<Line> = labels
        .iter()
        .zip(&series)
        .filter(|(_, (x, _))| !x.is_empty())
        .map(|(l, (x, y))| Line { label: l, x, y })
        .collect();
    if !lines.is_empty() {
        let title = format!("{}: coupling error per connection", plan.name);
        let fig = Figure::new(&title, "t (s)", "coupling error (input units)", lines).log(false, true);
        figs.push(emit(&fig, png.then(|| set.dir().join("coupling.png")).as_deref())?);
    }
    Ok(html_page(&format!("seatdyn cosim: {}", escape(&plan.name)), &text, &figs))
}

/// What `seatdyn cosim` gives back: the text it prints, summary.json's figures and
/// the run itself (channels and coupling errors per step).
#[derive(Debug, Clone)]
pub struct CosimFindings {
    pub text: String,
    pub figures: CosimFigures,
    pub run: CosimRun,
}

/// Runs `seatdyn cosim`.
pub fn cosim(a: CosimArgs) -> Result<CosimFindings, Failure> {
    let mut plan = load(&a.file)?;
    let mut set = ResultSet::begin(&a.out)?;
    for f in &plan.inputs {
        set.provenance.input_file(f);
    }
    let stage = Stage::new("cosim", 100, "%");
    let result = run_plan(&mut plan, &mut |t, end| stage.set((t / end * 100.0) as u64, &format!("t = {t:.3} s")));
    stage.finish("");
    let r = result?;
    let columns: Vec<(String, String, Vec<f64>)> =
        r.names.iter().zip(&r.units).map(|(n, u)| (n.clone(), u.clone(), r.channel(n).unwrap_or_default())).collect();
    set.write("timeseries.csv", table_csv(&r.t, &columns).as_bytes())?;
    let errors: Vec<(String, String, Vec<f64>)> = plan
        .connections
        .iter()
        .zip(&r.errors)
        .map(|(c, e)| (format!("{} -> {}", c.from, c.to), c.unit.clone(), e.clone()))
        .collect();
    set.write("coupling.csv", table_csv(&r.t, &errors).as_bytes())?;
    set.write("report.html", report(&plan, &r, &set, a.png)?.as_bytes())?;
    let figures = summary(&plan, &r);
    set.summary("summary.json", &figures);
    let out = set.publish()?;
    let worst = r.stats.iter().map(|s| s.max).fold(0.0, f64::max);
    let text = format!(
        "{}: {} units, {} steps, largest coupling error {worst:.3e}, {:.3} s; wrote {}\n",
        plan.name,
        plan.units.len(),
        r.steps,
        r.wall_s,
        out.display()
    );
    Ok(CosimFindings { text, figures, run: r })
}
