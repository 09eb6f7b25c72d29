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
pub fn floor_power_transfer(v: &VehicleRef, f: &[f64]) -> Result<Vec<f64>, String> {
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
