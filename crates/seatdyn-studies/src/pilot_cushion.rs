//! Study 4 (seed 003): a seated pilot on a nonlinear cushion. The Wan & Schimmels body's
//! seat-to-head transmissibility (Figure 2), the orbit diagram and largest exponent over
//! beta1 (Figures 6-7), the diagnostics at the source's three beta1 values (Figures
//! 8-10), seat-to-head transmissibility, driving-point impedance and apparent mass per
//! value (Figure 11), and a regime map over beta1 against the forcing amplitude and
//! frequency (added because the printed data do not reproduce the source's
//! cascade).

use crate::pilot_continuation::SearchFigures;
use nalgebra::Complex;
use rayon::prelude::*;
use seatdyn::jobs::dynamics::{channel_states, diagnose, diagnosis_figures, dyn_failure, setup};
use seatdyn::jobs::Findings;
use seatdyn::jobs::{bad, failed, Failure};
use seatdyn::output::csv_header;
use seatdyn::output::write_atomic;
use seatdyn::report::{emit, html_page, Figure, Line};
use seatdyn_dynamics::classify::period_of;
use seatdyn_dynamics::lyapunov::{spectrum, LyapunovSettings};
use seatdyn_dynamics::orbit::{orbit_diagram, Start};
use seatdyn_dynamics::poincare::{stroboscopic, Integration};
use seatdyn_dynamics::DynamicsError;
use seatdyn_model::doc::Reader;
use seatdyn_model::linear::{Input, Kind, Linear, Response};
use seatdyn_model::model::ExcitationSource;
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::sine::{stepped_sine, SineSettings};
use seatdyn_model::{Model, System};
use seatdyn_signal::Signal;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// Label, seat-to-head transmissibility, impedance and apparent mass moduli per frequency.
type FrfCurves = (String, Vec<f64>, Vec<f64>, Vec<f64>);

/// The amplitude and frequency of a model's harmonic excitation `name`.
fn harmonic(model: &Model, name: &str) -> Result<(f64, f64), Failure> {
    match model.excitations.iter().find(|x| x.name == name).map(|x| &x.source) {
        Some(ExcitationSource::Generated(Signal::Harmonic { amplitude, frequency, .. })) => {
            Ok((*amplitude, *frequency))
        }
        _ => Err(bad(format!("{}: `{name}` must be a harmonic excitation", model.file))),
    }
}

fn numbers(r: &Reader, key: &str) -> Result<Vec<f64>, Failure> {
    r.numbers(key)?.ok_or_else(|| bad(format!("{}: missing `{key}`", r.path_of(key))))
}

/// Regime from section points alone (period k within the commands' tolerance for
/// points integrated at `rtol`, else "not periodic").
fn label(points: &[f64], rtol: f64) -> String {
    let amp = points.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    match period_of(points, 16, seatdyn::jobs::dynamics::section_tolerance(amp, rtol)) {
        Some(k) => format!("P{k}"),
        None => "NP".into(),
    }
}

