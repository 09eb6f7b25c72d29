//! Study 4, "where is the chaos?": the period-1 orbit of the pilot model followed by
//! pseudo-arclength continuation, with its Floquet multipliers, over the sweeps of the
//! study file's `[[continuation]]` tables: beta1, the forcing amplitude far beyond the
//! source's 3 kN, the forcing frequency, and what the source leaves uncertain (the
//! cushion damping, the units of the cushion law, whether the occupant can leave the
//! cushion). A sweep may use another model file (`model`), change parameters first
//! (`set`, as `--set`), and give its interval in another unit (`unit`). Every fold,
//! period doubling and Neimark-Sacker point is reported; past each one, and past the
//! end of a branch that stops short of the interval's end (as at a grazing contact,
//! where the multipliers jump), the regime is checked by brute force with the 0-1 test
//! and the largest Lyapunov exponent, which must agree. Each regime gets its comfort
//! figures: the ISO 2631-1 Wk-weighted r.m.s. acceleration at the head and the seat.
//! When nothing bifurcates, the report states the box in which the orbit stays stable.

use rayon::prelude::*;
use seatdyn::jobs::continuation::{continuation, diagram, ContinuationResult, Guess, Steps};
use seatdyn::jobs::dynamics::{section, Forcing};
use seatdyn::jobs::{apply_set, bad, failed, Failure};
use seatdyn_dynamics::classify::K_CHAOTIC;
use seatdyn_dynamics::continuation::{BifurcationKind, BranchEnd, BranchPoint};
use seatdyn_dynamics::zero_one::{zero_one_k, ZeroOneSettings};
use seatdyn_model::doc::Reader;
use seatdyn_model::elements::Law;
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::units::Dim;
use seatdyn_model::Model;
use seatdyn_signal::weighting::Weighting;
use std::fmt::Write as _;
use std::path::Path;

/// One continuation of the study: the model it runs on, a parameter path (in the
/// sweep's unit) and its interval.
pub struct Sweep {
    /// What the sweep varies, for the report (default: the parameter path).
    pub label: String,
    pub model: Model,
    pub parameter: String,
    pub from: f64,
    pub to: f64,
    /// Brute-force values checked past a branch that ends short of `to`.
    pub scan: usize,
}

