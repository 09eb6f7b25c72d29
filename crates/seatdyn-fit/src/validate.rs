//! `seatdyn validate FILE --params BEST`: runs fitted parameters on records they were
//! not fitted to and reports study 3's relative deviations: per frequency on the PSD
//! (`(P_sim - P_meas) / P_meas` over the band), per time point on the time course
//! (`(y_sim - y_meas) / rms(y_meas)`: relative to the measured r.m.s., since a ratio to
//! a signal that crosses zero is undefined), their maxima, and the relative r.m.s. and
//! peak differences, with the plots.
//!
//! FILE is an identification file: its `[identify] model`, `[fixed]` values and PSD
//! settings (`psd_band`, `psd_nperseg`, `psd_overlap`) are used, and its
//! `[[validation]]` records (the same fields as `[[records]]`, including a per-record
//! `set` table for a load case) or, without any, its `[[records]]`. BEST is a TOML file
//! of `"path" = value` lines (the `best.toml` that `seatdyn identify` writes).

use crate::records::{apply_fixed, band, overlay, read_records, simulate, Sources, Tables};
use seatdyn::failure::{bad, failed, Failure};
use seatdyn::findings::Findings;
use seatdyn::inputs::{apply_params, read_source};
use seatdyn::output::{csv_header, psd_unit};
use seatdyn::report::{emit, html_page, Figure, Line};
use seatdyn::result_set::ResultSet;
use seatdyn_model::units::Dim;
use seatdyn_model::Model;
use seatdyn_signal::spectral::{welch, WelchConfig};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The figures of `validation.json` (and of `seatdyn.validate`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidationFigures {
    /// The fitted parameters the model ran with (SI).
    pub parameters: Vec<FittedValue>,
    /// The band the PSD deviation is taken over, Hz.
    pub psd_band: [f64; 2],
    pub records: Vec<RecordValidation>,
}

/// A parameter change: model path and value (SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FittedValue {
    pub path: String,
    pub value: f64,
}

/// How the simulated output of one validation record deviates from the measured one.
/// Deviations are in the output's unit (the PSD's: relative, (P_sim - P_meas) /
/// P_meas); relative differences are fractions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordValidation {
    pub name: String,
    pub output: String,
    pub time_max_abs_deviation: f64,
    pub time_rms_deviation: f64,
    pub psd_max_abs_deviation: f64,
    pub rms_simulated: f64,
    pub rms_measured: f64,
    pub rms_relative_difference: f64,
    pub peak_simulated: f64,
    pub peak_measured: f64,
    pub peak_relative_difference: f64,
}

/// Arguments of `seatdyn validate`.
#[derive(Debug)]
pub struct ValidateArgs {
    /// Identification file (TOML) with `[[validation]]` (or `[[records]]`) records.
    pub file: PathBuf,
    /// Fitted parameters: `"path" = value` lines (the `best.toml` of `seatdyn identify`).
    pub params: PathBuf,
    /// Output folder (validation.json, time-N.csv, psd-N.csv, report.html).
    pub out: PathBuf,
    /// Also write the figures as PNG.
    pub png: bool,
    /// Records in memory, by the `file` name the identification file gives them.
    pub tables: Tables,
}

