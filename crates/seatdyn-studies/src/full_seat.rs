//! The full seat, study 2's stated next step: study 1's suspension mechanism
//! (Bouc-Wen, from its model file, exported as an FMI 2.0 FMU by `seatdyn fmu` and
//! loaded back through seatdyn's importer, the path a user of another tool takes)
//! under study 2's FE foam cushion, with study 1's seated mass (x2: cushion top plate
//! and occupant) riding on the cushion's plate. Platform: study 1's random floor
//! acceleration at each magnitude. Result: the seat transmissibility (occupant over
//! floor motion, H1) next to study 1's lumped model on the same input, the coupling
//! error, the run time.
//!
//! The co-simulation: the suspension FMU advances first with the cushion force
//! extrapolated (Gauss–Seidel), then the FE cushion with the suspension top's motion
//! interpolated over the step. The FMU carries the static weight of the seated mass
//! as a constant force (`cushion_load`, set to −m g) and takes the cushion's dynamic
//! force as its input, so both sides start at their static equilibrium.

use super::{output_folder, write_file};
use crate::StudyFile;
use rayon::prelude::*;
use seatdyn::fe_rig::{load_setup, Setup};
use seatdyn::jobs::fmu::{export, FmuArgs};
use seatdyn::jobs::{bad, failed, Failure, Findings};
use seatdyn::output::{csv_header, DIMENSIONLESS};
use seatdyn::report::{emit, html_page, Figure, Line};
use seatdyn::rig::SeatedCushionUnit;
use seatdyn_cosim::{run_network, Link, Scheme, Settings, Subsystem};
use seatdyn_fmi::{Fmu, FmuUnit, UnitSpec};
use seatdyn_model::model::NodeKind;
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::units::Dim;
use seatdyn_model::Model;
use seatdyn_signal::spectral::{frequency_response, WelchConfig};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What the study file asks for.
struct Plan {
    title: String,
    suspension: PathBuf,
    lumped: Model,
    magnitude_path: String,
    magnitudes: Vec<f64>,
    /// The suspension top (under the cushion) and the seated mass, by node name.
    top: String,
    seated: String,
    mass: f64,
    cushion_file: PathBuf,
    scheme: Scheme,
    extrapolation: usize,
    fs: f64,
    duration: f64,
    nperseg: usize,
    band: (f64, f64),
    /// The coupling error the comparison tolerates, as a fraction of the r.m.s. of
    /// the cushion's dynamic force.
    coupling_limit: f64,
}

/// One magnitude's results.
struct Case {
    magnitude: f64,
    f: Vec<f64>,
    fe: Vec<f64>,
    lumped: Vec<f64>,
    coherence: Vec<f64>,
    coupling_max: f64,
    coupling_rms: f64,
    force_rms: f64,
    seconds: f64,
}

