//! The friction networks in the FE cushion: a glued block compressed cyclically runs
//! the closed-form loop of the 1-D Jenkins element beside the hyperfoam's elastic
//! curve (the block stays homogeneous: neither the beta = 0 foam nor the network has a
//! Poisson effect), and Newton keeps its quadratic convergence when elements slip.

use seatdyn_fe::mesh::block;
use seatdyn_fe::testing::{distorted_block, play};
use seatdyn_fe::{Analysis, Cushion, Friction, FrictionTerm, Hyperfoam, Indenter, OgdenTerm, Prony, Support};

const H: f64 = 0.04;
const AREA: f64 = 0.05 * 0.05;
const E_F: f64 = 6.0e3;
const SIGMA_Y: f64 = 240.0;

fn foam() -> Hyperfoam {
    Hyperfoam::new(vec![
        OgdenTerm { mu: 7.0e3, alpha: 4.0, beta: 0.0 },
        OgdenTerm { mu: 1.5e3, alpha: -2.0, beta: 0.0 },
    ])
    .unwrap()
}

/// Uniaxial-strain PK2 stress of the foam alone, Pa: sum (2 mu / alpha)(l^(alpha-2) - l^-2).
fn foam_stress(lam: f64) -> f64 {
    foam().terms().iter().map(|t| 2.0 * t.mu / t.alpha * (lam.powf(t.alpha - 2.0) - lam.powi(-2))).sum()
}

fn glued_block() -> Cushion {
    let mut c = Cushion::new(
        &block(0.05, 0.05, H, 0.0125).unwrap(),
        foam(),
        Prony::default(),
        Support::Glued,
        Analysis::QuasiStatic,
    )
    .unwrap();
    c.set_friction(Friction::new(vec![FrictionTerm { modulus: E_F, yield_stress: SIGMA_Y }]).unwrap());
    c.options.rtol = 1e-13;
    c
}

/// Runs the glued block through the Green-Lagrange strain path `ezz` (position
/// control) and returns the PK2 stress S_zz = -F / (A lambda) at each point.
fn run(c: &mut Cushion, ezz: &[f64]) -> Vec<f64> {
    ezz.iter()
        .map(|&e| {
            let lam = (1.0 + 2.0 * e).sqrt();
            c.step(1.0, 0.0, Indenter::Position(H * (lam - 1.0))).unwrap();
            -c.indenter_force() / (AREA * lam)
        })
        .collect()
}

/// Compression cycles about `mean`: a triangle wave of half-range `a` in steps of a / n.
fn cycles(mean: f64, a: f64, n: usize, count: usize) -> Vec<f64> {
    (1..=4 * n * count)
        .map(|c| {
            let k = (c + n) % (4 * n);
            let up = if k < 2 * n { k as f64 } else { (4 * n - k) as f64 };
            mean + a * (up / n as f64 - 1.0)
        })
        .collect()
}

#[test]
fn glued_block_runs_the_closed_form_loop() {
    // Reference: S_zz = S0(lambda) + Jenkins(E_f, sigma_y) on E_zz, sample by sample;
    // the loop area in the (E_zz, S_zz) plane 4 sigma_y (a - sigma_y / E_f), exact for
    // the trapezoidal sum because every kink of the triangle wave falls on a sample and
    // the elastic part cancels over the closed path.
    let mut c = glued_block();
    let n = 40;
    // The elastic stretch after a reversal, 2 sigma_y / E_f = 0.08, is 16 steps.
    let a = 2.0 * SIGMA_Y / E_F * n as f64 / 16.0;
    let mean = -0.15;
    let mut path: Vec<f64> = (1..=10).map(|k| mean * k as f64 / 10.0).collect();
    path.extend(cycles(mean, a, n, 2));
    let s = run(&mut c, &path);
    let friction = play(E_F, SIGMA_Y, &path);
    for (i, (&e, &si)) in path.iter().zip(&s).enumerate() {
        let want = foam_stress((1.0 + 2.0 * e).sqrt()) + friction[i];
        assert!((si - want).abs() < 1e-6 * SIGMA_Y, "step {i}: E_zz {e}: S_zz {si} vs {want}");
    }
    let last = path.len() - 4 * n - 1;
    let area: f64 =
        (last..path.len() - 1).map(|i| 0.5 * (s[i] + s[i + 1]) * (path[i + 1] - path[i])).sum::<f64>().abs();
    let closed = 4.0 * SIGMA_Y * (a - SIGMA_Y / E_F);
    assert!((area - closed).abs() < 1e-6 * closed, "loop area {area} vs {closed}");
}

