//! The `seatdyn` command line.

use clap::{Parser, Subcommand};
use seatdyn::output::{channel_stats, timeseries_csv, write_atomic};
use seatdyn::report::{html_page, line_plot_svg, Series};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::{Model, ModelError};
use seatdyn_solve::{Method, OdeSystem};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "seatdyn", version, about = "Vertical vibration of vehicle seats, cushions and seated people")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a model and write timeseries.csv, summary.json and report.html.
    Simulate {
        /// Model file (TOML).
        model: PathBuf,
        /// Change a parameter: PATH=VALUE, optionally with a unit (`cushion.k3=0.25kN/mm^3`).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// Record for an excitation: NAME=FILE (CSV with a time column).
        #[arg(long = "input", value_name = "NAME=FILE")]
        input: Vec<String>,
        /// Run length, s (default: the model's, or the length of its input records).
        #[arg(long)]
        duration: Option<f64>,
        /// Output sampling rate, Hz.
        #[arg(long)]
        fs: Option<f64>,
        /// Integration method: dopri5, dop853 or radau5.
        #[arg(long)]
        method: Option<String>,
        #[arg(long)]
        rtol: Option<f64>,
        #[arg(long)]
        atol: Option<f64>,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Solve the static equilibrium and print node positions and element forces.
    Equilibrium {
        model: PathBuf,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// Validate a model file and list its nodes, elements, states and parameter paths.
    Check { model: PathBuf },
}

/// A failure and the exit code it maps to (2: bad input, 1: the run failed).
struct Failure {
    code: u8,
    message: String,
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Self {
        Failure { code: 2, message: e.to_string() }
    }
}

fn bad(msg: impl Into<String>) -> Failure {
    Failure { code: 2, message: msg.into() }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let r = match cli.command {
        Command::Simulate { model, set, input, duration, fs, method, rtol, atol, out } => {
            simulate(model, &set, &input, duration, fs, method, rtol, atol, out)
        }
        Command::Equilibrium { model, set } => equilibrium(model, &set),
        Command::Check { model } => check(model),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

/// Splits `PATH=VALUE[unit]`.
fn parse_set(s: &str) -> Result<(String, f64, Option<String>), Failure> {
    let (path, rest) = s.split_once('=').ok_or_else(|| bad(format!("--set `{s}`: expected PATH=VALUE")))?;
    let rest = rest.trim();
    if let Ok(v) = rest.parse::<f64>() {
        return Ok((path.trim().to_string(), v, None));
    }
    let split = rest
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '-'
                || c == '+'
                || ((c == 'e' || c == 'E') && i > 0 && !rest[i + 1..].starts_with(|d: char| d.is_alphabetic())))
        })
        .map(|(i, _)| i)
        .unwrap_or(rest.len());
    let (num, unit) = rest.split_at(split);
    let v: f64 = num.parse().map_err(|_| bad(format!("--set `{s}`: `{num}` is not a number")))?;
    let unit = unit.trim();
    Ok((path.trim().to_string(), v, if unit.is_empty() { None } else { Some(unit.to_string()) }))
}

fn load(model: &Path, set: &[String]) -> Result<Model, Failure> {
    let mut m = Model::load(model)?;
    for s in set {
        let (p, v, u) = parse_set(s)?;
        m.set(&p, v, u.as_deref())?;
    }
    Ok(m)
}

