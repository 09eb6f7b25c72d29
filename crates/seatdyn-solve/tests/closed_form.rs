//! Integrators against closed-form solutions.

#![allow(clippy::needless_range_loop)]

use seatdyn_solve::{integrate, Direction, Method, OdeSystem, Options, Stats, Stop};

const METHODS: [Method; 3] = [Method::Dopri5, Method::Dop853, Method::Radau5];

/// Damped oscillator x'' + 2 z w x' + w^2 x = 0.
struct Oscillator {
    w: f64,
    z: f64,
}

impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -2.0 * self.z * self.w * y[1] - self.w * self.w * y[0];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[0.0, 1.0, -self.w * self.w, -2.0 * self.z * self.w]);
    }
}

/// Closed form for x(0) = 1, x'(0) = 0, underdamped.
fn oscillator_exact(o: &Oscillator, t: f64) -> f64 {
    let wd = o.w * (1.0 - o.z * o.z).sqrt();
    let s = o.z * o.w;
    (-s * t).exp() * ((wd * t).cos() + s / wd * (wd * t).sin())
}

/// Reference: closed-form free response of a damped oscillator; checked at the
/// end point and through the dense output at 500 interior points.
#[test]
fn damped_oscillator_matches_closed_form_with_dense_output() {
    let o = Oscillator { w: 2.0 * std::f64::consts::PI * 1.5, z: 0.05 };
    for m in METHODS {
        let opts = Options { rtol: 1e-12, atol: 1e-14, ..Options::default() };
        let mut y = vec![1.0, 0.0];
        let mut t = 0.0;
        let mut h = 0.0;
        let mut stats = Stats::default();
        let mut worst: f64 = 0.0;
        let mut buf = [0.0; 2];
        let samples: Vec<f64> = (0..=500).map(|k| k as f64 * 0.01).collect();
        let mut next = 0;
        let stop = integrate(&o, m, &mut t, &mut y, 5.0, &opts, &mut h, &mut stats, |d| {
            while next < samples.len() && samples[next] <= d.t1() {
                d.eval(samples[next], &mut buf);
                worst = worst.max((buf[0] - oscillator_exact(&o, samples[next])).abs());
                next += 1;
            }
        })
        .unwrap();
        assert_eq!(stop, Stop::Reached);
        assert_eq!(next, samples.len(), "{m:?}: every sample visited");
        assert!((t - 5.0).abs() < 1e-15);
        assert!((y[0] - oscillator_exact(&o, 5.0)).abs() < 1e-9, "{m:?} end {}", y[0]);
        // Dense output of DOPRI5 is 4th order: looser, but far inside 1e-8 here.
        assert!(worst < 1e-8, "{m:?}: dense-output error {worst:e}");
        assert!(stats.steps_accepted > 0 && stats.rhs_evals > 0);
    }
}

/// Reference: achieved accuracy must follow the requested tolerance (error falls by
/// at least 10x when rtol falls by 1000x) — a tolerance-tracking check that an
/// implicit solver with a broken error estimate fails.
#[test]
fn error_tracks_tolerance() {
    let o = Oscillator { w: 3.0, z: 0.1 };
    for m in METHODS {
        let mut errs = vec![];
        for rtol in [1e-5, 1e-8] {
            let opts = Options { rtol, atol: rtol * 1e-3, ..Options::default() };
            let mut y = vec![1.0, 0.0];
            let (mut t, mut h, mut s) = (0.0, 0.0, Stats::default());
            integrate(&o, m, &mut t, &mut y, 10.0, &opts, &mut h, &mut s, |_| {}).unwrap();
            errs.push((y[0] - oscillator_exact(&o, 10.0)).abs());
        }
        assert!(errs[1] < errs[0] / 10.0, "{m:?}: {errs:?}");
        assert!(errs[0] < 1e-3, "{m:?}: {errs:?}");
    }
}

/// A stiff linear system y' = diag(-1, -1e5) y with closed form exp(-t), exp(-1e5 t).
struct StiffDiag;
impl OdeSystem for StiffDiag {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = -y[0];
        d[1] = -1e5 * y[1];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[-1.0, 0.0, 0.0, -1e5]);
    }
}

/// Reference: closed form; Radau IIA must take few steps (L-stability) where an
/// explicit method is limited by the fast mode.
#[test]
fn radau_handles_stiffness() {
    let opts = Options { rtol: 1e-8, atol: 1e-12, ..Options::default() };
    let mut steps = vec![];
    for m in [Method::Radau5, Method::Dopri5] {
        let mut y = vec![1.0, 1.0];
        let (mut t, mut h, mut s) = (0.0, 0.0, Stats::default());
        integrate(&StiffDiag, m, &mut t, &mut y, 10.0, &opts, &mut h, &mut s, |_| {}).unwrap();
        assert!((y[0] - (-10f64).exp()).abs() < 1e-9, "{m:?} {}", y[0]);
        assert!(y[1].abs() < 1e-10);
        steps.push(s.steps_accepted + s.steps_rejected);
    }
    assert!(steps[0] * 20 < steps[1], "radau {} vs dopri5 {}", steps[0], steps[1]);
}

