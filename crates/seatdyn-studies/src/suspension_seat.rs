//! Study 1 (seed 000): the nonlinear suspension seat with inert mass. Complete-seat
//! transmissibility at three random magnitudes (Figure 11), suspension-mechanism
//! transmissibility (Figure 8), cushion force-deflection loops at a 600 N preload under
//! 5 Hz excitation (Figure 9), and the linear comparison model's exact transmissibility
//! checked by a stepped sine.

use super::cushion_calibration::Rig;
use super::seat_response::{exact_at, exact_transmissibility, resonance};
use super::suspension_calibration::{run as calibrate, Settings as CalibrationSettings, Subject, SuspensionFigures};
use seatdyn::jobs::Findings;
use seatdyn::jobs::{bad, failed, Failure};
use seatdyn::output::{csv_header, write_atomic, DIMENSIONLESS};
use seatdyn::progress::Stage;
use seatdyn::report::{emit, html_page, Figure, Line};
use seatdyn_model::doc::Reader;
use seatdyn_model::elements::Law;
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::sine::{random_frf, stepped_sine, RandomFrf, SineSettings};
use seatdyn_model::units::Dim;
use seatdyn_model::{Model, ModelError};
use seatdyn_signal::spectral::WelchConfig;
use std::fmt::Write as _;
use std::path::Path;

struct Section {
    path: std::path::PathBuf,
    model: Model,
    magnitude: String,
    input: String,
    output: String,
}

fn strings(r: &Reader, key: &str) -> Result<String, ModelError> {
    r.req_string(key)
}

fn section(r: &Reader, dir: &Path) -> Result<Section, Failure> {
    let path = super::model_file(r, dir, "model")?;
    let model = Model::load(&path)?;
    Ok(Section {
        path,
        model,
        magnitude: strings(r, "magnitude")?,
        input: strings(r, "input")?,
        output: strings(r, "output")?,
    })
}

/// Modulus and phase columns of a set of random-input estimates as CSV.
fn frf_csv(runs: &[RandomFrf]) -> String {
    // Acceleration over acceleration: dimensionless; each estimate named by the floor
    // r.m.s. acceleration it was made at.
    let mut cols = vec![("f".to_string(), "Hz")];
    for r in runs {
        let m = r.magnitude;
        cols.extend([
            (format!("modulus_{m}"), DIMENSIONLESS),
            (format!("phase_{m}"), "deg"),
            (format!("coherence_{m}"), DIMENSIONLESS),
        ]);
    }
    let mut s = csv_header(cols);
    for i in 0..runs[0].f.len() {
        let _ = write!(s, "{:e}", runs[0].f[i]);
        for r in runs {
            let _ = write!(s, ",{:e},{:e},{:e}", r.h1[i].norm(), r.h1[i].arg().to_degrees(), r.coherence[i]);
        }
        s.push('\n');
    }
    s
}

/// Deflection (m) of the cushion's elastic law at which it carries `preload` N, by
/// Newton's method on the polynomial of the rig model's `cushion` element.
fn preload_deflection(model: &Model, preload: f64) -> Result<f64, Failure> {
    let law = model.elements.iter().find(|e| e.name == "cushion").map(|e| e.law.clone());
    let Some(Law::Polynomial { terms }) = law else {
        return Err(bad(format!("{}: the rig needs a polynomial element named `cushion`", model.file)));
    };
    // Compression d > 0 carries F(d) = -f(-d) for the tension-positive law f(u).
    let force = |d: f64| -> (f64, f64) {
        let (mut f, mut k) = (0.0, 0.0);
        for &(p, c) in &terms {
            f -= c * (-d).powi(p);
            if p > 0 {
                k += c * p as f64 * (-d).powi(p - 1);
            }
        }
        (f, k)
    };
    let mut d = 0.01;
    for _ in 0..100 {
        let (f, k) = force(d);
        let step = (f - preload) / k;
        d -= step.clamp(-0.5 * d, 0.5 * d);
        if step.abs() < 1e-15 {
            break;
        }
    }
    Ok(d)
}

/// One cushion loop: (deflection mm, reaction N) over the last two cycles, with the
/// figures of the cushion characterization (`seatdyn_model::cushion::dynamic_loop`):
/// energy dissipated per cycle (J), secant stiffness (N/m), loss factor.
struct Loop {
    magnitude: f64,
    x_mm: Vec<f64>,
    f_n: Vec<f64>,
    energy: f64,
    secant: f64,
    loss_factor: f64,
}

