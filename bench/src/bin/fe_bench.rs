//! FE cushion benchmarks (study 2), on a 0.40 × 0.40 × 0.08 m block:
//! `fe_bench preload [SIZE]`: the static 600 N preload (element size 0.0125 m gives
//! 36 864 tet4, as the study's 37 152);
//! `fe_bench dynamic SIZE [DURATION]`: one dynamic-stiffness run (600 N, 0.5 m/s²
//! r.m.s., 256 samples/s, co-simulated with the held indenter), and where the time goes.
//! The foam is seatdyn_fe::testing::study_foam, without friction networks: the case
//! the figures in BENCHMARKS.md have been measured on since issue 6;
//! `fe_bench study SIZE [DURATION]`: the same case with everything else from
//! `studies/cushion-dynamic-stiffness.toml` (its foam, Prony terms, friction networks,
//! rig and tolerances), on a block of element size SIZE;
//! `fe_bench convergence block|seat [DURATION]`: mesh convergence, the study's case on
//! element sizes 0.025 m (4 608 tet4) and 0.0125 m (36 864 tet4), and the largest
//! relative difference of |K| over 2-20 Hz; `seat` is a contoured cushion (bolster and
//! front roll) whose field is not homogeneous, `block` the study's block, whose glued,
//! zero-Poisson field is homogeneous on any mesh.

use seatdyn::fe_rig::{load_setup, run_case, Case, CaseResult, Setup};
use seatdyn_cosim::Scheme;
use seatdyn_fe::mesh::{block, seat_cushion, Mesh};
use seatdyn_fe::testing::study_foam;
use seatdyn_fe::{Analysis, Cushion, Indenter, Prony, Support};
use seatdyn_studies::cushion_stiffness::{modulus_deviation, FIT_BAND};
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

fn benchmark_setup(size: f64, duration: f64) -> Setup {
    let (foam, prony) = study_foam();
    Setup {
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
    }
}

/// The study file's setup on `mesh`, for `duration` s.
fn study_setup(mesh: Mesh, duration: f64) -> Setup {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../studies/cushion-dynamic-stiffness.toml");
    let mut setup = load_setup(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    setup.mesh = mesh;
    setup.duration = duration;
    setup
}

/// The study's block, or a contoured seat cushion of the same footprint: 55 mm at the
/// centre, bolsters 15 mm higher at the sides, a 5 mm front roll (75 mm at most, so
/// both shapes have the same number of element layers).
fn shape(name: &str, size: f64) -> Mesh {
    match name {
        "seat" => seat_cushion(0.4, 0.4, 0.055, 0.015, 0.005, size),
        _ => block(0.4, 0.4, 0.08, size),
    }
    .expect("mesh")
}

fn convergence(name: &str, duration: f64) {
    let coarse = dynamic(&study_setup(shape(name, 0.025), duration));
    let fine = dynamic(&study_setup(shape(name, 0.0125), duration));
    println!(
        "fe_convergence_{name} static deflection {:.3} mm (4.6k) vs {:.3} mm (37k); largest |K| difference over {}-{} Hz {:.3} %",
        1e3 * coarse.deflection,
        1e3 * fine.deflection,
        FIT_BAND.0,
        FIT_BAND.1,
        100.0 * modulus_deviation(&coarse, &fine, FIT_BAND)
    );
}

fn dynamic(setup: &Setup) -> CaseResult {
    let duration = setup.duration;
    let n = setup.mesh.tets.len();
    let r = run_case(setup, Case { preload: 600.0, magnitude: 0.5 }).expect("run");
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
    r
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let num = |i: usize, d: f64| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    match args.get(1).map(String::as_str) {
        Some("dynamic") => drop(dynamic(&benchmark_setup(num(2, 0.025), num(3, 60.0)))),
        Some("study") => drop(dynamic(&study_setup(shape("block", num(2, 0.025)), num(3, 60.0)))),
        Some("convergence") => convergence(args.get(2).map_or("seat", String::as_str), num(3, 60.0)),
        _ => preload(num(2, 0.0125)),
    }
}
