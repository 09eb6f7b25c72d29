//! The model linearized at its static equilibrium, addressed by names: frequency
//! responses (what `seatdyn frf --method exact` computes), linear modes, and the
//! state-space matrices `(A, B, C, D)` for `scipy.signal` or MATLAB `ss`.
//!
//! Inputs and outputs are deviations from the equilibrium, SI units: displacement m,
//! velocity m/s, acceleration m/s^2, force N (positive up; element forces tension
//! positive).

use crate::failure::{bad, bad_argument, Failure};
use nalgebra::Complex;
use seatdyn_model::linear::{Input, Kind, Linear, Mode, Response, StateInput, StateOutput, StateSpace};
use seatdyn_model::simulate::{prepare, Prepared, RunOptions};
use seatdyn_model::Model;

/// The model at its static equilibrium (or at its `[initial]` state), ready to
/// linearize.
pub fn equilibrium_state(model: &Model) -> Result<Prepared, Failure> {
    Ok(prepare(model, &RunOptions { duration: Some(1.0), ..RunOptions::default() })?)
}

/// The node called `name`, or an error listing the nodes; `what` names the argument.
pub fn node(model: &Model, name: &str, what: &str) -> Result<usize, Failure> {
    model.node(name).ok_or_else(|| {
        let known: Vec<&str> = model.nodes.iter().map(|n| n.name.as_str()).collect();
        bad_argument(what, format!("`{name}`: no such node (nodes: {})", known.join(", ")))
    })
}

/// Where a harmonic excitation of node `name` enters: a base node's displacement or a
/// unit force on a mass node.
pub fn input(model: &Model, prep: &Prepared, name: &str, what: &str) -> Result<Input, Failure> {
    let k = node(model, name, what)?;
    if prep.system.is_base(k) {
        Ok(Input::Base(k))
    } else if prep.system.mass_state(k).is_some() {
        Ok(Input::Force(k))
    } else {
        Err(bad_argument(what, format!("`{name}` is a fixed node: excite a base or a mass node")))
    }
}

/// The ratio `kind` (`transmissibility`, `apparent-mass`, `impedance`,
/// `dynamic-stiffness`), with the node whose motion divides a transmissibility.
pub fn kind(model: &Model, kind: &str, reference: Option<&str>) -> Result<Kind, Failure> {
    Ok(match kind {
        "transmissibility" => {
            let reference = reference.map(|r| node(model, r, "reference")).transpose()?;
            Kind::Transmissibility { reference }
        }
        "apparent-mass" => Kind::ApparentMass,
        "impedance" => Kind::Impedance,
        "dynamic-stiffness" => Kind::DynamicStiffness,
        o => {
            return Err(bad_argument(
                "kind",
                format!("`{o}`: expected transmissibility, apparent-mass, impedance or dynamic-stiffness"),
            ))
        }
    })
}

/// The name of a ratio `kind`, as `--kind` spells it.
pub fn kind_label(kind: Kind) -> &'static str {
    match kind {
        Kind::Transmissibility { .. } => "transmissibility",
        Kind::ApparentMass => "apparent mass",
        Kind::Impedance => "impedance",
        Kind::DynamicStiffness => "dynamic stiffness",
    }
}

/// The unit of a ratio `kind`.
pub fn kind_unit(kind: Kind) -> &'static str {
    match kind {
        Kind::Transmissibility { .. } => "-",
        Kind::ApparentMass => "kg",
        Kind::Impedance => "N s/m",
        Kind::DynamicStiffness => "N/m",
    }
}

/// What is measured: a node (`head`, `head.a`: a transmissibility is the same for
/// displacement and acceleration), an element force (`cushion.f`), or `driving` / none
/// (the driving-point force, the default for apparent mass, impedance and stiffness).
pub fn response(model: &Model, output: Option<&str>, kind: Kind) -> Result<Response, Failure> {
    match output {
        None | Some("driving") => {
            if matches!(kind, Kind::Transmissibility { .. }) {
                return Err(bad_argument("output", "transmissibility needs a response node (e.g. `head`)"));
            }
            Ok(Response::DrivingForce)
        }
        Some(o) => {
            let (name, suffix) = o.rsplit_once('.').map_or((o, ""), |(n, s)| (n, s));
            if let Some(i) = model.elements.iter().position(|e| e.name == name).filter(|_| suffix == "f") {
                Ok(Response::Element(i))
            } else if let Some(n) = model.node(if ["x", "v", "a"].contains(&suffix) { name } else { o }) {
                if !matches!(kind, Kind::Transmissibility { .. }) {
                    return Err(bad_argument("output", format!("`{o}`: {} is a force over a motion of the input, and `{o}` is a motion; use `driving` (the driving-point force), an element force (`cushion.f`), or the kind `transmissibility` for the motion of `{o}`",
                        kind_label(kind)
                    )));
                }
                Ok(Response::Node(n))
            } else {
                Err(bad_argument(
                    "output",
                    format!("`{o}`: expected a node (`head`, `head.a`), an element force (`cushion.f`) or `driving`"),
                ))
            }
        }
    }
}

/// The frequencies of a response when none are given: 400 values log-spaced over
/// 0.1-50 Hz, Hz.
pub fn default_frequencies() -> Vec<f64> {
    (0..400).map(|k| 0.1 * 500f64.powf(k as f64 / 399.0)).collect()
}

