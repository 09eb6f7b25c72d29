//! Study 2 (seed 001): the dynamic stiffness of an FE foam cushion on the indenter rig.
//! For each preload/magnitude case of the source's Table 1: preload the cushion
//! quasi-statically, hold the indenter (or hang it on a spring), drive the platform with
//! broadband random acceleration, co-simulate rig and cushion, and estimate
//! `K(f) = G_xF / G_xx` (indenter force over platform displacement) with coherence.
//! The report plots modulus and phase per preload and per magnitude (Figures 2, 3, 7).

use crate::commands::{bad, read_source, Failure};
use crate::output::write_atomic;
use crate::report::{emit, escape, html_page, Figure, Line};
use crate::rig::{CushionUnit, HeldRig, SprungIndenter};
use rayon::prelude::*;
use seatdyn_cosim::ode::OdeSubsystem;
use seatdyn_cosim::{run as cosimulate, CouplingRecord, Scheme, Settings};
use seatdyn_fe::mesh::{block, seat_cushion};
use seatdyn_fe::{Analysis, Cushion, Hyperfoam, Indenter, Mesh, OgdenTerm, Prony, PronyTerm, Support};
use seatdyn_model::doc::Reader;
use seatdyn_model::units::Dim;
use seatdyn_signal::excitation::{Quantity, Signal, TrackOptions};
use seatdyn_signal::fdint::Band;
use seatdyn_signal::spectral::{frequency_response, WelchConfig};
use std::fmt::Write as _;
use std::path::Path;

/// Everything a case needs besides its preload and magnitude.
pub struct Setup {
    pub mesh: Mesh,
    pub foam: Hyperfoam,
    pub prony: Prony,
    /// Sprung indenter `(mass kg, stiffness N/m)`, or `None` for the held indenter.
    pub sprung: Option<(f64, f64)>,
    pub preload_steps: usize,
    /// Duration of each preload step, s (the foam relaxes meanwhile).
    pub preload_step_time: f64,
    pub duration: f64,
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// N
    pub preload: f64,
    /// Platform acceleration r.m.s., m/s².
    pub magnitude: f64,
}