fn read_plan(file: &Path) -> Result<Plan, Failure> {
    let study = StudyFile::open(file)?;
    let dir = &study.dir;
    let title = study.table("study")?.string("title")?.unwrap_or_else(|| "Full seat".into());
    let s = study.table("seat")?;
    let suspension = super::model_file(&s, dir, "suspension")?;
    let lumped = Model::load(&super::model_file(&s, dir, "lumped")?)?;
    let magnitude_path = s.req_string("magnitude")?;
    let magnitudes = s.numbers("magnitudes")?.unwrap_or_default();
    if magnitudes.is_empty() || magnitudes.iter().any(|&m| m.is_nan() || m <= 0.0) {
        return Err(s.err("magnitudes", "expected magnitudes > 0 m/s^2").into());
    }
    let (top, seated) = (s.req_string("top")?, s.req_string("seated")?);
    let mass = match lumped.node(&seated).map(|i| &lumped.nodes[i].kind) {
        Some(NodeKind::Mass(m)) => *m,
        _ => return Err(s.err("seated", format!("`{seated}` is not a mass node of the lumped model")).into()),
    };
    let c = study.table("cushion")?;
    let cushion_file = super::model_file(&c, dir, "study")?;
    let co = study.table("cosim")?;
    let (scheme, extrapolation) = seatdyn::coupling::coupling(&co, 2)?;
    let positive = |key: &str, dim: Dim| -> Result<f64, Failure> {
        let v = co.req_number(key, dim)?.si;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(co.err(key, "expected a value > 0").into())
        }
    };
    let (fs, duration, resolution) =
        (positive("fs", Dim::FREQUENCY)?, positive("duration", Dim::TIME)?, positive("resolution", Dim::FREQUENCY)?);
    let nperseg = (fs / resolution).round() as usize;
    if nperseg < 16 || nperseg as f64 > duration * fs / 2.0 {
        return Err(co
            .err("resolution", format!("{nperseg}-sample segments do not fit {duration} s at {fs} Hz"))
            .into());
    }
    let band = co.numbers("band")?.unwrap_or_else(|| vec![0.5, 25.0]);
    if band.len() != 2 || !(band[0] > 0.0 && band[1] > band[0] && band[1] < fs / 2.0) {
        return Err(co.err("band", "band = [f_lo, f_hi] Hz with 0 < f_lo < f_hi < fs/2").into());
    }
    let coupling_limit = positive("coupling_limit", Dim::NONE)?;
    Ok(Plan {
        title,
        suspension,
        lumped,
        magnitude_path,
        magnitudes,
        top,
        seated,
        mass,
        cushion_file,
        scheme,
        extrapolation,
        fs,
        duration,
        nperseg,
        band: (band[0], band[1]),
        coupling_limit,
    })
}

/// Frequencies (Hz), |H1| and coherence within the band.
type Transmissibility = (Vec<f64>, Vec<f64>, Vec<f64>);

/// |H1| and coherence of `y` over `x` within the band.
fn transmissibility(p: &Plan, x: &[f64], y: &[f64]) -> Result<Transmissibility, String> {
    let cfg = WelchConfig { nperseg: Some(p.nperseg), ..WelchConfig::new(p.fs) };
    let fr = frequency_response(x, y, &cfg).map_err(|e| e.to_string())?;
    let (h1, coh) = (fr.h1(), fr.coherence());
    let keep: Vec<usize> = (0..fr.f.len()).filter(|&i| fr.f[i] >= p.band.0 && fr.f[i] <= p.band.1).collect();
    Ok((
        keep.iter().map(|&i| fr.f[i]).collect(),
        keep.iter().map(|&i| h1[i].norm()).collect(),
        keep.iter().map(|&i| coh[i]).collect(),
    ))
}

