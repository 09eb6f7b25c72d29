//! The exact transmissibility of a seat model linearised at rest, and the resonance of
//! an estimated one: what the suspension-seat study and its calibration both read.

use seatdyn::jobs::{bad, Failure};
use seatdyn_model::linear::{Input, Kind, Linear, Response};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::sine::RandomFrf;
use seatdyn_model::Model;

/// Resonance (largest modulus inside the band) of one estimate: (Hz, modulus).
pub fn resonance(r: &RandomFrf, band: (f64, f64)) -> (f64, f64) {
    let mut best = (0.0, 0.0);
    for (f, h) in r.f.iter().zip(&r.h1) {
        if *f >= band.0 && *f <= band.1 && h.norm() > best.1 {
            best = (*f, h.norm());
        }
    }
    best
}

/// The exact transmissibility (frequency grid, modulus) of a model linearized at rest,
/// between the nodes of two channels (`base.a`, `x2.a`).
pub fn exact_transmissibility(model: &Model, input: &str, output: &str) -> Result<(Vec<f64>, Vec<f64>), Failure> {
    let f: Vec<f64> = (0..300).map(|k| 0.5 * 40f64.powf(k as f64 / 299.0)).collect();
    let h = exact_points(model, input, output, &f)?;
    Ok((f, h))
}

pub fn exact_at(model: &Model, input: &str, output: &str, f: f64) -> Option<f64> {
    exact_points(model, input, output, &[f]).ok().map(|v| v[0])
}

fn exact_points(model: &Model, input: &str, output: &str, f: &[f64]) -> Result<Vec<f64>, Failure> {
    let node = |c: &str| -> Result<usize, Failure> {
        let n = c.split('.').next().unwrap_or(c);
        model.node(n).ok_or_else(|| bad(format!("{}: no node `{n}`", model.file)))
    };
    let prep = prepare(model, &RunOptions { duration: Some(1.0), ..RunOptions::default() })?;
    let lin = Linear::new(&prep.system, 0.0, &prep.start);
    let h = lin.frequency_response(
        Input::Base(node(input)?),
        Response::Node(node(output)?),
        Kind::Transmissibility { reference: None },
        f,
    );
    Ok(h.into_iter().map(|c| c.map_or(f64::NAN, |c| c.norm())).collect())
}
