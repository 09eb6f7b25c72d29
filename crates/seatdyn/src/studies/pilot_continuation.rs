//! Study 4, "where is the chaos?": the period-1 orbit of the printed pilot model
//! followed by pseudo-arclength continuation, with its Floquet multipliers, over the
//! sweeps of the study file's `[[continuation]]` tables (beta1, the forcing amplitude
//! far beyond the source's 3 kN, the forcing frequency). Every fold, period doubling
//! and Neimark-Sacker point is reported; past the first one the regime is checked by
//! brute force with the 0-1 test and the largest Lyapunov exponent, which must agree.
//! When there is none, the report states the box in which the orbit stays stable.

use crate::jobs::continuation::{continuation, diagram, ContinuationResult, Guess, Steps};
use crate::jobs::dynamics::{section, Forcing};
use crate::jobs::{bad, Failure};
use seatdyn_dynamics::continuation::Bifurcation;
use seatdyn_dynamics::zero_one::{zero_one_k, ZeroOneSettings};
use seatdyn_model::doc::Reader;
use seatdyn_model::units::Dim;
use seatdyn_model::Model;
use std::fmt::Write as _;
use std::path::Path;

/// One continuation of the study: a parameter path (the file's unit) and its interval.
pub struct Sweep {
    pub parameter: String,
    pub from: f64,
    pub to: f64,
}

/// The `[[continuation]]` tables of the study file.
pub fn read_sweeps(root: &Reader) -> Result<Vec<Sweep>, Failure> {
    root.tables("continuation")?
        .iter()
        .map(|t| {
            let n = |k: &str| -> Result<f64, Failure> { Ok(t.req_number(k, Dim::NONE)?.si) };
            let s = Sweep { parameter: t.req_string("parameter")?, from: n("from")?, to: n("to")? };
            t.finish(&["parameter", "from", "to"])?;
            if s.from == s.to {
                return Err(bad(format!("{}: `from` and `to` are equal", t.path_of("from"))));
            }
            Ok(s)
        })
        .collect()
}

/// What the sweeps found: report text, JSON, and one figure per sweep.
pub struct Search {
    pub text: String,
    pub json: serde_json::Value,
    pub figures: Vec<String>,
}

/// The regime just past a bifurcation: the 0-1 test's K and the largest exponent on
/// 1000 sampled periods after `transient`, and whether they agree on chaos.
fn regime_past(
    model: &Model,
    b: &Bifurcation,
    sweep: &Sweep,
    head: &str,
    f: &Forcing,
) -> Result<serde_json::Value, Failure> {
    let past = b.parameter + 0.01 * (sweep.to - sweep.from);
    let mut m = model.clone();
    m.set(&sweep.parameter, past, None)?;
    let s = section(&m, f, head, 1000, 0.0, true)?;
    let k = zero_one_k(&s.diagnosis.sec_x, &ZeroOneSettings::default());
    let lambda = s.diagnosis.exponent.unwrap_or(0.0);
    let chaos_01 = k.is_some_and(|k| k > 0.8);
    let chaos_lyap = lambda > 1e-3 / s.period;
    Ok(serde_json::json!({
        "parameter": past,
        "regime": s.diagnosis.regime.label(),
        "zero_one_k": k.unwrap_or(0.0),
        "largest_exponent_per_s": lambda,
        "chaotic": chaos_01 && chaos_lyap,
        "tests_agree": chaos_01 == chaos_lyap,
    }))
}

/// Runs the sweeps on `model` (the head channel `head` for the plots and checks).
pub fn search(model: &Model, sweeps: &[Sweep], head: &str, png: Option<&Path>) -> Result<Search, Failure> {
    let f = Forcing { rtol: 1e-9, atol: 1e-12, ..Forcing::default() };
    let mut text = String::from("\nWhere is the chaos? The period-1 orbit followed by pseudo-arclength continuation with its Floquet multipliers:\n");
    let mut figures = vec![];
    let mut rows = vec![];
    let mut found_any = false;
    for (i, sw) in sweeps.iter().enumerate() {
        let r: ContinuationResult =
            continuation(model, &f, &sw.parameter, (sw.from, sw.to), 1, &Guess::Settled, &Steps::default())?;
        let pts: Vec<_> = r.result.branches.iter().flat_map(|b| &b.points).collect();
        let ic = r.states.iter().position(|s| s.ends_with(".x")).unwrap_or(0);
        let ih = r.states.iter().position(|s| *s == format!("{head}.x")).unwrap_or(0);
        let max_mod = pts.iter().map(|p| p.orbit.multipliers[0].modulus()).fold(0.0, f64::max);
        let (a0, a1) = (pts.first().map_or(0.0, |p| p.amplitude[ic]), pts.last().map_or(0.0, |p| p.amplitude[ic]));
        let _ = write!(
            text,
            "  {} from {} to {}: {} points, largest |multiplier| {max_mod:.4}, {} amplitude {:.4} mm to {:.4} mm; ",
            sw.parameter,
            sw.from,
            sw.to,
            pts.len(),
            r.states[ic],
            1e3 * a0,
            1e3 * a1
        );
        let mut bif_json = vec![];
        if r.result.bifurcations.is_empty() {
            let _ = writeln!(text, "stable throughout, no fold, period doubling or Neimark-Sacker point.");
        } else {
            found_any = true;
            let _ = writeln!(text, "{} bifurcation(s):", r.result.bifurcations.len());
            for b in &r.result.bifurcations {
                let past = regime_past(model, b, sw, head, &f)?;
                let _ = writeln!(
                    text,
                    "    {} at {} = {:.8} (multiplier {:+.6} {:+.6}i); just past it: {}, 0-1 test K = {:.3}, largest exponent {:.4} 1/s{}",
                    b.kind.label(),
                    sw.parameter,
                    b.parameter,
                    b.multiplier.re,
                    b.multiplier.im,
                    past["regime"].as_str().unwrap_or(""),
                    past["zero_one_k"].as_f64().unwrap_or(0.0),
                    past["largest_exponent_per_s"].as_f64().unwrap_or(0.0),
                    if past["tests_agree"] == true { "" } else { " (the two tests disagree)" }
                );
                bif_json.push(serde_json::json!({ "kind": b.kind.label(), "parameter": b.parameter, "past": past }));
            }
        }
        let png_path = png.map(|d| d.join(format!("figure_continuation_{}.png", i + 1)));
        figures.push(diagram(&model.name, &sw.parameter, head, ih, &r.result, None, png_path.as_deref())?);
        rows.push(serde_json::json!({
            "parameter": sw.parameter, "from": sw.from, "to": sw.to, "points": pts.len(),
            "largest_multiplier_modulus": max_mod, "bifurcations": bif_json,
            "cushion_amplitude_m": [a0, a1],
        }));
    }
    if !found_any && !sweeps.is_empty() {
        let boxes: Vec<String> =
            sweeps.iter().map(|s| format!("{} in [{}, {}]", s.parameter, s.from.min(s.to), s.from.max(s.to))).collect();
        let _ = writeln!(
            text,
            "  No bifurcation in the box searched ({}, each with the other parameters as printed): the printed model's period-1 orbit is stable there, so neither period doubling nor chaos occurs in it.",
            boxes.join("; ")
        );
    }
    Ok(Search { text, json: serde_json::json!({ "sweeps": rows, "bifurcation_found": found_any }), figures })
}
