//! FE cushion benchmarks (study 2), on a 0.40 × 0.40 × 0.08 m block:
//! `fe_bench preload [SIZE]`: the static 600 N preload (element size 0.0125 m gives
//! 36 864 tet4, as the study's 37 152);
//! `fe_bench dynamic SIZE [DURATION]`: one dynamic-stiffness run (600 N, 0.5 m/s²
//! r.m.s., 256 samples/s, co-simulated with the held indenter), and where the time goes.
//! The foam is seatdyn_fe::testing::study_foam, without friction networks: the case
//! the figures in BENCHMARKS.md have been measured on since issue 6.

use seatdyn::studies::cushion_stiffness::{run_case, Case, Setup};
use seatdyn_cosim::Scheme;
use seatdyn_fe::mesh::block;
use seatdyn_fe::testing::study_foam;
use seatdyn_fe::{Analysis, Cushion, Indenter, Prony, Support};
use std::time::Instant;

fn preload(size: f64) {
    let t0 = Instant::now();
    let mesh = block(0.4, 0.4, 0.08, size).expect("mesh");
    let mut c =
        Cushion::new(&mesh, study_foam().0, Prony::default(), Support::Glued, Analysis::QuasiStatic).expect("cushion");
    let setup = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let (mut iterations, mut factorizations) = (0, 0);
    let steps = 4;
    for k in 1..=steps {
        let r = c.step(1.0, 0.0, Indenter::Force(600.0 * k as f64 / steps as f64)).expect("preload step");
        iterations += r.iterations;
        factorizations += r.factorizations;
    }
    let solve = t1.elapsed().as_secs_f64();
    let tm = c.timing();
    println!("fe_preload_elements {} unknowns {} nonzeros {}", c.elements(), c.unknowns(), c.nonzeros());
    println!("fe_preload_setup_s {setup:.3}");
    println!(
        "fe_preload_solve_s {solve:.3} ({steps} load steps, {iterations} Newton iterations, {factorizations} factorizations; assembly {:.3} s, factorization+solves {:.3} s)",
        tm.assembly, tm.solve
    );
    println!("fe_preload_deflection_mm {:.3}", -1e3 * c.plate_position());
}

fn dynamic(size: f64, duration: f64) {
    let (foam, prony) = study_foam();
    let setup = Setup {
        mesh: block(0.4, 0.4, 0.08, size).expect("mesh"),
        foam,
        prony,
        friction: seatdyn_fe::Friction::default(),
        sprung: None,
        preload_steps: 8,
        preload_step_time: 5.0,
        duration,
        fade_in: 2.0,
        fs: 256.0,
        band: (0.5, 25.0),
        seed: 1,
        scheme: Scheme::GaussSeidel,
        extrapolation: 2,
        fe_substeps: 1,
        rtol: 1e-7,
        nperseg: 1024,
    };
    let n = setup.mesh.tets.len();
    let r = run_case(&setup, Case { preload: 600.0, magnitude: 0.5 }).expect("run");
    println!("fe_dynamic_elements {n}");
    println!(
        "fe_dynamic_s {:.1} ({duration} s at 256 samples/s: {} steps, {} Newton iterations, {} factorizations; assembly {:.1} s, factorization+solves {:.1} s)",
        r.seconds,
        r.force.len(),
        r.newton_iterations,
        r.factorizations,
        r.assembly_s,
        r.solve_s
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let num = |i: usize, d: f64| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    match args.get(1).map(String::as_str) {
        Some("dynamic") => dynamic(num(2, 0.025), num(3, 60.0)),
        _ => preload(num(2, 0.0125)),
    }
}