/// Runs the study described by `file`, writing its report into `out`.
pub fn run(file: &Path, out: &Path, png: bool) -> Result<Findings<PilotFigures>, Failure> {
    let study = super::StudyFile::open(file)?;
    let (root, dir, fname) = (study.root(), &study.dir, study.name());
    let need = |key: &str| study.table(key);
    let title = study.title()?;
    let body_t = need("body")?;
    let body = Model::load(&dir.join(body_t.req_string("model")?))?;
    let pilot_t = need("pilot")?;
    let pilot = Model::load(&dir.join(pilot_t.req_string("model")?))?;
    let param = pilot_t.req_string("parameter")?;
    let scalar = |k: &str| -> Result<f64, Failure> {
        pilot_t
            .number(k, seatdyn_model::units::Dim::NONE)?
            .map(|n| n.si)
            .ok_or_else(|| bad(format!("{fname}: [pilot] needs `{k}`")))
    };
    let (p_from, p_to, steps) = (scalar("from")?, scalar("to")?, scalar("steps")? as usize);
    let (transient, samples) = (scalar("transient")? as usize, scalar("samples")? as usize);
    let rtol = scalar("rtol")?;
    let (head, seat, exc) =
        (pilot_t.req_string("head")?, pilot_t.req_string("seat")?, pilot_t.req_string("excitation")?);
    let diag_values = numbers(&pilot_t, "diagnostics")?;
    let frf_freqs = numbers(&pilot_t, "frequencies")?;
    let map_t = need("map")?;
    let (betas, amps, freqs) =
        (numbers(&map_t, "betas")?, numbers(&map_t, "amplitudes")?, numbers(&map_t, "frequencies")?);
    let map_tr = map_t.number("transient", seatdyn_model::units::Dim::NONE)?.map_or(200.0, |n| n.si) as usize;
    let map_samples = map_t.number("samples", seatdyn_model::units::Dim::NONE)?.map_or(32.0, |n| n.si) as usize;
    if steps < 1 || samples < 2 || rtol.is_nan() || rtol <= 0.0 {
        return Err(bad(format!("{fname}: [pilot] needs steps >= 1, samples >= 2, rtol > 0")));
    }
    // The sweeps are read (their model files loaded, their changes applied) before any
    // computation, so a bad table is refused at once.
    let sweeps = super::pilot_continuation::read_sweeps(&root, &pilot, dir)?;
    let int = Integration { method: pilot.solver.method, rtol, atol: 1e-12 };
    let (f0, freq) = harmonic(&pilot, &exc)?;
    let unit = pilot.unit_of(&param).unwrap_or("SI").to_string();

    // 1. Body transmissibility (exact, linear).
    let bprep = prepare(&body, &RunOptions { duration: Some(1.0), ..RunOptions::default() })?;
    let blin = Linear::new(&bprep.system, 0.0, &bprep.start);
    let node = |m: &Model, n: &str| m.node(n).ok_or_else(|| bad(format!("{}: no node `{n}`", m.file)));
    let bf: Vec<f64> = (0..300).map(|k| 0.5 * 40f64.powf(k as f64 / 299.0)).collect();
    let bt: Vec<f64> = blin
        .frequency_response(
            Input::Base(node(&body, &body_t.req_string("input")?)?),
            Response::Node(node(&body, &body_t.req_string("output")?)?),
            Kind::Transmissibility { reference: None },
            &bf,
        )
        .into_iter()
        .map(|h| h.map_or(f64::NAN, |h| h.norm()))
        .collect();

    // 2. Orbit diagram and largest exponent over the parameter.
    let params: Vec<f64> = (0..=steps).map(|i| p_from + (p_to - p_from) * i as f64 / steps as f64).collect();
    let build = |p: f64| -> Result<(System, Vec<f64>, f64), DynamicsError> {
        let mut m = pilot.clone();
        m.set(&param, p, None).map_err(|e| DynamicsError::Invalid(e.to_string()))?;
        setup(&m, None).map_err(|f| DynamicsError::Invalid(f.message))
    };
    let (sys0, _, period) = setup(&pilot, None)?;
    let (ih, ihv) = channel_states(&sys0, &pilot, &head)?;
    let orbit = orbit_diagram(&params, build, Start::Fresh, transient, samples, &int).map_err(dyn_failure)?;
    let exps: Vec<f64> = orbit
        .par_iter()
        .map(|o| -> Result<f64, DynamicsError> {
            let (mut sys, _, period) = build(o.parameter)?;
            let s = LyapunovSettings {
                exponents: 1,
                transient: 0.0,
                duration: samples as f64 * period,
                renormalize: period,
                rtol,
                atol: 1e-12,
                ..LyapunovSettings::default()
            };
            Ok(spectrum(&mut sys, 0.0, o.section.last().expect("samples"), &s)?.exponents[0])
        })
        .collect::<Result<_, _>>()
        .map_err(dyn_failure)?;
    let regimes: Vec<String> =
        orbit.iter().map(|o| label(&o.section.iter().map(|s| s[ih]).collect::<Vec<_>>(), rtol)).collect();

    // 3. Diagnostics and 4. per-value FRFs at the chosen parameter values.
    let mut figs = vec![];
    let pngdir = png.then_some(out);
    std::fs::create_dir_all(out).map_err(|e| bad(format!("cannot create output folder {}: {e}", out.display())))?;
    let fig_png = |n: &str| png.then(|| out.join(n));
    figs.push(emit(
        &Figure::new(
            "Wan & Schimmels 4-DOF seat-to-head transmissibility (exact), cf. source Figure 2",
            "frequency (Hz)",
            "|head / seat|",
            vec![Line { label: "m1 / seat", x: &bf, y: &bt }],
        )
        .log(true, false),
        fig_png("figure_body.png").as_deref(),
    )?);
    let (px, py): (Vec<f64>, Vec<f64>) =
        orbit.iter().flat_map(|o| o.section.iter().map(move |s| (o.parameter, s[ih]))).unzip();
    let plabel = format!("{param} ({unit})");
    figs.push(emit(
        &Figure::new(
            "Orbit diagram of the head displacement at the stroboscopic section, cf. source Figure 6",
            &plabel,
            "head displacement (m)",
            vec![Line { label: &head, x: &px, y: &py }],
        )
        .points(),
        fig_png("figure_orbit.png").as_deref(),
    )?);
    figs.push(emit(
        &Figure::new(
            "Largest Lyapunov exponent, cf. source Figure 7",
            &plabel,
            "exponent (1/s)",
            vec![Line { label: "lambda1", x: &params, y: &exps }],
        ),
        fig_png("figure_lyapunov.png").as_deref(),
    )?);
    let mut diag_text = String::new();
    let mut frf_curves: Vec<FrfCurves> = vec![];
    for &b in &diag_values {
        let mut m = pilot.clone();
        m.set(&param, b, None)?;
        let (mut sys, y0, per) = setup(&m, None)?;
        let d = diagnose(&mut sys, &y0, per, (ih, ihv), transient, samples, 0.0, true, &int)?;
        let _ = writeln!(
            diag_text,
            "  {param} = {b}: {} (largest exponent {:.4} 1/s), dominant frequencies {}",
            d.regime.label(),
            d.exponent.unwrap_or(f64::NAN),
            d.peaks.iter().take(3).map(|(f, _)| format!("{f:.2} Hz")).collect::<Vec<_>>().join(", ")
        );
        let tag = format!("{param} = {b}");
        figs.extend(diagnosis_figures(&d, &head, &tag, pngdir.map(|p| (p, format!("diag_{b}_").leak() as &str)))?);
        let pts = stepped_sine(
            &m,
            &exc,
            f0,
            &format!("{seat}.a"),
            &format!("{head}.a"),
            &frf_freqs,
            &SineSettings { cycles_min: 32, cycles_max: 512, ..SineSettings::default() },
        )?;
        // The force is F0 sin(w t): its fundamental is -i F0.
        let force = Complex::new(0.0, -f0);
        let stht: Vec<f64> = pts.iter().map(|p| p.gain.norm()).collect();
        let apms: Vec<f64> = pts.iter().map(|p| (force / p.input).norm()).collect();
        let dpmi: Vec<f64> = pts
            .iter()
            .map(|p| (force / (p.input / Complex::new(0.0, 2.0 * std::f64::consts::PI * p.f))).norm())
            .collect();
        frf_curves.push((tag, stht, dpmi, apms));
    }
    let labels: Vec<String> = frf_curves.iter().map(|c| c.0.clone()).collect();
    for (k, (what, unit_y)) in [
        ("seat-to-head transmissibility |head / seat|", "-"),
        ("driving-point impedance |F / V|", "N s/m"),
        ("apparent mass |F / a|", "kg"),
    ]
    .iter()
    .enumerate()
    {
        let lines: Vec<Line> = frf_curves
            .iter()
            .zip(&labels)
            .map(|(c, l)| Line { label: l, x: &frf_freqs, y: [&c.1, &c.2, &c.3][k] })
            .collect();
        let t = format!("{what} at F0 = {f0} N (stepped sine), cf. source Figure 11");
        figs.push(emit(
            &Figure::new(&t, "frequency (Hz)", unit_y, lines),
            fig_png(&format!("figure_frf{}.png", k + 1)).as_deref(),
        )?);
    }

    // 5. Regime maps.
    let cell = |b: f64, amp: f64, fr: f64| -> Result<String, Failure> {
        let mut m = pilot.clone();
        m.set(&param, b, None)?;
        m.set(&format!("{exc}.amplitude"), amp, None)?;
        m.set(&format!("{exc}.frequency"), fr, None)?;
        let (mut sys, y0, per) = setup(&m, None)?;
        let s = stroboscopic(&mut sys, 0.0, &y0, per, map_tr, map_samples, 0.0, &int).map_err(dyn_failure)?;
        Ok(label(&s.points.iter().map(|p| p[ih]).collect::<Vec<_>>(), rtol))
    };
    let grid_a: Vec<(f64, f64)> = betas.iter().flat_map(|b| amps.iter().map(move |a| (*b, *a))).collect();
    let grid_f: Vec<(f64, f64)> = betas.iter().flat_map(|b| freqs.iter().map(move |f| (*b, *f))).collect();
    let map_a: Vec<String> = grid_a.par_iter().map(|&(b, a)| cell(b, a, freq)).collect::<Result<_, _>>()?;
    let map_f: Vec<String> = grid_f.par_iter().map(|&(b, f)| cell(b, f0, f)).collect::<Result<_, _>>()?;
    let table = |cols: &[f64], col_name: &str, cells: &[String]| -> String {
        let w = param.len();
        let mut t = format!(
            "  {param:>w$} | {}\n",
            cols.iter().map(|c| format!("{:>10}", format!("{col_name} {c}"))).collect::<Vec<_>>().join(" ")
        );
        for (i, b) in betas.iter().enumerate() {
            let _ = writeln!(
                t,
                "  {b:>w$} | {}",
                cells[i * cols.len()..(i + 1) * cols.len()]
                    .iter()
                    .map(|c| format!("{c:>10}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        t
    };

    // Summary.
    let mut s = format!("{title}\nstudy file {fname}\n\nCushion law units: {param} in {unit} (this project's reading of the source: force in kN, deflection in mm).\n");
    let (bpk, bpf) = bt.iter().zip(&bf).fold((0.0, 0.0), |a, (m, f)| if *m > a.0 { (*m, *f) } else { a });
    let _ = writeln!(
        s,
        "Wan & Schimmels body ({}): seat-to-head transmissibility peak {bpk:.3} at {bpf:.2} Hz.",
        body.file
    );
    let _ = writeln!(s, "\nOrbit diagram: {} values of {param} from {p_from} to {p_to}, {transient} transient + {samples} sampled periods of the {freq} Hz, {f0} N forcing (period {period:.4} s):", params.len());
    let mut last = String::new();
    for (p, (r, e)) in params.iter().zip(regimes.iter().zip(&exps)) {
        if *r != last {
            let _ = writeln!(s, "  from {p:.3}: {r} (largest exponent {e:.4} 1/s)");
            last = r.clone();
        }
    }
    let max_exp = exps.iter().cloned().fold(f64::MIN, f64::max);
    let all_p1 = regimes.iter().all(|r| r == "P1");
    let _ = writeln!(
        s,
        "  largest exponent over the sweep: {max_exp:.4} 1/s.\n  The source reports period 1 below 0.25, period doubling 0.25-0.28 and chaos 0.28-0.74 with periodic windows. {}",
        if all_p1 { "This model with the printed data is period-1 at every value: the source's thresholds do not reproduce (an independent computation found the same)." } else { "Compare the segments above with those thresholds." }
    );
    let _ = writeln!(s, "\nDiagnostics at the source's values:\n{diag_text}");
    let _ = writeln!(s, "Regime map (P k: period k at the section, NP: not periodic within 16 periods; {map_tr} transient + {map_samples} sampled periods):");
    let _ = writeln!(s, "{param} against the forcing amplitude F0 (N) at {freq} Hz:\n{}", table(&amps, "F0", &map_a));
    let _ = writeln!(s, "{param} against the forcing frequency (Hz) at F0 = {f0} N:\n{}", table(&freqs, "f", &map_f));
    let np = map_a.iter().chain(&map_f).filter(|c| c.as_str() != "P1").count();
    let _ = writeln!(s, "  {} of {} map cells leave period 1.", np, map_a.len() + map_f.len());
    // 6. Continuation: where, if anywhere, the period-1 orbit bifurcates.
    let search = super::pilot_continuation::search(&sweeps, &head, &seat, pngdir)?;
    s.push_str(&search.text);
    figs.extend(search.figures);
    let _ = writeln!(s, "\nwall time {:.1} s", study.seconds());
    // The parameter in the SI unit of its field; the value is the head's displacement.
    let mut csv = csv_header([(param.as_str(), "SI"), (&format!("{head}.x"), "m")]);
    for (x, y) in px.iter().zip(&py) {
        let _ = writeln!(csv, "{x:e},{y:e}");
    }
    let mut ecsv = csv_header([(param.as_str(), "SI"), ("largest_exponent", "1/s"), ("regime", "")]);
    for (p, (e, r)) in params.iter().zip(exps.iter().zip(&regimes)) {
        let _ = writeln!(ecsv, "{p:e},{e:e},{r}");
    }
    let summary = PilotFigures {
        parameter: param.clone(),
        body_transmissibility_peak: Peak { modulus: bpk, frequency_hz: bpf },
        orbit_diagram: params
            .iter()
            .zip(regimes.iter().zip(&exps))
            .map(|(p, (r, e))| DiagramPoint { parameter: *p, regime: r.clone(), largest_exponent_per_s: *e })
            .collect(),
        largest_exponent_per_s: max_exp,
        regime_map_amplitude: AmplitudeMap {
            betas: betas.clone(),
            amplitudes_n: amps.clone(),
            frequency_hz: freq,
            regimes: map_a,
        },
        regime_map_frequency: FrequencyMap {
            betas: betas.clone(),
            frequencies_hz: freqs.clone(),
            amplitude_n: f0,
            regimes: map_f,
        },
        continuation: search.summary,
    };
    let json = serde_json::to_string_pretty(&summary).expect("json");
    for (name, bytes) in [("orbit.csv", csv), ("lyapunov.csv", ecsv), ("report.txt", s.clone()), ("summary.json", json)]
    {
        let p = out.join(name);
        write_atomic(&p, bytes.as_bytes()).map_err(|e| failed(format!("cannot write {}: {e}", p.display())))?;
    }
    let p = out.join("report.html");
    write_atomic(&p, html_page("seatdyn study: pilot on a nonlinear cushion", &s, &figs).as_bytes())
        .map_err(|e| failed(format!("cannot write {}: {e}", p.display())))?;
    Ok(Findings { text: s, figures: summary, plots: figs })
}

/// The figures of the pilot study's summary.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PilotFigures {
    /// The cushion parameter of the orbit diagram and the regime maps (a model path).
    pub parameter: String,
    /// The body's seat-to-head transmissibility peak.
    pub body_transmissibility_peak: Peak,
    pub orbit_diagram: Vec<DiagramPoint>,
    /// The largest exponent over the orbit diagram, 1/s.
    pub largest_exponent_per_s: f64,
    /// Regime labels over parameter x forcing amplitude, and parameter x frequency
    /// (row-major, parameter slowest).
    pub regime_map_amplitude: AmplitudeMap,
    pub regime_map_frequency: FrequencyMap,
    /// The continuation search for the period-1 orbit's bifurcations.
    pub continuation: SearchFigures,
}

/// A peak of a modulus curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    pub modulus: f64,
    pub frequency_hz: f64,
}

/// A point of the orbit diagram: its regime and largest exponent, 1/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiagramPoint {
    pub parameter: f64,
    pub regime: String,
    pub largest_exponent_per_s: f64,
}

/// The regime map over the parameter and the forcing amplitude, N, at one frequency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AmplitudeMap {
    pub betas: Vec<f64>,
    pub amplitudes_n: Vec<f64>,
    pub frequency_hz: f64,
    pub regimes: Vec<String>,
}

/// The regime map over the parameter and the forcing frequency, Hz, at one amplitude.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrequencyMap {
    pub betas: Vec<f64>,
    pub frequencies_hz: Vec<f64>,
    pub amplitude_n: f64,
    pub regimes: Vec<String>,
}
