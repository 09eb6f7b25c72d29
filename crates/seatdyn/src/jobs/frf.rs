//! `seatdyn frf` and `seatdyn modes`: the exact frequency response and the linear modes
//! of a model linearized at its static equilibrium.

use super::{bad_argument, load, Failure};
use crate::linear::{self, equilibrium_state, node};
use crate::output::{csv_field, csv_header, ratio_unit, DIMENSIONLESS};
use crate::report::{emit, html_page, unwrap_degrees, Figure, Line};
use crate::result_set::ResultSet;
use seatdyn_model::linear::{Linear, Mode};
use seatdyn_model::Model;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `seatdyn frf`.
#[derive(Debug)]
pub struct FrfArgs {
    /// Model file (TOML).
    pub model: PathBuf,
    /// Excited node: a base node (unit displacement) or a mass node (unit force).
    pub input: String,
    /// Response: a node (`head`, `head.a`), an element force (`cushion.f`) or `driving`
    /// (the driving-point force; the default for apparent mass, impedance and stiffness).
    pub output: Option<String>,
    /// transmissibility, apparent-mass, impedance or dynamic-stiffness.
    pub kind: String,
    /// For transmissibility: the node whose motion divides the response (default: input).
    pub reference: Option<String>,
    /// Lowest frequency, Hz.
    pub f_min: f64,
    /// Highest frequency, Hz.
    pub f_max: f64,
    /// Number of frequencies (logarithmically spaced unless --linear; 30 for --method sine
    /// unless given).
    pub points: usize,
    /// Linear frequency spacing.
    pub linear: bool,
    /// exact (linearized state space), sine (stepped sine by simulation) or random
    /// (H1 of simulated random runs); sine and random give transmissibility only.
    pub method: String,
    /// sine/random: the excitation to drive (default: the one on the input node).
    pub excitation: Option<String>,
    /// sine: harmonic amplitude(s) in the excitation's quantity (SI), comma-separated.
    pub amplitudes: Vec<f64>,
    /// random: values of the magnitude parameter, comma-separated (default: the file's).
    pub magnitudes: Vec<f64>,
    /// random: the parameter the magnitudes set (default: `<excitation>.rms`).
    pub magnitude_param: Option<String>,
    /// random: Welch segment length, samples.
    pub nperseg: usize,
    pub set: Vec<String>,
    /// Output folder.
    pub out: PathBuf,
    /// Also write the plots as PNG.
    pub png: bool,
}

/// One simulated curve: label, frequencies (Hz), complex gain, and THD or coherence.
type Curve = (String, Vec<f64>, Vec<nalgebra::Complex<f64>>, Vec<f64>);

