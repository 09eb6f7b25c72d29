//! `seatdyn equilibrium` and `seatdyn check`: look at a model without running it.

use super::{load, Failure};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use seatdyn_solve::OdeSystem;
use std::path::PathBuf;

/// Prints the static equilibrium of a model.
pub fn equilibrium(model_path: PathBuf, set: &[String]) -> Result<(), Failure> {
    let model = load(&model_path, set)?;
    let prep = prepare(&model, &RunOptions { duration: Some(1.0), ..RunOptions::default() })?;
    let y = &prep.start;
    let sys = &prep.system;
    match &prep.equilibrium {
        Some(e) => println!(
            "static equilibrium of {} ({} Newton iterations, residual {:.2e} N)",
            model.name, e.iterations, e.residual
        ),
        None => println!("{}: [initial] gives the start state; no static solve", model.name),
    }
    println!("\nnode positions at t = 0 (m, from the unloaded geometry, positive up):");
    let ch = sys.channel_names();
    let mut vals = vec![];
    let (mut s1, mut s2) = (vec![], vec![]);
    sys.channels(0.0, y, &mut s1, &mut s2, &mut vals);
    for (k, c) in ch.iter().enumerate() {
        if let Some(node) = c.strip_suffix(".x") {
            let base = if model.node(node).is_some_and(|i| model.nodes[i].kind == seatdyn_model::model::NodeKind::Base)
            {
                "  (base, excitation at t = 0)"
            } else {
                ""
            };
            println!("  {node:<24} {:+.9e}{base}", vals[k]);
        }
    }
    println!("\nelements: force (N, tension positive) and extension u (m, compression negative):");
    let f = sys.element_forces(0.0, y);
    for (i, e) in model.elements.iter().enumerate() {
        let u = ch.iter().position(|c| c == &format!("{}.u", e.name)).map(|k| vals[k]).unwrap_or(f64::NAN);
        println!("  {:<24} f {:+.9e}   u {:+.9e}", e.name, f[i], u);
    }
    Ok(())
}

/// Validates a model and lists what it contains.
pub fn check(model_path: PathBuf) -> Result<(), Failure> {
    let mut model = Model::load(&model_path)?;
    println!("{}: {} — valid", model.file, if model.name.is_empty() { "(unnamed)" } else { &model.name });
    println!("\nnodes:");
    for n in &model.nodes {
        println!("  {:<20} {:?}  preload {} N", n.name, n.kind, n.preload);
    }
    println!("\nelements:");
    for e in &model.elements {
        println!("  {:<20} {} -> {}  {:?}", e.name, model.nodes[e.a].name, model.nodes[e.b].name, e.law);
    }
    println!("\nexcitations:");
    for x in &model.excitations {
        println!("  {:<20} on {} ({:?})", x.name, model.nodes[x.node].name, x.quantity);
    }
    let sys = seatdyn_model::System::new(&model, vec![], vec![]);
    println!("\nstates ({}): {}", sys.dim(), sys.state_names().join(", "));
    println!("\nparameters (SI values; --set uses the file's unit where it gave one):");
    let units = model.units.clone();
    for (p, v) in model.param_list() {
        let u = units.get(&p).map(|(u, f)| format!("  (file unit {u}: {})", v / f)).unwrap_or_default();
        println!("  {p:<32} {v:e}{u}");
    }
    for (a, t) in &model.aliases {
        println!("  {a:<32} alias of {t}");
    }
    Ok(())
}
