//! Lyapunov exponents, sections and regime labels on reference systems with published
//! values: Lorenz, Henon, the forced Duffing oscillator, Ueda.

use seatdyn_dynamics::classify::{classify, Regime};
use seatdyn_dynamics::lyapunov::{spectrum, LyapunovSettings};
use seatdyn_dynamics::map::{map_spectrum, Map};
use seatdyn_dynamics::orbit::{orbit_diagram, Start};
use seatdyn_dynamics::poincare::{stroboscopic, Integration};
use seatdyn_dynamics::reference::Lorenz;
use seatdyn_solve::{OdeSystem, Switching};

/// x'' + delta x' + alpha x + beta x^3 = gamma cos(w t).
#[derive(Clone)]
struct Duffing {
    delta: f64,
    alpha: f64,
    beta: f64,
    gamma: f64,
    w: f64,
}
impl OdeSystem for Duffing {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -self.delta * y[1] - self.alpha * y[0] - self.beta * y[0].powi(3) + self.gamma * (self.w * t).cos();
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[0.0, 1.0, -self.alpha - 3.0 * self.beta * y[0] * y[0], -self.delta]);
    }
}
impl Switching for Duffing {}

struct Henon;
impl Map for Henon {
    fn dim(&self) -> usize {
        2
    }
    fn step(&self, x: &[f64], out: &mut [f64]) {
        out[0] = 1.0 - 1.4 * x[0] * x[0] + x[1];
        out[1] = 0.3 * x[0];
    }
    fn jacobian(&self, x: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[-2.8 * x[0], 1.0, 0.3, 0.0]);
    }
}

/// Reference (Sprott): Lorenz (10, 28, 8/3) spectrum (0.906, 0, -14.572), sum -13.6667
/// (= -(sigma + 1 + beta) exactly, the trace of the Jacobian).
#[test]
fn lorenz_spectrum() {
    let s = LyapunovSettings {
        exponents: 3,
        transient: 50.0,
        duration: 4000.0,
        renormalize: 0.5,
        rtol: 1e-11,
        atol: 1e-12,
        ..Default::default()
    };
    let r = spectrum(&mut Lorenz, 0.0, &[1.0, 1.0, 20.0], &s).unwrap();
    let want = [0.906, 0.0, -14.572];
    for (l, w) in r.exponents.iter().zip(want) {
        assert!((l - w).abs() < 0.01, "{:?}", r.exponents);
    }
    assert!((r.sum() + 10.0 + 1.0 + 8.0 / 3.0).abs() < 1e-6, "sum {}", r.sum());
}

/// Reference: Henon (1.4, 0.3): largest exponent 0.4201 per iteration; the sum is
/// ln 0.3 exactly (constant Jacobian determinant -0.3).
#[test]
fn henon_map() {
    let l = map_spectrum(&Henon, &[0.1, 0.1], 1000, 400_000).unwrap();
    assert!((l[0] - 0.4201).abs() < 0.005, "{l:?}");
    assert!((l[0] + l[1] - 0.3f64.ln()).abs() < 1e-9);
}

/// A forced Duffing oscillator in a periodic regime (single well, weak forcing): the
/// largest exponent is negative, the two sum to -delta within 1e-6 (the divergence is
/// -delta everywhere), and the stroboscopic map's exponents are the flow's times the
/// period. With complex Floquet multipliers both exponents equal -delta/2.
#[test]
fn duffing_periodic() {
    let mut d = Duffing { delta: 0.2, alpha: 1.0, beta: 1.0, gamma: 0.3, w: 1.0 };
    let s =
        LyapunovSettings { exponents: 2, transient: 300.0, duration: 600.0, renormalize: 1.0, ..Default::default() };
    let r = spectrum(&mut d, 0.0, &[0.0, 0.0], &s).unwrap();
    assert!(r.exponents[0] < 0.0, "{:?}", r.exponents);
    assert!((r.sum() + 0.2).abs() < 1e-6, "sum {}", r.sum());
    let period = 2.0 * std::f64::consts::PI;
    let per = r.per_period(period);
    assert!((per[0] - r.exponents[0] * period).abs() < 1e-15);
}

