//! Timings of the dynamics kernels, printed as `name seconds (result)`: the Lorenz
//! largest exponent to +-0.01 (1000 s averaged after a 50 s transient), and the first
//! period doubling of the double-well Duffing located by continuation to 1e-6 (from
//! the settled period-1 orbit at g = 0.25; scipy's extended-system value 0.2655817861,
//! crates/seatdyn-dynamics/tests/fixtures/continuation_reference.py). Best of three.

use seatdyn_dynamics::continuation::{continue_orbit, BifurcationKind, ContinuationSettings};
use seatdyn_dynamics::lyapunov::{spectrum, LyapunovSettings};
use seatdyn_dynamics::poincare::{stroboscopic, Integration};
use seatdyn_dynamics::reference::Lorenz;
use seatdyn_dynamics::DynamicsError;
use seatdyn_solve::{OdeSystem, Switching};
use std::time::Instant;

/// x'' + 0.3 x' - x + x^3 = g cos(1.2 t).
struct DoubleWell(f64);
impl OdeSystem for DoubleWell {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -0.3 * y[1] + y[0] - y[0].powi(3) + self.0 * (1.2 * t).cos();
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[0.0, 1.0, 1.0 - 3.0 * y[0] * y[0], -0.3]);
    }
}
impl Switching for DoubleWell {}

fn locate_period_doubling() {
    let period = 2.0 * std::f64::consts::PI / 1.2;
    let build =
        |g: f64| -> Result<(DoubleWell, Vec<f64>, f64), DynamicsError> { Ok((DoubleWell(g), vec![1.0, 0.0], period)) };
    let guess = stroboscopic(&mut DoubleWell(0.25), 0.0, &[1.0, 0.0], period, 300, 1, 0.0, &Integration::default())
        .expect("settled")
        .final_state;
    let s = ContinuationSettings { ds: 0.005, ds_max: 0.01, locate_tol: 1e-8, ..Default::default() };
    let mut best = f64::INFINITY;
    let mut g = 0.0;
    for _ in 0..3 {
        let t = Instant::now();
        let c = continue_orbit(&build, &guess, 1, 0.25, 0.27, &s).expect("continuation");
        best = best.min(t.elapsed().as_secs_f64());
        g = c.bifurcations.iter().find(|b| b.kind == BifurcationKind::PeriodDoubling).expect("a doubling").parameter;
    }
    println!(
        "duffing_period_doubling_located {best:.4}  (g = {g:.10}, scipy 0.2655817861, difference {:.1e})",
        g - 0.265_581_786_055_616
    );
}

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
    locate_period_doubling();
}