/// Free fall y'' = -g from height 1 with an event at y = 0 (falling).
struct Fall;
impl OdeSystem for Fall {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -9.81;
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[0.0, 1.0, 0.0, 0.0]);
    }
    fn n_events(&self) -> usize {
        2
    }
    fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0];
        g[1] = y[0] - 2.0; // never reached
    }
    fn event_direction(&self, i: usize) -> Direction {
        if i == 0 {
            Direction::Falling
        } else {
            Direction::Rising
        }
    }
}

/// Reference: impact time sqrt(2 h / g) and velocity -sqrt(2 g h) in closed form.
#[test]
fn event_located_on_dense_output() {
    for m in METHODS {
        let opts = Options { rtol: 1e-10, atol: 1e-12, ..Options::default() };
        let mut y = vec![1.0, 0.0];
        let (mut t, mut h, mut s) = (0.0, 0.0, Stats::default());
        let stop = integrate(&Fall, m, &mut t, &mut y, 5.0, &opts, &mut h, &mut s, |_| {}).unwrap();
        assert_eq!(stop, Stop::Event { index: 0 });
        let te = (2.0 / 9.81f64).sqrt();
        assert!((t - te).abs() < 1e-12, "{m:?}: {t} vs {te}");
        assert!((y[1] + (2.0 * 9.81f64).sqrt()).abs() < 1e-10);
    }
}

/// An interval shorter than the floating-point resolution of t (a communication point
/// reached by rounding) is finished, not refused: t lands on the end and the state
/// moves by its derivative times the interval.
#[test]
fn an_interval_below_the_resolution_of_t_is_finished() {
    let o = Oscillator { w: 10.0, z: 0.05 };
    for method in METHODS {
        let mut t = 1.0f64;
        let t_end = f64::from_bits(1.0f64.to_bits() + 2);
        let mut y = [0.3, -2.0];
        let (mut h, mut st) = (0.0, Stats::default());
        integrate(&o, method, &mut t, &mut y, t_end, &Options::default(), &mut h, &mut st, |_| {}).unwrap();
        assert_eq!(t, t_end, "{method:?}");
        assert!((y[0] - 0.3).abs() < 1e-14 && (y[1] + 2.0).abs() < 1e-12, "{method:?}: {y:?}");
    }
}

/// A mass falling under gravity g until x = 0, then braked by a damper c as well
/// (x'' = -g - c x' for x < 0): its acceleration jumps by c |v| (about 2000 m/s² here)
/// at the crossing.
struct Brake {
    c: f64,
    g: f64,
}

impl OdeSystem for Brake {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -self.g - if y[0] < 0.0 { self.c * y[1] } else { 0.0 };
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[0.0, 1.0, 0.0, if y[0] < 0.0 { -self.c } else { 0.0 }]);
    }
    fn n_events(&self) -> usize {
        1
    }
    fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0];
    }
}

/// The jump met at t = 100 s, where the resolution of t (1.4e-14 s) is coarser than
/// atol / jump (5e-16 s): the crossing is located to 1e-12 s and passed, and the state
/// after it matches the closed form: crossing at s_c with x0 + v0 s_c - g s_c^2 / 2 = 0,
/// v_c = v0 - g s_c, then v = (v_c + g/c) exp(-c s) - g/c,
/// x = (v_c + g/c) (1 - exp(-c s)) / c - g s / c. (The stall this guards against, steps
/// shrinking towards a crossing closer than the resolution, is reproduced on study 4's
/// contact model in seatdyn-model's tests/contact.rs.)
#[test]
fn a_jump_of_the_field_far_from_t0_is_crossed() {
    let (c, g, v0, x0, t0): (f64, f64, f64, f64, f64) = (8000.0, 9.81, -0.2468, 1.234567e-3, 100.0);
    let s_c = (v0 + (v0 * v0 + 2.0 * g * x0).sqrt()) / g;
    let (t_c, v_c) = (t0 + s_c, v0 - g * s_c);
    for m in METHODS {
        let opts = Options { rtol: 1e-9, atol: 1e-12, ..Options::default() };
        let sys = Brake { c, g };
        let mut y = vec![x0, v0];
        let (mut t, mut h, mut st) = (t0, 0.0, Stats::default());
        let stop = integrate(&sys, m, &mut t, &mut y, t0 + 1.0, &opts, &mut h, &mut st, |_| {}).unwrap();
        assert_eq!(stop, Stop::Event { index: 0 }, "{m:?}");
        assert!((t - t_c).abs() < 1e-12, "{m:?}: crossing at {t}, exact {t_c}");
        let t_end = t_c + 5e-4;
        let stop = integrate(&sys, m, &mut t, &mut y, t_end, &opts, &mut h, &mut st, |_| {}).unwrap();
        assert_eq!(stop, Stop::Reached, "{m:?}");
        let (s, a) = (t_end - t_c, v_c + g / c);
        let e = (-c * s).exp();
        let (x, v) = (a * (1.0 - e) / c - g * s / c, a * e - g / c);
        assert!((y[0] - x).abs() < 1e-10 && (y[1] - v).abs() < 1e-7 * v0.abs(), "{m:?}: {y:?} against {x}, {v}");
    }
}