/// `seatdyn frf --method sine|random`: transmissibility by simulation, one curve per
/// amplitude or magnitude.
fn simulated(a: &FrfArgs, model: &Model, freqs: &[f64]) -> Result<String, Failure> {
    let in_node = node(model, &a.input, "input")?;
    let out_name = a.output.as_deref().ok_or_else(|| bad_argument("output", "give the response node (e.g. `x2`)"))?;
    let out_node = out_name.split('.').next().unwrap_or(out_name);
    node(model, out_node, "output")?;
    if a.kind != "transmissibility" {
        return Err(bad_argument(
            "method",
            format!("`{}`: only the kind `transmissibility` is estimated by simulation", a.method),
        ));
    }
    let excitation = match &a.excitation {
        Some(e) => e.clone(),
        None => model.excitations.iter().find(|x| x.node == in_node).map(|x| x.name.clone()).ok_or_else(|| {
            bad_argument("excitation", format!("no excitation drives `{}`: name the one to use", a.input))
        })?,
    };
    let (input_ch, output_ch) = (format!("{}.a", a.input), format!("{out_node}.a"));
    let mut curves: Vec<Curve> = vec![];
    match a.method.as_str() {
        "sine" => {
            for &amp in &a.amplitudes {
                let pts = seatdyn_model::sine::stepped_sine(
                    model,
                    &excitation,
                    amp,
                    &input_ch,
                    &output_ch,
                    freqs,
                    &Default::default(),
                )?;
                let unsettled: Vec<String> = pts.iter().filter(|p| !p.settled).map(|p| format!("{:.3}", p.f)).collect();
                if !unsettled.is_empty() {
                    crate::progress::note(&format!(
                        "warning: not settled within the cycle limit at {} Hz",
                        unsettled.join(", ")
                    ));
                }
                curves.push((
                    format!("amplitude {amp}"),
                    pts.iter().map(|p| p.f).collect(),
                    pts.iter().map(|p| p.gain).collect(),
                    pts.iter().map(|p| p.thd).collect(),
                ));
            }
        }
        "random" => {
            let param = a.magnitude_param.clone().unwrap_or_else(|| format!("{excitation}.rms"));
            let mut m = model.clone();
            let mags = if a.magnitudes.is_empty() {
                let v = m.param_list().into_iter().find(|(p, _)| *p == param).map(|(_, v)| v);
                vec![v.ok_or_else(|| bad_argument("magnitude_param", format!("`{param}`: no such parameter")))?]
            } else {
                a.magnitudes.clone()
            };
            let cfg = seatdyn_signal::spectral::WelchConfig {
                nperseg: Some(a.nperseg),
                ..seatdyn_signal::spectral::WelchConfig::new(1.0)
            };
            let runs = seatdyn_model::sine::random_frf(model, &param, &mags, &input_ch, &output_ch, &cfg)?;
            for r in runs {
                let keep: Vec<usize> = (0..r.f.len()).filter(|&i| r.f[i] >= a.f_min && r.f[i] <= a.f_max).collect();
                curves.push((
                    format!("{param} = {}", r.magnitude),
                    keep.iter().map(|&i| r.f[i]).collect(),
                    keep.iter().map(|&i| r.h1[i]).collect(),
                    keep.iter().map(|&i| r.coherence[i]).collect(),
                ));
            }
        }
        o => return Err(bad_argument("method", format!("`{o}`: expected exact, sine or random"))),
    }
    let third = if a.method == "sine" { "thd" } else { "coherence" };
    let unit = |c: &str| model.channel_unit(c).unwrap_or_default();
    let h_unit = ratio_unit(unit(&output_ch), unit(&input_ch));
    let mut csv =
        csv_header([("curve", ""), ("f", "Hz"), ("modulus", &*h_unit), ("phase", "deg"), (third, DIMENSIONLESS)]);
    for (label, f, h, extra) in &curves {
        let label = csv_field(label);
        for i in 0..f.len() {
            let _ = writeln!(csv, "{label},{:e},{:e},{:e},{:e}", f[i], h[i].norm(), h[i].arg().to_degrees(), extra[i]);
        }
    }
    let moduli: Vec<Vec<f64>> = curves.iter().map(|c| c.2.iter().map(|h| h.norm()).collect()).collect();
    let lines = curves.iter().zip(&moduli).map(|(c, m)| Line { label: &c.0, x: &c.1, y: m }).collect();
    let title = format!("{} — {output_ch} / {input_ch} by {}", model.name, a.method);
    let mut set = ResultSet::begin(&a.out)?;
    set.provenance.input_file(&a.model);
    let png = a.png.then(|| set.dir().join("frf_modulus.png"));
    let fig = Figure::new(&title, "frequency (Hz)", "modulus", lines).log(true, false);
    let svg = emit(&fig, png.as_deref())?;
    let mut text = format!("{title}\n");
    let mut peaks = vec![];
    // A random-input estimate is trusted where the output follows the input: its peak
    // is sought among the bins of coherence >= 0.5 (as `transmissibility` does), not
    // where the excitation has no power and H1 is noise over nothing.
    let random = a.method == "random";
    for (label, f, h, extra) in &curves {
        let trusted = |i: &usize| !random || extra[*i] >= RANDOM_MIN_COHERENCE;
        match (0..f.len()).filter(trusted).max_by(|&i, &j| h[i].norm().total_cmp(&h[j].norm())) {
            Some(i) => {
                let _ = writeln!(text, "{label}: peak modulus {:.4} at {:.3} Hz", h[i].norm(), f[i]);
                peaks.push(CurvePeak { curve: label.clone(), peak_modulus: h[i].norm(), peak_frequency_hz: f[i] });
            }
            None => {
                let _ = writeln!(text, "{label}: no bin reaches coherence {RANDOM_MIN_COHERENCE}");
            }
        }
    }
    for (name, bytes) in [
        ("frf.csv", csv.into_bytes()),
        ("frf_modulus.svg", svg.clone().into_bytes()),
        ("frf.html", html_page("seatdyn frf", &text, &[svg]).into_bytes()),
    ] {
        set.write(name, &bytes)?;
    }
    set.summary("summary.json", &FrfFigures { method: a.method.clone(), curves: Some(peaks), ..FrfFigures::default() });
    set.publish()?;
    Ok(text)
}