/// The double-well Duffing oscillator (delta 0.3, alpha -1, beta 1, w 1.2) at gamma 0.5
/// is chaotic: the largest exponent is positive and converged, three averaging lengths
/// agreeing within 5 %.
#[test]
fn duffing_chaotic_converges() {
    let mut d = Duffing { delta: 0.3, alpha: -1.0, beta: 1.0, gamma: 0.5, w: 1.2 };
    let mut values = vec![];
    for duration in [3000.0, 6000.0, 12000.0] {
        let s = LyapunovSettings {
            exponents: 1,
            transient: 200.0,
            duration,
            renormalize: 1.0,
            rtol: 1e-9,
            ..Default::default()
        };
        values.push(spectrum(&mut d, 0.0, &[0.1, 0.0], &s).unwrap().exponents[0]);
    }
    assert!(values.iter().all(|v| *v > 0.05), "{values:?}");
    let mean = values.iter().sum::<f64>() / 3.0;
    assert!(values.iter().all(|v| (v - mean).abs() < 0.05 * mean), "{values:?}");
}

/// Reference (Sprott): the Ueda oscillator x'' + 0.05 x' + x^3 = 7.5 cos t has a
/// largest exponent of about 0.10.
#[test]
fn ueda_oscillator() {
    let mut d = Duffing { delta: 0.05, alpha: 0.0, beta: 1.0, gamma: 7.5, w: 1.0 };
    let s =
        LyapunovSettings { exponents: 2, transient: 200.0, duration: 20000.0, renormalize: 1.0, ..Default::default() };
    let r = spectrum(&mut d, 0.0, &[2.5, 0.0], &s).unwrap();
    assert!((r.exponents[0] - 0.10).abs() < 0.01, "{:?}", r.exponents);
    assert!((r.sum() + 0.05).abs() < 1e-6);
}

/// The period-doubling cascade of the double-well Duffing oscillator (delta 0.3,
/// alpha -1, beta 1, w 1.2) as the forcing grows: period 1 at gamma 0.20, period 2 at
/// 0.28, period 4 at 0.29, chaos at 0.50 (0.37 lies in a period-5 window) (values chosen from a scan and cross-checked
/// with scipy's DOP853 by tests/fixtures/duffing_cascade.py, which prints the same
/// labels). The classifier labels them from 64 stroboscopic points (tolerance 1e-6 of
/// the response) and the largest exponent.
#[test]
fn duffing_period_doubling_cascade() {
    let int = Integration::default();
    let expect = [
        (0.20, Regime::Periodic(1)),
        (0.28, Regime::Periodic(2)),
        (0.29, Regime::Periodic(4)),
        (0.50, Regime::Chaotic),
    ];
    for (gamma, want) in expect {
        let mut d = Duffing { delta: 0.3, alpha: -1.0, beta: 1.0, gamma, w: 1.2 };
        let period = 2.0 * std::f64::consts::PI / 1.2;
        let sec = stroboscopic(&mut d, 0.0, &[1.0, 0.0], period, 600, 64, 0.0, &int).unwrap();
        let (pts, y_end) = (sec.points, sec.final_state);
        let x: Vec<f64> = pts.iter().map(|p| p[0]).collect();
        let lyap =
            spectrum(&mut d, 0.0, &y_end, &LyapunovSettings { transient: 0.0, duration: 3000.0, ..Default::default() })
                .unwrap();
        let regime = classify(&x, 16, 1e-6, Some(lyap.exponents[0]), 0.01);
        assert_eq!(regime, want, "gamma {gamma}: points {:?}, exponent {}", &x[..8], lyap.exponents[0]);
    }
}

/// Points of an orbit diagram from fresh starts are identical on 1 and 2 threads.
#[test]
fn orbit_diagram_is_thread_count_independent() {
    let params: Vec<f64> = (0..8).map(|i| 0.2 + 0.03 * i as f64).collect();
    let build = |g: f64| {
        Ok((
            Duffing { delta: 0.3, alpha: -1.0, beta: 1.0, gamma: g, w: 1.2 },
            vec![1.0, 0.0],
            2.0 * std::f64::consts::PI / 1.2,
        ))
    };
    let int = Integration::default();
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| orbit_diagram(&params, build, Start::Fresh, 100, 10, &int).unwrap())
    };
    let (a, b) = (run(1), run(2));
    for (p, q) in a.iter().zip(&b) {
        assert_eq!(p.section, q.section);
    }
    // Continuation visits the values in order and carries the state.
    let c = orbit_diagram(&params, build, Start::ForwardBackward, 100, 10, &int).unwrap();
    assert_eq!(c.len(), 16);
    assert!(c[..8].iter().all(|p| p.forward) && c[8..].iter().all(|p| !p.forward));
}
