//! The command line's options: one clap struct per command, mirroring the library's
//! plain option structs field by field (`seatdyn::jobs::*::*Args`, `seatdyn_fit::*::*Args`), with the help texts,
//! flag names and defaults (`seatdyn::defaults`) that belong to the command line alone.

use seatdyn::defaults as d;
use seatdyn::jobs::{comfort, continuation, cosim, cushion, dynamics, fmu, frf, simulate, spectrum};
use seatdyn_fit::records::Tables;
use seatdyn_fit::{identify, validate};
use std::path::PathBuf;

/// Defines the clap struct `$cli` with the given fields and attributes, and its
/// conversion into the library's `$lib`, which has the same fields: a field added to
/// one and not the other does not compile.
macro_rules! mirror {
    ($(#[$sm:meta])* $cli:ident => $lib:path { $($(#[$fm:meta])* $f:ident : $t:ty),* $(,)? }) => {
        $(#[$sm])*
        #[derive(clap::Args, Debug)]
        pub struct $cli { $($(#[$fm])* pub $f: $t),* }

        impl From<$cli> for $lib {
            fn from(a: $cli) -> Self {
                Self { $($f: a.$f.into()),* }
            }
        }
    };
}

mirror! {
    /// Arguments of `seatdyn comfort`.
    ComfortArgs => comfort::ComfortArgs {
        /// CSV record with a header row (acceleration channels in m/s^2).
        file: PathBuf,
        /// Channel(s), e.g. x2.a.
        #[arg(long = "channel", required = true)]
        channels: Vec<String>,
        /// Weighting per channel (one for all, or one per channel): Wk Wd Wb Wc We Wf Wj.
        #[arg(long = "weighting", default_value = d::WEIGHTING)]
        weightings: Vec<String>,
        /// Axis multiplying factor per channel for the axis sum (default 1).
        #[arg(long = "k")]
        k: Vec<f64>,
        /// Floor (input) channel for SEAT (ISO 10326-1), weighted like each channel.
        #[arg(long)]
        reference: Option<String>,
        /// Weighting method: fft (exact analog response) or filter (pre-warped IIR).
        #[arg(long, default_value = d::WEIGHTING_METHOD)]
        method: String,
        /// Running r.m.s. integration time, s.
        #[arg(long, default_value_t = d::RUNNING_RMS_TAU_S)]
        tau: f64,
        #[arg(long, default_value = d::TIME_COLUMN)]
        time_column: String,
        /// Sampling rate, Hz, for a record without a time column (the time column, if
        /// any, is then not read).
        #[arg(long)]
        fs: Option<f64>,
        /// Output folder (comfort.json).
        #[arg(long, default_value = d::OUT)]
        out: PathBuf,
    }
}

mirror! {
    /// Options shared by `seatdyn orbit` and `seatdyn continue`.
    OrbitCommon => continuation::OrbitCommon {
        /// Model file (TOML).
        model: PathBuf,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// Orbit period in forcing periods: K of a period-K orbit.
        #[arg(long, default_value_t = d::ORBIT_PERIOD_K)]
        period: usize,
        /// Start guess: the orbit.json of `seatdyn orbit`, or a CSV whose header names the
        /// states (its last row is used, e.g. a poincare.csv). Default: the model's start
        /// state settled over --transient forcing periods.
        #[arg(long)]
        guess: Option<PathBuf>,
        /// Forcing period, s (default: from the model's harmonic excitation).
        #[arg(long)]
        forcing_period: Option<f64>,
        /// Forcing periods integrated to settle the default guess.
        #[arg(long, default_value_t = d::SHOOTING_TRANSIENT)]
        transient: usize,
        /// Integration method of the flows: dopri5, dop853 or radau5 (default dop853: the
        /// flows carry the n x n variational system, which an explicit method integrates
        /// without an n(n+1)-square Newton matrix).
        #[arg(long)]
        method: Option<String>,
        /// Relative tolerance of the flows (state and monodromy matrix).
        #[arg(long, default_value_t = d::SHOOTING_RTOL)]
        rtol: f64,
        #[arg(long, default_value_t = d::SHOOTING_ATOL)]
        atol: f64,
        /// Output folder.
        #[arg(long, default_value = d::OUT)]
        out: PathBuf,
        /// Also write the plots as PNG.
        #[arg(long)]
        png: bool,
    }
}

mirror! {
    /// Arguments of `seatdyn orbit`.
    OrbitArgs => continuation::OrbitArgs {
        #[command(flatten)]
        common: OrbitCommon,
    }
}

mirror! {
    /// Arguments of `seatdyn continue`.
    ContinueArgs => continuation::ContinueArgs {
        #[command(flatten)]
        common: OrbitCommon,
        /// Parameter path followed (e.g. `cushion.beta1`), in the file's unit for it.
        #[arg(long)]
        param: String,
        #[arg(long)]
        from: f64,
        #[arg(long)]
        to: f64,
        #[command(flatten)]
        steps: Steps,
        /// Node (or state) whose section value the plot shows (default: the first state).
        #[arg(long)]
        channel: Option<String>,
        /// Also draw the brute-force orbit diagram under the branches, at this many steps
        /// (fresh starts, --transient periods, 100 sampled).
        #[arg(long)]
        brute_force: Option<usize>,
    }
}

mirror! {
    /// Step control of a continuation.
    Steps => continuation::Steps {
        /// First arclength step in (state, parameter) units (default: 1/50 of the interval).
        #[arg(long)]
        ds: Option<f64>,
        /// Largest arclength step (default: 1/10 of the interval).
        #[arg(long)]
        ds_max: Option<f64>,
        /// Points per branch at most.
        #[arg(long, default_value_t = d::CONTINUATION_MAX_POINTS)]
        max_points: usize,
        /// Period doublings whose doubled branch is followed (the cascade): 0 for none.
        #[arg(long, default_value_t = d::CONTINUATION_DOUBLINGS)]
        doublings: usize,
    }
}

mirror! {
    /// Arguments of `seatdyn cosim`.
    CosimArgs => cosim::CosimArgs {
        /// Co-simulation file (TOML).
        file: PathBuf,
        /// Output folder.
        #[arg(long, default_value = d::COSIM_OUT)]
        out: PathBuf,
        /// Also write the report's plots as PNG.
        #[arg(long)]
        png: bool,
    }
}

mirror! {
    /// Arguments of `seatdyn cushion`.
    CushionArgs => cushion::CushionArgs {
        /// CSV record with a header row.
        file: PathBuf,
        /// Deflection column (compression positive).
        #[arg(long, default_value = d::DEFLECTION_COLUMN)]
        deflection: String,
        /// Force column (compression positive).
        #[arg(long, default_value = d::FORCE_COLUMN)]
        force: String,
        /// Unit of the deflection column, e.g. mm (required: records rarely say).
        #[arg(long, required = true)]
        deflection_unit: String,
        /// Unit of the force column, e.g. N or kN.
        #[arg(long, required = true)]
        force_unit: String,
        /// Time column (needed for dynamic-loop figures with --frequency).
        #[arg(long)]
        time: Option<String>,
        /// Frequency of a sinusoidal test, Hz: secant/storage/loss stiffness, loss factor.
        #[arg(long)]
        frequency: Option<f64>,
        /// Preload, N: the static deflection where the central line carries it.
        #[arg(long)]
        preload: Option<f64>,
        /// Fits: poly:1,3,5 (powers) or hyperfoam:N (needs --thickness and --area).
        #[arg(long = "fit")]
        fits: Vec<String>,
        /// Constrain polynomial fits to a non-decreasing force.
        #[arg(long)]
        monotonic: bool,
        /// Also report polynomial coefficients in these units, FORCE/LENGTH (e.g. kN/mm:
        /// k_p in kN/mm^p).
        #[arg(long)]
        coefficient_units: Option<String>,
        /// Static deflection to add to a dynamic loop for its actual-deflection copy, m
        /// (study 1's Figure 5(c) step; default: --preload's static deflection).
        #[arg(long)]
        static_deflection: Option<f64>,
        /// Specimen thickness, m (hyperfoam, ISO 2439, ISO 3386-1).
        #[arg(long)]
        thickness: Option<f64>,
        /// Loaded area, m^2 (hyperfoam, ISO 3386-1).
        #[arg(long)]
        area: Option<f64>,
        /// Output folder.
        #[arg(long, default_value = d::OUT)]
        out: PathBuf,
        #[arg(long)]
        png: bool,
    }
}

mirror! {
    /// How a forced response is computed: the forcing period, the transient discarded
    /// and the integration. What the three commands, their Python functions and sweep
    /// tasks share.
    Forcing => dynamics::Forcing {
        /// Forcing period, s (default: from the model's harmonic excitation).
        #[arg(long)]
        period: Option<f64>,
        /// Forcing periods discarded before sampling.
        #[arg(long, default_value_t = d::TRANSIENT_PERIODS)]
        transient: usize,
        /// Integration method: dopri5, dop853 or radau5 (default: the model file's
        /// `[solver] method`; radau5 for models with stiff modes, such as a light cushion mass).
        #[arg(long)]
        method: Option<String>,
        #[arg(long, default_value_t = d::DYNAMICS_RTOL)]
        rtol: f64,
        #[arg(long, default_value_t = d::DYNAMICS_ATOL)]
        atol: f64,
    }
}

mirror! {
    /// Options shared by the three commands.
    Common => dynamics::Common {
        /// Model file (TOML).
        model: PathBuf,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        #[command(flatten)]
        forcing: Forcing,
        /// Output folder.
        #[arg(long, default_value = d::OUT)]
        out: PathBuf,
        /// Also write the plots as PNG.
        #[arg(long)]
        png: bool,
    }
}

mirror! {
    /// Arguments of `seatdyn lyapunov`.
    LyapunovArgs => dynamics::LyapunovArgs {
        #[command(flatten)]
        common: Common,
        /// Number of exponents (default: all).
        #[arg(long)]
        exponents: Option<usize>,
        /// Averaging length, forcing periods.
        #[arg(long, default_value_t = d::LYAPUNOV_PERIODS)]
        periods: usize,
    }
}

mirror! {
    /// Arguments of `seatdyn poincare`.
    PoincareArgs => dynamics::PoincareArgs {
        #[command(flatten)]
        common: Common,
        /// Node whose displacement and velocity are plotted (or a state name).
        #[arg(long)]
        channel: String,
        /// Section points (forcing periods sampled).
        #[arg(long, default_value_t = d::SECTION_POINTS)]
        points: usize,
        /// Phase of the section within the period, 0..1.
        #[arg(long, default_value_t = d::SECTION_PHASE)]
        phase: f64,
        /// Also compute the largest Lyapunov exponent for the regime label.
        #[arg(long)]
        lyapunov: bool,
    }
}

mirror! {
    /// Arguments of `seatdyn bifurcation`.
    BifurcationArgs => dynamics::BifurcationArgs {
        #[command(flatten)]
        common: Common,
        /// Parameter path swept (e.g. `cushion.beta1`), in the file's unit for it.
        #[arg(long)]
        param: String,
        #[arg(long)]
        from: f64,
        #[arg(long)]
        to: f64,
        #[arg(long, default_value_t = d::BIFURCATION_STEPS)]
        steps: usize,
        /// Node (or state) sampled at the section.
        #[arg(long)]
        channel: String,
        /// fresh (parallel), continuation, or forward-backward.
        #[arg(long, default_value = d::BIFURCATION_START)]
        start: String,
        /// Section points per parameter value.
        #[arg(long, default_value_t = d::BIFURCATION_SAMPLES)]
        samples: usize,
        /// Also compute the largest Lyapunov exponent per value (over `samples` periods).
        #[arg(long)]
        lyapunov: bool,
    }
}

mirror! {
    FmuArgs => fmu::FmuArgs {
        /// Model file (TOML).
        model: PathBuf,
        /// Make an excitation an FMU input (its node and quantity kept, its signal dropped);
        /// excitations declared `signal = "input"` are inputs already.
        #[arg(long = "input", value_name = "EXCITATION")]
        inputs: Vec<String>,
        /// Change a parameter's start value: PATH=VALUE, optionally with a unit.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// The default experiment's communication step, s.
        #[arg(long, default_value_t = d::FMU_STEP_S)]
        step: f64,
        /// The FMU binary to pack (default: libseatdyn_fmu.so beside this executable).
        #[arg(long)]
        library: Option<PathBuf>,
        /// The FMU file to write.
        #[arg(long)]
        out: PathBuf,
    }
}

mirror! {
    /// Arguments of `seatdyn frf`.
    FrfArgs => frf::FrfArgs {
        /// Model file (TOML).
        model: PathBuf,
        /// Excited node: a base node (unit displacement) or a mass node (unit force).
        #[arg(long)]
        input: String,
        /// Response: a node (`head`, `head.a`), an element force (`cushion.f`) or `driving`
        /// (the driving-point force; the default for apparent mass, impedance and stiffness).
        #[arg(long)]
        output: Option<String>,
        /// transmissibility, apparent-mass, impedance or dynamic-stiffness.
        #[arg(long, default_value = d::FRF_KIND)]
        kind: String,
        /// For transmissibility: the node whose motion divides the response (default: input).
        #[arg(long)]
        reference: Option<String>,
        /// Lowest frequency, Hz.
        #[arg(long, default_value_t = d::FRF_MIN_HZ)]
        f_min: f64,
        /// Highest frequency, Hz.
        #[arg(long, default_value_t = d::FRF_MAX_HZ)]
        f_max: f64,
        /// Number of frequencies (logarithmically spaced unless --linear; 30 for --method sine
        /// unless given).
        #[arg(long, default_value_t = d::FRF_POINTS)]
        points: usize,
        /// Linear frequency spacing.
        #[arg(long)]
        linear: bool,
        /// exact (linearized state space), sine (stepped sine by simulation) or random
        /// (H1 of simulated random runs); sine and random give transmissibility only.
        #[arg(long, default_value = d::FRF_METHOD)]
        method: String,
        /// sine/random: the excitation to drive (default: the one on the input node).
        #[arg(long)]
        excitation: Option<String>,
        /// sine: harmonic amplitude(s) in the excitation's quantity (SI), comma-separated.
        #[arg(long, value_delimiter = ',', default_value = d::FRF_AMPLITUDES)]
        amplitudes: Vec<f64>,
        /// random: values of the magnitude parameter, comma-separated (default: the file's).
        #[arg(long, value_delimiter = ',')]
        magnitudes: Vec<f64>,
        /// random: the parameter the magnitudes set (default: `<excitation>.rms`).
        #[arg(long)]
        magnitude_param: Option<String>,
        /// random: Welch segment length, samples.
        #[arg(long, default_value_t = d::FRF_NPERSEG)]
        nperseg: usize,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// Output folder.
        #[arg(long, default_value = d::OUT)]
        out: PathBuf,
        /// Also write the plots as PNG.
        #[arg(long)]
        png: bool,
    }
}

mirror! {
    /// Arguments of `seatdyn identify`.
    IdentifyArgs => identify::IdentifyArgs {
        /// Identification file (TOML).
        file: PathBuf,
        /// Output folder (best.toml, history.csv, report.html, checkpoint.json).
        #[arg(long, default_value = d::IDENTIFY_OUT)]
        out: PathBuf,
        /// Continue from the folder's checkpoint.
        #[arg(long)]
        resume: bool,
        /// Also write the figures as PNG (convergence.png, fit-N.png).
        #[arg(long)]
        png: bool,
        /// Records in memory, by the `file` name the identification file gives them.
        #[arg(skip)]
        tables: Tables,
    }
}

mirror! {
    /// Arguments of `seatdyn simulate`.
    SimulateArgs => simulate::SimulateArgs {
        /// Model file (TOML).
        model: PathBuf,
        /// Change a parameter: PATH=VALUE, optionally with a unit (`cushion.k3=0.25kN/mm^3`).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// Parameters from a file of `"PATH" = VALUE` lines (an identification's
        /// `best.toml`), applied before `--set`.
        #[arg(long, value_name = "FILE")]
        params: Option<PathBuf>,
        /// Record for an excitation: NAME=FILE (CSV with a time column).
        #[arg(long = "input", value_name = "NAME=FILE")]
        input: Vec<String>,
        /// Sampling rate of an input record that has no time column (a MAT-file of
        /// samples): NAME=HZ; overrides the excitation's `sample_rate`.
        #[arg(long = "input-rate", value_name = "NAME=HZ")]
        input_rate: Vec<String>,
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
        /// Step budget of the run (default: the model's `[solver] max_steps`, else 1e6 plus
        /// 200 per output sample): the run fails when the step size collapses.
        #[arg(long)]
        max_steps: Option<u64>,
        /// Output folder.
        #[arg(long, default_value = d::OUT)]
        out: PathBuf,
        /// Also write the report's plots as PNG.
        #[arg(long)]
        png: bool,
    }
}

mirror! {
    /// Welch settings, with scipy.signal's defaults.
    WelchArgs => spectrum::WelchArgs {
        /// Window: hann, hamming, blackman, boxcar, flattop (periodic, as scipy).
        #[arg(long, default_value = d::WINDOW)]
        window: String,
        /// Segment length, samples (default 256, or the record length if shorter).
        #[arg(long)]
        nperseg: Option<usize>,
        /// Overlap, samples (default nperseg / 2).
        #[arg(long)]
        noverlap: Option<usize>,
        /// FFT length, samples (default nperseg; larger zero-pads).
        #[arg(long)]
        nfft: Option<usize>,
        /// Trend removed from each segment: constant, linear or none.
        #[arg(long, default_value = d::DETREND)]
        detrend: String,
        /// density (units^2/Hz) or spectrum (units^2).
        #[arg(long, default_value = d::SCALING)]
        scaling: String,
        /// Name of the time column.
        #[arg(long, default_value = d::TIME_COLUMN)]
        time_column: String,
        /// Sampling rate, Hz, for a record without a time column (the time column, if
        /// any, is then not read).
        #[arg(long)]
        fs: Option<f64>,
        /// Output folder.
        #[arg(long, default_value = d::OUT)]
        out: PathBuf,
        /// Also write the plots as PNG.
        #[arg(long)]
        png: bool,
    }
}

mirror! {
    /// Arguments of `seatdyn spectrum`.
    SpectrumArgs => spectrum::SpectrumArgs {
        /// CSV record with a header row.
        file: PathBuf,
        /// Channel(s) to analyse.
        #[arg(long = "channel", required = true)]
        channels: Vec<String>,
        #[command(flatten)]
        welch: WelchArgs,
    }
}

mirror! {
    /// Arguments of `seatdyn transmissibility`.
    TransmissibilityArgs => spectrum::TransmissibilityArgs {
        /// CSV record with a header row.
        file: PathBuf,
        /// Input (reference) channel, e.g. base.a.
        #[arg(long)]
        input: String,
        /// Output (response) channel, e.g. x2.a.
        #[arg(long)]
        output: String,
        /// Estimator: h1 (Pxy/Pxx, noise on the output) or h2 (Pyy/Pyx, noise on the input).
        #[arg(long, default_value = d::ESTIMATOR)]
        estimator: String,
        /// Bins below this coherence are left out of the plots and the peak (kept in the CSV).
        #[arg(long, default_value_t = d::MIN_COHERENCE)]
        min_coherence: f64,
        #[command(flatten)]
        welch: WelchArgs,
    }
}

mirror! {
    /// Arguments of `seatdyn validate`.
    ValidateArgs => validate::ValidateArgs {
        /// Identification file (TOML) with `[[validation]]` (or `[[records]]`) records.
        file: PathBuf,
        /// Fitted parameters: `"path" = value` lines (the `best.toml` of `seatdyn identify`).
        #[arg(long)]
        params: PathBuf,
        /// Output folder (validation.json, time-N.csv, psd-N.csv, report.html).
        #[arg(long, default_value = d::VALIDATE_OUT)]
        out: PathBuf,
        /// Also write the figures as PNG.
        #[arg(long)]
        png: bool,
        /// Records in memory, by the `file` name the identification file gives them.
        #[arg(skip)]
        tables: Tables,
    }
}
