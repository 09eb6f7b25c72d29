//! `seatdyn equilibrium` and `seatdyn check`: look at a model without running it.

use super::{load, Failure};
use seatdyn_model::model::{ExcitationSource, NodeKind};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use seatdyn_solve::OdeSystem;
use std::fmt::Write as _;
use std::path::PathBuf;

/// A model at rest: the static equilibrium (or the `[initial]` state).
pub struct StaticState {
    /// Newton iterations and the largest residual force (N) of the static solve; None
    /// when `[initial]` gives the state.
    pub solve: Option<(usize, f64)>,
    /// Node positions at t = 0, m from the unloaded geometry, positive up, with whether
    /// the node is a base (its excitation's value at t = 0).
    pub positions: Vec<(String, f64, bool)>,
    /// Element force (N, tension positive) and extension (m, compression negative).
    pub elements: Vec<(String, f64, f64)>,
}

/// Solves the static equilibrium of a model.
pub fn static_state(model: &Model) -> Result<StaticState, Failure> {
    let prep = prepare(model, &RunOptions { duration: Some(1.0), ..RunOptions::default() })?;
    let y = &prep.start;
    let sys = &prep.system;
    let ch = sys.channel_names();
    let mut vals = vec![];
    let (mut s1, mut s2) = (vec![], vec![]);
    sys.channels(0.0, y, &mut s1, &mut s2, &mut vals);
    let positions = ch
        .iter()
        .enumerate()
        .filter_map(|(k, c)| {
            let node = c.strip_suffix(".x")?;
            let base = model.node(node).is_some_and(|i| model.nodes[i].kind == seatdyn_model::model::NodeKind::Base);
            Some((node.to_string(), vals[k], base))
        })
        .collect();
    let f = sys.element_forces(0.0, y);
    let elements = model
        .elements
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let u = ch.iter().position(|c| c == &format!("{}.u", e.name)).map(|k| vals[k]).unwrap_or(f64::NAN);
            (e.name.clone(), f[i], u)
        })
        .collect();
    Ok(StaticState { solve: prep.equilibrium.as_ref().map(|e| (e.iterations, e.residual)), positions, elements })
}

/// The static equilibrium of a model, as `seatdyn equilibrium` prints it.
pub fn equilibrium(model_path: PathBuf, set: &[String]) -> Result<String, Failure> {
    let model = load(&model_path, set)?;
    let st = static_state(&model)?;
    let mut s = String::new();
    let _ = match st.solve {
        Some((iterations, residual)) => writeln!(
            s,
            "static equilibrium of {} ({iterations} Newton iterations, residual {residual:.2e} N)",
            model.name
        ),
        None => writeln!(s, "{}: [initial] gives the start state; no static solve", model.name),
    };
    let _ = writeln!(s, "\nnode positions at t = 0 (m, from the unloaded geometry, positive up):");
    for (node, x, base) in &st.positions {
        let base = if *base { "  (base, excitation at t = 0)" } else { "" };
        let _ = writeln!(s, "  {node:<24} {x:+.9e}{base}");
    }
    let _ = writeln!(s, "\nelements: force (N, tension positive) and extension u (m, compression negative):");
    for (name, f, u) in &st.elements {
        let _ = writeln!(s, "  {name:<24} f {f:+.9e}   u {u:+.9e}");
    }
    Ok(s)
}

/// Validates a model and lists what it contains.
pub fn check(model_path: PathBuf) -> Result<String, Failure> {
    let mut model = Model::load(&model_path)?;
    let mut s = String::new();
    let _ = writeln!(s, "{}: {} — valid", model.file, if model.name.is_empty() { "(unnamed)" } else { &model.name });
    let params = model.param_list();
    // The parameters under `prefix.`, as `name = value unit` in the file's units.
    let fields = |prefix: &str| -> String {
        let mut v = vec![];
        for (p, x) in &params {
            let Some(field) = p.strip_prefix(prefix).and_then(|r| r.strip_prefix('.')) else { continue };
            let (value, unit) = match model.units.get(p) {
                Some((u, f)) => (x / f, u.clone()),
                None => (*x, model.meta.get(p).map(|m| m.dim.si_name()).unwrap_or_default()),
            };
            let plain = unit.is_empty() || unit == "1" || unit.contains("dimensionless");
            let unit = if plain { String::new() } else { format!(" {unit}") };
            v.push(format!("{field} = {value}{unit}"));
        }
        v.join(", ")
    };
    let _ = writeln!(s, "\nnodes:");
    for n in &model.nodes {
        let kind = match n.kind {
            NodeKind::Mass(m) => format!("mass {m} kg"),
            NodeKind::Base => "base (moved by its excitation)".into(),
            NodeKind::Fixed => "fixed".into(),
        };
        let preload = if n.preload != 0.0 { format!(", preload {} N", n.preload) } else { String::new() };
        let _ = writeln!(s, "  {:<20} {kind}{preload}", n.name);
    }
    let _ = writeln!(s, "\nelements (a -> b: extension u = x_a - x_b, force tension-positive):");
    for e in &model.elements {
        let (a, b) = (&model.nodes[e.a].name, &model.nodes[e.b].name);
        let _ = writeln!(s, "  {:<20} {:<14} {a} -> {b}  {}", e.name, e.law.type_name(), fields(&e.name));
    }
    let _ = writeln!(s, "\nexcitations:");
    for x in &model.excitations {
        let signal = match &x.source {
            ExcitationSource::Generated(g) => g.kind(),
            ExcitationSource::Road(_) => "iso8608",
            ExcitationSource::Record { .. } => "record",
            ExcitationSource::Input => "input",
        };
        let q = format!("{:?}", x.quantity).to_lowercase();
        let _ = writeln!(s, "  {:<20} {signal} {q} on {}  {}", x.name, model.nodes[x.node].name, fields(&x.name));
    }
    let sys = seatdyn_model::System::new(&model, vec![], vec![]);
    let _ = writeln!(s, "\nstates ({}): {}", sys.dim(), sys.state_names().join(", "));
    let _ = writeln!(s, "\nparameters (SI values; a parameter change takes the file's unit where it gave one):");
    let units = model.units.clone();
    for (p, v) in model.param_list() {
        let u = units.get(&p).map(|(u, f)| format!("  (file unit {u}: {})", v / f)).unwrap_or_default();
        let _ = writeln!(s, "  {p:<32} {v:e}{u}");
    }
    for (a, t) in &model.aliases {
        let _ = writeln!(s, "  {a:<32} alias of {t}");
    }
    Ok(s)
}
