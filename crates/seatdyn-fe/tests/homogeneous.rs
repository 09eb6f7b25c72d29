//! Homogeneous deformations of a foam block, against the closed forms of the
//! Ogden-Storakers hyperfoam (Storakers 1986; Abaqus's `hyperfoam`) and the
//! linear-viscoelastic Prony solution.

use seatdyn_fe::mesh::block;
use seatdyn_fe::{Analysis, Cushion, Hyperfoam, Indenter, OgdenTerm, Prony, PronyTerm, Support};

fn foam(beta: f64) -> Hyperfoam {
    Hyperfoam::new(vec![OgdenTerm { mu: 1.6e4, alpha: 8.0, beta }, OgdenTerm { mu: 2.0e3, alpha: -2.5, beta }]).unwrap()
}

/// Nominal stress of uniaxial stress at stretch `lam` with lateral stretch `lat`:
/// `T = (1/lam) sum (2 mu/alpha)(lam^alpha - J^(-alpha beta))`, `J = lam lat^2`.
fn nominal(m: &Hyperfoam, lam: f64, lat: f64) -> f64 {
    let j = lam * lat * lat;
    m.terms().iter().map(|t| 2.0 * t.mu / t.alpha * (lam.powf(t.alpha) - j.powf(-t.alpha * t.beta))).sum::<f64>() / lam
}

#[test]
fn uniaxial_compression_to_half_height_matches_closed_form() {
    // Hyperfoam with beta = 0: the lateral stretches stay exactly 1, J = lambda.
    let (lx, ly, h) = (0.1, 0.08, 0.05);
    let mesh = block(lx, ly, h, 0.02).unwrap();
    let m = foam(0.0);
    let mut c = Cushion::new(&mesh, m.clone(), Prony::default(), Support::Glued, Analysis::QuasiStatic).unwrap();
    for k in 1..=10 {
        let lam = 1.0 - 0.05 * k as f64;
        c.step(0.1, 0.0, Indenter::Position(-(1.0 - lam) * h)).unwrap();
        let t_fe = c.indenter_force() / (lx * ly);
        let t_exact = -nominal(&m, lam, 1.0);
        assert!((t_fe - t_exact).abs() < 1e-8 * t_exact.abs(), "lambda {lam}: {t_fe} vs {t_exact}");
    }
    let lateral = c.displacements().iter().map(|u| u[0].abs().max(u[1].abs())).fold(0.0, f64::max);
    assert!(lateral < 1e-10, "lateral displacement {lateral:e} m");
    // Quasi-static: the platform carries the same force.
    let (top, base) = c.forces();
    assert!((top - base).abs() < 1e-8 * top.abs());
}

#[test]
fn compressible_foam_contracts_laterally_as_closed_form() {
    // Equal beta in every term: lateral stretch lambda^(-beta/(1+2beta)) exactly.
    let beta = 0.2;
    let (lx, ly, h) = (0.06, 0.05, 0.04);
    let mesh = block(lx, ly, h, 0.02).unwrap();
    let m = foam(beta);
    let mut c = Cushion::new(&mesh, m.clone(), Prony::default(), Support::Sliding, Analysis::QuasiStatic).unwrap();
    let lam = 0.6;
    for k in 1..=8 {
        c.step(0.1, 0.0, Indenter::Position(-(1.0 - lam) * h * k as f64 / 8.0)).unwrap();
    }
    let lat = lam.powf(-beta / (1.0 + 2.0 * beta));
    let u = c.displacements();
    for (x, d) in mesh.nodes.iter().zip(&u) {
        assert!((d[0] - (lat - 1.0) * x[0]).abs() < 1e-10, "x {x:?}: {} vs {}", d[0], (lat - 1.0) * x[0]);
        assert!((d[1] - (lat - 1.0) * x[1]).abs() < 1e-10);
    }
    let t_fe = c.indenter_force() / (lx * ly);
    let t_exact = -nominal(&m, lam, lat);
    assert!((t_fe - t_exact).abs() < 1e-8 * t_exact.abs(), "{t_fe} vs {t_exact}");
}

#[test]
fn stress_relaxation_under_held_compression_follows_prony() {
    // Linear viscoelasticity (small strain): a ramp to strain eps over T, then held:
    // sigma(t) = E0 (eps/T) [g_inf T + sum g_n tau_n e^(-t/tau_n) (e^(T/tau_n) - 1)].
    let (lx, ly, h) = (0.05, 0.05, 0.05);
    let mesh = block(lx, ly, h, 0.025).unwrap();
    let m = foam(0.0);
    let prony = Prony::new(vec![PronyTerm { g: 0.3, tau: 0.05 }, PronyTerm { g: 0.25, tau: 0.8 }]).unwrap();
    let mut c = Cushion::new(&mesh, m.clone(), prony.clone(), Support::Glued, Analysis::QuasiStatic).unwrap();
    let (eps, ramp, n_ramp) = (1e-5, 0.02, 10);
    let dt = ramp / n_ramp as f64;
    for k in 1..=n_ramp {
        c.step(dt, 0.0, Indenter::Position(-eps * h * k as f64 / n_ramp as f64)).unwrap();
    }
    let e0 = m.initial_modulus();
    let mut t = ramp;
    let mut worst: f64 = 0.0;
    // Hold for 10 tau_2, sampling the whole relaxation.
    for _ in 0..160 {
        c.step(0.05, 0.0, Indenter::Position(-eps * h)).unwrap();
        t += 0.05;
        let sigma = c.indenter_force() / (lx * ly);
        let mut g = prony.long_term() * ramp;
        for p in prony.terms() {
            g += p.g * p.tau * (-t / p.tau).exp() * ((ramp / p.tau).exp() - 1.0);
        }
        let exact = e0 * eps / ramp * g;
        worst = worst.max((sigma - exact).abs() / exact);
    }
    // The residual is the O(eps) geometric and material nonlinearity.
    assert!(worst < 1e-4, "worst relative deviation {worst:e}");
}
