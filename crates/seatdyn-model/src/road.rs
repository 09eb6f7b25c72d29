//! ISO 8608 road excitation as a seat-floor input: the road displacement PSD at a speed,
//! optionally through a vehicle model (a model file whose base node is the road and
//! whose chosen mass node is the floor under the seat; `models/quarter-car.toml` is the
//! documented default), tabulated for the shaped random generator.

use crate::linear::{Input, Kind, Linear, Response};
use crate::model::Model;
use crate::simulate::{prepare, RunOptions};
use seatdyn_signal::standard::{iso8608_gd0, iso8608_temporal_psd};
use seatdyn_signal::Signal;
use std::path::Path;

/// How the road reaches the seat.
pub struct Vehicle<'a> {
    pub file: &'a Path,
    /// Base node of the vehicle model driven by the road profile.
    pub input: &'a str,
    /// Mass node whose motion is the floor input.
    pub output: &'a str,
}

/// The PSD table (Hz, quantity^2/Hz) of an ISO 8608 road of `class` at `speed` m/s, in
/// the quantity of derivative order `order` (0 displacement, 1 velocity, 2 acceleration),
/// through `vehicle` if given, on 2000 logarithmic points from `f_lo` to `f_hi`.
#[allow(clippy::too_many_arguments)]
pub fn road_signal(
    class: char,
    upper: bool,
    speed: f64,
    order: i32,
    f_lo: f64,
    f_hi: f64,
    vehicle: Option<Vehicle>,
    duration: f64,
    seed: u64,
) -> Result<Signal, String> {
    let gd0 = iso8608_gd0(class, upper).ok_or_else(|| format!("unknown ISO 8608 class `{class}` (A to H)"))?;
    let n = 2000;
    let f: Vec<f64> = (0..n).map(|i| f_lo * (f_hi / f_lo).powf(i as f64 / (n - 1) as f64)).collect();
    let transfer: Vec<f64> = match vehicle {
        None => vec![1.0; n],
        Some(v) => {
            let model = Model::load(v.file).map_err(|e| format!("vehicle model: {e}"))?;
            let prep = prepare(&model, &RunOptions { duration: Some(1.0), ..RunOptions::default() })
                .map_err(|e| format!("vehicle model: {e}"))?;
            let node = |name: &str| {
                model.node(name).ok_or_else(|| format!("vehicle model {}: no node `{name}`", v.file.display()))
            };
            let (i, o) = (node(v.input)?, node(v.output)?);
            if !prep.system.is_base(i) {
                return Err(format!(
                    "vehicle model {}: `{}` must be a base node (the road)",
                    v.file.display(),
                    v.input
                ));
            }
            let lin = Linear::new(&prep.system, 0.0, &prep.start);
            lin.frequency_response(Input::Base(i), Response::Node(o), Kind::Transmissibility { reference: None }, &f)
                .into_iter()
                .map(|h| h.map_or(0.0, |h| h.norm_sqr()))
                .collect()
        }
    };
    let g = f
        .iter()
        .zip(&transfer)
        .map(|(&fr, t)| t * iso8608_temporal_psd(gd0, speed, fr) * (2.0 * std::f64::consts::PI * fr).powi(2 * order))
        .collect();
    Ok(Signal::Shaped { f, g, duration, seed })
}
