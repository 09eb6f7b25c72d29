//! FE cushion benchmark: the static 600 N preload of a cushion block meshed with about
//! 37 000 linear tetrahedra (study 2 used 37 152), quasi-static Newton with load steps.

use seatdyn_fe::mesh::block;
use seatdyn_fe::{Analysis, Cushion, Hyperfoam, Indenter, OgdenTerm, Prony, Support};
use std::time::Instant;

fn main() {
    let size: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(0.0125);
    let t0 = Instant::now();
    let mesh = block(0.4, 0.4, 0.08, size).expect("mesh");
    let foam = Hyperfoam::new(vec![
        OgdenTerm { mu: 6.0e3, alpha: 6.0, beta: 0.0 },
        OgdenTerm { mu: 1.5e3, alpha: -2.0, beta: 0.0 },
    ])
    .expect("foam");
    let mut c = Cushion::new(&mesh, foam, Prony::default(), Support::Glued, Analysis::QuasiStatic).expect("cushion");
    let setup = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut iterations = 0;
    let steps = 4;
    for k in 1..=steps {
        let r = c.step(1.0, 0.0, Indenter::Force(600.0 * k as f64 / steps as f64)).expect("preload step");
        iterations += r.iterations;
    }
    let solve = t1.elapsed().as_secs_f64();
    let tm = c.timing();
    println!("fe_preload_elements {}", c.elements());
    println!("fe_preload_unknowns {}", c.unknowns());
    println!("fe_preload_nonzeros {}", c.nonzeros());
    println!("fe_preload_setup_s {setup:.3}");
    println!("fe_preload_solve_s {solve:.3} ({steps} load steps, {iterations} Newton iterations; assembly {:.3} s, factorization+solve {:.3} s)", tm.assembly, tm.solve);
    println!("fe_preload_deflection_mm {:.3}", -1e3 * c.plate_position());
}