/// The figures of `seatdyn frf`'s summary.json. The exact response gives its kind,
/// unit and peak; a measured one (sine or random) the peak of each curve.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FrfFigures {
    /// exact, sine or random.
    pub method: String,
    /// The exact response's kind (transmissibility, apparent-mass, ...) and unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// The exact response's largest modulus (in `unit`) and where it is, Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_modulus: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_frequency_hz: Option<f64>,
    /// A measured response's curves (one per amplitude or magnitude) with their peaks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curves: Option<Vec<CurvePeak>>,
}

/// The peak of one measured FRF curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurvePeak {
    /// The curve's label ("amplitude 0.5", "floor.rms = 1").
    pub curve: String,
    /// Largest modulus (output unit / input unit) and where it is, Hz.
    pub peak_modulus: f64,
    pub peak_frequency_hz: f64,
}

/// The coherence a random-input estimate's bin needs to count for its peak.
const RANDOM_MIN_COHERENCE: f64 = 0.5;

/// Formats the modes as a table.
pub fn modes_table(model: &Model, modes: &[Mode]) -> String {
    let mut s = String::from(
        "mode  f_n (Hz)   f_d (Hz)   damping ratio   shape (mass-node displacement, |.| and phase)\n\
         (a real eigenvalue is an overdamped mode: f_n is then its decay rate |lambda| / 2 pi)\n",
    );
    for (k, m) in modes.iter().enumerate() {
        let shape: Vec<String> = m
            .shape
            .iter()
            .map(|(n, c)| format!("{} {:.3}∠{:.0}°", model.nodes[*n].name, c.norm(), c.arg().to_degrees()))
            .collect();
        let _ = writeln!(
            s,
            "{:>4}  {:>9.4}  {:>9.4}  {:>13.4}   {}",
            k + 1,
            m.natural_frequency,
            m.damped_frequency,
            m.damping_ratio,
            shape.join(", ")
        );
    }
    s
}

/// Checks the frequency grid: 0 < f_min < f_max (Hz) and at least 2 points.
fn frequency_grid(a: &FrfArgs) -> Result<(), Failure> {
    if !(a.f_min > 0.0 && a.f_min.is_finite()) {
        return Err(bad_argument("f_min", format!("`{}`: expected a frequency > 0 Hz", a.f_min)));
    }
    if !(a.f_max > a.f_min && a.f_max.is_finite()) {
        return Err(bad_argument(
            "f_max",
            format!("`{}`: expected a finite frequency above `f_min` ({} Hz)", a.f_max, a.f_min),
        ));
    }
    if a.points < 2 {
        return Err(bad_argument("points", format!("`{}`: expected at least 2 frequencies", a.points)));
    }
    Ok(())
}

