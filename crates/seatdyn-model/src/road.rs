//! ISO 8608 road excitation as a seat-floor input, as a model file describes it: the
//! road class at a speed, optionally through a vehicle model (a model file whose base
//! node is the road and whose chosen mass node is the floor under the seat;
//! `models/quarter-car.toml` is the documented default). Parsing keeps this description
//! (so that a road's speed is a parameter like any other); [`crate::vehicle`] resolves
//! it into the shaped random signal when a run is prepared.

use seatdyn_signal::standard::{iso8608_gd0, iso8608_temporal_psd};
use seatdyn_signal::Signal;
use std::path::PathBuf;

/// Points of the PSD table a road is tabulated on (logarithmic from `f_lo` to `f_hi`).
const TABLE_POINTS: usize = 2000;

/// An ISO 8608 road at a speed, as the floor motion of derivative order `order`.
#[derive(Debug, Clone, PartialEq)]
pub struct Road {
    /// Class letter, A to H.
    pub class: char,
    /// The class's upper bound instead of its geometric mean.
    pub upper: bool,
    /// Vehicle speed, m/s.
    pub speed: f64,
    /// The quantity's derivative order: 0 displacement, 1 velocity, 2 acceleration.
    pub order: i32,
    /// Band of the generated signal, Hz.
    pub f_lo: f64,
    pub f_hi: f64,
    /// Length of the generated signal, s.
    pub duration: f64,
    pub seed: u64,
    /// The vehicle between road and floor; `None`: the road profile is the floor's.
    pub vehicle: Option<VehicleRef>,
}

/// How the road reaches the seat: a vehicle model file and two of its nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleRef {
    pub file: PathBuf,
    /// Base node of the vehicle model driven by the road profile.
    pub input: String,
    /// Mass node whose motion is the floor input.
    pub output: String,
    /// The line of the model file that names the vehicle, for messages.
    pub line: Option<usize>,
}

impl Road {
    /// The frequencies the road's PSD is tabulated at, Hz.
    pub fn frequencies(&self) -> Vec<f64> {
        let n = TABLE_POINTS;
        (0..n).map(|i| self.f_lo * (self.f_hi / self.f_lo).powf(i as f64 / (n - 1) as f64)).collect()
    }

    /// The shaped random signal of this road: its PSD (quantity^2/Hz) at `f` (from
    /// [`Road::frequencies`]) times `power_transfer` (the vehicle's |H(f)|^2, 1 without
    /// a vehicle).
    pub fn signal(&self, f: Vec<f64>, power_transfer: Option<&[f64]>) -> Result<Signal, String> {
        let gd0 = iso8608_gd0(self.class, self.upper)
            .ok_or_else(|| format!("unknown ISO 8608 class `{}` (A to H)", self.class))?;
        let g = f
            .iter()
            .enumerate()
            .map(|(i, &fr)| {
                let t = power_transfer.map_or(1.0, |p| p[i]);
                t * iso8608_temporal_psd(gd0, self.speed, fr) * (2.0 * std::f64::consts::PI * fr).powi(2 * self.order)
            })
            .collect();
        Ok(Signal::Shaped { f, g, duration: self.duration, seed: self.seed })
    }
}
