//! The 0-1 test for chaos on forced oscillators, sampled once per forcing period.
//! References: the double-well Duffing x'' + 0.3 x' - x + x^3 = g cos(1.2 t) is
//! chaotic at g = 0.5 and period 1 at g = 0.2 (Guckenheimer and Holmes, section 2.2);
//! Ueda's oscillator x'' + 0.05 x' + x^3 = 7.5 cos t is chaotic (Ueda, 1979); the
//! Duffing is period 4 at g = 0.289, between its second and third period doublings
//! (0.28669 and 0.29109, tests/continuation.rs against scipy). K near 1 for chaos, near 0
//! for the periodic orbits and for a quasi-periodic signal (two incommensurate
//! frequencies, as on a torus).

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

/// The section's x over 2000 periods after 200, from `(x0, 0)`.
fn section(mut sys: Forced, x0: f64) -> Vec<f64> {
    let period = 2.0 * std::f64::consts::PI / sys.w;
    let s = stroboscopic(&mut sys, 0.0, &[x0, 0.0], period, 200, 2000, 0.0, &Integration::default()).unwrap();
    s.points.iter().map(|p| p[0]).collect()
}

fn k_of(sys: Forced) -> f64 {
    zero_one_k(&section(sys, 0.1), &ZeroOneSettings::default()).unwrap()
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

#[test]
fn period_four_and_quasi_periodic_give_k_near_zero() {
    use seatdyn_dynamics::classify::period_of;
    let x = section(Forced { delta: 0.3, alpha: -1.0, g: 0.289, w: 1.2 }, 1.0);
    assert_eq!(period_of(&x, 16, 1e-6), Some(4), "the Duffing at g = 0.289 should be period 4");
    let k4 = zero_one_k(&x, &ZeroOneSettings::default()).unwrap();
    assert!(k4.abs() < 0.1, "period 4: K = {k4}");
    let golden = (5f64.sqrt() - 1.0) / 2.0;
    let q: Vec<f64> = (0..2000)
        .map(|j| {
            (2.0 * std::f64::consts::PI * golden * j as f64).cos() + 0.5 * (0.2 * std::f64::consts::PI * j as f64).sin()
        })
        .collect();
    let kq = zero_one_k(&q, &ZeroOneSettings::default()).unwrap();
    assert!(kq.abs() < 0.1, "quasi-periodic: K = {kq}");
}
