//! `seatdyn comfort`: ISO 2631-1 figures of channels of a CSV record, and the same
//! figures for the simulate summary.

use super::{bad, failed, sample_rate_hint, Failure};
use crate::result_set::ResultSet;
use seatdyn_model::records::load_record;
use seatdyn_signal::comfort::{axis_sum, comfort_reaction, figures, seat_percent, Figures};
use seatdyn_signal::weighting::{filter_error, Weighting};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `seatdyn comfort`.
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[derive(Debug)]
pub struct ComfortArgs {
    /// CSV record with a header row (acceleration channels in m/s^2).
    pub file: PathBuf,
    /// Channel(s), e.g. x2.a.
    #[cfg_attr(feature = "cli", arg(long = "channel", required = true))]
    pub channels: Vec<String>,
    /// Weighting per channel (one for all, or one per channel): Wk Wd Wb Wc We Wf Wj.
    #[cfg_attr(feature = "cli", arg(long = "weighting", default_value = "Wk"))]
    pub weightings: Vec<String>,
    /// Axis multiplying factor per channel for the axis sum (default 1).
    #[cfg_attr(feature = "cli", arg(long = "k"))]
    pub k: Vec<f64>,
    /// Floor (input) channel for SEAT (ISO 10326-1), weighted like each channel.
    #[cfg_attr(feature = "cli", arg(long))]
    pub reference: Option<String>,
    /// Weighting method: fft (exact analog response) or filter (pre-warped IIR).
    #[cfg_attr(feature = "cli", arg(long, default_value = "fft"))]
    pub method: String,
    /// Running r.m.s. integration time, s.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = 1.0))]
    pub tau: f64,
    #[cfg_attr(feature = "cli", arg(long, default_value = "t"))]
    pub time_column: String,
    /// Sampling rate, Hz, for a record without a time column (the time column, if
    /// any, is then not read).
    #[cfg_attr(feature = "cli", arg(long))]
    pub fs: Option<f64>,
    /// Output folder (comfort.json).
    #[cfg_attr(feature = "cli", arg(long, default_value = "out"))]
    pub out: PathBuf,
}

/// Weights `x` sampled at `fs` with `w` by `method` ("fft" or "filter").
pub fn weigh(w: Weighting, x: &[f64], fs: f64, method: &str) -> Result<Vec<f64>, Failure> {
    match method {
        "fft" => Ok(w.apply_fft(x, fs)),
        "filter" => w.filter(fs).map(|f| f.apply(x)).ok_or_else(|| {
            bad(format!(
                "{} needs a sampling rate above twice its top corner (100 Hz); this record has {fs} Hz",
                w.name()
            ))
        }),
        o => Err(bad(format!("--method `{o}`: expected fft or filter"))),
    }
}

/// Checks an ISO 2631-1 axis multiplying factor `k` (1.4 for x and y, 1 for z).
pub fn axis_factor(k: f64) -> Result<f64, Failure> {
    if k.is_finite() && k > 0.0 {
        Ok(k)
    } else {
        Err(bad(format!("--k {k}: expected a multiplying factor > 0 (ISO 2631-1: 1.4 for x and y, 1 for z)")))
    }
}

/// JSON of one channel's figures.
pub fn figures_json(w: Weighting, g: &Figures) -> serde_json::Value {
    serde_json::json!({
        "units": { "aw": "m/s^2", "peak": "m/s^2", "vdv": "m/s^1.75", "msdv": "m/s^1.5", "mtvv": "m/s^2" },
        "weighting": w.name(),
        "aw": g.aw,
        "peak": g.peak,
        "crest_factor": g.crest_factor,
        "vdv": g.vdv,
        "msdv": g.msdv,
        "mtvv_linear": g.mtvv_linear,
        "mtvv_exponential": g.mtvv_exponential,
        "mtvv_over_aw": g.mtvv_ratio,
        "vdv_over_aw_t4": g.vdv_ratio,
        "comfort_reaction": comfort_reaction(g.aw),
    })
}

/// The band over which a weighting filter's magnitude error is reported, Hz.
fn filter_band(w: Weighting) -> (f64, f64) {
    if w == Weighting::Wf {
        (0.02, 4.0)
    } else {
        (0.5, 80.0)
    }
}

