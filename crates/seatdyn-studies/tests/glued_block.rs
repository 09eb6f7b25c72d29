//! The glued block reduced to one dimension (seatdyn_studies::glued_block) against
//! the FE co-simulation it reduces: a glued block with beta = 0 and friction networks
//! deforms homogeneously, so on the platform record the FE run used, the reduced
//! model's indenter force must equal the FE's at every sample, to the Newton
//! tolerance, with Prony terms and slipping friction networks.

use seatdyn::fe_rig::{run_case, Case, Setup};
use seatdyn_cosim::Scheme;
use seatdyn_fe::mesh::block;
use seatdyn_fe::{Friction, FrictionTerm, Hyperfoam, OgdenTerm, Prony, PronyTerm};
use seatdyn_studies::glued_block::{run, Block, Material, Schedule};

#[test]
fn reduced_block_equals_the_fe_block_sample_by_sample() {
    let (l, h) = (0.4, 0.08);
    let foam = Hyperfoam::new(vec![
        OgdenTerm { mu: 8.0e3, alpha: 2.0, beta: 0.0 },
        OgdenTerm { mu: 200.0, alpha: -1.0, beta: 0.0 },
    ])
    .unwrap();
    let prony = Prony::new(vec![PronyTerm { g: 0.25, tau: 0.02 }, PronyTerm { g: 0.15, tau: 0.2 }]).unwrap();
    let friction = Friction::new(vec![
        FrictionTerm { modulus: 1.0e4, yield_stress: 60.0 },
        FrictionTerm { modulus: 1.0e4, yield_stress: 400.0 },
    ])
    .unwrap();
    let setup = Setup {
        mesh: block(l, l, h, 0.08).unwrap(),
        foam: foam.clone(),
        prony: prony.clone(),
        friction: friction.clone(),
        sprung: None,
        preload_steps: 4,
        preload_step_time: 5.0,
        duration: 12.0,
        fade_in: 2.0,
        fs: 256.0,
        band: (0.5, 25.0),
        seed: 5,
        scheme: Scheme::GaussSeidel,
        extrapolation: 2,
        fe_substeps: 1,
        rtol: 1e-11,
        nperseg: 1024,
    };
    let fe = run_case(&setup, Case { preload: 600.0, magnitude: 0.5 }).unwrap();
    let material = Material { foam, prony, friction };
    let schedule = Schedule { preload_steps: 4, preload_step_time: 5.0, fs: 256.0 };
    let (deflection, force) =
        run(&material, Block { area: l * l, thickness: h }, &schedule, 600.0, &fe.platform).unwrap();
    assert!((deflection - fe.deflection).abs() < 1e-9 * h, "static deflection {deflection} vs FE {}", fe.deflection);
    assert_eq!(force.len(), fe.force.len());
    let range = fe.force.iter().fold(0.0f64, |m, f| m.max((f - 600.0).abs()));
    let worst = force.iter().zip(&fe.force).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst < 1e-6 * range, "largest force difference {worst:e} N of a {range} N swing");
}