/// The outcome of a case.
pub struct CaseResult {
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

/// Runs one case: preload, co-simulated random test, dynamic stiffness.
pub fn run_case(s: &Setup, case: Case) -> Result<CaseResult, String> {
    let started = std::time::Instant::now();
    let mut cushion = Cushion::new(&s.mesh, s.foam.clone(), s.prony.clone(), Support::Glued, Analysis::QuasiStatic)
        .map_err(|e| e.to_string())?;
    cushion.options.rtol = s.rtol;
    for k in 1..=s.preload_steps {
        let p = case.preload * k as f64 / s.preload_steps as f64;
        cushion.step(s.preload_step_time, 0.0, Indenter::Force(p)).map_err(|e| format!("preload to {p} N: {e}"))?;
    }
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
    match s.sprung {
        None => {
            let mut rig = HeldRig::new(track, w0, 0.0);
            cosimulate(&mut rig, &mut fe, &settings, s.duration, |r, _, _| record(r)).map_err(|e| e.to_string())?;
        }
        Some((mass, stiffness)) => {
            let origin = track.eval(0.0).x;
            let model = SprungIndenter { platform: track, origin, mass, stiffness, neutral: w0, preload: case.preload };
            let opts = seatdyn_solve::Options { rtol: 1e-8, atol: 1e-12, ..Default::default() };
            let mut rig =
                OdeSubsystem::new(model, 0.0, vec![w0, 0.0], vec![case.preload], seatdyn_solve::Method::Dopri5, opts);
            cosimulate(&mut rig, &mut fe, &settings, s.duration, |r, _, _| record(r)).map_err(|e| e.to_string())?;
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

fn list(r: &Reader, key: &str) -> Result<Vec<f64>, Failure> {
    r.numbers(key)?.ok_or_else(|| bad(format!("{}: missing `{key}`", r.path_of(key))))
}

fn positive(r: &Reader, key: &str, dim: Dim, default: Option<f64>) -> Result<f64, Failure> {
    let v = match (r.number(key, dim)?, default) {
        (Some(n), _) => n.si,
        (None, Some(d)) => d,
        (None, None) => return Err(bad(format!("{}: missing `{key}`", r.path_of(key)))),
    };
    if !(v.is_finite() && v > 0.0) {
        return Err(bad(format!("{}: `{key}` = {v}; expected a positive number", r.path_of(key))));
    }
    Ok(v)
}

/// Reads the study file's cushion, foam, rig and co-simulation tables.
fn read_setup(root: &Reader, dir: &Path, fname: &str) -> Result<(Setup, Vec<Case>, String), Failure> {
    let need = |key: &str| -> Result<Reader, Failure> {
        root.table(key)?.ok_or_else(|| bad(format!("{fname}: missing table [{key}]")))
    };
    let title = need("study")?.req_string("title")?;
    let c = need("cushion")?;
    let mesh_err = |e: seatdyn_fe::MeshError| bad(format!("{}: {e}", c.path_of("shape")));
    let shape = c.req_string("shape")?;
    let mesh = match shape.as_str() {
        "block" | "seat" => {
            let (l, w, h) = (
                positive(&c, "length", Dim::LENGTH, None)?,
                positive(&c, "width", Dim::LENGTH, None)?,
                positive(&c, "thickness", Dim::LENGTH, None)?,
            );
            let size = positive(&c, "element_size", Dim::LENGTH, None)?;
            if shape == "block" {
                block(l, w, h, size).map_err(mesh_err)?
            } else {
                let bolster = c.number("bolster", Dim::LENGTH)?.map_or(0.0, |n| n.si);
                let roll = c.number("front_roll", Dim::LENGTH)?.map_or(0.0, |n| n.si);
                seat_cushion(l, w, h, bolster, roll, size).map_err(mesh_err)?
            }
        }
        "gmsh" => {
            let file = dir.join(c.req_string("mesh")?);
            let scale = c.number("mesh_scale", Dim::NONE)?.map_or(1.0, |n| n.si);
            seatdyn_fe::gmsh::read(&file, scale)
                .map_err(|e| bad(format!("{} (from {}): {e}", file.display(), c.path_of("mesh"))))?
        }
        other => return Err(bad(format!("{}: shape `{other}`; expected block, seat or gmsh", c.path_of("shape")))),
    };
    let f = need("foam")?;
    let (mu, alpha) = (list(&f, "mu")?, list(&f, "alpha")?);
    let beta = f.numbers("beta")?.unwrap_or_else(|| vec![0.0; mu.len()]);
    if alpha.len() != mu.len() || beta.len() != mu.len() {
        return Err(bad(format!(
            "{}: mu, alpha and beta need one value per term ({} given for mu)",
            f.path_of("alpha"),
            mu.len()
        )));
    }
    let terms = (0..mu.len()).map(|i| OgdenTerm { mu: mu[i], alpha: alpha[i], beta: beta[i] }).collect();
    let foam = Hyperfoam::new(terms).map_err(|e| bad(format!("{}: {e}", f.path_of("mu"))))?;
    let (g, tau) = (f.numbers("prony_g")?.unwrap_or_default(), f.numbers("prony_tau")?.unwrap_or_default());
    if g.len() != tau.len() {
        return Err(bad(format!("{}: prony_g and prony_tau need the same length", f.path_of("prony_tau"))));
    }
    let prony = Prony::new(g.iter().zip(&tau).map(|(&g, &tau)| PronyTerm { g, tau }).collect())
        .map_err(|e| bad(format!("{}: {e}", f.path_of("prony_g"))))?;
    let r = need("rig")?;
    let sprung = match r.req_string("indenter")?.as_str() {
        "held" => None,
        "sprung" => Some((
            positive(&r, "indenter_mass", Dim::MASS, None)?,
            positive(&r, "indenter_stiffness", Dim::FORCE.per(Dim::LENGTH), None)?,
        )),
        other => return Err(bad(format!("{}: indenter `{other}`; expected held or sprung", r.path_of("indenter")))),
    };
    let band = list(&r, "band")?;
    if band.len() != 2 || !(band[0] > 0.0 && band[1] > band[0]) {
        return Err(bad(format!("{}: band = [f_lo, f_hi] Hz with 0 < f_lo < f_hi", r.path_of("band"))));
    }
    let fs = positive(&r, "fs", Dim::FREQUENCY, None)?;
    let co = need("cosim")?;
    let scheme = match co.string("scheme")?.as_deref().unwrap_or("gauss-seidel") {
        "gauss-seidel" => Scheme::GaussSeidel,
        "jacobi" => Scheme::Jacobi,
        other => {
            return Err(bad(format!("{}: scheme `{other}`; expected gauss-seidel or jacobi", co.path_of("scheme"))))
        }
    };
    let extrapolation = co.integer("extrapolation")?.unwrap_or(2) as usize;
    if extrapolation > 2 {
        return Err(bad(format!("{}: extrapolation {extrapolation}; expected 0, 1 or 2", co.path_of("extrapolation"))));
    }
    let setup = Setup {
        mesh,
        foam,
        prony,
        sprung,
        preload_steps: r.integer("preload_steps")?.unwrap_or(8).max(1) as usize,
        preload_step_time: positive(&r, "preload_step_time", Dim::TIME, Some(5.0))?,
        duration: positive(&r, "duration", Dim::TIME, None)?,
        fs,
        band: (band[0], band[1]),
        seed: r.integer("seed")?.unwrap_or(1),
        scheme,
        extrapolation,
        fe_substeps: co.integer("fe_substeps")?.unwrap_or(1).max(1) as usize,
        rtol: positive(&co, "newton_rtol", Dim::NONE, Some(1e-8))?,
        nperseg: (fs / positive(&r, "resolution", Dim::FREQUENCY, Some(0.25))?).round() as usize,
    };
    let mut cases = Vec::new();
    for t in root.tables("cases")? {
        cases.push(Case {
            preload: positive(&t, "preload", Dim::FORCE, None)?,
            magnitude: positive(&t, "magnitude", Dim::ACCELERATION, None)?,
        });
    }
    if cases.is_empty() {
        return Err(bad(format!("{fname}: no [[cases]]")));
    }
    Ok((setup, cases, title))
}

/// Runs the study described by `file`, writing its report into `out`.
pub fn run(file: &Path, out: &Path, png: bool) -> Result<(), Failure> {
    let started = std::time::Instant::now();
    let (src, dir) = read_source(file, "study file")?;
    let fname = src.file.clone();
    let (setup, cases, title) = read_setup(&src.root(), &dir, &fname)?;
    std::fs::create_dir_all(out).map_err(|e| Failure { code: 1, message: format!("{}: {e}", out.display()) })?;
    let q = setup.mesh.quality();
    eprintln!(
        "mesh: {} tet4, {} nodes, min dihedral {:.1} deg, max aspect {:.2}; {} cases",
        q.elements,
        q.nodes,
        q.min_dihedral_deg,
        q.max_aspect_ratio,
        cases.len()
    );
    let results: Vec<CaseResult> = cases
        .par_iter()
        .map(|&c| {
            let r = run_case(&setup, c).map_err(|e| Failure {
                code: 1,
                message: format!("case {} N, {} m/s^2: {e}", c.preload, c.magnitude),
            })?;
            eprintln!(
                "case {:>4} N {:>5} m/s^2: static deflection {:.1} mm, {:.1} s",
                c.preload,
                c.magnitude,
                1e3 * r.deflection,
                r.seconds
            );
            Ok(r)
        })
        .collect::<Result<_, Failure>>()?;
    write_outputs(&setup, &results, &title, out, png, started.elapsed().as_secs_f64())
}

fn write_outputs(
    setup: &Setup,
    results: &[CaseResult],
    title: &str,
    out: &Path,
    png: bool,
    seconds: f64,
) -> Result<(), Failure> {
    let io = |p: &Path| {
        let name = p.display().to_string();
        move |e: std::io::Error| Failure { code: 1, message: format!("{name}: {e}") }
    };
    // CSV: one row per frequency, modulus/phase/coherence per case.
    let mut csv = String::from("f_hz");
    for r in results {
        let tag = format!("{}N_{}ms2", r.case.preload, r.case.magnitude);
        write!(csv, ",K_{tag}_n_per_m,phase_{tag}_deg,coherence_{tag}").unwrap();
    }
    csv.push('\n');
    for i in 0..results[0].f.len() {
        write!(csv, "{}", results[0].f[i]).unwrap();
        for r in results {
            write!(csv, ",{},{},{}", r.modulus[i], r.phase[i], r.coherence[i]).unwrap();
        }
        csv.push('\n');
    }
    let p = out.join("dynamic-stiffness.csv");
    write_atomic(&p, csv.as_bytes()).map_err(io(&p))?;

    let label = |r: &CaseResult| format!("{} N, {} m/s²", r.case.preload, r.case.magnitude);
    let labels: Vec<String> = results.iter().map(label).collect();
    let png_path = |name: &str| if png { Some(out.join(format!("{name}.png"))) } else { None };
    let mut figures = Vec::new();
    let mut group =
        |name: &str, heading: &str, pick: &dyn Fn(&CaseResult) -> bool, phase: bool| -> Result<(), Failure> {
            let lines: Vec<Line> = results
                .iter()
                .zip(&labels)
                .filter(|(r, _)| pick(r))
                .map(|(r, l)| Line { label: l, x: &r.f, y: if phase { &r.phase } else { &r.modulus } })
                .collect();
            if lines.len() < 2 {
                return Ok(());
            }
            let fig = Figure {
                title: heading,
                x_label: "frequency, Hz",
                y_label: if phase { "phase, degrees" } else { "dynamic stiffness, N/m" },
                x_log: false,
                y_log: false,
                lines,
                points: false,
            };
            figures.push(emit(&fig, png_path(name).as_deref())?);
            Ok(())
        };
    let lowest = results.iter().map(|r| r.case.magnitude).fold(f64::INFINITY, f64::min);
    group(
        "preloads-lowest-magnitude",
        &format!("Dynamic stiffness per preload at {lowest} m/s² r.m.s. (source Figure 2)"),
        &|r| r.case.magnitude == lowest,
        false,
    )?;
    let mut preloads: Vec<f64> = results.iter().map(|r| r.case.preload).collect();
    preloads.sort_by(f64::total_cmp);
    preloads.dedup();
    for &p in &preloads {
        group(
            &format!("magnitudes-{p}N"),
            &format!("Effect of vibration magnitude at {p} N preload (source Figure 3)"),
            &|r| r.case.preload == p,
            false,
        )?;
    }
    let mut mags: Vec<f64> = results.iter().map(|r| r.case.magnitude).collect();
    mags.sort_by(f64::total_cmp);
    mags.dedup();
    for &m in &mags {
        if m != lowest {
            group(
                &format!("preloads-{m}ms2"),
                &format!("Effect of preload at {m} m/s² r.m.s. (source Figure 3c)"),
                &|r| r.case.magnitude == m,
                false,
            )?;
        }
    }
    group("phase", "Phase of the dynamic stiffness, all cases", &|_| true, true)?;
    let coh: Vec<Line> =
        results.iter().zip(&labels).map(|(r, l)| Line { label: l, x: &r.f, y: &r.coherence }).collect();
    figures.push(emit(
        &Figure {
            title: "Coherence between platform displacement and indenter force",
            x_label: "frequency, Hz",
            y_label: "coherence",
            x_log: false,
            y_log: false,
            lines: coh,
            points: false,
        },
        png_path("coherence").as_deref(),
    )?);
    let r0 = &results[0];
    let t: Vec<f64> = (1..=r0.coupling.len()).map(|k| k as f64 / setup.fs).collect();
    figures.push(emit(
        &Figure {
            title: &format!("Coupling error |f_p − f_c| per communication step, {}", labels[0]),
            x_label: "time, s",
            y_label: "coupling error, N",
            x_log: false,
            y_log: true,
            lines: vec![Line { label: "coupling error", x: &t, y: &r0.coupling }],
            points: false,
        },
        png_path("coupling-error").as_deref(),
    )?);
    let n_show = (4.0 * setup.fs) as usize;
    let fz: Vec<f64> = r0.force.iter().take(n_show).copied().collect();
    figures.push(emit(
        &Figure {
            title: &format!("Indenter force, first 4 s, {}", labels[0]),
            x_label: "time, s",
            y_label: "force, N",
            x_log: false,
            y_log: false,
            lines: vec![Line { label: "force", x: &t[..fz.len()], y: &fz }],
            points: false,
        },
        png_path("force").as_deref(),
    )?);

    let q = setup.mesh.quality();
    let mut summary = String::new();
    write!(
        summary,
        "<p>Foam: hyperfoam N = {}, mu = {:?} Pa, alpha = {:?}, beta = {:?}; Prony g = {:?}, tau = {:?} s. Mesh: {} linear tetrahedra, {} nodes, minimum dihedral angle {:.1}°, largest aspect ratio {:.2}, volume {:.4} m³. \
         Both cushion faces glued to rigid plates; indenter {}; quasi-static FE steps; co-simulation {:?} with degree-{} extrapolation, communication step 1/{} s, {} FE step(s) per communication step. \
         Random platform acceleration {}–{} Hz, {} s per run at {} samples/s; H1 dynamic stiffness K(f) = G_xF/G_xx with {}-sample Welch segments ({} Hz resolution).</p>",
        setup.foam.terms().len(),
        setup.foam.terms().iter().map(|t| t.mu).collect::<Vec<_>>(),
        setup.foam.terms().iter().map(|t| t.alpha).collect::<Vec<_>>(),
        setup.foam.terms().iter().map(|t| t.beta).collect::<Vec<_>>(),
        setup.prony.terms().iter().map(|t| t.g).collect::<Vec<_>>(),
        setup.prony.terms().iter().map(|t| t.tau).collect::<Vec<_>>(),
        q.elements,
        q.nodes,
        q.min_dihedral_deg,
        q.max_aspect_ratio,
        q.volume,
        match setup.sprung {
            None => "held at its preloaded position (as the study)".to_string(),
            Some((m, k)) => format!("of {m} kg on a {k} N/m spring"),
        },
        setup.scheme,
        setup.extrapolation,
        setup.fs,
        setup.fe_substeps,
        setup.band.0,
        setup.band.1,
        setup.duration,
        setup.fs,
        setup.nperseg,
        setup.fs / setup.nperseg as f64,
    )
    .unwrap();
    summary.push_str("<table><tr><th>preload, N</th><th>magnitude, m/s²</th><th>static deflection, mm</th><th>|K| at 2 / 5 / 10 / 20 Hz, kN/m</th><th>max coupling error, N</th><th>Newton iterations / factorizations</th><th>time, s (assembly / solves)</th></tr>");
    for r in results {
        let at = |f: f64| r.f.iter().position(|&x| x >= f).map_or(f64::NAN, |i| r.modulus[i] / 1e3);
        let max_c = r.coupling.iter().skip(1).fold(0.0f64, |m, &e| m.max(e));
        write!(
            summary,
            "<tr><td>{}</td><td>{}</td><td>{:.2}</td><td>{:.2} / {:.2} / {:.2} / {:.2}</td><td>{:.3e}</td><td>{} / {}</td><td>{:.1} ({:.1} / {:.1})</td></tr>",
            r.case.preload,
            r.case.magnitude,
            1e3 * r.deflection,
            at(2.0),
            at(5.0),
            at(10.0),
            at(20.0),
            max_c,
            r.newton_iterations,
            r.factorizations,
            r.seconds,
            r.assembly_s,
            r.solve_s
        )
        .unwrap();
    }
    write!(summary, "</table><p>Total {seconds:.1} s. The measured curves of the source are not available; the foam parameters are the study file's (see its comments for their origin).</p>").unwrap();
    let html = html_page(&escape(title), &summary, &figures);
    let p = out.join("report.html");
    write_atomic(&p, html.as_bytes()).map_err(io(&p))?;
    let json = serde_json::json!({
        "title": title,
        "elements": q.elements,
        "nodes": q.nodes,
        "seconds": seconds,
        "cases": results.iter().map(|r| serde_json::json!({
            "preload_n": r.case.preload,
            "magnitude_ms2": r.case.magnitude,
            "static_deflection_m": r.deflection,
            "seconds": r.seconds,
            "assembly_s": r.assembly_s,
            "solve_s": r.solve_s,
            "newton_iterations": r.newton_iterations,
            "factorizations": r.factorizations,
            "max_coupling_error_n": r.coupling.iter().skip(1).fold(0.0f64, |m, &e| m.max(e)),
        })).collect::<Vec<_>>(),
    });
    let p = out.join("summary.json");
    write_atomic(&p, serde_json::to_string_pretty(&json).unwrap_or_default().as_bytes()).map_err(io(&p))?;
    eprintln!("wrote {}", out.join("report.html").display());
    Ok(())
}
