//! The FE cushion rig's tables of a study file (`[cushion]`, `[foam]`, `[rig]`,
//! `[cosim]`) read into a [`Setup`]: the mesh, the hyperfoam, Prony and friction terms,
//! the indenter and the platform's drive, the coupling. Each problem is refused at its
//! line.

use super::case::Setup;
use crate::coupling::coupling;
use crate::failure::Failure;
use crate::inputs::{need, read_source};
use seatdyn_fe::mesh::{block, seat_cushion};
use seatdyn_fe::{
    Friction, FrictionError, FrictionTerm, Hyperfoam, MaterialError, OgdenTerm, Prony, PronyError, PronyTerm,
};
use seatdyn_model::doc::Reader;
use seatdyn_model::ogden::OgdenConvention;
use seatdyn_model::units::Dim;
use std::path::Path;

/// The Ogden convention of a table's `mu` (`convention`; Abaqus's by default).
pub fn ogden_form(t: &Reader) -> Result<OgdenConvention, Failure> {
    match t.string("convention")? {
        None => Ok(OgdenConvention::Abaqus),
        Some(c) => OgdenConvention::parse(&c).map_err(|m| Failure::from(t.err("convention", m))),
    }
}

pub fn list(r: &Reader, key: &str) -> Result<Vec<f64>, Failure> {
    r.numbers(key)?.ok_or_else(|| Failure::from(r.err_table(format!("missing `{key}` (a list of numbers)"))))
}

pub fn positive(r: &Reader, key: &str, dim: Dim, default: Option<f64>) -> Result<f64, Failure> {
    let v = match (r.number(key, dim)?, default) {
        (Some(n), _) => n.si,
        (None, Some(d)) => d,
        (None, None) => return Err(Failure::from(r.err_table(format!("missing `{key}`")))),
    };
    if !(v.is_finite() && v > 0.0) {
        return Err(Failure::from(r.err(key, format!("{v}; expected a positive number"))));
    }
    Ok(v)
}

/// The `[foam]` table's friction networks: `friction_modulus` (Young's modulus E_f, Pa)
/// and `friction_yield` (yield stress sigma_y, Pa), one value per network.
fn read_friction(f: &Reader) -> Result<Friction, Failure> {
    let (modulus, yield_stress) =
        (f.numbers("friction_modulus")?.unwrap_or_default(), f.numbers("friction_yield")?.unwrap_or_default());
    if modulus.len() != yield_stress.len() {
        return Err(Failure::from(
            f.err("friction_yield", "friction_modulus and friction_yield need one value per network"),
        ));
    }
    let terms =
        modulus.iter().zip(&yield_stress).map(|(&modulus, &yield_stress)| FrictionTerm { modulus, yield_stress });
    Friction::new(terms.collect()).map_err(|e| {
        let key = if matches!(e, FrictionError::Yield { .. }) { "friction_yield" } else { "friction_modulus" };
        Failure::from(f.err(key, e.to_string()))
    })
}