#[allow(clippy::too_many_arguments)]
fn simulate(
    model_path: PathBuf,
    set: &[String],
    input: &[String],
    duration: Option<f64>,
    fs: Option<f64>,
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
    out: PathBuf,
) -> Result<(), Failure> {
    let model = load(&model_path, set)?;
    let mut inputs = BTreeMap::new();
    for i in input {
        let (n, f) = i.split_once('=').ok_or_else(|| bad(format!("--input `{i}`: expected NAME=FILE")))?;
        inputs.insert(n.to_string(), PathBuf::from(f));
    }
    let method = match method {
        None => None,
        Some(m) => Some(
            Method::from_name(&m).ok_or_else(|| bad(format!("--method `{m}`: expected dopri5, dop853 or radau5")))?,
        ),
    };
    for (name, v) in [("--rtol", rtol), ("--atol", atol)] {
        if let Some(v) = v {
            if v.is_nan() || v <= 0.0 {
                return Err(bad(format!("{name} must be > 0, found {v}")));
            }
        }
    }
    let opts = RunOptions { duration, fs, inputs, method, rtol, atol };
    let mut prep = prepare(&model, &opts)?;
    std::fs::create_dir_all(&out).map_err(|e| bad(format!("cannot create output folder {}: {e}", out.display())))?;
    let t_end = (prep.n_samples - 1) as f64 / prep.fs;
    let mut progress = Progress::new(t_end);
    let started = std::time::Instant::now();
    let result = prep.run(&mut |t| progress.update(t));
    progress.finish();
    let output = result.map_err(|e| Failure { code: 1, message: e.to_string() })?;
    let wall = started.elapsed().as_secs_f64();

    // summary.json
    let mut channels = serde_json::Map::new();
    let mut lines = vec![];
    for name in &output.names {
        let x = output.channel(name).unwrap_or_default();
        let (rms, peak, crest) = channel_stats(&x);
        channels.insert(name.clone(), serde_json::json!({ "rms": rms, "peak": peak, "crest_factor": crest }));
        lines.push(format!("{name:<28} rms {rms:12.5e}  peak {peak:12.5e}  crest {crest:6.2}"));
    }
    let st = &output.stats;
    let summary = serde_json::json!({
        "model": model.name,
        "model_file": model.file,
        "duration_s": t_end,
        "fs_hz": output.fs,
        "samples": output.n_samples(),
        "solver": {
            "method": output.method.name(),
            "rtol": prep.options.rtol,
            "atol": prep.options.atol,
            "steps_accepted": st.steps_accepted,
            "steps_rejected": st.steps_rejected,
            "rhs_evals": st.rhs_evals,
            "jacobian_evals": st.jacobian_evals,
            "lu_decompositions": st.lu_decompositions,
            "events": st.events,
            "wall_time_s": wall,
        },
        "equilibrium": prep.equilibrium.as_ref().map(|e| serde_json::json!({ "iterations": e.iterations, "residual_n": e.residual })),
        "channels": channels,
    });
    let json = serde_json::to_string_pretty(&summary).expect("json");
    let write = |name: &str, bytes: &[u8]| -> Result<(), Failure> {
        let p = out.join(name);
        write_atomic(&p, bytes).map_err(|e| Failure { code: 1, message: format!("cannot write {}: {e}", p.display()) })
    };
    write("timeseries.csv", timeseries_csv(&output).as_bytes())?;
    write("summary.json", json.as_bytes())?;

    // report.html: displacement and acceleration of mass and base nodes, element forces.
    let t: Vec<f64> = (0..output.n_samples()).map(|k| k as f64 / output.fs).collect();
    let mut figs = vec![];
    for (suffix, what, unit) in [(".a", "acceleration", "m/s^2"), (".x", "displacement", "m"), (".f", "force", "N")] {
        let names: Vec<&String> = output.names.iter().filter(|n| n.ends_with(suffix)).take(6).collect();
        let data: Vec<Vec<f64>> = names.iter().map(|n| output.channel(n).unwrap_or_default()).collect();
        let series: Vec<Series> = names.iter().zip(&data).map(|(n, y)| Series { label: n, y }).collect();
        if !series.is_empty() {
            figs.push(line_plot_svg(
                &format!("{} — {what}", model.name),
                &t,
                &series,
                "t (s)",
                &format!("{what} ({unit})"),
            ));
        }
    }
    let text = format!(
        "{}\n{}\nsolver {} rtol {:e} atol {:e}: {} steps ({} rejected), {} rhs evaluations, {} events, {:.3} s wall\n\n{}",
        model.name,
        model.description,
        output.method.name(),
        prep.options.rtol,
        prep.options.atol,
        st.steps_accepted,
        st.steps_rejected,
        st.rhs_evals,
        st.events,
        wall,
        lines.join("\n")
    );
    write("report.html", html_page(&format!("seatdyn simulate: {}", model.name), &text, &figs).as_bytes())?;
    eprintln!(
        "{}: {} samples at {} Hz, {} steps, {:.3} s; wrote {}",
        model.name,
        output.n_samples(),
        output.fs,
        st.steps_accepted,
        wall,
        out.display()
    );
    Ok(())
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

fn equilibrium(model_path: PathBuf, set: &[String]) -> Result<(), Failure> {
    let model = load(&model_path, set)?;
    let prep = prepare(&model, &RunOptions { duration: Some(1.0), ..RunOptions::default() })?;
    let y = &prep.start;
    let sys = &prep.system;
    match &prep.equilibrium {
        Some(e) => println!(
            "static equilibrium of {} ({} Newton iterations, residual {:.2e} N)",
            model.name, e.iterations, e.residual
        ),
        None => println!("{}: [initial] gives the start state; no static solve", model.name),
    }
    println!("\nnode positions at t = 0 (m, from the unloaded geometry, positive up):");
    let ch = sys.channel_names();
    let mut vals = vec![];
    let (mut s1, mut s2) = (vec![], vec![]);
    sys.channels(0.0, y, &mut s1, &mut s2, &mut vals);
    for (k, c) in ch.iter().enumerate() {
        if let Some(node) = c.strip_suffix(".x") {
            let base = if model.node(node).is_some_and(|i| model.nodes[i].kind == seatdyn_model::model::NodeKind::Base)
            {
                "  (base, excitation at t = 0)"
            } else {
                ""
            };
            println!("  {node:<24} {:+.9e}{base}", vals[k]);
        }
    }
    println!("\nelements: force (N, tension positive) and extension u (m, compression negative):");
    let f = sys.element_forces(0.0, y);
    for (i, e) in model.elements.iter().enumerate() {
        let u = ch.iter().position(|c| c == &format!("{}.u", e.name)).map(|k| vals[k]).unwrap_or(f64::NAN);
        println!("  {:<24} f {:+.9e}   u {:+.9e}", e.name, f[i], u);
    }
    Ok(())
}

fn check(model_path: PathBuf) -> Result<(), Failure> {
    let mut model = Model::load(&model_path)?;
    println!("{}: {} — valid", model.file, if model.name.is_empty() { "(unnamed)" } else { &model.name });
    println!("\nnodes:");
    for n in &model.nodes {
        println!("  {:<20} {:?}  preload {} N", n.name, n.kind, n.preload);
    }
    println!("\nelements:");
    for e in &model.elements {
        println!("  {:<20} {} -> {}  {:?}", e.name, model.nodes[e.a].name, model.nodes[e.b].name, e.law);
    }
    println!("\nexcitations:");
    for x in &model.excitations {
        println!("  {:<20} on {} ({:?})", x.name, model.nodes[x.node].name, x.quantity);
    }
    let sys = seatdyn_model::System::new(&model, vec![], vec![]);
    println!("\nstates ({}): {}", sys.dim(), sys.state_names().join(", "));
    println!("\nparameters (SI values; --set uses the file's unit where it gave one):");
    let units = model.units.clone();
    for (p, v) in model.param_list() {
        let u = units.get(&p).map(|(u, f)| format!("  (file unit {u}: {})", v / f)).unwrap_or_default();
        println!("  {p:<32} {v:e}{u}");
    }
    for (a, t) in &model.aliases {
        println!("  {a:<32} alias of {t}");
    }
    Ok(())
}
