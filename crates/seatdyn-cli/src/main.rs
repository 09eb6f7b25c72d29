//! The `seatdyn` command line: argument parsing, dispatch to the library's jobs
//! (`seatdyn::jobs`, `seatdyn::studies`), printing and exit codes. No numerics here.

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use seatdyn::jobs::{
    comfort, continuation, cosim, cushion, dynamics, fmu, frf, identify, inspect, simulate, spectrum, validate, Failure,
};
use seatdyn::solve::cancel;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "seatdyn", version, about = "Vertical vibration of vehicle seats, cushions and seated people")]
struct Cli {
    /// No progress display on stderr (results and errors are still printed).
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a model and write timeseries.csv, summary.json and report.html.
    Simulate(simulate::SimulateArgs),
    /// Solve the static equilibrium and print node positions and element forces.
    Equilibrium {
        model: PathBuf,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// Validate a model file and list its nodes, elements, states and parameter paths.
    Check { model: PathBuf },
    /// Power spectral density of channels of a CSV record (Welch, as scipy.signal.welch).
    Spectrum(spectrum::SpectrumArgs),
    /// Transmissibility (H1 or H2) and coherence between two channels of a CSV record.
    Transmissibility(spectrum::TransmissibilityArgs),
    /// ISO 2631-1 comfort figures (a_w, VDV, MTVV, crest factor, SEAT) of CSV channels.
    Comfort(comfort::ComfortArgs),
    /// Exact frequency response of the model linearized at its static equilibrium.
    Frf(frf::FrfArgs),
    /// Cushion characterization from a force-deflection record (central line, fits, ISO figures).
    Cushion(cushion::CushionArgs),
    /// Lyapunov exponents of a periodically forced model (Benettin, exact tangent dynamics).
    Lyapunov(dynamics::LyapunovArgs),
    /// Stroboscopic Poincare section with time history, phase portrait, spectrum and regime.
    Poincare(dynamics::PoincareArgs),
    /// Orbit (bifurcation) diagram over a parameter, with regime labels.
    Bifurcation(dynamics::BifurcationArgs),
    /// Periodic orbit by shooting (Newton on the monodromy matrix) with its Floquet multipliers.
    Orbit(continuation::OrbitArgs),
    /// Pseudo-arclength continuation of a periodic orbit in a parameter: folds, period doublings, Neimark-Sacker points.
    Continue(continuation::ContinueArgs),
    /// Fit model parameters to measured records (DE, island GA, CMA-ES, Levenberg-Marquardt; resumable).
    Identify(identify::IdentifyArgs),
    /// Run fitted parameters on held-out records: relative deviations of time course and PSD.
    Validate(validate::ValidateArgs),
    /// Export a model as an FMI 2.0 Co-Simulation FMU (x86_64 Linux) for Simulink, Adams, FMPy.
    Fmu(fmu::FmuArgs),
    /// Co-simulate seatdyn models and FMI 2.0 FMUs joined by a co-simulation file.
    Cosim(cosim::CosimArgs),
    /// Run a study file (one of the seed studies) and write its report.
    Study {
        /// Study name (`suspension-seat`) or study file.
        name: String,
        /// Output folder.
        #[arg(long, default_value = "out/study")]
        out: PathBuf,
        /// Also write the figures as PNG.
        #[arg(long)]
        png: bool,
    },
    /// Linear modes (natural frequencies, damping ratios, mode shapes).
    Modes {
        model: PathBuf,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
}

fn main() -> ExitCode {
    // Values may be negative numbers (`--duration -1` reaches the value check and its
    // message instead of clap's "unexpected argument").
    let command = Cli::command().mut_subcommands(|sub| {
        sub.mut_args(|a| if a.get_action().takes_values() { a.allow_negative_numbers(true) } else { a })
    });
    let cli = match command.try_get_matches().and_then(|m| Cli::from_arg_matches(&m)) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    seatdyn::progress::set_quiet(cli.quiet);
    // The first Ctrl-C asks the work to stop at its next step (an optimizer keeps its
    // last generation's checkpoint; no result folder is published); a second ends the
    // process at once.
    let _ = ctrlc::set_handler(|| {
        if cancel::requested() {
            std::process::exit(130);
        }
        cancel::request();
        eprintln!("\ninterrupting (Ctrl-C again to stop at once)");
    });
    let r: Result<String, Failure> = match cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Equilibrium { model, set } => inspect::equilibrium(model, &set),
        Command::Check { model } => inspect::check(model),
        Command::Spectrum(a) => spectrum::spectrum(a),
        Command::Transmissibility(a) => spectrum::transmissibility(a),
        Command::Frf(a) => frf::frf(a),
        Command::Comfort(a) => comfort::comfort(a),
        Command::Cushion(a) => cushion::cushion(a).map(|f| f.text),
        Command::Lyapunov(a) => dynamics::lyapunov(a),
        Command::Poincare(a) => dynamics::poincare(a),
        Command::Bifurcation(a) => dynamics::bifurcation(a),
        Command::Orbit(a) => continuation::orbit(a),
        Command::Continue(a) => continuation::continue_command(a),
        Command::Identify(a) => identify::identify(a).map(|f| f.text),
        Command::Validate(a) => validate::validate(a).map(|f| f.text),
        Command::Modes { model, set } => frf::modes(model, &set),
        Command::Fmu(a) => fmu::export(a),
        Command::Cosim(a) => cosim::cosim(a).map(|f| f.text),
        Command::Study { name, out, png } => seatdyn::studies::run(&name, &out, png).map(|f| f.text),
    };
    match r {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(_) if cancel::requested() => {
            eprintln!("error: interrupted");
            ExitCode::from(130)
        }
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
