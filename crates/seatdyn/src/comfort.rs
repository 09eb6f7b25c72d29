//! ISO 2631-1 figures of one acceleration channel (a_w, VDV, MSDV, MTVV, crest factor,
//! SEAT against a floor channel) with the weighting applied exactly (FFT) or by its
//! filter: what `seatdyn comfort`, the simulate summary and sweeps report.

use crate::failure::{bad, bad_argument, failed, Failure};
use seatdyn_signal::comfort::{comfort_reaction, figures, seat_percent, Figures};
use seatdyn_signal::weighting::{filter_error, Weighting};
use serde::{Deserialize, Serialize};

/// The units of the comfort figures, as each channel's figures state them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComfortUnits {
    pub aw: String,
    pub peak: String,
    pub vdv: String,
    pub msdv: String,
    pub mtvv: String,
}

impl Default for ComfortUnits {
    fn default() -> Self {
        let s = |u: &str| u.to_string();
        ComfortUnits { aw: s("m/s^2"), peak: s("m/s^2"), vdv: s("m/s^1.75"), msdv: s("m/s^1.5"), mtvv: s("m/s^2") }
    }
}

/// ISO 2631-1 figures of one acceleration channel, as `comfort.json` and the simulate
/// summary hold them: accelerations in m/s^2 (weighted), VDV in m/s^1.75, MSDV in
/// m/s^1.5; a ratio over a zero a_w (a channel at rest) is 0. Written to JSON from
/// this struct and read back into it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComfortFigures {
    pub units: ComfortUnits,
    /// The frequency weighting applied (`Wk`, `Wd`, ...).
    pub weighting: String,
    /// Weighted r.m.s. acceleration a_w, m/s^2.
    pub aw: f64,
    /// Largest absolute weighted acceleration, m/s^2.
    pub peak: f64,
    /// Peak over a_w.
    pub crest_factor: f64,
    /// Fourth-power vibration dose value, m/s^1.75.
    pub vdv: f64,
    /// Motion sickness dose value, m/s^1.5.
    pub msdv: f64,
    /// Maximum transient vibration value (running r.m.s., linear and exponential
    /// integration), m/s^2.
    pub mtvv_linear: f64,
    pub mtvv_exponential: f64,
    /// MTVV / a_w and VDV / (a_w T^(1/4)): ISO 2631-1's triggers of the additional methods.
    pub mtvv_over_aw: f64,
    pub vdv_over_aw_t4: f64,
    /// ISO 2631-1 Annex C's likely reaction to a_w.
    pub comfort_reaction: String,
    /// SEAT (ISO 10326-1) against the reference (floor) channel, %, when it vibrates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seat_percent: Option<f64>,
    /// a_w of the reference channel, m/s^2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_aw: Option<f64>,
    /// Largest magnitude error of the weighting filter against the exact weighting
    /// (a fraction), when the filter was used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filter_error: Option<f64>,
}

impl ComfortFigures {
    /// The figures `g` of a channel weighted by `w` (no reference, no filter error).
    pub fn new(w: Weighting, g: &Figures) -> ComfortFigures {
        ComfortFigures {
            units: ComfortUnits::default(),
            weighting: w.name().to_string(),
            aw: g.aw,
            peak: g.peak,
            crest_factor: g.crest_factor,
            vdv: g.vdv,
            msdv: g.msdv,
            mtvv_linear: g.mtvv_linear,
            mtvv_exponential: g.mtvv_exponential,
            mtvv_over_aw: g.mtvv_ratio,
            vdv_over_aw_t4: g.vdv_ratio,
            comfort_reaction: comfort_reaction(g.aw).to_string(),
            seat_percent: None,
            reference_aw: None,
            filter_error: None,
        }
    }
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
        o => Err(bad_argument("method", format!("`{o}`: expected fft or filter"))),
    }
}

/// Checks an ISO 2631-1 axis multiplying factor `k` (1.4 for x and y, 1 for z).
pub fn axis_factor(k: f64) -> Result<f64, Failure> {
    if k.is_finite() && k > 0.0 {
        Ok(k)
    } else {
        Err(bad_argument(
            "k",
            format!("`{k}`: expected a multiplying factor > 0 (ISO 2631-1: 1.4 for x and y, 1 for z)"),
        ))
    }
}

/// The band over which a weighting filter's magnitude error is reported, Hz.
pub fn filter_band(w: Weighting) -> (f64, f64) {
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
/// signal crate's figures and the typed ones (as `comfort.json` holds them per channel).
pub fn channel_figures(
    a: &[f64],
    fs: f64,
    w: Weighting,
    method: &str,
    tau: f64,
    reference: Option<&[f64]>,
) -> Result<(Figures, ComfortFigures), Failure> {
    if !(tau.is_finite() && tau > 0.0) {
        return Err(bad_argument("tau", format!("must be > 0 s, found {tau}")));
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
    let mut j = ComfortFigures::new(w, &g);
    if let Some(r) = reference {
        if r.len() != a.len() {
            return Err(bad(format!("the reference has {} samples, the channel {}", r.len(), a.len())));
        }
        let floor = weigh(w, r, fs, method)?;
        let fg = figures(&floor, fs, tau);
        // SEAT is undefined against a reference without vibration: no figure then.
        if fg.aw > 0.0 && fg.aw.is_finite() {
            j.seat_percent = Some(seat_percent(g.aw, fg.aw));
        }
        j.reference_aw = Some(fg.aw);
    }
    if method == "filter" {
        let (lo, hi) = filter_band(w);
        j.filter_error = filter_error(w, fs, lo, hi);
    }
    Ok((g, j))
}