/// The `[[continuation]]` tables of the study file; `base` is the study's pilot model
/// and `dir` the study file's folder (a sweep's `model` is relative to it).
pub fn read_sweeps(root: &Reader, base: &Model, dir: &Path) -> Result<Vec<Sweep>, Failure> {
    root.tables("continuation")?
        .iter()
        .map(|t| {
            let n = |k: &str| -> Result<f64, Failure> { Ok(t.req_number(k, Dim::NONE)?.si) };
            let parameter = t.req_string("parameter")?;
            let mut model = match t.string("model")? {
                Some(p) => Model::load(&dir.join(p))?,
                None => base.clone(),
            };
            apply_set(&mut model, &t.strings("set")?.unwrap_or_default()).map_err(|e| t.err("set", e.message))?;
            if let Some(u) = t.string("unit")? {
                model.set_unit(&parameter, &u).map_err(|e| t.err("unit", e.message))?;
            }
            let scan = t.number("scan", Dim::NONE)?.map_or(0.0, |v| v.si);
            if !(0.0..=1000.0).contains(&scan) || scan.fract() != 0.0 {
                return Err(t
                    .err("scan", format!("expected a whole number of values, 0 to 1000, found {scan:e}"))
                    .into());
            }
            let s = Sweep {
                label: t.string("label")?.unwrap_or_else(|| parameter.clone()),
                model,
                parameter,
                from: n("from")?,
                to: n("to")?,
                scan: scan as usize,
            };
            t.finish(&["label", "model", "set", "parameter", "unit", "from", "to", "scan"])?;
            if s.from == s.to {
                return Err(t.err("to", "`from` and `to` are equal").into());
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

/// Sampled periods of a brute-force regime check (the 0-1 test needs 100 or more).
const CHECK_PERIODS: usize = 200;

/// ISO 2631-1 Wk-weighted r.m.s. accelerations (m/s²) at `head` and `seat` of `model`'s
/// response from the state `x0` at phase 0 (a section state of the settled response):
/// 20 s simulated, the r.m.s. over the last 10 s (the weighting's start transient gone).
fn comfort(model: &Model, x0: &[f64], head: &str, seat: &str) -> Result<(f64, f64), Failure> {
    let opts = RunOptions { duration: Some(20.0), fs: Some(2000.0), ..RunOptions::default() };
    let mut prep = prepare(model, &opts)?;
    if prep.start.len() != x0.len() {
        return Err(failed(format!(
            "{}: the section state has {} values, the model {}",
            model.file,
            x0.len(),
            prep.start.len()
        )));
    }
    prep.start.copy_from_slice(x0);
    let out = prep.run(&mut |_| {})?;
    let aw = |node: &str| -> Result<f64, Failure> {
        let a = out
            .channel(&format!("{node}.a"))
            .ok_or_else(|| bad(format!("{}: no acceleration channel `{node}.a`", model.file)))?;
        let w = Weighting::Wk.apply_fft(&a, out.fs);
        let tail = &w[w.len() / 2..];
        Ok((tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64).sqrt())
    };
    Ok((aw(head)?, aw(seat)?))
}

/// [`comfort`] as JSON fields (`head_aw_m_s2`, `seat_aw_m_s2`, and `comfort_error` when
/// the run failed, which is reported rather than fatal).
fn comfort_json(model: &Model, x0: &[f64], head: &str, seat: &str) -> serde_json::Value {
    match comfort(model, x0, head, seat) {
        Ok((h, s)) => serde_json::json!({ "head_aw_m_s2": h, "seat_aw_m_s2": s }),
        Err(e) => serde_json::json!({ "comfort_error": e.message }),
    }
}

/// The comfort figures of a [`comfort_json`] value, for the report.
fn comfort_text(c: &serde_json::Value) -> String {
    match c["comfort_error"].as_str() {
        Some(e) => format!("no comfort figures ({e})"),
        None => format!(
            "Wk a_w head {:.3} m/s², seat {:.3} m/s²",
            c["head_aw_m_s2"].as_f64().unwrap_or(f64::NAN),
            c["seat_aw_m_s2"].as_f64().unwrap_or(f64::NAN)
        ),
    }
}

/// Adds the fields of the JSON object `extra` to the object `v`.
fn merged(mut v: serde_json::Value, extra: serde_json::Value) -> serde_json::Value {
    if let (Some(o), serde_json::Value::Object(e)) = (v.as_object_mut(), extra) {
        o.extend(e);
    }
    v
}

/// The regime of the sweep's model at parameter `p` by brute force: the 0-1 test's K and
/// the largest exponent over [`CHECK_PERIODS`] sampled periods after the forcing's
/// transient, whether they agree on chaos, and the comfort figures of that response.
fn brute_force(sw: &Sweep, p: f64, head: &str, seat: &str, f: &Forcing) -> Result<serde_json::Value, Failure> {
    let mut m = sw.model.clone();
    m.set(&sw.parameter, p, None)?;
    let s = section(&m, f, head, CHECK_PERIODS, 0.0, true)?;
    let k = zero_one_k(&s.diagnosis.sec_x, &ZeroOneSettings::default());
    let lambda = s.diagnosis.exponent.unwrap_or(0.0);
    let chaos_01 = k.is_some_and(|k| k > K_CHAOTIC);
    let chaos_lyap = lambda > 1e-3 / s.period;
    let last = s.diagnosis.sections.last().ok_or_else(|| failed("no section point"))?;
    let check = serde_json::json!({
        "parameter": p,
        "regime": s.diagnosis.regime.label(),
        "reason": s.diagnosis.regime.reason(),
        "zero_one_k": k.unwrap_or(0.0),
        "largest_exponent_per_s": lambda,
        "chaotic": chaos_01 && chaos_lyap,
        "tests_agree": chaos_01 == chaos_lyap,
    });
    Ok(merged(check, comfort_json(&m, last, head, seat)))
}

/// A brute-force check, or the reason it could not be made (an integration that failed
/// there is reported, not fatal to the study).
fn check(sw: &Sweep, p: f64, head: &str, seat: &str, f: &Forcing) -> serde_json::Value {
    brute_force(sw, p, head, seat, f).unwrap_or_else(|e| serde_json::json!({ "parameter": p, "error": e.message }))
}

/// One line of a brute-force check.
fn check_line(param: &str, c: &serde_json::Value) -> String {
    let num = |k: &str| c[k].as_f64().unwrap_or(f64::NAN);
    if let Some(e) = c["error"].as_str() {
        return format!("{param} = {:.6}: no brute-force check ({e})", num("parameter"));
    }
    format!(
        "{param} = {:.6}: {}, 0-1 test K = {:.3}, largest exponent {:.4} 1/s{}; {}",
        num("parameter"),
        c["regime"].as_str().unwrap_or(""),
        num("zero_one_k"),
        num("largest_exponent_per_s"),
        if c["tests_agree"] == true { "" } else { " (the two tests disagree)" },
        comfort_text(c)
    )
}

/// Whether a brute-force check left period 1 for a firm period k >= 2 or for chaos on
/// which both tests agree.
fn departs(c: &serde_json::Value) -> bool {
    let r = c["regime"].as_str().unwrap_or("");
    (r.starts_with("period-") && r != "period-1") || (c["chaotic"] == true && c["tests_agree"] == true)
}

/// Runs the sweeps (the head and seat nodes for the plots, checks and comfort figures).
pub fn search(sweeps: &[Sweep], head: &str, seat: &str, png: Option<&Path>) -> Result<Search, Failure> {
    let f = Forcing { rtol: 1e-9, atol: 1e-12, ..Forcing::default() };
    let mut text = String::from("\nWhere is the chaos? The period-1 orbit followed by pseudo-arclength continuation with its Floquet multipliers (comfort figures: ISO 2631-1 Wk-weighted r.m.s. acceleration):\n");
    let mut figures = vec![];
    let mut rows = vec![];
    let mut found_any = false;
    let mut first_departure: Option<(String, serde_json::Value)> = None;
    for (i, sw) in sweeps.iter().enumerate() {
        let unit = sw.model.unit_of(&sw.parameter).map_or(String::new(), |u| format!(" {u}"));
        let r: ContinuationResult =
            continuation(&sw.model, &f, &sw.parameter, (sw.from, sw.to), 1, &Guess::Settled, &Steps::default())?;
        let main = &r.result.branches[0];
        let pts = &main.points;
        let ic = r.states.iter().position(|s| *s == format!("{seat}.x")).unwrap_or(0);
        let ih = r.states.iter().position(|s| *s == format!("{head}.x")).unwrap_or(0);
        let max_mod = pts.iter().map(|p| p.orbit.multipliers[0].modulus()).fold(0.0, f64::max);
        let (p0, p1) = (pts.first().expect("a point"), pts.last().expect("a point"));
        let comfort_at = |p: &BranchPoint| -> Result<serde_json::Value, Failure> {
            let mut m = sw.model.clone();
            m.set(&sw.parameter, p.parameter, None)?;
            let at = serde_json::json!({ "parameter": p.parameter, "cushion_amplitude_m": p.amplitude[ic] });
            Ok(merged(at, comfort_json(&m, &p.orbit.state, head, seat)))
        };
        let ends = [comfort_at(p0)?, comfort_at(p1)?];
        let at_end = |e: &serde_json::Value| -> String {
            let mm = 1e3 * e["cushion_amplitude_m"].as_f64().unwrap_or(f64::NAN);
            let p = e["parameter"].as_f64().unwrap_or(f64::NAN);
            format!("{} amplitude {mm:.4} mm at {p}, {}", r.states[ic], comfort_text(e))
        };
        let what = if sw.label == sw.parameter { sw.label.clone() } else { format!("{} ({})", sw.label, sw.parameter) };
        let _ = writeln!(
            text,
            "  {what} from {} to {}{unit}{}: {} points, largest |multiplier| {max_mod:.4}; {}; {};",
            sw.from,
            sw.to,
            if sw.model.name != sweeps[0].model.name { format!(", model {}", sw.model.name) } else { String::new() },
            pts.len(),
            at_end(&ends[0]),
            at_end(&ends[1]),
        );
        let neutral = pts.iter().all(|p| p.orbit.neutral());
        if neutral {
            let _ = writeln!(
                text,
                "    a complex multiplier pair stays on the unit circle all along (| |rho| - 1 | < {:.0e}): an undamped mode, neutrally stable: a free oscillation started in it neither decays nor grows, so a brute-force run never settles onto the orbit;",
                seatdyn_dynamics::shooting::NEUTRAL
            );
        }
        let mut bif_json = vec![];
        if r.result.bifurcations.is_empty() {
            let _ = writeln!(text, "    no fold, period doubling or Neimark-Sacker point.");
        } else {
            found_any = true;
            let _ = writeln!(text, "    {} bifurcation(s):", r.result.bifurcations.len());
            for b in &r.result.bifurcations {
                let past = check(sw, b.parameter + 0.01 * (sw.to - sw.from), head, seat, &f);
                let _ = writeln!(
                    text,
                    "    {} at {} = {:.8} (multiplier {:+.6} {:+.6}i); just past it, {}",
                    b.kind.label(),
                    sw.parameter,
                    b.parameter,
                    b.multiplier.re,
                    b.multiplier.im,
                    check_line(&sw.parameter, &past)
                );
                if b.kind != BifurcationKind::Fold && first_departure.is_none() && departs(&past) {
                    first_departure = Some((sw.label.clone(), past.clone()));
                }
                bif_json.push(serde_json::json!({ "kind": b.kind.label(), "parameter": b.parameter, "past": past }));
            }
        }
        // A branch that stops short of the interval's end: brute force beyond it.
        let mut scan_json = vec![];
        if let BranchEnd::Failed(why) = &main.end {
            let contact = sw.model.elements.iter().any(|e| matches!(e.law, Law::Contact { .. }));
            let _ = writeln!(
                text,
                "    the branch stops short of {}: {why}{}",
                sw.to,
                if contact {
                    " (with a contact, the orbit's lift-off and landing events change with the parameter and the multipliers jump where a contact phase appears or vanishes (grazing): the smooth corrector stops there, and brute force takes over)"
                } else {
                    ""
                }
            );
            if sw.scan > 0 {
                let values: Vec<f64> =
                    (1..=sw.scan).map(|j| p1.parameter + (sw.to - p1.parameter) * j as f64 / sw.scan as f64).collect();
                let checks: Vec<serde_json::Value> = values.par_iter().map(|&p| check(sw, p, head, seat, &f)).collect();
                let _ = writeln!(
                    text,
                    "    brute force beyond it ({} transient + {CHECK_PERIODS} sampled periods):",
                    f.transient
                );
                for c in &checks {
                    let _ = writeln!(text, "      {}", check_line(&sw.parameter, c));
                    if first_departure.is_none() && departs(c) {
                        first_departure = Some((sw.label.clone(), c.clone()));
                    }
                }
                found_any |= checks.iter().any(departs);
                scan_json = checks;
            }
        }
        let png_path = png.map(|d| d.join(format!("figure_continuation_{}.png", i + 1)));
        let title =
            if sw.label == sw.parameter { sw.model.name.clone() } else { format!("{}, {}", sw.model.name, sw.label) };
        figures.push(diagram(&title, &sw.parameter, head, ih, &r.result, None, png_path.as_deref())?);
        rows.push(serde_json::json!({
            "label": sw.label, "model": sw.model.name, "parameter": sw.parameter, "from": sw.from, "to": sw.to,
            "points": pts.len(), "largest_multiplier_modulus": max_mod, "bifurcations": bif_json,
            "neutral": neutral,
            "branch_end": match &main.end { BranchEnd::Failed(w) => w.clone(), BranchEnd::Boundary => "boundary".into(), BranchEnd::MaxPoints => "max points".into() },
            "ends": ends, "beyond_branch": scan_json,
        }));
    }
    match &first_departure {
        Some((label, c)) => {
            let _ =
                writeln!(text, "  First departure from period 1 found: {label}, {}.", check_line("the parameter", c));
        }
        None if !sweeps.is_empty() => {
            let boxes: Vec<String> =
                sweeps.iter().map(|s| format!("{} in [{}, {}]", s.label, s.from.min(s.to), s.from.max(s.to))).collect();
            let _ = writeln!(
                text,
                "  No period doubling or chaos in the box searched ({}, each with the other parameters as printed){}.",
                boxes.join("; "),
                if found_any { ", only the bifurcations listed" } else { ": the period-1 orbit is stable there" }
            );
        }
        None => {}
    }
    Ok(Search {
        text,
        json: serde_json::json!({ "sweeps": rows, "bifurcation_found": found_any,
            "first_departure": first_departure.map(|(l, c)| serde_json::json!({ "sweep": l, "check": c })) }),
        figures,
    })
}
