//! The dual mass oscillator of the OMSimulator test suite: the
//! co-simulated solution converges to the monolithic one, and the coupling error
//! falls as H^1, H^2, H^3 for constant, linear and quadratic extrapolation.

use seatdyn_cosim::ode::{InputOde, OdeSubsystem};
use seatdyn_cosim::{run, Scheme, Settings};
use seatdyn_solve::{integrate, Method, OdeSystem, Options, Stats};

const M1: f64 = 1.0;
const M2: f64 = 1.0;
const K1: f64 = 10.0;
const C1: f64 = 0.2;
const K2: f64 = 10.0;
const C2: f64 = 0.5;
const K3: f64 = 20.0;
const C3: f64 = 0.3;

/// Input F, outputs x1, v1.
struct Mass1;
impl InputOde for Mass1 {
    fn dim(&self) -> usize {
        2
    }
    fn n_inputs(&self) -> usize {
        1
    }
    fn n_outputs(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], u: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = (-K1 * y[0] - C1 * y[1] + u[0]) / M1;
    }
    fn outputs(&self, _t: f64, y: &[f64], _u: &[f64], out: &mut [f64]) {
        out.copy_from_slice(y);
    }
}

/// Inputs x1, v1, output F.
struct Mass2;
impl InputOde for Mass2 {
    fn dim(&self) -> usize {
        2
    }
    fn n_inputs(&self) -> usize {
        2
    }
    fn n_outputs(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, y: &[f64], u: &[f64], d: &mut [f64]) {
        let f = K2 * (y[0] - u[0]) + C2 * (y[1] - u[1]);
        d[0] = y[1];
        d[1] = (-K3 * y[0] - C3 * y[1] - f) / M2;
    }
    fn outputs(&self, _t: f64, y: &[f64], u: &[f64], out: &mut [f64]) {
        out[0] = K2 * (y[0] - u[0]) + C2 * (y[1] - u[1]);
    }
}

struct Monolithic;
impl OdeSystem for Monolithic {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        let f = K2 * (y[2] - y[0]) + C2 * (y[3] - y[1]);
        d[0] = y[1];
        d[1] = (-K1 * y[0] - C1 * y[1] + f) / M1;
        d[2] = y[3];
        d[3] = (-K3 * y[2] - C3 * y[3] - f) / M2;
    }
    fn jacobian(&self, _t: f64, _y: &[f64], _j: &mut [f64]) {
        unreachable!("explicit method")
    }
}

fn tight() -> Options {
    Options { rtol: 1e-12, atol: 1e-14, ..Options::default() }
}

const T_END: f64 = 10.0;

fn monolithic_end() -> [f64; 4] {
    let mut y = [0.0, 0.0, 0.5, 0.0];
    let (mut t, mut h, mut st) = (0.0, 0.0, Stats::default());
    integrate(&Monolithic, Method::Dop853, &mut t, &mut y, T_END, &tight(), &mut h, &mut st, |_| {}).unwrap();
    y
}

/// (max coupling error on t in [1, T], |x1 - x1_mono| at T).
fn cosim(scheme: Scheme, degree: usize, step: f64) -> (f64, f64) {
    let x2_0 = 0.5;
    let mut a = OdeSubsystem::new(Mass1, 0.0, vec![0.0, 0.0], vec![K2 * x2_0], Method::Dop853, tight());
    let mut b = OdeSubsystem::new(Mass2, 0.0, vec![x2_0, 0.0], vec![0.0, 0.0], Method::Dop853, tight());
    let log = run(&mut a, &mut b, &Settings::fixed(scheme, degree, step), T_END, |_| {}).unwrap();
    let coupling = log.iter().filter(|r| r.t >= 1.0).map(|r| r.error).fold(0.0, f64::max);
    let mono = monolithic_end();
    (coupling, (a.state()[0] - mono[0]).abs())
}