fn run_case(p: &Plan, setup: &Setup, fmu: &Fmu, magnitude: f64) -> Result<Case, String> {
    let started = std::time::Instant::now();
    let weight = p.mass * p.lumped.gravity;
    let spec = UnitSpec {
        instance_name: format!("suspension-{magnitude}"),
        inputs: vec!["cushion".into()],
        outputs: vec![format!("{}.x", p.top), "base.x".into()],
        start_values: vec![
            (p.magnitude_path.clone(), magnitude.to_string()),
            ("cushion_load.value".into(), (-weight).to_string()),
        ],
        input_derivatives: Some(2),
        ..UnitSpec::default()
    };
    let mut suspension = FmuUnit::new(fmu, &spec).map_err(|e| e.to_string())?;
    let mut start = [0.0; 2];
    suspension.outputs(&mut start);
    let mut fe =
        SeatedCushionUnit::new(setup.preloaded(weight)?, p.mass, weight, Some(start[0]), setup.fe_substeps, 0.0);
    let links = [Link { from: (0, 0), to: (1, 0), gain: 1.0 }, Link { from: (1, 0), to: (0, 0), gain: 1.0 }];
    let settings = Settings { start_at_rest: true, ..Settings::fixed(p.scheme, p.extrapolation, 1.0 / p.fs) };
    let (mut base, mut occupant, mut force, mut errors) = (vec![start[1]], vec![0.0], vec![0.0], vec![]);
    let mut units: [&mut dyn Subsystem; 2] = [&mut suspension, &mut fe];
    run_network(&mut units, &links, &[0, 1], &settings, p.duration, |r| {
        base.push(r.outputs[0][1]);
        occupant.push(r.outputs[1][1]);
        force.push(r.outputs[1][0]);
        errors.push(r.errors[1].unwrap_or(0.0));
    })
    .map_err(|e| e.to_string())?;
    let (f, fe_t, coherence) = transmissibility(p, &base, &occupant)?;

    let mut lumped = p.lumped.clone();
    lumped.set_si(&p.magnitude_path, magnitude).map_err(|e| e.message)?;
    let run = prepare(&lumped, &RunOptions { duration: Some(p.duration), fs: Some(p.fs), ..RunOptions::default() })
        .map_err(|e| e.to_string())?
        .run(&mut |_| {})
        .map_err(|e| e.to_string())?;
    let lb = run.channel("base.x").ok_or("the lumped model has no base.x")?;
    let lx = run.channel(&format!("{}.x", p.seated)).ok_or("the lumped model has no seated mass channel")?;
    let (_, lumped_t, _) = transmissibility(p, &lb, &lx)?;
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    Ok(Case {
        magnitude,
        f,
        fe: fe_t,
        lumped: lumped_t,
        coherence,
        coupling_max: errors.iter().copied().fold(0.0, f64::max),
        coupling_rms: rms(&errors),
        force_rms: rms(&force),
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// Runs the study file `file` into `out`.
pub fn run(file: &Path, out: &Path, png: bool) -> Result<Findings<FullSeatFigures>, Failure> {
    let started = std::time::Instant::now();
    let out = output_folder(out)?;
    let plan = read_plan(file)?;
    let setup = load_setup(&plan.cushion_file)?;
    // The suspension as another tool would receive it: an FMU file.
    let fmu_path = out.join("suspension.fmu");
    export(FmuArgs {
        model: plan.suspension.clone(),
        inputs: vec![],
        set: vec![],
        step: 1.0 / plan.fs,
        library: None,
        out: fmu_path.clone(),
    })
    .map_err(|f| bad(format!("exporting the suspension as an FMU: {}", f.message)))?;
    let fmu = Fmu::load(&fmu_path).map_err(|e| failed(e.to_string()))?;
    seatdyn::progress::note(&format!(
        "full seat: {} tet4, {} magnitudes, {} s each at {} Hz",
        setup.mesh.quality().elements,
        plan.magnitudes.len(),
        plan.duration,
        plan.fs
    ));
    let cases: Vec<Case> = plan
        .magnitudes
        .par_iter()
        .map(|&m| run_case(&plan, &setup, &fmu, m).map_err(|e| failed(format!("magnitude {m} m/s^2: {e}"))))
        .collect::<Result<_, _>>()?;
    let seconds = started.elapsed().as_secs_f64();
    report(&plan, &setup, &cases, seconds, &out, png)
}

fn report(
    plan: &Plan,
    setup: &Setup,
    cases: &[Case],
    seconds: f64,
    out: &Path,
    png: bool,
) -> Result<Findings<FullSeatFigures>, Failure> {
    // transmissibility.csv: per frequency, FE and lumped |T| and coherence per magnitude.
    let mut cols: Vec<(String, &str)> = vec![("f".into(), "Hz")];
    for c in cases {
        cols.push((format!("fe_{}", c.magnitude), DIMENSIONLESS));
        cols.push((format!("lumped_{}", c.magnitude), DIMENSIONLESS));
        cols.push((format!("coherence_{}", c.magnitude), DIMENSIONLESS));
    }
    let mut csv = csv_header(cols.iter().map(|(n, u)| (n.as_str(), *u)));
    for i in 0..cases[0].f.len() {
        write!(csv, "{}", cases[0].f[i]).unwrap();
        for c in cases {
            write!(csv, ",{},{},{}", c.fe[i], c.lumped[i], c.coherence[i]).unwrap();
        }
        csv.push('\n');
    }
    write_file(&out.join("transmissibility.csv"), csv.as_bytes())?;

    let labels: Vec<(String, String)> = cases
        .iter()
        .map(|c| (format!("FE cushion, {} m/s²", c.magnitude), format!("lumped (study 1), {} m/s²", c.magnitude)))
        .collect();
    let mut lines = Vec::new();
    for (c, (a, b)) in cases.iter().zip(&labels) {
        lines.push(Line { label: a, x: &c.f, y: &c.fe });
        lines.push(Line { label: b, x: &c.f, y: &c.lumped });
    }
    let figure = emit(
        &Figure::new(
            "Seat transmissibility: occupant over floor motion (H1)",
            "frequency, Hz",
            "transmissibility",
            lines,
        )
        .paired(),
        png.then(|| out.join("transmissibility.png")).as_deref(),
    )?;

    let at = |c: &Case, v: &[f64], f: f64| c.f.iter().position(|&x| x >= f).map_or(f64::NAN, |i| v[i]);
    let peak = |c: &Case, v: &[f64]| {
        let i = (0..v.len()).max_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap_or(0);
        (c.f[i], v[i])
    };
    let mut text = format!("{}\n\n", plan.title);
    write!(
        text,
        "Suspension: {} exported as an FMI 2.0 FMU (suspension.fmu in this folder) and run through seatdyn's importer. \
         Cushion: the FE foam of {} ({} tet4), preloaded by the seated mass {} kg ({:.1} N), which rides on its plate. \
         Co-simulation {:?}, extrapolation degree {}, communication step 1/{} s, {} FE step(s) per communication step; \
         {} s of study 1's random floor acceleration ({}–{} Hz) per magnitude; H1 with {}-sample Welch segments.\n\n",
        plan.suspension.display(),
        plan.cushion_file.display(),
        setup.mesh.quality().elements,
        plan.mass,
        plan.mass * plan.lumped.gravity,
        plan.scheme,
        plan.extrapolation,
        plan.fs,
        setup.fe_substeps,
        plan.duration,
        plan.band.0,
        plan.band.1,
        plan.nperseg
    )
    .unwrap();
    text.push_str("magnitude   |T| FE / lumped at 2 Hz     4 Hz          8 Hz          16 Hz        peak FE (Hz, |T|)   peak lumped        coupling error max / r.m.s. (N)   r.m.s. / force r.m.s.   time, s\n");
    let mut worst_relative: f64 = 0.0;
    for c in cases {
        let (pf, pv) = peak(c, &c.fe);
        let (lf, lv) = peak(c, &c.lumped);
        let relative = c.coupling_rms / c.force_rms.max(f64::MIN_POSITIVE);
        worst_relative = worst_relative.max(relative);
        writeln!(
            text,
            "{:>6} m/s²   {:.3} / {:.3}   {:.3} / {:.3}   {:.3} / {:.3}   {:.3} / {:.3}   {:5.2} Hz, {:.3}     {:5.2} Hz, {:.3}    {:.3e} / {:.3e}             {:.2e}          {:.1}",
            c.magnitude,
            at(c, &c.fe, 2.0),
            at(c, &c.lumped, 2.0),
            at(c, &c.fe, 4.0),
            at(c, &c.lumped, 4.0),
            at(c, &c.fe, 8.0),
            at(c, &c.lumped, 8.0),
            at(c, &c.fe, 16.0),
            at(c, &c.lumped, 16.0),
            pf,
            pv,
            lf,
            lv,
            c.coupling_max,
            c.coupling_rms,
            relative,
            c.seconds
        )
        .unwrap();
    }
    let verdict = if worst_relative <= plan.coupling_limit {
        format!(
            "The coupling error's r.m.s. is at most {:.2e} of the cushion force's r.m.s., below the {:.0e} the comparison tolerates \
             (the transmissibility moves by about the same fraction), so the differences below are the cushion models', not the coupling's.",
            worst_relative, plan.coupling_limit
        )
    } else {
        format!(
            "The coupling error's r.m.s. reaches {:.2e} of the cushion force's r.m.s., above the {:.0e} the comparison tolerates: \
             shorten the communication step before reading the differences below as the cushion models'.",
            worst_relative, plan.coupling_limit
        )
    };
    write!(text, "\n{verdict} Lumped against FE (study 1's cushion is a fitted polynomial and exponential-kernel element; here the same seated mass rides on study 2's FE foam):").unwrap();
    for c in cases {
        let (pf, pv) = peak(c, &c.fe);
        let (lf, lv) = peak(c, &c.lumped);
        let mid: Vec<usize> = (0..c.f.len()).filter(|&i| c.f[i] >= 4.0 && c.f[i] <= 10.0).collect();
        let ratio = mid.iter().map(|&i| c.fe[i] / c.lumped[i]).sum::<f64>() / mid.len().max(1) as f64;
        write!(
            text,
            " at {} m/s² the FE seat resonates at {pf:.2} Hz with |T| = {pv:.2} (lumped: {lf:.2} Hz, {lv:.2}) and transmits {:.0} % {} than the lumped seat between 4 and 10 Hz;",
            c.magnitude,
            (100.0 * (ratio - 1.0)).abs(),
            if ratio < 1.0 { "less" } else { "more" }
        )
        .unwrap();
    }
    write!(text, " Total {seconds:.1} s.").unwrap();
    let html = html_page(&plan.title, &text, &[figure]);
    write_file(&out.join("report.html"), html.as_bytes())?;
    let figures = FullSeatFigures {
        title: plan.title.clone(),
        elements: setup.mesh.quality().elements,
        seated_mass_kg: plan.mass,
        seconds,
        coupling_limit: plan.coupling_limit,
        largest_relative_coupling_error: worst_relative,
        cases: cases
            .iter()
            .map(|c| FullSeatCase {
                magnitude_ms2: c.magnitude,
                frequencies_hz: c.f.clone(),
                transmissibility_fe: c.fe.clone(),
                transmissibility_lumped: c.lumped.clone(),
                coherence: c.coherence.clone(),
                coupling_error_max_n: c.coupling_max,
                coupling_error_rms_n: c.coupling_rms,
                cushion_force_rms_n: c.force_rms,
                seconds: c.seconds,
            })
            .collect(),
    };
    write_file(&out.join("summary.json"), serde_json::to_string_pretty(&figures).unwrap_or_default().as_bytes())?;
    Ok(Findings { text, figures, plots: vec![] })
}

/// The figures of the full-seat study's summary.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FullSeatFigures {
    pub title: String,
    /// Tet4 elements of the cushion, the seated mass (kg), the wall time (s).
    pub elements: usize,
    pub seated_mass_kg: f64,
    pub seconds: f64,
    /// The largest coupling error the study accepts, relative to the cushion force's
    /// r.m.s., and the largest found.
    pub coupling_limit: f64,
    pub largest_relative_coupling_error: f64,
    pub cases: Vec<FullSeatCase>,
}

/// One magnitude of the full seat: seat-pan over floor transmissibility moduli of the
/// FE seat and of the lumped one, over `frequencies_hz`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FullSeatCase {
    pub magnitude_ms2: f64,
    pub frequencies_hz: Vec<f64>,
    pub transmissibility_fe: Vec<f64>,
    pub transmissibility_lumped: Vec<f64>,
    pub coherence: Vec<f64>,
    /// Coupling error between the FMU and the FE cushion, N; the cushion force, N r.m.s.
    pub coupling_error_max_n: f64,
    pub coupling_error_rms_n: f64,
    pub cushion_force_rms_n: f64,
    pub seconds: f64,
}