/// The exact frequency response at `freqs` (Hz) of `output` to a harmonic excitation
/// of node `input`, as the ratio `kind` (see [`kind`], [`response`]). NaN where the
/// linear system is singular.
pub fn frequency_response(
    model: &Model,
    input_node: &str,
    output: Option<&str>,
    kind_name: &str,
    reference: Option<&str>,
    freqs: &[f64],
) -> Result<Vec<Complex<f64>>, Failure> {
    frequency_response_at(model, &equilibrium_state(model)?, input_node, output, kind_name, reference, freqs)
}

/// The highest frequency a response is computed at, Hz: a thousand times beyond any
/// vibration of a seat, where the dynamic stiffness (mass times (2 pi f)^2) still
/// fits a double with all the digits the solve needs; 1e308 Hz overflowed to NaN.
pub const MAX_FREQUENCY_HZ: f64 = 1e9;

/// [`frequency_response`] about a state already prepared by [`equilibrium_state`].
pub fn frequency_response_at(
    model: &Model,
    prep: &Prepared,
    input_node: &str,
    output: Option<&str>,
    kind_name: &str,
    reference: Option<&str>,
    freqs: &[f64],
) -> Result<Vec<Complex<f64>>, Failure> {
    if let Some(f) = freqs.iter().find(|f| !f.is_finite() || **f < 0.0 || **f > MAX_FREQUENCY_HZ) {
        return Err(bad(format!(
            "frequencies: each must be a finite number from 0 to {MAX_FREQUENCY_HZ:e} Hz, found {f}"
        )));
    }
    let inp = input(model, prep, input_node, "input")?;
    let k = kind(model, kind_name, reference)?;
    let resp = response(model, output, k)?;
    let lin = Linear::new(&prep.system, 0.0, &prep.start);
    let nan = Complex::new(f64::NAN, f64::NAN);
    Ok(lin.frequency_response(inp, resp, k, freqs).into_iter().map(|v| v.unwrap_or(nan)).collect())
}

/// The linear modes at the static equilibrium, sorted by natural frequency.
pub fn modes(model: &Model) -> Result<Vec<Mode>, Failure> {
    let prep = equilibrium_state(model)?;
    Ok(Linear::new(&prep.system, 0.0, &prep.start).modes())
}

/// A state-space model with the names of its signals.
pub struct Named {
    pub model: StateSpace,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
}

/// The model linearized at its static equilibrium as `x' = A x + B u`, `y = C x + D u`.
/// `inputs`: `BASE.x`, `BASE.v` or `BASE.a` (a base node driven by its displacement,
/// velocity or acceleration; a bare `BASE` is its displacement) or `MASS.f` (a force on
/// a mass node). `outputs`: `NODE.x`, `NODE.v`, `NODE.a`, `ELEMENT.f`, `ELEMENT.u` or
/// an element's internal state (`mount.z1`); a bare node name is its displacement.
/// Bases that are not inputs are held at their equilibrium position.
pub fn state_space(model: &Model, inputs: &[String], outputs: &[String]) -> Result<Named, Failure> {
    if inputs.is_empty() || outputs.is_empty() {
        return Err(bad("linearize: give at least one input and one output"));
    }
    let prep = equilibrium_state(model)?;
    let sys = &prep.system;
    let split = |s: &str| s.rsplit_once('.').map_or((s.to_string(), String::new()), |(a, b)| (a.to_string(), b.into()));
    let mut ins = vec![];
    for name in inputs {
        let (n, q) = split(name);
        let (n, q) = if model.node(name).is_some() { (name.clone(), "x".to_string()) } else { (n, q) };
        let k = node(model, &n, "input")?;
        ins.push(match (q.as_str(), sys.is_base(k)) {
            ("x", true) => StateInput::BaseDisplacement(k),
            ("v", true) => StateInput::BaseVelocity(k),
            ("a", true) => StateInput::BaseAcceleration(k),
            ("f", false) => StateInput::Force(k),
            _ => {
                return Err(bad(format!(
                    "input `{name}`: expected BASE.x, BASE.v or BASE.a for a base node, or MASS.f for a force on a mass node"
                )))
            }
        });
    }
    let state_names = sys.state_names();
    let mut outs = vec![];
    for name in outputs {
        if let Some(k) = model.node(name) {
            outs.push(StateOutput::Displacement(k));
            continue;
        }
        let (n, q) = split(name);
        let element = model.elements.iter().position(|e| e.name == n);
        let out = if let Some(k) = model.node(&n) {
            match q.as_str() {
                "x" => StateOutput::Displacement(k),
                "v" => StateOutput::Velocity(k),
                "a" => StateOutput::Acceleration(k),
                _ => return Err(bad(format!("output `{name}`: a node's outputs are .x, .v and .a"))),
            }
        } else if let (Some(i), "f") = (element, q.as_str()) {
            StateOutput::ElementForce(i)
        } else if let (Some(i), "u") = (element, q.as_str()) {
            StateOutput::ElementExtension(i)
        } else if let Some(i) = state_names.iter().position(|s| s == name) {
            StateOutput::State(i)
        } else {
            return Err(bad(format!(
                "output `{name}`: expected NODE.x/.v/.a, ELEMENT.f/.u or an element state (states: {})",
                state_names.join(", ")
            )));
        };
        outs.push(out);
    }
    let lin = Linear::new(sys, 0.0, &prep.start);
    let ss = lin.state_space(&ins, &outs).map_err(bad)?;
    Ok(Named { model: ss, inputs: inputs.to_vec(), outputs: outputs.to_vec() })
}
