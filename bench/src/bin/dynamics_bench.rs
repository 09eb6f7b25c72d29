//! Timings of the dynamics kernels, printed as `name seconds (result)`: the Lorenz
//! largest exponent to +-0.01 (1000 s averaged after a 50 s transient). Best of three.

use seatdyn_dynamics::lyapunov::{spectrum, LyapunovSettings};
use seatdyn_dynamics::reference::Lorenz;
use std::time::Instant;

fn main() {
    let s = LyapunovSettings {
        exponents: 1,
        transient: 50.0,
        duration: 1000.0,
        renormalize: 1.0,
        rtol: 1e-8,
        atol: 1e-10,
        ..Default::default()
    };
    let mut best = f64::INFINITY;
    let mut l = 0.0;
    for _ in 0..3 {
        let t = Instant::now();
        l = spectrum(&mut Lorenz, 0.0, &[1.0, 1.0, 20.0], &s).expect("lorenz").exponents[0];
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("lorenz_largest_exponent_1000s {best:.4}  (lambda1 {l:.4}, published 0.906)");
}
