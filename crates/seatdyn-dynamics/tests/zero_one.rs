//! The 0-1 test for chaos on forced oscillators, sampled once per forcing period.
//! References: the double-well Duffing x'' + 0.3 x' - x + x^3 = g cos(1.2 t) is
//! chaotic at g = 0.5 and period 1 at g = 0.2 (Guckenheimer and Holmes, section 2.2);
//! Ueda's oscillator x'' + 0.05 x' + x^3 = 7.5 cos t is chaotic (Ueda, 1979). K near 1
//! for chaos, near 0 for the periodic orbit.

use seatdyn_dynamics::poincare::{stroboscopic, Integration};
use seatdyn_dynamics::zero_one::{zero_one_k, ZeroOneSettings};
use seatdyn_solve::{OdeSystem, Switching};

/// x'' + delta x' + alpha x + x^3 = g cos(w t).
struct Forced {
    delta: f64,
    alpha: f64,
    g: f64,
    w: f64,
}

impl OdeSystem for Forced {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -self.delta * y[1] - self.alpha * y[0] - y[0].powi(3) + self.g * (self.w * t).cos();
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[0.0, 1.0, -self.alpha - 3.0 * y[0] * y[0], -self.delta]);
    }
}

impl Switching for Forced {}

fn k_of(mut sys: Forced) -> f64 {
    let period = 2.0 * std::f64::consts::PI / sys.w;
    let s = stroboscopic(&mut sys, 0.0, &[0.1, 0.0], period, 200, 2000, 0.0, &Integration::default()).unwrap();
    let x: Vec<f64> = s.points.iter().map(|p| p[0]).collect();
    zero_one_k(&x, &ZeroOneSettings::default()).unwrap()
}

#[test]
fn forced_oscillators_chaotic_and_periodic() {
    let chaotic = k_of(Forced { delta: 0.3, alpha: -1.0, g: 0.5, w: 1.2 });
    assert!(chaotic > 0.9, "Duffing g = 0.5: K = {chaotic}");
    let ueda = k_of(Forced { delta: 0.05, alpha: 0.0, g: 7.5, w: 1.0 });
    assert!(ueda > 0.9, "Ueda: K = {ueda}");
    let period1 = k_of(Forced { delta: 0.3, alpha: -1.0, g: 0.2, w: 1.2 });
    assert!(period1.abs() < 0.1, "Duffing g = 0.2: K = {period1}");
}
