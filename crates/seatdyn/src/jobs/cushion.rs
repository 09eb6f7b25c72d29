//! `seatdyn cushion`: characterization of a force-deflection record (central line,
//! static deflection, polynomial and hyperfoam fits, dynamic-loop figures, ISO 2439 and
//! ISO 3386-1 figures).

use super::{bad, bad_argument, failed, Failure, Findings};
use crate::output::csv_header;
use crate::report::{emit, html_page, Figure, Line};
use crate::result_set::ResultSet;
use seatdyn_model::cushion::{
    branches, central_line, dynamic_loop, fit_hyperfoam, fit_polynomial, hyperfoam_stress, iso2439, iso3386_cv40,
};
use seatdyn_model::records::{load_columns, load_raw};
use seatdyn_model::units::{unit_factor, Dim};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The highest power of a polynomial fit (cushion laws in use stop at 5 or 7).
const MAX_POWER: i32 = 9;
/// The most terms of a hyperfoam fit (Abaqus and MARC allow up to 6; foams need 1-3).
const MAX_FOAM_TERMS: usize = 6;

/// Arguments of `seatdyn cushion`.
#[derive(Debug)]
pub struct CushionArgs {
    /// CSV record with a header row.
    pub file: PathBuf,
    /// Deflection column (compression positive).
    pub deflection: String,
    /// Force column (compression positive).
    pub force: String,
    /// Unit of the deflection column, e.g. mm (required: records rarely say).
    pub deflection_unit: String,
    /// Unit of the force column, e.g. N or kN.
    pub force_unit: String,
    /// Time column (needed for dynamic-loop figures with --frequency).
    pub time: Option<String>,
    /// Frequency of a sinusoidal test, Hz: secant/storage/loss stiffness, loss factor.
    pub frequency: Option<f64>,
    /// Preload, N: the static deflection where the central line carries it.
    pub preload: Option<f64>,
    /// Fits: poly:1,3,5 (powers) or hyperfoam:N (needs --thickness and --area).
    pub fits: Vec<String>,
    /// Constrain polynomial fits to a non-decreasing force.
    pub monotonic: bool,
    /// Also report polynomial coefficients in these units, FORCE/LENGTH (e.g. kN/mm:
    /// k_p in kN/mm^p).
    pub coefficient_units: Option<String>,
    /// Static deflection to add to a dynamic loop for its actual-deflection copy, m
    /// (study 1's Figure 5(c) step; default: --preload's static deflection).
    pub static_deflection: Option<f64>,
    /// Specimen thickness, m (hyperfoam, ISO 2439, ISO 3386-1).
    pub thickness: Option<f64>,
    /// Loaded area, m^2 (hyperfoam, ISO 3386-1).
    pub area: Option<f64>,
    /// Output folder.
    pub out: PathBuf,
    pub png: bool,
}

/// The figures of `cushion.json` (and of `seatdyn.cushion`). Deflection and force are
/// compression positive, SI.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CushionFigures {
    /// The record and how many loading/unloading branches it holds.
    pub file: String,
    pub branches: usize,
    /// The deflections the central line of the last loop spans, m.
    pub central_line_range_m: [f64; 2],
    /// The central line's deflection at the preload, m (with a preload).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_deflection_m: Option<f64>,
    /// The fits asked for, in order.
    pub fits: Vec<CushionFit>,
    /// The loop at the test frequency (with a frequency).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamic: Option<DynamicLoopFigures>,
    /// ISO 2439 figures (with a specimen thickness).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iso2439: Option<Iso2439Figures>,
    /// ISO 3386-1 compression stress value at 40 %, Pa (with thickness and area).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iso3386_cv40_pa: Option<f64>,
}

/// A fit of the central line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum CushionFit {
    /// F = sum k_p x^p: coefficients in N/m^p.
    Polynomial {
        powers: Vec<i32>,
        coefficients_si: Vec<f64>,
        rms_residual_n: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        coefficients_in_units: Option<CoefficientsInUnits>,
    },
    /// Ogden-Hill hyperfoam of the specimen (beta = 0): mu in Pa.
    Hyperfoam { mu_pa: Vec<f64>, alpha: Vec<f64>, beta: f64, rms_residual_pa: f64 },
}

