//! Study 3 (seed 002) as one command: synthetic field records of a bus driver seat, its
//! identification with the island GA and a Levenberg–Marquardt polish, the
//! identifiability report, and the validation on a held-out load case.
//!
//! The floor acceleration is sampled from the ISO 8608 road through the vehicle model;
//! the seat's response is made from it by `synthetic::noisy_records`.

use super::synthetic::{identification_text, noisy_records, records_block, Case, Channels, Noise};
use super::{output_folder, write_file, Recovered, StudyFile, StudyModel};
use seatdyn::jobs::Findings;
use seatdyn::jobs::{bad, Failure};
use seatdyn::report::html_page;
use seatdyn_fit::identify::{identify, IdentifyArgs};
use seatdyn_fit::validate::{validate, RecordValidation, ValidateArgs};
use seatdyn_model::road::{Road, VehicleRef};
use seatdyn_model::units::Dim;
use seatdyn_model::vehicle::road_signal;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// The vehicle model's text with the body mass of one load case.
fn laden_vehicle(text: &str, node: &str, mass: f64) -> Result<String, String> {
    let header = format!("[nodes.{node}]");
    let at = text.find(&header).ok_or_else(|| format!("the vehicle model has no {header} table"))?;
    let rest = &text[at..];
    let line = rest.find("\nmass").ok_or_else(|| format!("{header} has no `mass` line"))?;
    let start = at + line + 1;
    let end = text[start..].find('\n').map_or(text.len(), |e| start + e);
    Ok(format!("{}mass = {mass:?}{}", &text[..start], &text[end..]))
}

