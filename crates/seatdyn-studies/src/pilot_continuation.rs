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
use serde::{Deserialize, Serialize};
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
    pub summary: SearchFigures,
    pub figures: Vec<String>,
}

/// Where the continuation search found the period-1 orbit bifurcating (the
/// `continuation` object of the pilot study's summary.json).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchFigures {
    pub sweeps: Vec<SweepFigures>,
    pub bifurcation_found: bool,
    /// The first brute-force check that left period 1 (`null` when none did).
    pub first_departure: Option<Departure>,
}

/// The first departure from period 1: in which sweep, and the check that found it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Departure {
    pub sweep: String,
    pub check: Check,
}

/// One sweep's continuation of the period-1 orbit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepFigures {
    pub label: String,
    pub model: String,
    /// The parameter (a model path) followed from `from` to `to` (the file's unit).
    pub parameter: String,
    pub from: f64,
    pub to: f64,
    /// Branch points, and the largest Floquet multiplier modulus along the branch.
    pub points: usize,
    pub largest_multiplier_modulus: f64,
    pub bifurcations: Vec<SweepBifurcation>,
    /// Whether a multiplier pair stays on the unit circle all along (an undamped mode).
    pub neutral: bool,
    /// "boundary", "max points", or why the branch stopped.
    pub branch_end: String,
    /// The orbit at the branch's two ends.
    pub ends: [BranchEndFigures; 2],
    /// Brute-force checks beyond a branch that stopped short.
    pub beyond_branch: Vec<Check>,
}

/// A bifurcation of a sweep, with a brute-force check just past it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepBifurcation {
    pub kind: String,
    pub parameter: f64,
    pub past: Check,
}

/// The orbit at an end of a branch: the cushion's amplitude, m, and the comfort there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchEndFigures {
    pub parameter: f64,
    pub cushion_amplitude_m: f64,
    #[serde(flatten)]
    pub comfort: PointComfort,
}

/// The ISO 2631-1 Wk-weighted r.m.s. accelerations (m/s^2) of a steady response at
/// the head and the seat, or why they could not be computed (reported, not fatal).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointComfort {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub head_aw_m_s2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seat_aw_m_s2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub comfort_error: Option<String>,
}

/// A brute-force regime check at one parameter value, or why it could not be made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    pub parameter: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    #[serde(flatten, default, skip_serializing_if = "Option::is_none")]
    pub found: Option<CheckRegime>,
}

/// What a brute-force check found: the regime label, the 0-1 test's K, the largest
/// exponent (1/s), whether both call it chaotic and whether they agree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckRegime {
    pub regime: String,
    pub reason: Option<String>,
    pub zero_one_k: f64,
    pub largest_exponent_per_s: f64,
    pub chaotic: bool,
    pub tests_agree: bool,
    #[serde(flatten)]
    pub comfort: PointComfort,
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

/// [`comfort`] as figures; a failed run is reported rather than fatal.
fn point_comfort(model: &Model, x0: &[f64], head: &str, seat: &str) -> PointComfort {
    match comfort(model, x0, head, seat) {
        Ok((h, s)) => PointComfort { head_aw_m_s2: Some(h), seat_aw_m_s2: Some(s), comfort_error: None },
        Err(e) => PointComfort { head_aw_m_s2: None, seat_aw_m_s2: None, comfort_error: Some(e.message) },
    }
}

/// The comfort figures of a point, for the report.
fn comfort_text(c: &PointComfort) -> String {
    match &c.comfort_error {
        Some(e) => format!("no comfort figures ({e})"),
        None => format!(
            "Wk a_w head {:.3} m/s², seat {:.3} m/s²",
            c.head_aw_m_s2.unwrap_or(f64::NAN),
            c.seat_aw_m_s2.unwrap_or(f64::NAN)
        ),
    }
}

/// The regime of the sweep's model at parameter `p` by brute force: the 0-1 test's K and
/// the largest exponent over [`CHECK_PERIODS`] sampled periods after the forcing's
/// transient, whether they agree on chaos, and the comfort figures of that response.
fn brute_force(sw: &Sweep, p: f64, head: &str, seat: &str, f: &Forcing) -> Result<CheckRegime, Failure> {
    let mut m = sw.model.clone();
    m.set(&sw.parameter, p, None)?;
    let s = section(&m, f, head, CHECK_PERIODS, 0.0, true)?;
    let k = zero_one_k(&s.diagnosis.sec_x, &ZeroOneSettings::default());
    let lambda = s.diagnosis.exponent.unwrap_or(0.0);
    let chaos_01 = k.is_some_and(|k| k > K_CHAOTIC);
    let chaos_lyap = lambda > 1e-3 / s.period;
    let last = s.diagnosis.sections.last().ok_or_else(|| failed("no section point"))?;
    Ok(CheckRegime {
        regime: s.diagnosis.regime.label(),
        reason: s.diagnosis.regime.reason(),
        zero_one_k: k.unwrap_or(0.0),
        largest_exponent_per_s: lambda,
        chaotic: chaos_01 && chaos_lyap,
        tests_agree: chaos_01 == chaos_lyap,
        comfort: point_comfort(&m, last, head, seat),
    })
}