/// ISO 2631-1 figures of one acceleration channel `a` (m/s^2) sampled at `fs` (Hz),
/// weighted by `w` with `method` ("fft": the exact analog response; "filter": the
/// pre-warped IIR filter, whose magnitude error is then reported as `filter_error`),
/// running r.m.s. over `tau` s; with the floor acceleration `reference` (weighted the
/// same way) also SEAT % (ISO 10326-1) and the floor's `reference_aw`. Returns the
/// figures and their JSON (as `comfort.json` holds them per channel).
pub fn channel_figures(
    a: &[f64],
    fs: f64,
    w: Weighting,
    method: &str,
    tau: f64,
    reference: Option<&[f64]>,
) -> Result<(Figures, serde_json::Value), Failure> {
    if !(tau.is_finite() && tau > 0.0) {
        return Err(bad(format!("--tau must be > 0 s, found {tau}")));
    }
    if !(fs.is_finite() && fs > 0.0) {
        return Err(bad(format!("fs must be a finite rate > 0 Hz, found {fs}")));
    }
    if let Some(k) = a.iter().chain(reference.unwrap_or(&[])).position(|v| !v.is_finite()) {
        return Err(bad(format!("sample {k} is not a finite number")));
    }
    if a.is_empty() {
        return Err(bad("the record has no samples"));
    }
    let aw = weigh(w, a, fs, method)?;
    let g = figures(&aw, fs, tau);
    if ![g.aw, g.vdv, g.msdv, g.mtvv_linear, g.mtvv_exponential, g.crest_factor].iter().all(|v| v.is_finite()) {
        let top = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        return Err(failed(format!(
            "the ISO 2631-1 figures overflow (VDV {:e}): samples up to {top:e} are too large for them",
            g.vdv
        )));
    }
    let mut j = figures_json(w, &g);
    if let Some(r) = reference {
        if r.len() != a.len() {
            return Err(bad(format!("the reference has {} samples, the channel {}", r.len(), a.len())));
        }
        let floor = weigh(w, r, fs, method)?;
        let fg = figures(&floor, fs, tau);
        // SEAT is undefined against a reference without vibration: no figure then.
        if fg.aw > 0.0 && fg.aw.is_finite() {
            j["seat_percent"] = serde_json::json!(seat_percent(g.aw, fg.aw));
        }
        j["reference_aw"] = serde_json::json!(fg.aw);
    }
    if method == "filter" {
        let (lo, hi) = filter_band(w);
        if let Some(e) = filter_error(w, fs, lo, hi) {
            j["filter_error"] = serde_json::json!(e);
        }
    }
    Ok((g, j))
}

fn per_channel<T: Clone>(v: &[T], n: usize, what: &str, default: T) -> Result<Vec<T>, Failure> {
    match v.len() {
        0 => Ok(vec![default; n]),
        1 => Ok(vec![v[0].clone(); n]),
        m if m == n => Ok(v.to_vec()),
        m => Err(bad(format!("{m} values of {what} for {n} channels: give one, or one per channel"))),
    }
}

/// Runs `seatdyn comfort`.
pub fn comfort(a: ComfortArgs) -> Result<String, Failure> {
    let n = a.channels.len();
    let weightings: Vec<Weighting> = per_channel(&a.weightings, n, "--weighting", "Wk".to_string())?
        .iter()
        .map(|s| {
            Weighting::from_name(s)
                .ok_or_else(|| bad(format!("--weighting `{s}`: expected Wk, Wd, Wb, Wc, We, Wf or Wj")))
        })
        .collect::<Result<_, _>>()?;
    let ks = per_channel(&a.k, n, "--k", 1.0)?;
    for k in &ks {
        axis_factor(*k)?;
    }
    if a.tau.is_nan() || a.tau <= 0.0 {
        return Err(bad(format!("--tau must be > 0 s, found {}", a.tau)));
    }
    let mut names: Vec<&str> = a.channels.iter().map(String::as_str).collect();
    if let Some(r) = &a.reference {
        names.push(r);
    }
    let table =
        load_record(&a.file, &a.time_column, a.fs, &names).map_err(Failure::from).map_err(sample_rate_hint("--fs"))?;
    let fs = 1.0 / table.dt;
    let mut text = format!(
        "{}: fs {} Hz, {:.1} s, weighting by {}\n",
        a.file.display(),
        super::rate(fs),
        table.columns[0].len() as f64 / fs,
        a.method
    );
    let mut json = serde_json::Map::new();
    let mut parts = vec![];
    for (i, ch) in a.channels.iter().enumerate() {
        let w = weightings[i];
        let reference = a.reference.is_some().then(|| table.columns[n].as_slice());
        let (g, j) = channel_figures(&table.columns[i], fs, w, &a.method, a.tau, reference)?;
        let _ = writeln!(
            text,
            "{ch} ({}, k = {}): a_w {:.4} m/s^2, VDV {:.4} m/s^1.75, MTVV {:.4} m/s^2 (MTVV/a_w {:.2}), crest {:.2}, {}",
            w.name(),
            ks[i],
            g.aw,
            g.vdv,
            g.mtvv_linear,
            g.mtvv_ratio,
            g.crest_factor,
            comfort_reaction(g.aw)
        );
        if let Some(seat) = j["seat_percent"].as_f64() {
            let _ = writeln!(
                text,
                "  SEAT {seat:.1} % (floor a_w {:.4} m/s^2)",
                j["reference_aw"].as_f64().unwrap_or(f64::NAN)
            );
        }
        if let Some(e) = j["filter_error"].as_f64() {
            let (lo, hi) = filter_band(w);
            let _ = writeln!(
                text,
                "  filter magnitude error against the exact weighting, {lo}-{hi} Hz: {:.2} %",
                100.0 * e
            );
        }
        parts.push((ks[i], g.aw));
        json.insert(ch.clone(), j);
    }
    if n > 1 {
        let av = axis_sum(&parts);
        let _ = writeln!(text, "axis sum a_v = {av:.4} m/s^2: {}", comfort_reaction(av));
        json.insert("axis_sum".into(), serde_json::json!({ "av": av, "comfort_reaction": comfort_reaction(av) }));
    }
    let mut set = ResultSet::begin(&a.out)?;
    set.provenance.input_file(&a.file);
    set.summary("comfort.json", serde_json::Value::Object(json));
    set.publish()?;
    Ok(text)
}
