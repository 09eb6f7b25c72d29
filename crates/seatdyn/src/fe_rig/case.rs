//! One case of the FE foam cushion on the indenter rig (seed 001's test): the cushion
//! preloaded quasi-statically, the indenter held (or hung on a spring), the platform
//! driven with broadband random acceleration, rig and cushion co-simulated, and the
//! dynamic stiffness `K(f) = G_xF / G_xx` (indenter force over platform displacement,
//! N/m) estimated with its coherence.

use crate::rig::{CushionUnit, HeldRig, Platform, SprungIndenter};
use seatdyn_cosim::ode::OdeSubsystem;
use seatdyn_cosim::{run as cosimulate, CouplingRecord, Scheme, Settings};
use seatdyn_fe::{Analysis, Cushion, Friction, Hyperfoam, Indenter, Mesh, Prony, Support};
use seatdyn_signal::excitation::{Quantity, Signal, TrackOptions};
use seatdyn_signal::fdint::Band;
use seatdyn_signal::spectral::{frequency_response, WelchConfig};
use serde::{Deserialize, Serialize};

/// Everything a case needs besides its preload and magnitude.
pub struct Setup {
    pub mesh: Mesh,
    pub foam: Hyperfoam,
    pub prony: Prony,
    /// Friction networks beside the foam (none: hyperfoam and Prony only).
    pub friction: Friction,
    /// Sprung indenter `(mass kg, stiffness N/m)`, or `None` for the held indenter.
    pub sprung: Option<(f64, f64)>,
    pub preload_steps: usize,
    /// Duration of each preload step, s (the foam relaxes meanwhile).
    pub preload_step_time: f64,
    pub duration: f64,
    /// The platform's fade-in, s (raised cosine; the drive oscillates about the
    /// preloaded position).
    pub fade_in: f64,
    pub fs: f64,
    pub band: (f64, f64),
    pub seed: u64,
    pub scheme: Scheme,
    pub extrapolation: usize,
    pub fe_substeps: usize,
    pub rtol: f64,
    pub nperseg: usize,
}

/// One preload/magnitude case.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Case {
    /// N
    pub preload: f64,
    /// Platform acceleration r.m.s., m/s².
    pub magnitude: f64,
}

/// The outcome of a case. Its JSON (a study's case cache) leaves the case out: the
/// cache file's name and key say which case it is.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseResult {
    #[serde(skip)]
    pub case: Case,
    /// Static indenter deflection at the preload, m (positive down).
    pub deflection: f64,
    pub f: Vec<f64>,
    /// Dynamic stiffness modulus, N/m, and phase, degrees.
    pub modulus: Vec<f64>,
    pub phase: Vec<f64>,
    pub coherence: Vec<f64>,
    /// Platform displacement (m) and indenter force (N) at the communication points.
    pub platform: Vec<f64>,
    pub force: Vec<f64>,
    /// Local coupling error per communication step, N.
    pub coupling: Vec<f64>,
    pub seconds: f64,
    pub newton_iterations: usize,
    pub factorizations: usize,
    pub assembly_s: f64,
    pub solve_s: f64,
}

impl Setup {
    /// The FE cushion (foam, Prony series and friction networks) preloaded to `preload`
    /// N: the load steps, then two hold steps at the preload so that the viscous
    /// overstress of the ramp relaxes before the test (a step of length dt leaves the
    /// fraction tau/dt).
    pub fn preloaded(&self, preload: f64) -> Result<Cushion, String> {
        let mut c =
            Cushion::new(&self.mesh, self.foam.clone(), self.prony.clone(), Support::Glued, Analysis::QuasiStatic)
                .map_err(|e| e.to_string())?;
        c.set_friction(self.friction.clone());
        c.options.rtol = self.rtol;
        for k in 1..=self.preload_steps + 2 {
            let p = preload * k.min(self.preload_steps) as f64 / self.preload_steps as f64;
            c.step(self.preload_step_time, 0.0, Indenter::Force(p)).map_err(|e| format!("preload to {p} N: {e}"))?;
        }
        Ok(c)
    }
}

/// Runs one case: preload, co-simulated random test, dynamic stiffness.
pub fn run_case(s: &Setup, case: Case) -> Result<CaseResult, String> {
    let started = std::time::Instant::now();
    let cushion = s.preloaded(case.preload)?;
    let w0 = cushion.plate_position();
    let signal =
        Signal::Random { rms: case.magnitude, f_lo: s.band.0, f_hi: s.band.1, duration: s.duration, seed: s.seed };
    let track = signal
        .track(
            Quantity::Acceleration,
            &TrackOptions { fs: s.fs, band: Band { f_lo: s.band.0, f_hi: s.band.1, pad: false } },
        )
        .map_err(|e| e.to_string())?;
    let settings = Settings { start_at_rest: true, ..Settings::fixed(s.scheme, s.extrapolation, 1.0 / s.fs) };
    let mut fe = CushionUnit::new(cushion, s.fe_substeps, 0.0);
    let mut platform = Vec::new();
    let mut force = Vec::new();
    let mut coupling = Vec::new();
    let mut record = |r: &CouplingRecord| {
        platform.push(r.outputs_1[0]);
        force.push(r.outputs_2[0]);
        coupling.push(r.error);
    };
    let platform_motion = Platform::new(track, s.fade_in);
    match s.sprung {
        None => {
            let mut rig = HeldRig::new(platform_motion, w0, 0.0);
            cosimulate(&mut rig, &mut fe, &settings, s.duration, |r| record(r)).map_err(|e| e.to_string())?;
        }
        Some((mass, stiffness)) => {
            let model =
                SprungIndenter { platform: platform_motion, mass, stiffness, neutral: w0, preload: case.preload };
            let opts = seatdyn_solve::Options { rtol: 1e-8, atol: 1e-12, ..Default::default() };
            let mut rig =
                OdeSubsystem::new(model, 0.0, vec![w0, 0.0], vec![case.preload], seatdyn_solve::Method::Dopri5, opts);
            cosimulate(&mut rig, &mut fe, &settings, s.duration, |r| record(r)).map_err(|e| e.to_string())?;
        }
    }
    let cfg = WelchConfig { nperseg: Some(s.nperseg), ..WelchConfig::new(s.fs) };
    let fr = frequency_response(&platform, &force, &cfg).map_err(|e| e.to_string())?;
    let h1 = fr.h1();
    let coherence = fr.coherence();
    let keep: Vec<usize> = (0..fr.f.len()).filter(|&i| fr.f[i] >= s.band.0 && fr.f[i] <= s.band.1).collect();
    let timing = fe.cushion.timing();
    Ok(CaseResult {
        case,
        deflection: -w0,
        f: keep.iter().map(|&i| fr.f[i]).collect(),
        modulus: keep.iter().map(|&i| h1[i].norm()).collect(),
        phase: keep.iter().map(|&i| h1[i].arg().to_degrees()).collect(),
        coherence: keep.iter().map(|&i| coherence[i]).collect(),
        platform,
        force,
        coupling,
        seconds: started.elapsed().as_secs_f64(),
        newton_iterations: fe.newton.iterations,
        factorizations: fe.newton.factorizations,
        assembly_s: timing.assembly,
        solve_s: timing.solve,
    })
}
