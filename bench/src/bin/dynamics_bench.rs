//! Timings of the dynamics kernels, printed as `name seconds (result)`: the Lorenz
//! largest exponent to +-0.01 (1000 s averaged after a 50 s transient). Best of three.

use seatdyn_dynamics::lyapunov::{spectrum, LyapunovSettings};
use seatdyn_solve::{OdeSystem, Switching};
use std::time::Instant;

struct Lorenz;
impl OdeSystem for Lorenz {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = 10.0 * (y[1] - y[0]);
        d[1] = y[0] * (28.0 - y[2]) - y[1];
        d[2] = y[0] * y[1] - 8.0 / 3.0 * y[2];
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[-10.0, 10.0, 0.0, 28.0 - y[2], -1.0, -y[0], y[1], y[0], -8.0 / 3.0]);
    }
}
impl Switching for Lorenz {}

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