fn slope(e_coarse: f64, e_fine: f64) -> f64 {
    (e_coarse / e_fine).log2()
}

#[test]
fn coupling_error_falls_with_the_extrapolation_order() {
    for scheme in [Scheme::GaussSeidel, Scheme::Jacobi] {
        for degree in 0..=2 {
            let (c1, g1) = cosim(scheme, degree, 0.004);
            let (c2, g2) = cosim(scheme, degree, 0.002);
            let expect = degree as f64 + 1.0;
            let s = slope(c1, c2);
            assert!(
                (s - expect).abs() < 0.2,
                "{scheme:?} degree {degree}: coupling-error slope {s:.3} (errors {c1:e}, {c2:e})"
            );
            // The co-simulated solution converges to the monolithic one.
            assert!(g2 < g1 && g2 < 0.05, "{scheme:?} degree {degree}: global error {g1:e} -> {g2:e}");
        }
    }
}

/// An adaptive run with coupling-error target 1e-4 and, when given, step rejection
/// above `reject` times the target; the log and x1 at the end.
fn adaptive(reject: Option<f64>) -> (Vec<seatdyn_cosim::CouplingRecord>, f64) {
    let x2_0 = 0.5;
    let mut a = OdeSubsystem::new(Mass1, 0.0, vec![0.0, 0.0], vec![K2 * x2_0], Method::Dop853, tight());
    let mut b = OdeSubsystem::new(Mass2, 0.0, vec![x2_0, 0.0], vec![0.0, 0.0], Method::Dop853, tight());
    let settings = Settings {
        error_target: Some(TARGET),
        min_step: 1e-5,
        max_step: 0.1,
        reject_above: reject,
        ..Settings::fixed(Scheme::GaussSeidel, 1, 0.01)
    };
    let log = run(&mut a, &mut b, &settings, T_END, |_| {}).unwrap();
    assert!((log.last().unwrap().t - T_END).abs() < 1e-9);
    (log, a.state()[0])
}

const TARGET: f64 = 1e-4;

#[test]
fn adaptive_communication_step_holds_the_coupling_error_near_its_target() {
    // The step is resized after every communication from the measured coupling error
    // (which scales as H^(p+1)); the error then stays near the target, and the step
    // follows the motion instead of staying fixed.
    let (log, _) = adaptive(None);
    let late: Vec<_> = log.iter().filter(|r| r.t >= 1.0).collect();
    let worst = late.iter().map(|r| r.error).fold(0.0, f64::max);
    let mean = late.iter().map(|r| r.error).sum::<f64>() / late.len() as f64;
    // No step is rejected (no reject_above), so single steps overshoot; the mean sits
    // at the target.
    let ok = worst < 10.0 * TARGET && mean > 0.5 * TARGET && mean < 2.0 * TARGET;
    assert!(ok, "coupling error mean {mean:e}, worst {worst:e}, target {TARGET:e}");
    let (hmin, hmax) = late.iter().fold((f64::MAX, 0.0f64), |(lo, hi), r| (lo.min(r.step), hi.max(r.step)));
    assert!(hmax > 1.5 * hmin, "steps {hmin} .. {hmax}");
}

#[test]
fn rejected_steps_keep_every_coupling_error_below_the_limit() {
    // With rollback, a step whose coupling error exceeds twice the target is taken
    // again shorter: no accepted step then exceeds the limit (without it, single steps
    // overshoot up to several times the target).
    let (log, x1) = adaptive(Some(2.0));
    let worst = log.iter().filter(|r| r.step > 1.0001e-5).map(|r| r.error).fold(0.0, f64::max);
    assert!(worst <= 2.0 * TARGET, "worst accepted coupling error {worst:e}");
    // The co-simulated solution still converges to the monolithic one.
    let mono = monolithic_end();
    assert!((x1 - mono[0]).abs() < 5e-3, "{x1} vs {}", mono[0]);
}