/// The deviations of one record.
struct Deviations {
    t: Vec<f64>,
    time: Vec<f64>,
    f: Vec<f64>,
    p_meas: Vec<f64>,
    p_sim: Vec<f64>,
    psd: Vec<f64>,
    rms: (f64, f64),
    peak: (f64, f64),
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Runs `seatdyn validate`.
pub fn validate(a: ValidateArgs) -> Result<Findings<ValidationFigures>, Failure> {
    let (src, dir) = read_source(&a.file, "validation file")?;
    let fname = src.file.clone();
    let root = src.root();
    let id = root.table("identify")?.ok_or_else(|| bad(format!("{fname}: missing table [identify]")))?;
    let model_file = dir.join(id.req_string("model")?);
    let mut model = Model::load(&model_file)?;
    apply_fixed(&root, &fname, &mut model)?;
    let fitted = apply_params(&mut model, &a.params)?;
    let band = band(&id, "psd_band")?.unwrap_or((0.5, 100.0));
    // Welch segment: the file's psd_nperseg, else 4096 samples or the largest power of
    // two within a quarter of the record (at least four segments).
    let nperseg_given = id.number("psd_nperseg", Dim::NONE)?.map(|n| n.si as usize);
    let nperseg = nperseg_given.unwrap_or(4096);
    let overlap = id.number("psd_overlap", Dim::NONE)?.map_or(0.75, |n| n.si);
    if !(0.0..1.0).contains(&overlap) || nperseg < 8 {
        return Err(id.err("psd_overlap", "psd_overlap must be in [0, 1) and psd_nperseg >= 8").into());
    }
    let key = if root.tables("validation")?.is_empty() { "records" } else { "validation" };
    let records = read_records(&Sources { dir: &dir, tables: &a.tables }, &root, key, &fname, &model, None, None)?;

    let mut text =
        format!("{fname}: validation of {} on {} record(s) ([[{key}]])\n", a.params.display(), records.len());
    for (k, v) in &fitted {
        let _ = writeln!(text, "  {k} = {v:.6e}");
    }
    let mut figs = vec![];
    let mut summary = vec![];
    let mut set = ResultSet::begin(&a.out)?;
    set.provenance.input_file(&a.file);
    set.provenance.input_file(&model_file);
    set.provenance.input_file(&a.params);
    for r in &records {
        set.provenance.add(r.origin.clone());
    }
    let mut files: Vec<(String, Vec<u8>)> = vec![];
    for (i, r) in records.iter().enumerate() {
        let y = simulate(&[], &[], r).map_err(|m| failed(format!("{}: {m}", r.name)))?;
        let meas = &r.measured;
        let n = y.len().min(meas.len());
        let ref_rms = rms(meas).max(1e-300);
        let seg = match nperseg_given {
            Some(s) => s,
            None => nperseg.min(1usize << ((n / 4).max(8) as f64).log2().floor() as u32),
        };
        let welch_of = |x: &[f64]| {
            welch(
                x,
                &WelchConfig {
                    nperseg: Some(seg),
                    noverlap: Some((overlap * seg as f64).round() as usize),
                    ..WelchConfig::new(1.0 / r.dt)
                },
            )
            .map_err(|e| bad(format!("{fname}: {}: PSD (psd_nperseg {seg}): {e}", r.name)))
        };
        let (ws, wm) = (welch_of(&y[..n])?, welch_of(&meas[..n])?);
        let keep: Vec<usize> = (0..ws.f.len()).filter(|&k| ws.f[k] >= band.0 && ws.f[k] <= band.1).collect();
        let d = Deviations {
            t: (0..n).map(|k| r.t0 + (r.range.0 + k) as f64 * r.dt).collect(),
            time: (0..n).map(|k| (y[k] - meas[k]) / ref_rms).collect(),
            f: keep.iter().map(|&k| ws.f[k]).collect(),
            p_meas: keep.iter().map(|&k| wm.p[k]).collect(),
            p_sim: keep.iter().map(|&k| ws.p[k]).collect(),
            psd: keep.iter().map(|&k| (ws.p[k] - wm.p[k]) / wm.p[k].max(1e-300)).collect(),
            rms: (rms(&y[..n]), rms(&meas[..n])),
            peak: (peak(&y[..n]), peak(&meas[..n])),
        };
        let rel_rms = d.rms.0 / d.rms.1.max(1e-300) - 1.0;
        let rel_peak = d.peak.0 / d.peak.1.max(1e-300) - 1.0;
        let _ = writeln!(
            text,
            "  {}: {} compared over {:.1} s\n    time course: max |deviation| {:.3e}, r.m.s. deviation {:.3e} (of the measured r.m.s.)\n    PSD over {}-{} Hz: max |deviation| {:.3e}, mean |deviation| {:.3e}\n    r.m.s. {:.6e} simulated vs {:.6e} measured ({:+.3} %), peak {:.6e} vs {:.6e} ({:+.3} %)",
            r.name,
            r.output,
            n as f64 * r.dt,
            peak(&d.time),
            rms(&d.time),
            band.0,
            band.1,
            peak(&d.psd),
            d.psd.iter().map(|v| v.abs()).sum::<f64>() / d.psd.len().max(1) as f64,
            d.rms.0,
            d.rms.1,
            100.0 * rel_rms,
            d.peak.0,
            d.peak.1,
            100.0 * rel_peak
        );
        summary.push(RecordValidation {
            name: r.name.clone(),
            output: r.output.clone(),
            time_max_abs_deviation: peak(&d.time),
            time_rms_deviation: rms(&d.time),
            psd_max_abs_deviation: peak(&d.psd),
            rms_simulated: d.rms.0,
            rms_measured: d.rms.1,
            rms_relative_difference: rel_rms,
            peak_simulated: d.peak.0,
            peak_measured: d.peak.1,
            peak_relative_difference: rel_peak,
        });
        let unit = model.channel_unit(&r.output).unwrap_or_default();
        let mut tcsv = csv_header([("t", "s"), ("measured", unit), ("simulated", unit), ("deviation", unit)]);
        for k in 0..n {
            let _ = writeln!(tcsv, "{:e},{:e},{:e},{:e}", d.t[k], meas[k], y[k], d.time[k]);
        }
        let psd = psd_unit(unit, true);
        let mut fcsv = csv_header([("f", "Hz"), ("psd_measured", &*psd), ("psd_simulated", &psd), ("deviation", &psd)]);
        for k in 0..d.f.len() {
            let _ = writeln!(fcsv, "{:e},{:e},{:e},{:e}", d.f[k], d.p_meas[k], d.p_sim[k], d.psd[k]);
        }
        files.push((format!("time-{}.csv", i + 1), tcsv.into_bytes()));
        files.push((format!("psd-{}.csv", i + 1), fcsv.into_bytes()));
        let png = |tag: &str| a.png.then(|| set.dir().join(format!("{tag}-{}.png", i + 1)));
        let title = format!("{}: {} simulated and measured", r.name, r.output);
        figs.extend(overlay(&title, &r.output, &d.t, &meas[..n], "simulated", &y[..n], png("time").as_deref())?);
        let title = format!("{}: PSD of {}", r.name, r.output);
        figs.push(emit(
            &Figure::new(
                &title,
                "f (Hz)",
                "PSD (unit^2/Hz)",
                vec![
                    Line { label: "measured", x: &d.f, y: &d.p_meas },
                    Line { label: "simulated", x: &d.f, y: &d.p_sim },
                ],
            )
            .log(true, true),
            png("psd").as_deref(),
        )?);
        let title = format!("{}: relative PSD deviation (P_sim - P_meas) / P_meas", r.name);
        figs.push(emit(
            &Figure::new(&title, "f (Hz)", "relative deviation", vec![Line { label: "deviation", x: &d.f, y: &d.psd }])
                .log(true, false),
            png("psd-deviation").as_deref(),
        )?);
    }
    let figures = ValidationFigures {
        parameters: fitted.iter().map(|(k, v)| FittedValue { path: k.clone(), value: *v }).collect(),
        psd_band: [band.0, band.1],
        records: summary,
    };
    files.push(("report.html".into(), html_page("seatdyn validate", &text, &figs).into_bytes()));
    for (name, bytes) in &files {
        set.write(name, bytes)?;
    }
    set.summary("validation.json", &figures);
    set.publish()?;
    Ok(Findings { text, figures, plots: figs })
}