fn cushion_loop(
    rig: &Model,
    hold: &str,
    drive: &str,
    preload_d: f64,
    freq: f64,
    magnitude: f64,
) -> Result<Loop, Failure> {
    let mut m = rig.clone();
    m.set(hold, -preload_d, Some("m"))?;
    m.set(drive, magnitude * 2f64.sqrt(), Some("m/s^2"))?;
    let fs = 200.0 * freq;
    let cycles = 30.0;
    let mut prep = prepare(&m, &RunOptions { duration: Some(cycles / freq), fs: Some(fs), ..RunOptions::default() })?;
    let out = prep.run(&mut |_| {})?;
    let ch = |n: &str| out.channel(n).ok_or_else(|| bad(format!("{}: no channel `{n}`", m.file)));
    let u = ch("cushion.u")?;
    let f: Vec<f64> = ch("cushion.f")?
        .iter()
        .zip(ch("cushion_damper.f")?)
        .zip(ch("cushion_ve.f")?)
        .map(|((a, b), c)| a + b + c)
        .collect();
    let per = (fs / freq).round() as usize;
    let start = u.len() - 2 * per;
    // Compression positive, as the cushion characterization expects.
    let x: Vec<f64> = u.iter().map(|v| -v).collect();
    let fc: Vec<f64> = f.iter().map(|v| -v).collect();
    let d = seatdyn_model::cushion::dynamic_loop(&x[start..], &fc[start..], fs, freq).map_err(bad)?;
    let x_mm: Vec<f64> = x[start..].iter().map(|v| 1e3 * v).collect();
    Ok(Loop {
        magnitude,
        x_mm,
        f_n: fc[start..].to_vec(),
        energy: d.energy_per_cycle,
        secant: d.secant_stiffness,
        loss_factor: d.loss_factor,
    })
}