/// A brute-force check, or the reason it could not be made (an integration that failed
/// there is reported, not fatal to the study).
fn check(sw: &Sweep, p: f64, head: &str, seat: &str, f: &Forcing) -> Check {
    match brute_force(sw, p, head, seat, f) {
        Ok(found) => Check { parameter: p, error: None, found: Some(found) },
        Err(e) => Check { parameter: p, error: Some(e.message), found: None },
    }
}

/// One line of a brute-force check.
fn check_line(param: &str, c: &Check) -> String {
    match (&c.error, &c.found) {
        (None, Some(r)) => format!(
            "{param} = {:.6}: {}, 0-1 test K = {:.3}, largest exponent {:.4} 1/s{}; {}",
            c.parameter,
            r.regime,
            r.zero_one_k,
            r.largest_exponent_per_s,
            if r.tests_agree { "" } else { " (the two tests disagree)" },
            comfort_text(&r.comfort)
        ),
        (e, _) => format!("{param} = {:.6}: no brute-force check ({})", c.parameter, e.as_deref().unwrap_or("")),
    }
}

/// Whether a brute-force check left period 1 for a firm period k >= 2 or for chaos on
/// which both tests agree.
fn departs(c: &Check) -> bool {
    c.found
        .as_ref()
        .is_some_and(|r| (r.regime.starts_with("period-") && r.regime != "period-1") || (r.chaotic && r.tests_agree))
}

/// Runs the sweeps (the head and seat nodes for the plots, checks and comfort figures).
pub fn search(sweeps: &[Sweep], head: &str, seat: &str, png: Option<&Path>) -> Result<Search, Failure> {
    let f = Forcing { rtol: 1e-9, atol: 1e-12, ..Forcing::default() };
    let mut text = String::from("\nWhere is the chaos? The period-1 orbit followed by pseudo-arclength continuation with its Floquet multipliers (comfort figures: ISO 2631-1 Wk-weighted r.m.s. acceleration):\n");
    let mut figures = vec![];
    let mut rows = vec![];
    let mut found_any = false;
    let mut first_departure: Option<(String, Check)> = None;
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
        let comfort_at = |p: &BranchPoint| -> Result<BranchEndFigures, Failure> {
            let mut m = sw.model.clone();
            m.set(&sw.parameter, p.parameter, None)?;
            Ok(BranchEndFigures {
                parameter: p.parameter,
                cushion_amplitude_m: p.amplitude[ic],
                comfort: point_comfort(&m, &p.orbit.state, head, seat),
            })
        };
        let ends = [comfort_at(p0)?, comfort_at(p1)?];
        let at_end = |e: &BranchEndFigures| -> String {
            let mm = 1e3 * e.cushion_amplitude_m;
            format!("{} amplitude {mm:.4} mm at {}, {}", r.states[ic], e.parameter, comfort_text(&e.comfort))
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
                bif_json.push(SweepBifurcation { kind: b.kind.label().to_string(), parameter: b.parameter, past });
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
                let checks: Vec<Check> = values.par_iter().map(|&p| check(sw, p, head, seat, &f)).collect();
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
        rows.push(SweepFigures {
            label: sw.label.clone(),
            model: sw.model.name.clone(),
            parameter: sw.parameter.clone(),
            from: sw.from,
            to: sw.to,
            points: pts.len(),
            largest_multiplier_modulus: max_mod,
            bifurcations: bif_json,
            neutral,
            branch_end: match &main.end {
                BranchEnd::Failed(w) => w.clone(),
                BranchEnd::Boundary => "boundary".into(),
                BranchEnd::MaxPoints => "max points".into(),
            },
            ends,
            beyond_branch: scan_json,
        });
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
        summary: SearchFigures {
            sweeps: rows,
            bifurcation_found: found_any,
            first_departure: first_departure.map(|(sweep, check)| Departure { sweep, check }),
        },
        figures,
    })
}

#[cfg(test)]
mod tests {
    use super::{Check, CheckRegime, PointComfort};

    /// A check's JSON keeps the shape the study's summary.json always had: a failed
    /// check holds only its parameter and error; a made one its figures flat beside the
    /// parameter, `reason` null when the regime was told; both read back unchanged.
    #[test]
    fn a_check_reads_back_in_the_summary_shape() {
        let failed = Check { parameter: 0.5, error: Some("diverged".into()), found: None };
        let json = serde_json::to_value(&failed).unwrap();
        assert_eq!(json, serde_json::json!({ "parameter": 0.5, "error": "diverged" }));
        assert_eq!(serde_json::from_value::<Check>(json).unwrap(), failed);
        let comfort = PointComfort { head_aw_m_s2: Some(0.4), seat_aw_m_s2: Some(0.3), comfort_error: None };
        let found = CheckRegime {
            regime: "period-2".into(),
            reason: None,
            zero_one_k: 0.01,
            largest_exponent_per_s: -0.2,
            chaotic: false,
            tests_agree: true,
            comfort,
        };
        let made = Check { parameter: 0.6, error: None, found: Some(found) };
        let json = serde_json::to_value(&made).unwrap();
        let keys: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(
            keys,
            [
                "chaotic",
                "head_aw_m_s2",
                "largest_exponent_per_s",
                "parameter",
                "reason",
                "regime",
                "seat_aw_m_s2",
                "tests_agree",
                "zero_one_k"
            ]
        );
        assert!(json["reason"].is_null());
        assert_eq!(serde_json::from_value::<Check>(json).unwrap(), made);
    }
}