/// Polynomial coefficients in the units asked for (`kN/mm^p`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoefficientsInUnits {
    pub unit: String,
    pub values: Vec<f64>,
}

/// The loop at the test frequency: stiffnesses in N/m, damping in N s/m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicLoopFigures {
    /// The central line's slope at the mean deflection.
    pub tangent_stiffness: f64,
    pub frequency_hz: f64,
    pub amplitude_m: f64,
    pub mean_deflection_m: f64,
    pub mean_force_n: f64,
    pub secant_stiffness: f64,
    pub storage_stiffness: f64,
    pub loss_stiffness: f64,
    pub loss_factor: f64,
    pub energy_per_cycle_j: f64,
    pub equivalent_damping: f64,
}

/// ISO 2439 indentation hardness (from the last loading branch as recorded).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Iso2439Figures {
    /// Forces at 25, 40 and 65 % indentation, N (`null` when the loop is shallower).
    pub forces_n_25_40_65: Option<[f64; 3]>,
    pub hysteresis_loss_percent: f64,
}

/// Runs `seatdyn cushion`.
pub fn cushion(a: CushionArgs) -> Result<Findings<CushionFigures>, Failure> {
    let kx = unit_factor(&a.deflection_unit, Dim::LENGTH).map_err(|m| bad_argument("deflection_unit", m))?;
    let kf = unit_factor(&a.force_unit, Dim::FORCE).map_err(|m| bad_argument("force_unit", m))?;
    let cols = [a.deflection.as_str(), a.force.as_str()];
    let (x, f, fs) = match &a.time {
        Some(t) => {
            let tab = load_columns(&a.file, t, &cols)?;
            (tab.columns[0].clone(), tab.columns[1].clone(), Some(1.0 / tab.dt))
        }
        None => {
            let raw = load_raw(&a.file, &cols)?;
            (raw[0].clone(), raw[1].clone(), None)
        }
    };
    let x: Vec<f64> = x.iter().map(|v| v * kx).collect();
    let f: Vec<f64> = f.iter().map(|v| v * kf).collect();
    let range = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let br = branches(&x, &f, 1e-3 * range);
    let file = a.file.display();
    let n = br.len();
    // The loop: of the last few pairs of consecutive branches, the one whose loading
    // and unloading share the widest deflection range (a record often ends mid-branch).
    let span =
        |b: &seatdyn_model::cushion::Branch| b.x.iter().fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
    let mut best: Option<(usize, f64)> = None;
    for i in (n.saturating_sub(4)..n.saturating_sub(1)).rev() {
        if br[i].loading == br[i + 1].loading {
            continue;
        }
        let ((a0, a1), (b0, b1)) = (span(&br[i]), span(&br[i + 1]));
        let overlap = a1.min(b1) - a0.max(b0);
        if best.is_none_or(|(_, o)| overlap > o * (1.0 + 1e-9)) {
            best = Some((i, overlap));
        }
    }
    let Some((i, _)) = best else {
        let kind = if br.iter().all(|b| b.loading) { "loading" } else { "unloading" };
        return Err(bad(format!(
            "{file}: the record holds {n} branch(es), all {kind}: a loop needs a loading and an unloading branch"
        )));
    };
    let (load, unload) = if br[i].loading { (&br[i], &br[i + 1]) } else { (&br[i + 1], &br[i]) };
    let cl = central_line(load, unload, 400)
        .ok_or_else(|| bad(format!("{file}: the last loading and unloading branches share no deflection range")))?;
    let mut figures = CushionFigures {
        file: file.to_string(),
        branches: n,
        central_line_range_m: [cl.x[0], cl.x[cl.x.len() - 1]],
        static_deflection_m: None,
        fits: vec![],
        dynamic: None,
        iso2439: None,
        iso3386_cv40_pa: None,
    };
    let mut text = format!(
        "{file}: {n} branches; central line of the last loop over {:.3}-{:.3} mm\n",
        cl.x[0] * 1e3,
        cl.x[cl.x.len() - 1] * 1e3
    );
    let mut static_d = None;
    if let Some(p) = a.preload {
        match cl.deflection_at(p) {
            Some(d) => {
                static_d = Some(d);
                let _ = writeln!(text, "static deflection at {p} N: {:.3} mm (central line)", d * 1e3);
                figures.static_deflection_m = Some(d);
            }
            None => return Err(bad(format!("{file}: the central line does not reach {p} N"))),
        }
    }
    let coef_units = match &a.coefficient_units {
        None => None,
        Some(u) => {
            let (fu, lu) = u.split_once('/').ok_or_else(|| {
                bad_argument("coefficient_units", format!("`{u}`: expected FORCE/LENGTH, e.g. kN/mm"))
            })?;
            let f_si = unit_factor(fu, Dim::FORCE).map_err(|m| bad_argument("coefficient_units", m))?;
            let l_si = unit_factor(lu, Dim::LENGTH).map_err(|m| bad_argument("coefficient_units", m))?;
            Some((fu.to_string(), lu.to_string(), f_si, l_si))
        }
    };
    let mut fit_curves: Vec<(String, Vec<f64>)> = vec![];
    for spec in &a.fits {
        let (kind, rest) = spec
            .split_once(':')
            .ok_or_else(|| bad_argument("fit", format!("`{spec}`: expected poly:1,3,5 or hyperfoam:N")))?;
        match kind {
            "poly" => {
                let powers: Vec<i32> = rest
                    .split(',')
                    .map(|p| p.trim().parse())
                    .collect::<Result<_, _>>()
                    .map_err(|_| bad_argument("fit", format!("`{spec}`: powers must be integers")))?;
                if let Some(p) = powers.iter().find(|p| !(0..=MAX_POWER).contains(*p)) {
                    return Err(bad_argument("fit", format!("`{spec}`: power {p}; expected powers 0 to {MAX_POWER}")));
                }
                let fit = fit_polynomial(&cl.x, &cl.f, &powers, a.monotonic)
                    .map_err(|m| bad_argument("fit", format!("`{spec}`: {m}")))?;
                if !(fit.rms_residual.is_finite() && fit.coefficients.iter().all(|c| c.is_finite())) {
                    return Err(failed(format!(
                        "fit `{spec}`: the least-squares fit is not finite (ill-conditioned powers)"
                    )));
                }
                let terms: Vec<String> =
                    fit.powers.iter().zip(&fit.coefficients).map(|(p, c)| format!("k{p} = {c:.6e} N/m^{p}")).collect();
                let _ = writeln!(
                    text,
                    "polynomial fit: {} (r.m.s. residual {:.4} N{})",
                    terms.join(", "),
                    fit.rms_residual,
                    if a.monotonic { ", monotonic" } else { "" }
                );
                let mut in_units = None;
                if let Some((fu, lu, f_si, l_si)) = &coef_units {
                    let conv: Vec<f64> =
                        fit.powers.iter().zip(&fit.coefficients).map(|(p, c)| c * l_si.powi(*p) / f_si).collect();
                    let terms: Vec<String> =
                        fit.powers.iter().zip(&conv).map(|(p, c)| format!("k{p} = {c:.6e} {fu}/{lu}^{p}")).collect();
                    let _ = writeln!(text, "  in {fu}/{lu}: {}", terms.join(", "));
                    in_units = Some(CoefficientsInUnits { unit: format!("{fu}/{lu}^p"), values: conv });
                }
                figures.fits.push(CushionFit::Polynomial {
                    powers: fit.powers.clone(),
                    coefficients_si: fit.coefficients.clone(),
                    rms_residual_n: fit.rms_residual,
                    coefficients_in_units: in_units,
                });
                fit_curves.push((spec.clone(), cl.x.iter().map(|x| fit.eval(*x)).collect()));
            }
            "hyperfoam" => {
                let terms: usize = rest
                    .trim()
                    .parse()
                    .map_err(|_| bad_argument("fit", format!("`{spec}`: expected the number of terms")))?;
                if !(1..=MAX_FOAM_TERMS).contains(&terms) {
                    return Err(bad_argument(
                        "fit",
                        format!("`{spec}`: {terms} terms; expected 1 to {MAX_FOAM_TERMS}"),
                    ));
                }
                let (h, area) = match (a.thickness, a.area) {
                    (Some(h), Some(ar)) if h.is_finite() && ar.is_finite() && h > 0.0 && ar > 0.0 => (h, ar),
                    _ => {
                        return Err(bad_argument(
                            "fit",
                            "hyperfoam needs the specimen's `thickness` (m) and `area` (m^2), both finite and > 0",
                        ))
                    }
                };
                let deepest = cl.x.iter().fold(0.0f64, |m, v| m.max(*v));
                if h <= deepest {
                    return Err(bad_argument(
                        "thickness",
                        format!("{h} m: the specimen must be thicker than its largest deflection, {deepest} m"),
                    ));
                }
                let lambda: Vec<f64> = cl.x.iter().map(|d| 1.0 - d / h).collect();
                let stress: Vec<f64> = cl.f.iter().map(|f| -f / area).collect();
                let fit = fit_hyperfoam(&lambda, &stress, terms)
                    .map_err(|m| bad_argument("fit", format!("`{spec}`: {m}")))?;
                if !(fit.rms_residual.is_finite() && fit.mu.iter().chain(&fit.alpha).all(|v| v.is_finite())) {
                    return Err(failed(format!("fit `{spec}`: the hyperfoam fit did not converge to finite values")));
                }
                let _ = writeln!(
                    text,
                    "hyperfoam fit (beta = 0): mu = {:?} Pa, alpha = {:?} (r.m.s. residual {:.3} Pa)",
                    fit.mu, fit.alpha, fit.rms_residual
                );
                figures.fits.push(CushionFit::Hyperfoam {
                    mu_pa: fit.mu.clone(),
                    alpha: fit.alpha.clone(),
                    beta: 0.0,
                    rms_residual_pa: fit.rms_residual,
                });
                fit_curves.push((
                    spec.clone(),
                    lambda.iter().map(|l| -hyperfoam_stress(&fit.mu, &fit.alpha, *l) * area).collect(),
                ));
            }
            o => return Err(bad_argument("fit", format!("`{o}`: expected poly or hyperfoam"))),
        }
    }
    let mut extra_files: Vec<(String, Vec<u8>)> = vec![];
    if let Some(freq) = a.frequency {
        let fs = fs.ok_or_else(|| bad_argument("frequency", "needs a timed record (its `time` column)"))?;
        let d = dynamic_loop(&x, &f, fs, freq).map_err(|m| bad(format!("{file}: {m}")))?;
        let _ = writeln!(
            text,
            "dynamic loop at {freq} Hz: amplitude {:.3} mm about {:.3} mm; secant {:.0} N/m, storage {:.0} N/m, loss {:.0} N/m, loss factor {:.4}, {:.4} J per cycle, equivalent damping {:.1} N s/m",
            d.amplitude * 1e3, d.mean_deflection * 1e3, d.secant_stiffness, d.storage_stiffness, d.loss_stiffness, d.loss_factor, d.energy_per_cycle, d.equivalent_damping
        );
        // Tangent stiffness: the central line's slope at the mean deflection.
        let j = cl.x.partition_point(|v| *v < d.mean_deflection).clamp(1, cl.x.len() - 1);
        let tangent = (cl.f[j] - cl.f[j - 1]) / (cl.x[j] - cl.x[j - 1]);
        let _ = writeln!(text, "  tangent stiffness of the central line at the mean deflection: {tangent:.0} N/m");
        // The loop translated to the origin, and to the actual deflection (study 1, Fig. 5).
        let mut origin = csv_header([("deflection", "m"), ("force", "N")]);
        for (xi, fi) in x.iter().zip(&f) {
            let _ = writeln!(origin, "{:e},{:e}", xi - d.mean_deflection, fi - d.mean_force);
        }
        extra_files.push(("loop_origin.csv".into(), origin.into_bytes()));
        if let Some(sd) = a.static_deflection.or(static_d) {
            let mut actual = csv_header([("deflection", "m"), ("force", "N")]);
            for (xi, fi) in x.iter().zip(&f) {
                let _ = writeln!(actual, "{:e},{fi:e}", xi - d.mean_deflection + sd);
            }
            extra_files.push(("loop_actual.csv".into(), actual.into_bytes()));
        }
        figures.dynamic = Some(DynamicLoopFigures {
            tangent_stiffness: tangent,
            frequency_hz: freq,
            amplitude_m: d.amplitude,
            mean_deflection_m: d.mean_deflection,
            mean_force_n: d.mean_force,
            secant_stiffness: d.secant_stiffness,
            storage_stiffness: d.storage_stiffness,
            loss_stiffness: d.loss_stiffness,
            loss_factor: d.loss_factor,
            energy_per_cycle_j: d.energy_per_cycle,
            equivalent_damping: d.equivalent_damping,
        });
    }
    if let Some(h) = a.thickness {
        let (forces, loss) = iso2439(load, unload, h);
        let _ = writeln!(text, "ISO 2439 (from the last loading branch as recorded; the method's preflexing and 30 s holds are the test's): hysteresis loss {loss:.1} %");
        if let Some([f25, f40, f65]) = forces {
            let _ =
                writeln!(text, "  indentation hardness: {f25:.1} N at 25 %, {f40:.1} N at 40 %, {f65:.1} N at 65 %");
        }
        figures.iso2439 = Some(Iso2439Figures { forces_n_25_40_65: forces, hysteresis_loss_percent: loss });
        if let Some(area) = a.area {
            if let Some(cv) = iso3386_cv40(load, h, area) {
                let _ = writeln!(text, "ISO 3386-1 compression stress value CV40: {:.3} kPa", cv / 1e3);
                figures.iso3386_cv40_pa = Some(cv);
            }
        }
    }
    // Files and plots.
    let mm = |v: &[f64]| -> Vec<f64> { v.iter().map(|x| x * 1e3).collect() };
    let (lx, ux, cx) = (mm(&load.x), mm(&unload.x), mm(&cl.x));
    let mut lines = vec![
        Line { label: "loading", x: &lx, y: &load.f },
        Line { label: "unloading", x: &ux, y: &unload.f },
        Line { label: "central line", x: &cx, y: &cl.f },
    ];
    for (label, y) in &fit_curves {
        lines.push(Line { label, x: &cx, y });
    }
    let mut set = ResultSet::begin(&a.out)?;
    set.provenance.input_file(&a.file);
    let png = |n: &str| a.png.then(|| set.dir().join(n));
    let title = format!("force-deflection loop — {file}");
    let mut figs = vec![emit(&Figure::new(&title, "deflection (mm)", "force (N)", lines), png("loop.png").as_deref())?];
    let residuals: Vec<(String, Vec<f64>)> =
        fit_curves.iter().map(|(l, y)| (l.clone(), y.iter().zip(&cl.f).map(|(a, b)| a - b).collect())).collect();
    if !residuals.is_empty() {
        let rl = residuals.iter().map(|(l, y)| Line { label: l, x: &cx, y }).collect();
        figs.push(emit(
            &Figure::new("fit residuals (fit - central line)", "deflection (mm)", "force (N)", rl),
            png("residuals.png").as_deref(),
        )?);
    }
    let mut columns = vec![("deflection", "m"), ("central", "N"), ("loading", "N"), ("unloading", "N")];
    columns.extend(fit_curves.iter().map(|(l, _)| (l.as_str(), "N")));
    let mut csv = csv_header(columns);
    for i in 0..cl.x.len() {
        let _ = write!(csv, "{:e},{:e},{:e},{:e}", cl.x[i], cl.f[i], cl.loading[i], cl.unloading[i]);
        for (_, y) in &fit_curves {
            let _ = write!(csv, ",{:e}", y[i]);
        }
        csv.push('\n');
    }
    for (name, bytes) in
        [("cushion.csv", csv.into_bytes()), ("cushion.html", html_page("seatdyn cushion", &text, &figs).into_bytes())]
            .into_iter()
            .map(|(n, b)| (n.to_string(), b))
            .chain(extra_files)
    {
        set.write(&name, &bytes)?;
    }
    set.summary("cushion.json", &figures);
    set.publish()?;
    Ok(Findings { text, figures, plots: figs })
}