/// Runs the study described by `file` and writes its report into `out`.
pub fn run(file: &Path, out: &Path, png: bool) -> Result<Findings<Option<SuspensionFigures>>, Failure> {
    let study = super::StudyFile::open(file)?;
    let (root, dir, fname) = (study.root(), &study.dir, study.name());
    let need = |key: &str| study.table(key);
    let title = study.title()?;
    let seat_t = need("seat")?;
    let seat = section(&seat_t, dir)?;
    let magnitudes = seat_t.numbers("magnitudes")?.ok_or_else(|| seat_t.err_table("missing `magnitudes`"))?;
    let susp = section(&need("suspension")?, dir)?;
    let cush_t = need("cushion")?;
    let rig_path = super::model_file(&cush_t, dir, "model")?;
    let rig = Model::load(&rig_path)?;
    let preload = cush_t.req_number("preload", Dim::FORCE)?.si;
    let loop_freq = cush_t.req_number("frequency", Dim::FREQUENCY)?.si;
    let (hold, drive) = (cush_t.req_string("hold")?, cush_t.req_string("drive")?);
    let lin_t = need("linear")?;
    let linear_path = super::model_file(&lin_t, dir, "model")?;
    let linear = Model::load(&linear_path)?;
    let (lin_exc, lin_in, lin_out) =
        (lin_t.req_string("excitation")?, lin_t.req_string("input")?, lin_t.req_string("output")?);
    let sine_f = lin_t.numbers("sine_frequencies")?.ok_or_else(|| lin_t.err_table("missing `sine_frequencies`"))?;
    let welch_t = need("welch")?;
    let nperseg = welch_t.integer("nperseg")?.unwrap_or(1024) as usize;
    let band = match welch_t.numbers("band")?.as_deref() {
        Some([a, b]) if a < b => (*a, *b),
        _ => (0.5, 20.0),
    };
    let cfg = WelchConfig { nperseg: Some(nperseg), ..WelchConfig::new(256.0) };
    let calibration = match root.table("calibration")? {
        Some(t) => Some(CalibrationSettings::read(&t, dir)?),
        None => None,
    };

    // The four parts run in parallel (and the magnitudes inside each).
    let d600 = preload_deflection(&rig, preload)?;
    let stage = Stage::new("suspension-seat", 4, "parts");
    let done = std::sync::atomic::AtomicU64::new(0);
    let finished = |what: &str| stage.set(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, what);
    let ((seat_runs, susp_runs), (loops, (sine, lin_exact))) = rayon::join(
        || {
            rayon::join(
                || {
                    let r = random_frf(&seat.model, &seat.magnitude, &magnitudes, &seat.input, &seat.output, &cfg);
                    finished("seat transmissibility");
                    r
                },
                || {
                    let r = random_frf(&susp.model, &susp.magnitude, &magnitudes, &susp.input, &susp.output, &cfg);
                    finished("suspension transmissibility");
                    r
                },
            )
        },
        || {
            rayon::join(
                || -> Result<Vec<Loop>, Failure> {
                    let r = magnitudes.iter().map(|&m| cushion_loop(&rig, &hold, &drive, d600, loop_freq, m)).collect();
                    finished("cushion loops");
                    r
                },
                || {
                    let sine =
                        stepped_sine(&linear, &lin_exc, 1.0, &lin_in, &lin_out, &sine_f, &SineSettings::default());
                    let exact = exact_transmissibility(&linear, &lin_in, &lin_out);
                    finished("linear stepped sine");
                    (sine, exact)
                },
            )
        },
    );
    stage.finish("");
    let (seat_runs, susp_runs, loops, sine, lin_exact) = (seat_runs?, susp_runs?, loops?, sine?, lin_exact?);
    let seat_exact = exact_transmissibility(&seat.model, &seat.input, &seat.output)?;

    // Figures.
    let in_band = |f: &[f64], y: &[f64]| -> (Vec<f64>, Vec<f64>) {
        f.iter().zip(y).filter(|(f, _)| **f >= band.0 && **f <= band.1).map(|(a, b)| (*a, *b)).unzip()
    };
    let labels: Vec<String> = magnitudes.iter().map(|m| format!("{m} m/s² r.m.s.")).collect();
    let curves = |runs: &[RandomFrf]| -> Vec<(Vec<f64>, Vec<f64>)> {
        runs.iter().map(|r| in_band(&r.f, &r.h1.iter().map(|c| c.norm()).collect::<Vec<_>>())).collect()
    };
    let seat_c = curves(&seat_runs);
    let susp_c = curves(&susp_runs);
    let (ef, em) = &seat_exact;
    let mut seat_lines: Vec<Line> = seat_c.iter().zip(&labels).map(|((f, y), l)| Line { label: l, x: f, y }).collect();
    seat_lines.push(Line { label: "linearized at rest (exact)", x: ef, y: em });
    let susp_lines: Vec<Line> = susp_c.iter().zip(&labels).map(|((f, y), l)| Line { label: l, x: f, y }).collect();
    let loop_labels: Vec<String> = loops.iter().map(|l| format!("{} m/s² r.m.s.", l.magnitude)).collect();
    let loop_lines: Vec<Line> =
        loops.iter().zip(&loop_labels).map(|(l, lab)| Line { label: lab, x: &l.x_mm, y: &l.f_n }).collect();
    let (lf, lm) = &lin_exact;
    let sine_x: Vec<f64> = sine.iter().map(|p| p.f).collect();
    let sine_y: Vec<f64> = sine.iter().map(|p| p.gain.norm()).collect();
    let lin_lines = vec![
        Line { label: "exact (linearized state space)", x: lf, y: lm },
        Line { label: "stepped sine, 1 m/s² amplitude", x: &sine_x, y: &sine_y },
    ];
    std::fs::create_dir_all(out).map_err(|e| bad(format!("cannot create output folder {}: {e}", out.display())))?;
    let mut figs = vec![];
    let specs: [(&str, &str, &str, bool, Vec<Line>); 4] = [
        (
            "Complete seat transmissibility x2/base (H1), cf. source Figure 11",
            "frequency (Hz)",
            "modulus",
            true,
            seat_lines,
        ),
        (
            "Suspension mechanism transmissibility top/base (H1), cf. source Figure 8",
            "frequency (Hz)",
            "modulus",
            true,
            susp_lines,
        ),
        (
            "Cushion force-deflection at the preload, cf. source Figure 9",
            "deflection (mm)",
            "reaction force (N)",
            false,
            loop_lines,
        ),
        (
            "Linear comparison model: exact transmissibility and stepped sine",
            "frequency (Hz)",
            "modulus",
            true,
            lin_lines,
        ),
    ];
    for (k, (title, x_label, y_label, x_log, lines)) in specs.into_iter().enumerate() {
        let png_path = png.then(|| out.join(format!("figure{}.png", k + 1)));
        figs.push(emit(&Figure::new(title, x_label, y_label, lines).log(x_log, false), png_path.as_deref())?);
    }

    // Summary.
    let mut s = format!("{title}\nstudy file {fname}\n\n");
    let mut log = String::new();
    let mut summary = None;
    let _ = writeln!(
        s,
        "Complete seat ({}), H1 of {} over {}, Welch Hann {nperseg} samples:",
        seat.model.file, seat.output, seat.input
    );
    for r in &seat_runs {
        let (f, m) = resonance(r, band);
        let _ = writeln!(s, "  {} m/s^2 r.m.s.: resonance {f:.2} Hz, modulus {m:.3}", r.magnitude);
    }
    let _ = writeln!(s, "Suspension mechanism ({}):", susp.model.file);
    for r in &susp_runs {
        let (f, m) = resonance(r, band);
        let _ = writeln!(s, "  {} m/s^2 r.m.s.: resonance {f:.2} Hz, modulus {m:.3}", r.magnitude);
    }
    for (name, runs) in [("complete seat", &seat_runs), ("suspension mechanism", &susp_runs)] {
        let res: Vec<(f64, f64)> = runs.iter().map(|r| resonance(r, band)).collect();
        let (first, last) = (res[0], res[res.len() - 1]);
        let trend = |a: f64, b: f64| {
            if b < a {
                "falls"
            } else if b > a {
                "rises"
            } else {
                "stays"
            }
        };
        let _ = writeln!(
            s,
            "  {name}: from the lowest to the highest magnitude the resonance frequency {} ({:.2} -> {:.2} Hz, 0.25 Hz bins) and its modulus {} ({:.3} -> {:.3}); the source reports falling resonance frequencies (softening)",
            trend(first.0, last.0), first.0, last.0, trend(first.1, last.1), first.1, last.1
        );
    }
    let _ = writeln!(
        s,
        "Cushion submodel ({}): preload {preload} N held at {:.2} mm deflection of the elastic law:",
        rig.file,
        d600 * 1e3
    );
    for l in &loops {
        let _ = writeln!(
            s,
            "  {} m/s^2 r.m.s. at {loop_freq} Hz: secant stiffness {:.0} N/m, loss factor {:.3}, energy dissipated {:.4} J per cycle",
            l.magnitude, l.secant, l.loss_factor, l.energy
        );
    }
    let worst = sine
        .iter()
        .map(|p| {
            let e = exact_at(&linear, &lin_in, &lin_out, p.f).unwrap_or(f64::NAN);
            (p.gain.norm() - e).abs() / e
        })
        .fold(0.0, f64::max);
    let _ = writeln!(
        s,
        "Linear model ({}, as calibrated below): stepped sine vs exact, largest difference {:.2e} (relative), all settled: {}",
        linear.file,
        worst,
        sine.iter().all(|p| p.settled)
    );
    if let Some(set) = &calibration {
        let mechanism = Subject {
            path: &susp.path,
            model: &susp.model,
            magnitude: &susp.magnitude,
            input: &susp.input,
            output: &susp.output,
        };
        let lin = Subject { path: &linear_path, model: &linear, magnitude: "", input: &lin_in, output: &lin_out };
        let cushion = Rig {
            path: &rig_path,
            model: &rig,
            hold: &hold,
            drive: &drive,
            preload,
            deflection: d600,
            frequency: loop_freq,
        };
        let c = calibrate(set, &mechanism, &lin, &cushion, &magnitudes, &cfg, band, out, png, figs.len() + 1)?;
        s.push_str(&c.text);
        figs.extend(c.figures);
        log = c.log;
        summary = Some(c.summary);
    }
    let _ = writeln!(s, "\nwall time {:.2} s", study.seconds());

    let write = |name: &str, bytes: &[u8]| -> Result<(), Failure> {
        let p = out.join(name);
        write_atomic(&p, bytes).map_err(|e| failed(format!("cannot write {}: {e}", p.display())))
    };
    write("seat_transmissibility.csv", frf_csv(&seat_runs).as_bytes())?;
    write("suspension_transmissibility.csv", frf_csv(&susp_runs).as_bytes())?;
    let mut lc = csv_header([("magnitude", "m/s^2"), ("deflection", "mm"), ("force", "N")]);
    for l in &loops {
        for (x, f) in l.x_mm.iter().zip(&l.f_n) {
            let _ = writeln!(lc, "{},{x:e},{f:e}", l.magnitude);
        }
    }
    write("cushion_loops.csv", lc.as_bytes())?;
    let mut sc = csv_header([
        ("f", "Hz"),
        ("stepped_sine_modulus", DIMENSIONLESS),
        ("stepped_sine_phase", "deg"),
        ("thd", DIMENSIONLESS),
        ("settled", ""),
    ]);
    for p in &sine {
        let _ = writeln!(sc, "{:e},{:e},{:e},{:e},{}", p.f, p.gain.norm(), p.gain.arg().to_degrees(), p.thd, p.settled);
    }
    write("linear_stepped_sine.csv", sc.as_bytes())?;
    for (i, f) in figs.iter().enumerate() {
        write(&format!("figure{}.svg", i + 1), f.as_bytes())?;
    }
    write("report.html", html_page("seatdyn study: suspension seat", &s, &figs).as_bytes())?;
    Ok(Findings { text: log + &s, figures: summary, plots: figs })
}