/// Runs the study described by `file`, writing everything into `out`.
pub fn run(file: &Path, out: &Path, png: bool) -> Result<Findings<BusSeatFigures>, Failure> {
    let study = StudyFile::open(file)?;
    let (dir, fname) = (&study.dir, study.name());
    let title = study.title()?;
    let StudyModel { path: seat_path, model: mut seat, excitation, output } = study.model("seat", "model")?;
    let road = study.table("road")?;
    let num = |t: &seatdyn_model::doc::Reader, k: &str| -> Result<f64, Failure> { Ok(t.req_number(k, Dim::NONE)?.si) };
    let vehicle_file = dir.join(road.req_string("vehicle")?);
    let class = road.req_string("class")?.chars().next().unwrap_or('?');
    let (speed, duration, fs) = (num(&road, "speed")?, num(&road, "duration")?, num(&road, "fs")?);
    let band = road
        .numbers("band")?
        .filter(|b| b.len() == 2 && b[0] > 0.0 && b[1] > b[0])
        .ok_or_else(|| Failure::from(road.err("band", "expected [f_lo, f_hi] in Hz with 0 < f_lo < f_hi")))?;
    let road_seed = road.integer("seed")?.unwrap_or(1);
    let cases_t = study.table("cases")?;
    let cases = [("half-laden", num(&cases_t, "half_laden")?), ("fully-laden", num(&cases_t, "fully_laden")?)];
    let noise_t = study.table("noise")?;
    let (noise, noise_seed) = (num(&noise_t, "output")?, noise_t.integer("seed")?.unwrap_or(1));
    let fit = study.table("fit")?;
    let template = std::fs::read_to_string(dir.join(fit.req_string("file")?))
        .map_err(|e| bad(format!("{fname}: [fit] file: {e}")))?;
    let window =
        fit.numbers("window")?.filter(|w| w.len() == 2 && w[0] < w[1] && w[1] <= duration).ok_or_else(|| {
            Failure::from(fit.err("window", format!("expected [start, end] in s inside the {duration} s record")))
        })?;
    let tolerance = num(&fit, "tolerance")?;
    let out = output_folder(out)?;

    // 1. Floor records: the road through the vehicle model at each load case.
    let vehicle_text = std::fs::read_to_string(&vehicle_file)
        .map_err(|e| bad(format!("{fname}: [road] vehicle {}: {e}", vehicle_file.display())))?;
    let n = (duration * fs).round() as usize;
    let mut floors = vec![];
    for (k, (case, mass)) in cases.iter().enumerate() {
        let text = laden_vehicle(&vehicle_text, "body", *mass).map_err(|m| bad(format!("{fname}: [cases]: {m}")))?;
        let vfile = out.join(format!("vehicle-{case}.toml"));
        write_file(&vfile, text.as_bytes())?;
        let vehicle = VehicleRef { file: vfile, input: "road".into(), output: "body".into(), line: None };
        let road = Road {
            class,
            upper: false,
            speed,
            order: 2,
            f_lo: band[0],
            f_hi: band[1],
            duration,
            seed: road_seed + k as u64,
            vehicle: Some(vehicle),
        };
        let signal = road_signal(&road).map_err(|m| bad(format!("{fname}: [road]: {m}")))?;
        floors.push(Case { name: case.to_string(), input: signal.samples(fs, n) });
    }
    // 2. The true responses with noise, by the identification's own record pipeline.
    let ch =
        Channels { model_path: &seat_path, excitation: &excitation, input: "floor.a", output: &output, fs, pad: false };
    noisy_records(&out, &seat, &ch, &floors, Noise::OfStd(noise), noise_seed)?;
    // 3. Identification on the half-laden record, validation on the fully-laden one.
    let records = format!(
        "{}{}",
        records_block("records", &[cases[0].0], &ch, &output, Some([window[0], window[1]])),
        records_block("validation", &[cases[1].0], &ch, &output, Some([window[0], window[1]]))
    );
    let id_text = identification_text(&template, "the [fit] file", &seat_path, &records)
        .map_err(|m| bad(format!("{fname}: {m}")))?;
    let id_file = out.join("identify.toml");
    write_file(&id_file, id_text.as_bytes())?;
    let fit_started = std::time::Instant::now();
    let found = identify(IdentifyArgs {
        file: id_file.clone(),
        out: out.join("identify"),
        resume: false,
        png,
        tables: Default::default(),
    })?;
    let fit_seconds = fit_started.elapsed().as_secs_f64();
    let checked = validate(ValidateArgs {
        file: id_file,
        params: out.join("identify/best.toml"),
        out: out.join("validate"),
        png,
        tables: Default::default(),
    })?;

    // 4. The report: true against fitted values, intervals, validation deviations.
    let (result, validation) = (&found.figures, &checked.figures);
    let truth: std::collections::BTreeMap<String, f64> = seat.param_list().into_iter().collect();
    let mut text = format!("{title}\n\n");
    let _ = writeln!(
        text,
        "Records: ISO 8608 class {class} road at {speed} m/s through {} (body mass {} / {} kg), {duration} s at {fs} Hz; white noise of {:.1} % of the response's standard deviation on {output}. Fit on {}-{} s of the half-laden record; validation on the same window of the fully-laden one.",
        vehicle_file.display(),
        cases[0].1,
        cases[1].1,
        100.0 * noise,
        window[0],
        window[1]
    );
    let _ = writeln!(
        text,
        "\nParameter                true           fitted         error     95 % interval (contains the truth?)"
    );
    let ci = result.identifiability.as_ref().map(|i| i.ci95.clone()).unwrap_or_default();
    let mut worst = 0.0f64;
    let mut rows = vec![];
    for (j, (p, &v)) in result.parameters.iter().zip(&result.values).enumerate() {
        let t = truth.get(p).copied().unwrap_or(f64::NAN);
        let err = v / t - 1.0;
        worst = worst.max(err.abs());
        let (lo, hi) = (ci.get(j).and_then(|c| c[0]), ci.get(j).and_then(|c| c[1]));
        let inside = match (lo, hi) {
            (Some(lo), Some(hi)) => format!("[{lo:.5e}, {hi:.5e}] {}", if lo <= t && t <= hi { "yes" } else { "no" }),
            _ => "undetermined".into(),
        };
        let _ = writeln!(text, "{p:<24} {t:<14.6e} {v:<14.6e} {:+7.3} %  {inside}", 100.0 * err);
        rows.push(Recovered { path: p.clone(), truth: t, fitted: v, relative_error: err });
    }
    let verdict = if worst <= tolerance { "within" } else { "NOT within" };
    let _ = writeln!(
        text,
        "\nLargest relative error {:.3} %: {verdict} the study's tolerance of {:.1} %. Identification {fit_seconds:.1} s ({} evaluations; {}).",
        100.0 * worst,
        100.0 * tolerance,
        result.evaluations,
        result.reason
    );
    if let Some(r) = validation.records.first() {
        let _ = writeln!(
            text,
            "Validation on the fully-laden record: time course max |deviation| {:.3} and r.m.s. deviation {:.3} (of the measured r.m.s.; the noise alone gives {noise:.3}), PSD max |deviation| {:.3} over the band, r.m.s. {:+.2} %, peak {:+.2} %.",
            r.time_max_abs_deviation,
            r.time_rms_deviation,
            r.psd_max_abs_deviation,
            100.0 * r.rms_relative_difference,
            100.0 * r.peak_relative_difference
        );
    }
    let _ = writeln!(text, "\nDetails: identify/report.html (convergence, fit, identifiability), validate/report.html (overlays, PSD deviation).\nwall time {:.1} s", study.seconds());
    let summary = BusSeatFigures {
        parameters: rows,
        largest_relative_error: worst,
        tolerance,
        within_tolerance: worst <= tolerance,
        identification_seconds: fit_seconds,
        validation: validation.records.clone(),
    };
    write_file(&out.join("summary.json"), serde_json::to_string_pretty(&summary).expect("json").as_bytes())?;
    write_file(&out.join("report.txt"), text.as_bytes())?;
    // The key figures on the study's own page: convergence, the fit and its residual,
    // the validation overlay and the PSD deviation.
    let plots: Vec<String> = found.plots.iter().chain(&checked.plots).cloned().collect();
    write_file(&out.join("report.html"), html_page(&title, &text, &plots).as_bytes())?;
    Ok(Findings { text: found.text.clone() + &checked.text + &text, figures: summary, plots })
}

/// The figures of the bus-seat study's summary.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BusSeatFigures {
    /// Each identified parameter against its true value.
    pub parameters: Vec<Recovered>,
    /// The largest |relative error|, the study's tolerance for it, and the verdict.
    pub largest_relative_error: f64,
    pub tolerance: f64,
    pub within_tolerance: bool,
    pub identification_seconds: f64,
    /// The validation on the fully-laden record.
    pub validation: Vec<RecordValidation>,
}