#[test]
fn secant_stiffness_falls_with_amplitude_as_the_closed_form() {
    // Reference: a Jenkins network beside a linear spring k_inf has the secant stiffness
    // (peak-to-peak force over peak-to-peak strain) E_f below yield and
    // (sigma_y + k_inf a) / a above it; the foam's share is taken out through its own
    // closed-form stress, so the network's secant must follow sigma_y / a for a >
    // sigma_y / E_f, falling with amplitude.
    let mean = -0.1;
    let mut previous = f64::INFINITY;
    for a in [0.02, 0.06, 0.12, 0.24] {
        let mut c = glued_block();
        let mut path: Vec<f64> = (1..=10).map(|k| mean * k as f64 / 10.0).collect();
        path.extend(cycles(mean, a, 8, 2));
        let s = run(&mut c, &path);
        let last = &path.len() - 32;
        let net: Vec<f64> = (last..path.len()).map(|i| s[i] - foam_stress((1.0 + 2.0 * path[i]).sqrt())).collect();
        let range = net.iter().cloned().fold(f64::MIN, f64::max) - net.iter().cloned().fold(f64::MAX, f64::min);
        let secant = range / (2.0 * a);
        let closed = if a <= SIGMA_Y / E_F { E_F } else { SIGMA_Y / a };
        assert!((secant - closed).abs() < 1e-6 * closed, "amplitude {a}: secant {secant} vs {closed}");
        assert!(secant <= previous);
        previous = secant;
    }
}

#[test]
fn newton_stays_quadratic_while_elements_slip() {
    // Reference: the radial return's consistent tangent keeps Newton's order 2 (measured
    // order >= 1.8) on the distorted mesh, with one network slipping in every element
    // and a stronger one sticking, so both branches of the tangent are exercised.
    let mut c =
        Cushion::new(&distorted_block(), foam(), Prony::default(), Support::Glued, Analysis::QuasiStatic).unwrap();
    c.set_friction(
        Friction::new(vec![
            FrictionTerm { modulus: 2.0e4, yield_stress: 300.0 },
            FrictionTerm { modulus: 1.0e4, yield_stress: 8000.0 },
        ])
        .unwrap(),
    );
    c.options.rtol = 1e-14;
    c.options.reuse_tangent = false;
    c.step(1.0, 0.0, Indenter::Force(4.0)).unwrap();
    let report = c.step(1.0, 0.0, Indenter::Force(6.0)).unwrap();
    assert_eq!(report.substeps, 1, "{report:?}");
    let slipped = |network: usize| {
        c.slip_strains().iter().skip(network).step_by(2).filter(|p| p.iter().any(|v| *v != 0.0)).count()
    };
    assert_eq!((slipped(0), slipped(1)), (c.elements(), 0));
    let r = &report.residuals;
    let reference = 6.0;
    let mut orders = Vec::new();
    for k in 1..r.len() - 1 {
        if r[k] < 1e-1 * reference && r[k + 1] > 1e-12 * reference {
            orders.push((r[k + 1] / r[k]).ln() / (r[k] / r[k - 1]).ln());
        }
    }
    assert!(!orders.is_empty(), "residuals {r:?}");
    eprintln!("orders {orders:?}, residuals {r:?}");
    assert!(orders.iter().all(|&p| p > 1.8), "orders {orders:?}, residuals {r:?}");
}
