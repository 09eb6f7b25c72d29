//! `seatdyn simulate`: a dynamic run and its result files.

use super::{apply_params, apply_set, bad, Failure};
use crate::output::timeseries_csv;
use crate::report::{emit, html_page, Figure, Line};
use crate::result_set::ResultSet;
use crate::run::simulate;
use seatdyn_model::simulate::RunOptions;
use seatdyn_model::Model;
use seatdyn_solve::Method;
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments of `seatdyn simulate`.
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[derive(Debug)]
pub struct SimulateArgs {
    /// Model file (TOML).
    pub model: PathBuf,
    /// Change a parameter: PATH=VALUE, optionally with a unit (`cushion.k3=0.25kN/mm^3`).
    #[cfg_attr(feature = "cli", arg(long = "set", value_name = "PATH=VALUE"))]
    pub set: Vec<String>,
    /// Parameters from a file of `"PATH" = VALUE` lines (an identification's
    /// `best.toml`), applied before `--set`.
    #[cfg_attr(feature = "cli", arg(long, value_name = "FILE"))]
    pub params: Option<PathBuf>,
    /// Record for an excitation: NAME=FILE (CSV with a time column).
    #[cfg_attr(feature = "cli", arg(long = "input", value_name = "NAME=FILE"))]
    pub input: Vec<String>,
    /// Run length, s (default: the model's, or the length of its input records).
    #[cfg_attr(feature = "cli", arg(long))]
    pub duration: Option<f64>,
    /// Output sampling rate, Hz.
    #[cfg_attr(feature = "cli", arg(long))]
    pub fs: Option<f64>,
    /// Integration method: dopri5, dop853 or radau5.
    #[cfg_attr(feature = "cli", arg(long))]
    pub method: Option<String>,
    #[cfg_attr(feature = "cli", arg(long))]
    pub rtol: Option<f64>,
    #[cfg_attr(feature = "cli", arg(long))]
    pub atol: Option<f64>,
    /// Step budget of the run (default: the model's `[solver] max_steps`, else 1e6 plus
    /// 200 per output sample): the run fails when the step size collapses.
    #[cfg_attr(feature = "cli", arg(long))]
    pub max_steps: Option<u64>,
    /// Output folder.
    #[cfg_attr(feature = "cli", arg(long, default_value = "out"))]
    pub out: PathBuf,
    /// Also write the report's plots as PNG.
    #[cfg_attr(feature = "cli", arg(long))]
    pub png: bool,
}

/// Runs `seatdyn simulate`.
pub fn run(args: SimulateArgs) -> Result<String, Failure> {
    let SimulateArgs { model: model_path, set, params, input, duration, fs, method, rtol, atol, max_steps, out, png } =
        args;
    let mut model = Model::load(&model_path)?;
    if let Some(p) = &params {
        apply_params(&mut model, p)?;
    }
    apply_set(&mut model, &set)?;
    let mut inputs = BTreeMap::new();
    for i in &input {
        let (n, f) = i.split_once('=').ok_or_else(|| bad(format!("--input `{i}`: expected NAME=FILE")))?;
        inputs.insert(n.to_string(), PathBuf::from(f));
    }
    let method = match method {
        None => None,
        Some(m) => Some(
            Method::from_name(&m).ok_or_else(|| bad(format!("--method `{m}`: expected dopri5, dop853 or radau5")))?,
        ),
    };
    let opts = RunOptions { duration, fs, inputs, method, rtol, atol, max_steps, ..RunOptions::default() };
    let mut set = ResultSet::begin(&out)?;
    set.provenance.input_file(&model_path);
    if let Some(p) = &params {
        set.provenance.input_file(p);
    }
    for f in opts.inputs.values() {
        set.provenance.input_file(f);
    }
    let mut progress: Option<Progress> = None;
    let result = simulate(&model, &opts, &mut |t, t_end| {
        progress.get_or_insert_with(|| Progress::new(t_end)).update(t);
    });
    if let Some(p) = &progress {
        p.finish();
    }
    let run = result?;
    let (output, summary) = (&run.output, &run.summary);
    set.write("timeseries.csv", timeseries_csv(output).as_bytes())?;
    set.summary("summary.json", summary.clone());

    // report.html: displacement and acceleration of mass and base nodes, element forces.
    let t: Vec<f64> = (0..output.n_samples()).map(|k| k as f64 / output.fs).collect();
    let mut figs = vec![];
    for (suffix, what, unit) in [(".a", "acceleration", "m/s^2"), (".x", "displacement", "m"), (".f", "force", "N")] {
        let names: Vec<&String> = output.names.iter().filter(|n| n.ends_with(suffix)).take(6).collect();
        let data: Vec<Vec<f64>> = names.iter().map(|n| output.channel(n).unwrap_or_default()).collect();
        if !names.is_empty() {
            let title = format!("{} — {what}", model.name);
            let y_label = format!("{what} ({unit})");
            let lines = names.iter().zip(&data).map(|(n, y)| Line { label: n, x: &t, y }).collect();
            let fig = Figure {
                title: &title,
                x_label: "t (s)",
                y_label: &y_label,
                x_log: false,
                y_log: false,
                lines,
                points: false,
                paired: false,
            };
            let png_path = png.then(|| set.dir().join(format!("{what}.png")));
            figs.push(emit(&fig, png_path.as_deref())?);
        }
    }
    let st = &output.stats;
    let solver = &summary["solver"];
    let wall = solver["wall_time_s"].as_f64().unwrap_or(f64::NAN);
    let text = format!(
        "{}\n{}\nsolver {} rtol {:e} atol {:e}: {} steps ({} rejected), {} rhs evaluations, {} events, {:.3} s wall\n\n{}",
        model.name,
        model.description,
        output.method.name(),
        solver["rtol"].as_f64().unwrap_or(f64::NAN),
        solver["atol"].as_f64().unwrap_or(f64::NAN),
        st.steps_accepted,
        st.steps_rejected,
        st.rhs_evals,
        st.events,
        wall,
        run.lines.join("\n")
    );
    set.write("report.html", html_page(&format!("seatdyn simulate: {}", model.name), &text, &figs).as_bytes())?;
    let out = set.publish()?;
    eprintln!(
        "{}: {} samples at {} Hz, {} steps, {:.3} s; wrote {}",
        model.name,
        output.n_samples(),
        output.fs,
        st.steps_accepted,
        wall,
        out.display()
    );
    Ok(String::new())
}

/// A progress bar on stderr, shown only once a run has lasted about a second and only
/// when stderr is a terminal.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    started: std::time::Instant,
    t_end: f64,
    shown: bool,
}

impl Progress {
    fn new(t_end: f64) -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::with_draw_target(Some(1000), indicatif::ProgressDrawTarget::hidden());
            b.set_style(
                indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {percent}% of {msg}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b.set_message(format!("{t_end:.1} s simulated"));
            b
        });
        Progress { bar, started: std::time::Instant::now(), t_end, shown: false }
    }

    fn update(&mut self, t: f64) {
        let Some(b) = &self.bar else { return };
        if !self.shown && self.started.elapsed().as_secs_f64() > 1.0 {
            b.set_draw_target(indicatif::ProgressDrawTarget::stderr_with_hz(4));
            self.shown = true;
        }
        b.set_position((t / self.t_end.max(1e-12) * 1000.0) as u64);
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
