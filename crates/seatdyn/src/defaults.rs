//! The default of every option that both front ends offer, one constant each: the
//! command line's `default_value`s and the Python signatures read these, and the
//! library's `Default` impls are built from them. Units are in the names' docs.

/// Result folder of most commands.
pub const OUT: &str = "out";
/// Result folder of `identify`.
pub const IDENTIFY_OUT: &str = "out/identify";
/// Result folder of `validate`.
pub const VALIDATE_OUT: &str = "out/validate";
/// Result folder of `cosim`.
pub const COSIM_OUT: &str = "out/cosim";
/// Result folder of `study`.
pub const STUDY_OUT: &str = "out/study";

/// Name of a record's time column.
pub const TIME_COLUMN: &str = "t";

/// ISO 2631-1 frequency weighting of comfort figures.
pub const WEIGHTING: &str = "Wk";
/// How the weighting is applied: `fft` or `filter`.
pub const WEIGHTING_METHOD: &str = "fft";
/// Integration time of the running r.m.s. (MTVV), s.
pub const RUNNING_RMS_TAU_S: f64 = 1.0;

/// Welch window (periodic, as scipy).
pub const WINDOW: &str = "hann";
/// Welch segment detrending.
pub const DETREND: &str = "constant";
/// Welch scaling: `density` (units^2/Hz) or `spectrum` (units^2).
pub const SCALING: &str = "density";
/// Transmissibility estimator: `h1` or `h2`.
pub const ESTIMATOR: &str = "h1";
/// Coherence below which transmissibility bins are left out of plots and the peak.
pub const MIN_COHERENCE: f64 = 0.5;

/// Kind of frequency response.
pub const FRF_KIND: &str = "transmissibility";
/// How a frequency response is computed: `exact`, `sine` or `random`.
pub const FRF_METHOD: &str = "exact";
/// Lowest frequency of a frequency response, Hz.
pub const FRF_MIN_HZ: f64 = 0.1;
/// Highest frequency of a frequency response, Hz.
pub const FRF_MAX_HZ: f64 = 50.0;
/// Frequencies of a frequency response (log-spaced).
pub const FRF_POINTS: usize = 400;
/// Amplitude of a stepped sine, in the excitation's unit (the command line's text form).
pub const FRF_AMPLITUDES: &str = "1.0";
/// Segment length of a random-input frequency response, samples.
pub const FRF_NPERSEG: usize = 1024;

/// Forcing periods integrated and dropped before a dynamics command samples.
pub const TRANSIENT_PERIODS: usize = 300;
/// Relative tolerance of the dynamics commands' integration.
pub const DYNAMICS_RTOL: f64 = 1e-9;
/// Absolute tolerance of the dynamics commands' integration.
pub const DYNAMICS_ATOL: f64 = 1e-12;
/// Forcing periods over which Lyapunov exponents are averaged.
pub const LYAPUNOV_PERIODS: usize = 1000;
/// Points of a Poincare section.
pub const SECTION_POINTS: usize = 200;
/// Phase of the stroboscopic section, as a fraction of the forcing period.
pub const SECTION_PHASE: f64 = 0.0;
/// Parameter values of an orbit diagram.
pub const BIFURCATION_STEPS: usize = 100;
/// Start of each orbit-diagram point: `fresh` or `follow`.
pub const BIFURCATION_START: &str = "fresh";
/// Section points sampled at each orbit-diagram point.
pub const BIFURCATION_SAMPLES: usize = 100;

/// Period multiplicity of a periodic orbit (1: the forcing period).
pub const ORBIT_PERIOD_K: usize = 1;
/// Forcing periods integrated before shooting starts.
pub const SHOOTING_TRANSIENT: usize = 300;
/// Relative tolerance of shooting's integration.
pub const SHOOTING_RTOL: f64 = 1e-10;
/// Absolute tolerance of shooting's integration.
pub const SHOOTING_ATOL: f64 = 1e-13;
/// Points of a continuation branch at most.
pub const CONTINUATION_MAX_POINTS: usize = 1000;
/// Period doublings followed from a continuation branch.
pub const CONTINUATION_DOUBLINGS: usize = 0;

/// Communication step of an exported FMU, s.
pub const FMU_STEP_S: f64 = 1.0 / 256.0;

/// Names of a force-deflection record's columns.
pub const DEFLECTION_COLUMN: &str = "deflection";
pub const FORCE_COLUMN: &str = "force";