/// Reads the rig tables of the study file `fname` (folder `dir`: a gmsh mesh is read
/// from there).
pub fn read_setup(root: &Reader, dir: &Path, fname: &str) -> Result<Setup, Failure> {
    let need = |key: &str| need(root, fname, key);
    let c = need("cushion")?;
    let mesh_err = |e: seatdyn_fe::MeshError| Failure::from(c.err("shape", format!("{e}")));
    let shape = c.req_string("shape")?;
    let mesh = match shape.as_str() {
        "block" | "seat" => {
            let (l, w, h) = (
                positive(&c, "length", Dim::LENGTH, None)?,
                positive(&c, "width", Dim::LENGTH, None)?,
                positive(&c, "thickness", Dim::LENGTH, None)?,
            );
            let size = positive(&c, "element_size", Dim::LENGTH, None)?;
            if shape == "block" {
                block(l, w, h, size).map_err(mesh_err)?
            } else {
                let bolster = c.number("bolster", Dim::LENGTH)?.map_or(0.0, |n| n.si);
                let roll = c.number("front_roll", Dim::LENGTH)?.map_or(0.0, |n| n.si);
                seat_cushion(l, w, h, bolster, roll, size).map_err(mesh_err)?
            }
        }
        "gmsh" => {
            let file = dir.join(c.req_string("mesh")?);
            let scale = c.number("mesh_scale", Dim::NONE)?.map_or(1.0, |n| n.si);
            seatdyn_fe::gmsh::read(&file, scale).map_err(|e| Failure::from(c.err("mesh", e)))?
        }
        other => return Err(Failure::from(c.err("shape", format!("shape `{other}`; expected block, seat or gmsh")))),
    };
    for face in ["bottom", "top"] {
        mesh.node_set(face).map_err(|e| Failure::from(c.err("shape", format!("{e} (the glued faces)"))))?;
    }
    let f = need("foam")?;
    let convention = ogden_form(&f)?;
    let (mu, alpha) = (list(&f, "mu")?, list(&f, "alpha")?);
    let mu: Vec<f64> = mu.iter().zip(&alpha).map(|(&m, &a)| convention.abaqus_mu(m, a)).collect();
    let beta = f.numbers("beta")?.unwrap_or_else(|| vec![0.0; mu.len()]);
    if alpha.len() != mu.len() || beta.len() != mu.len() {
        return Err(Failure::from(
            f.err("alpha", format!("mu, alpha and beta need one value per term ({} given for mu)", mu.len())),
        ));
    }
    let terms = (0..mu.len()).map(|i| OgdenTerm { mu: mu[i], alpha: alpha[i], beta: beta[i] }).collect();
    let foam = Hyperfoam::new(terms).map_err(|e| {
        let key = match e {
            MaterialError::Alpha { .. } => "alpha",
            MaterialError::Beta { .. } => "beta",
            _ => "mu",
        };
        Failure::from(f.err(key, e.to_string()))
    })?;
    let (g, tau) = (f.numbers("prony_g")?.unwrap_or_default(), f.numbers("prony_tau")?.unwrap_or_default());
    if g.len() != tau.len() {
        return Err(Failure::from(f.err("prony_tau", "prony_g and prony_tau need the same length")));
    }
    let prony = Prony::new(g.iter().zip(&tau).map(|(&g, &tau)| PronyTerm { g, tau }).collect()).map_err(|e| {
        let key = if matches!(e, PronyError::Time { .. }) { "prony_tau" } else { "prony_g" };
        Failure::from(f.err(key, e.to_string()))
    })?;
    let friction = read_friction(&f)?;
    let r = need("rig")?;
    let sprung = match r.req_string("indenter")?.as_str() {
        "held" => None,
        "sprung" => Some((
            positive(&r, "indenter_mass", Dim::MASS, None)?,
            positive(&r, "indenter_stiffness", Dim::FORCE.per(Dim::LENGTH), None)?,
        )),
        other => return Err(Failure::from(r.err("indenter", format!("indenter `{other}`; expected held or sprung")))),
    };
    let band = list(&r, "band")?;
    if band.len() != 2 || !(band[0] > 0.0 && band[1] > band[0]) {
        return Err(Failure::from(r.err("band", "band = [f_lo, f_hi] Hz with 0 < f_lo < f_hi")));
    }
    let fs = positive(&r, "fs", Dim::FREQUENCY, None)?;
    let co = need("cosim")?;
    let (scheme, extrapolation) = coupling(&co, 2)?;
    let setup = Setup {
        mesh,
        foam,
        prony,
        friction,
        sprung,
        preload_steps: r.integer("preload_steps")?.unwrap_or(8).max(1) as usize,
        preload_step_time: positive(&r, "preload_step_time", Dim::TIME, Some(5.0))?,
        duration: positive(&r, "duration", Dim::TIME, None)?,
        fade_in: positive(&r, "fade_in", Dim::TIME, Some(2.0))?,
        fs,
        band: (band[0], band[1]),
        seed: r.integer("seed")?.unwrap_or(1),
        scheme,
        extrapolation,
        fe_substeps: co.integer("fe_substeps")?.unwrap_or(1).max(1) as usize,
        rtol: positive(&co, "newton_rtol", Dim::NONE, Some(1e-8))?,
        nperseg: (fs / positive(&r, "resolution", Dim::FREQUENCY, Some(0.25))?).round() as usize,
    };
    Ok(setup)
}

/// The FE setup of the study file `file` (mesh, foam, Prony terms, preload steps, FE
/// steps per communication step, tolerances): what another study puts its own rig on.
pub fn load_setup(file: &Path) -> Result<Setup, Failure> {
    let (src, dir) = read_source(file, "study file")?;
    read_setup(&src.root(), &dir, &src.file)
}
