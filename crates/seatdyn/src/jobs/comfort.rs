//! `seatdyn comfort`: ISO 2631-1 figures of channels of a CSV record, and the same
//! figures for the simulate summary.

use super::{bad_argument, Failure};
use crate::comfort::ComfortFigures;
use crate::comfort::{axis_factor, channel_figures, filter_band};
use crate::result_set::ResultSet;
use seatdyn_model::records::load_record;
use seatdyn_signal::comfort::{axis_sum, comfort_reaction};
use seatdyn_signal::weighting::Weighting;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// `comfort.json`: each channel's figures under its name, and the axis sum when there
/// are several channels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComfortReport {
    #[serde(flatten)]
    pub channels: BTreeMap<String, ComfortFigures>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis_sum: Option<AxisSum>,
}

/// ISO 2631-1's vector sum of the channels' weighted r.m.s. values with their axis
/// factors k, m/s^2, and its likely reaction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisSum {
    pub av: f64,
    pub comfort_reaction: String,
}

/// Arguments of `seatdyn comfort`.
#[derive(Debug)]
pub struct ComfortArgs {
    /// CSV record with a header row (acceleration channels in m/s^2).
    pub file: PathBuf,
    /// Channel(s), e.g. x2.a.
    pub channels: Vec<String>,
    /// Weighting per channel (one for all, or one per channel): Wk Wd Wb Wc We Wf Wj.
    pub weightings: Vec<String>,
    /// Axis multiplying factor per channel for the axis sum (default 1).
    pub k: Vec<f64>,
    /// Floor (input) channel for SEAT (ISO 10326-1), weighted like each channel.
    pub reference: Option<String>,
    /// Weighting method: fft (exact analog response) or filter (pre-warped IIR).
    pub method: String,
    /// Running r.m.s. integration time, s.
    pub tau: f64,
    pub time_column: String,
    /// Sampling rate, Hz, for a record without a time column (the time column, if
    /// any, is then not read).
    pub fs: Option<f64>,
    /// Output folder (comfort.json).
    pub out: PathBuf,
}

fn per_channel<T: Clone>(v: &[T], n: usize, what: &str, default: T) -> Result<Vec<T>, Failure> {
    match v.len() {
        0 => Ok(vec![default; n]),
        1 => Ok(vec![v[0].clone(); n]),
        m if m == n => Ok(v.to_vec()),
        m => Err(bad_argument(what, format!("{m} values for {n} channels: give one, or one per channel"))),
    }
}

/// Runs `seatdyn comfort`.
pub fn comfort(a: ComfortArgs) -> Result<String, Failure> {
    let n = a.channels.len();
    let weightings: Vec<Weighting> =
        per_channel(&a.weightings, n, "weighting", crate::defaults::WEIGHTING.to_string())?
            .iter()
            .map(|s| crate::inputs::weighting_arg(s))
            .collect::<Result<_, _>>()?;
    let ks = per_channel(&a.k, n, "k", 1.0)?;
    for k in &ks {
        axis_factor(*k)?;
    }
    if a.tau.is_nan() || a.tau <= 0.0 {
        return Err(bad_argument("tau", format!("must be > 0 s, found {}", a.tau)));
    }
    let mut names: Vec<&str> = a.channels.iter().map(String::as_str).collect();
    if let Some(r) = &a.reference {
        names.push(r);
    }
    let table = load_record(&a.file, &a.time_column, a.fs, &names).map_err(Failure::from)?;
    let fs = 1.0 / table.dt;
    let mut text = format!(
        "{}: fs {} Hz, {:.1} s, weighting by {}\n",
        a.file.display(),
        super::rate(fs),
        table.columns[0].len() as f64 / fs,
        a.method
    );
    let mut report = ComfortReport { channels: BTreeMap::new(), axis_sum: None };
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
        if let Some(seat) = j.seat_percent {
            let _ = writeln!(text, "  SEAT {seat:.1} % (floor a_w {:.4} m/s^2)", j.reference_aw.unwrap_or(f64::NAN));
        }
        if let Some(e) = j.filter_error {
            let (lo, hi) = filter_band(w);
            let _ = writeln!(
                text,
                "  filter magnitude error against the exact weighting, {lo}-{hi} Hz: {:.2} %",
                100.0 * e
            );
        }
        parts.push((ks[i], g.aw));
        report.channels.insert(ch.clone(), j);
    }
    if n > 1 {
        let av = axis_sum(&parts);
        let _ = writeln!(text, "axis sum a_v = {av:.4} m/s^2: {}", comfort_reaction(av));
        report.axis_sum = Some(AxisSum { av, comfort_reaction: comfort_reaction(av).to_string() });
    }
    let mut set = ResultSet::begin(&a.out)?;
    set.provenance.input_file(&a.file);
    set.summary("comfort.json", &report);
    set.publish()?;
    Ok(text)
}
