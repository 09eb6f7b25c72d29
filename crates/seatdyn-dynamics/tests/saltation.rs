//! The monodromy matrix through impacts: a forced mass bouncing on a damped unilateral
//! contact, whose vector field jumps on impact (the damper force appears at once). The
//! tangent dynamics with saltation matrices must equal the central finite differences
//! of the flow map itself (an independent computation: state integration and event
//! location only), and without the saltation jump they must not.

use seatdyn_dynamics::poincare::Integration;
use seatdyn_dynamics::shooting::flow;
use seatdyn_solve::{Direction, Method, OdeSystem, Switching};

/// x'' = -1 + F cos(w t) + f_c, with the contact force f_c = max(0, -(k x + c x')) while
/// x < 0 (the mass presses into the contact) and 0 above it.
#[derive(Clone)]
struct Bouncer {
    k: f64,
    c: f64,
    f: f64,
    w: f64,
    /// Whether the contact surface is reported as an event (false hides it, so the
    /// tangent crosses it without the saltation jump).
    events: bool,
}
impl Bouncer {
    fn pressing(&self, x: f64, v: f64) -> bool {
        x < 0.0 && self.k * x + self.c * v < 0.0
    }
}
impl OdeSystem for Bouncer {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        let (x, v) = (y[0], y[1]);
        let fc = if self.pressing(x, v) { -(self.k * x + self.c * v) } else { 0.0 };
        d[0] = v;
        d[1] = -1.0 + self.f * (self.w * t).cos() + fc;
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        let p = self.pressing(y[0], y[1]);
        j.copy_from_slice(&[0.0, 1.0, if p { -self.k } else { 0.0 }, if p { -self.c } else { 0.0 }]);
    }
    fn n_events(&self) -> usize {
        usize::from(self.events)
    }
    fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
        if self.events {
            g[0] = y[0];
        }
    }
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Both
    }
}
impl Switching for Bouncer {}

const INT: Integration = Integration { method: Method::Dop853, rtol: 1e-12, atol: 1e-14 };

fn map(sys: &Bouncer, x0: &[f64], period: f64) -> Vec<f64> {
    flow(&mut sys.clone(), x0, period, 1, false, &INT).unwrap().end().to_vec()
}

/// Central differences of the one-period map, row-major (step 1e-5: the error is least
/// there, about 1e-6 of the largest entry, between truncation and event-location noise).
fn finite_differences(sys: &Bouncer, x0: &[f64], period: f64) -> Vec<f64> {
    let mut m = vec![0.0; 4];
    for c in 0..2 {
        let h = 1e-5;
        let (mut a, mut b) = (x0.to_vec(), x0.to_vec());
        a[c] += h;
        b[c] -= h;
        let (pa, pb) = (map(sys, &a, period), map(sys, &b, period));
        for r in 0..2 {
            m[r * 2 + c] = (pa[r] - pb[r]) / (2.0 * h);
        }
    }
    m
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn monodromy_through_damped_impacts_matches_the_flow_maps_differences() {
    let sys = Bouncer { k: 400.0, c: 4.0, f: 1.5, w: 2.0, events: true };
    let period = 2.0 * std::f64::consts::PI / sys.w;
    // Start in flight above the contact: the period holds several impacts and lift-offs.
    let x0 = [0.3, 0.0];
    let tangent = flow(&mut sys.clone(), &x0, period, 1, true, &INT).unwrap().monodromy.unwrap();
    let fd = finite_differences(&sys, &x0, period);
    let scale = fd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(max_diff(&tangent, &fd) < 1e-5 * scale, "tangent {tangent:?} against differences {fd:?}");

    // Without the saltation jump (the surface hidden from the integrator) the tangent is
    // wrong by far more than the differences' error: the check above can fail.
    let blind = Bouncer { events: false, ..sys.clone() };
    let no_jump = flow(&mut blind.clone(), &x0, period, 1, true, &INT).unwrap().monodromy.unwrap();
    assert!(max_diff(&no_jump, &fd) > 1e-2 * scale, "no jump {no_jump:?} against differences {fd:?}");
}