/// Runs `seatdyn frf`: writes `frf.csv` (f, modulus, phase in degrees, re, im),
/// modulus and phase plots and `frf.html` with the linear modes.
pub fn frf(a: FrfArgs) -> Result<String, Failure> {
    let model = load(&a.model, &a.set)?;
    if a.method != "exact" {
        frequency_grid(&a)?;
        let n = if a.method == "sine" && a.points == 400 { 30 } else { a.points };
        let freqs: Vec<f64> = (0..n).map(|k| a.f_min * (a.f_max / a.f_min).powf(k as f64 / (n - 1) as f64)).collect();
        return simulated(&a, &model, &freqs);
    }
    let prep = equilibrium_state(&model)?;
    // The names are checked before the frequency grid, in the command's argument order.
    linear::input(&model, &prep, &a.input, "input")?;
    let kind = linear::kind(&model, &a.kind, a.reference.as_deref())?;
    linear::response(&model, a.output.as_deref(), kind)?;
    frequency_grid(&a)?;
    let freqs: Vec<f64> = (0..a.points)
        .map(|k| {
            let s = k as f64 / (a.points - 1) as f64;
            if a.linear {
                a.f_min + s * (a.f_max - a.f_min)
            } else {
                a.f_min * (a.f_max / a.f_min).powf(s)
            }
        })
        .collect();
    let h = linear::frequency_response_at(
        &model,
        &prep,
        &a.input,
        a.output.as_deref(),
        &a.kind,
        a.reference.as_deref(),
        &freqs,
    )?;
    let modulus: Vec<f64> = h.iter().map(|c| c.norm()).collect();
    let phase: Vec<f64> = h.iter().map(|c| c.arg().to_degrees()).collect();
    let unit = linear::kind_unit(kind);
    let mut csv = csv_header([("f", "Hz"), ("modulus", unit), ("phase", "deg"), ("re", unit), ("im", unit)]);
    for i in 0..freqs.len() {
        let _ = writeln!(csv, "{:e},{:e},{:e},{:e},{:e}", freqs[i], modulus[i], phase[i], h[i].re, h[i].im);
    }
    let label = format!("{} ({}) / {}", a.output.as_deref().unwrap_or("driving force"), a.kind, a.input);
    let title = format!("{} — {label}", model.name);
    let y_label = format!("modulus ({unit})");
    let mut set = ResultSet::begin(&a.out)?;
    set.provenance.input_file(&a.model);
    let png = |n: &str| a.png.then(|| set.dir().join(n));
    let modulus_fig =
        Figure::new(&title, "frequency (Hz)", &y_label, vec![Line { label: &label, x: &freqs, y: &modulus }])
            .log(true, true);
    let unwrapped = unwrap_degrees(&phase);
    let phase_fig = Figure::new(
        "phase (unwrapped)",
        "frequency (Hz)",
        "phase (degrees)",
        vec![Line { label: &label, x: &freqs, y: &unwrapped }],
    )
    .log(true, false);
    let figs = vec![
        emit(&modulus_fig, png("frf_modulus.png").as_deref())?,
        emit(&phase_fig, png("frf_phase.png").as_deref())?,
    ];
    let modes = Linear::new(&prep.system, 0.0, &prep.start).modes();
    let peak = (0..freqs.len()).filter(|&i| modulus[i].is_finite()).max_by(|&i, &j| modulus[i].total_cmp(&modulus[j]));
    let mut text = format!("{}: exact frequency response linearized at the static equilibrium\n{label}\n", model.name);
    let mut figures = FrfFigures {
        method: "exact".into(),
        kind: Some(a.kind.clone()),
        unit: Some(unit.to_string()),
        ..FrfFigures::default()
    };
    if let Some(i) = peak {
        let _ = writeln!(text, "peak modulus {:.5} {unit} at {:.4} Hz", modulus[i], freqs[i]);
        figures.peak_modulus = Some(modulus[i]);
        figures.peak_frequency_hz = Some(freqs[i]);
    }
    text.push('\n');
    text.push_str(&modes_table(&model, &modes));
    set.write("frf.csv", csv.as_bytes())?;
    set.write("frf_modulus.svg", figs[0].as_bytes())?;
    set.write("frf_phase.svg", figs[1].as_bytes())?;
    set.write("frf.html", html_page(&format!("seatdyn frf: {}", model.name), &text, &figs).as_bytes())?;
    set.summary("summary.json", &figures);
    let out = set.publish()?;
    crate::progress::note(&format!("wrote {}", out.display()));
    Ok(text)
}

/// Runs `seatdyn modes`: prints the linear modes at the static equilibrium.
pub fn modes(model_path: PathBuf, set: &[String]) -> Result<String, Failure> {
    let model = load(&model_path, set)?;
    Ok(format!(
        "{}: linear modes at the static equilibrium\n{}",
        model.name,
        modes_table(&model, &linear::modes(&model)?)
    ))
}
