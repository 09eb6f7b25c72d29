//! The one-dimensional hyperfoam column element (seatdyn-model's `hyperfoam`) against
//! the FE cushion it reduces: a glued block with beta = 0 deforms homogeneously, so an
//! indenter mass resting on the column under gravity, with the platform vibrating,
//! must move as the mass on the FE block (monolithic Newmark solve, fine step).

use seatdyn_fe::mesh::block;
use seatdyn_fe::{Analysis, Cushion, Indenter, PlateRig, Support};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use std::path::Path;

const MASS: f64 = 20.0;
const G: f64 = 9.81;

const COLUMN: &str = r#"
[model]
gravity = 9.81
[nodes.platform]
kind = "base"
[nodes.indenter]
mass = 20.0
[elements.foam]
type = "hyperfoam"
a = "indenter"
b = "platform"
area = 0.04
thickness = 0.08
mu1 = { value = 7.0, unit = "kPa" }
alpha1 = 4.0
mu2 = 1500.0
alpha2 = -2.0
g1 = 0.25
tau1 = 0.02
g2 = 0.15
tau2 = 0.2
[excitations.vibration]
node = "platform"
quantity = "displacement"
signal = "harmonic"
amplitude = 0.002
frequency = 3.0
[solver]
rtol = 1e-11
atol = 1e-14
[output]
fs = 512.0
duration = 1.0
"#;

/// A friction network for the column and the FE foam: Young's modulus and yield
/// stress, Pa. Its elastic range 2 sigma_y / E_f = 0.01 is below the strain amplitude
/// of the vibration (about 0.025), so it slips every half cycle.
const FRICTION: (f64, f64) = (6.0e4, 300.0);

#[test]
fn foam_column_moves_as_the_glued_fe_block() {
    let x = column_motion(COLUMN);
    let worst = largest_difference_from_fe(&x, None);
    let amplitude = x.iter().fold(0.0f64, |m, v| m.max((v - x[0]).abs()));
    // Newmark's O(h^2) phase error at 8192 steps per second is below 1e-4 of the motion.
    assert!(worst < 2e-3 * amplitude, "largest difference {worst:e} m of {amplitude:e} m");
}

#[test]
fn foam_column_with_friction_moves_as_the_glued_fe_block() {
    // The friction network keeps the glued block homogeneous (no Poisson effect), so the
    // column with the same network (a slider switched by events) is exact for it too.
    let text = COLUMN.replace(
        "g1 = 0.25",
        &format!("friction_modulus = {}\nfriction_yield = {}\ng1 = 0.25", FRICTION.0, FRICTION.1),
    );
    let x = column_motion(&text);
    let amplitude = x.iter().fold(0.0f64, |m, v| m.max((v - x[0]).abs()));
    let friction =
        seatdyn_fe::Friction::new(vec![seatdyn_fe::FrictionTerm { modulus: FRICTION.0, yield_stress: FRICTION.1 }])
            .unwrap();
    let worst = largest_difference_from_fe(&x, Some(friction));
    assert!(worst < 2e-3 * amplitude, "largest difference {worst:e} m of {amplitude:e} m");
    // The network matters: without it the column moves measurably differently.
    let plain = column_motion(COLUMN);
    let effect = x.iter().zip(&plain).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(effect > 20.0 * worst, "friction changes the motion by {effect:e} m only");
}

fn column_motion(text: &str) -> Vec<f64> {
    let model = Model::parse("column.toml", text, Path::new(".")).unwrap();
    let mut prep = prepare(&model, &RunOptions::default()).unwrap();
    let out = prep.run(&mut |_| {}).unwrap();
    assert_eq!(out.fs, 512.0);
    out.channel("indenter.x").unwrap()
}

/// Runs the FE block (with `friction` beside the foam) relaxed under the weight, then
/// through the same platform motion as the column, and returns the largest difference
/// from the column's indenter displacement `x`, m.
fn largest_difference_from_fe(x: &[f64], friction: Option<seatdyn_fe::Friction>) -> f64 {
    let (foam, prony) = seatdyn_fe::testing::study_foam();
    let mut c = Cushion::new(&block(0.2, 0.2, 0.08, 0.04).unwrap(), foam, prony, Support::Glued, Analysis::QuasiStatic)
        .unwrap();
    if let Some(f) = friction {
        c.set_friction(f);
    }
    for k in 1..=6 {
        // Four load steps, then two holds: the ramp's viscous overstress relaxes (each
        // step of length dt leaves a fraction tau/dt of its increment's overstress).
        c.step(20.0, 0.0, Indenter::Force(MASS * G * k.min(4) as f64 / 4.0)).unwrap();
    }
    let w0 = c.plate_position();
    // The column model starts from its static equilibrium too.
    assert!((x[0] - w0).abs() < 1e-9, "static deflection: column {} m, FE {w0} m", x[0]);
    c.set_rig(PlateRig { mass: MASS, stiffness: 0.0, neutral: w0 });
    let per_sample = 16;
    let h = 1.0 / (512.0 * per_sample as f64);
    let w = 2.0 * std::f64::consts::PI * 3.0;
    let mut worst: f64 = 0.0;
    for (k, xk) in x.iter().enumerate().skip(1) {
        for j in 1..=per_sample {
            let t = ((k - 1) * per_sample + j) as f64 * h;
            c.step(h, 0.002 * (w * t).sin(), Indenter::Force(MASS * G)).unwrap();
        }
        worst = worst.max((c.plate_position() - xk).abs());
    }
    worst
}

/// The source's eq. (1) is MARC's Ogden form (mu_MARC = 2 mu / alpha): the column
/// written that way, with `convention = "marc"`, runs exactly as the Abaqus-form file;
/// a MARC term with mu alpha <= 0 is refused at its line.
#[test]
fn a_marc_form_column_runs_as_its_abaqus_form() {
    let abaqus = Model::parse("abaqus.toml", COLUMN, Path::new(".")).unwrap();
    let marc_text = COLUMN
        .replace(
            "mu1 = { value = 7.0, unit = \"kPa\" }",
            "convention = \"marc\"\nmu1 = { value = 3.5, unit = \"kPa\" }",
        )
        .replace("mu2 = 1500.0", "mu2 = -1500.0");
    assert_ne!(marc_text, COLUMN);
    let marc = Model::parse("marc.toml", &marc_text, Path::new(".")).unwrap();
    let run = |m: &Model| {
        let mut p = prepare(m, &RunOptions { duration: Some(0.5), ..RunOptions::default() }).unwrap();
        p.run(&mut |_| {}).unwrap().channel("indenter.x").unwrap()
    };
    assert_eq!(run(&abaqus), run(&marc));
    let bad = marc_text.replace("mu2 = -1500.0", "mu2 = 1500.0");
    let e = Model::parse("bad.toml", &bad, Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("bad.toml:") && e.contains("mu2") && e.contains("MARC"), "{e}");
}
