//! Static equilibrium: Newton's method on the static forces of the mass
//! nodes, with velocities zero, hysteretic states held at their initial values, memory
//! states relaxed, and the excitation at its value at `t0`.

use crate::error::ModelError;
use crate::model::Model;
use crate::system::System;
use seatdyn_solve::linalg::Lu;
use seatdyn_solve::OdeSystem;

/// The outcome of a static solve.
#[derive(Debug, Clone)]
pub struct Equilibrium {
    /// Full state at equilibrium (velocities zero, internal states at rest).
    pub state: Vec<f64>,
    pub iterations: usize,
    /// Largest residual force at the solution, N.
    pub residual: f64,
}

/// The state a run of `model` starts from: its `[initial]` state, or else the static
/// equilibrium at t = 0 (returned too); the friction phases of `sys` are set from it.
pub fn start_state(model: &Model, sys: &mut System) -> Result<(Vec<f64>, Option<Equilibrium>), ModelError> {
    let mut start = vec![0.0; sys.dim()];
    let equilibrium = match &model.initial {
        Some(init) => {
            for (name, v) in init {
                let i = sys.state_index(name).expect("checked at load");
                start[i] = *v;
            }
            None
        }
        None => {
            let eq = solve(sys, 0.0, &start, &model.file)?;
            start.copy_from_slice(&eq.state);
            Some(eq)
        }
    };
    sys.init_phases(0.0, &start);
    Ok((start, equilibrium))
}

/// Solves for the static equilibrium at time `t0`, starting from the displacements in
/// `y0`. Updates the kernels' reference deflection in `sys`.
pub fn solve(sys: &mut System, t0: f64, y0: &[f64], file: &str) -> Result<Equilibrium, ModelError> {
    let masses = sys.mass_nodes();
    let nm = masses.len();
    let mut y = y0.to_vec();
    for &(_, ix, _) in &masses {
        y[ix + 1] = 0.0;
    }
    let mut r = vec![0.0; nm];
    let mut k = vec![0.0; nm * nm];
    let weight: f64 = masses.iter().map(|(_, _, m)| m * 9.81).sum::<f64>().max(1.0);
    let tol = 1e-10 * weight;
    let norm = |r: &[f64]| r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    sys.static_residual(t0, &y, &mut r, &mut k);
    let mut res = norm(&r);
    let mut iterations = 0;
    let mut lu = Lu::new(nm);
    while res > tol {
        iterations += 1;
        if iterations > 200 {
            return Err(ModelError::new(file, None, None, format!(
                "static equilibrium not found after 200 Newton iterations (residual {res:.3e} N); check the spring laws or give [initial] values"
            )));
        }
        // Newton step: K dx = -R.
        lu.matrix_mut().copy_from_slice(&k);
        if !lu.factor() {
            let names = sys.node_names();
            let free: Vec<&str> = masses
                .iter()
                .enumerate()
                .filter(|(p, _)| (0..nm).all(|c| k[p * nm + c] == 0.0))
                .map(|(_, (i, _, _))| names[*i].as_str())
                .collect();
            let which =
                if free.is_empty() { String::from("the model") } else { format!("node(s) {}", free.join(", ")) };
            return Err(ModelError::new(file, None, None, format!(
                "no static equilibrium: {which} has no static stiffness (a mass carried only by dampers, friction or nothing); add a spring or give [initial] values"
            )));
        }
        let mut dx: Vec<f64> = r.iter().map(|v| -v).collect();
        lu.solve(&mut dx);
        // Backtracking on the residual norm.
        let x_old: Vec<f64> = masses.iter().map(|&(_, ix, _)| y[ix]).collect();
        let mut lambda = 1.0;
        loop {
            for (p, &(_, ix, _)) in masses.iter().enumerate() {
                y[ix] = x_old[p] + lambda * dx[p];
            }
            sys.static_residual(t0, &y, &mut r, &mut k);
            let new = norm(&r);
            if new.is_finite() && (new < res || lambda < 1e-12) {
                res = new;
                break;
            }
            lambda *= 0.5;
        }
        if lambda < 1e-12 {
            return Err(ModelError::new(
                file,
                None,
                None,
                format!("static equilibrium: Newton's method stalled (residual {res:.3e} N)"),
            ));
        }
    }
    sys.settle_states(t0, &mut y);
    Ok(Equilibrium { state: y, iterations, residual: res })
}
