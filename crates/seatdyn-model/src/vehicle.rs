//! The road-to-floor transfer of a vehicle model, and a road resolved through it into
//! the signal that drives the seat (what a run's preparation does with a
//! [`Road`](crate::road::Road) excitation).

use crate::equilibrium::start_state;
use crate::linear::{Input, Kind, Linear, Response};
use crate::model::Model;
use crate::road::{Road, VehicleRef};
use crate::system::System;
use seatdyn_signal::Signal;

/// |H(f)|^2 of the floor motion over the road motion of vehicle `v`, linearised at its
/// static equilibrium (or its `[initial]` state), at `f` Hz. The vehicle model's own
/// excitations, if any, are not applied.
///
/// The transfers computed in this process are kept by the vehicle file's text, its
/// input and output nodes and the frequencies: a run prepared again (a sweep point, an
/// identification's evaluation) does not solve the vehicle again, and a file changed
/// meanwhile is solved anew.
pub fn floor_power_transfer(v: &VehicleRef, f: &[f64]) -> Result<Vec<f64>, String> {
    let Ok(text) = std::fs::read_to_string(&v.file) else { return solve_transfer(v, f) };
    let key = TransferKey {
        text,
        input: v.input.clone(),
        output: v.output.clone(),
        f: f.iter().map(|x| x.to_bits()).collect(),
    };
    let cache = || TRANSFERS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, t)) = cache().iter().find(|(k, _)| *k == key) {
        return Ok(t.clone());
    }
    let t = solve_transfer(v, f)?;
    let mut c = cache();
    if c.len() >= TRANSFERS_KEPT {
        c.remove(0);
    }
    c.push((key, t.clone()));
    Ok(t)
}

/// What a vehicle transfer depends on (the frequencies by their bits).
#[derive(PartialEq)]
struct TransferKey {
    text: String,
    input: String,
    output: String,
    f: Vec<u64>,
}

/// The most vehicle transfers kept (the oldest goes first): a sweep over vehicles keeps
/// a few; each is a few thousand numbers.
const TRANSFERS_KEPT: usize = 16;

static TRANSFERS: std::sync::Mutex<Vec<(TransferKey, Vec<f64>)>> = std::sync::Mutex::new(Vec::new());

/// [`floor_power_transfer`] solved: the vehicle read, at equilibrium, linearised.
fn solve_transfer(v: &VehicleRef, f: &[f64]) -> Result<Vec<f64>, String> {
    let model = Model::load(&v.file).map_err(|e| format!("vehicle model: {e}"))?;
    let mut system = System::new(&model, vec![], vec![]);
    let start = start_state(&model, &mut system).map_err(|e| format!("vehicle model: {e}"))?.0;
    let node =
        |name: &str| model.node(name).ok_or_else(|| format!("vehicle model {}: no node `{name}`", v.file.display()));
    let (i, o) = (node(&v.input)?, node(&v.output)?);
    if !system.is_base(i) {
        return Err(format!("vehicle model {}: `{}` must be a base node (the road)", v.file.display(), v.input));
    }
    let lin = Linear::new(&system, 0.0, &start);
    Ok(lin
        .frequency_response(Input::Base(i), Response::Node(o), Kind::Transmissibility { reference: None }, f)
        .into_iter()
        .map(|h| h.map_or(0.0, |h| h.norm_sqr()))
        .collect())
}

/// The signal of `road` at the floor: its PSD through its vehicle, if it has one.
pub fn road_signal(road: &Road) -> Result<Signal, String> {
    let f = road.frequencies();
    let transfer = road.vehicle.as_ref().map(|v| floor_power_transfer(v, &f)).transpose()?;
    road.signal(f, transfer.as_deref())
}
