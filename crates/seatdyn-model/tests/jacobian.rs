//! Every element's exact partial derivatives, and whole-model Jacobians, against
//! central finite differences at random states (reference: the definition of the
//! derivative; step h = 1e-6 relative, error O(h^2)).

#![allow(clippy::needless_range_loop)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use seatdyn_model::elements::{ColumnFriction, FoamColumn, FrictionModel, FrictionPhase, Law, LocalJac, PowerLaw};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use seatdyn_solve::OdeSystem;
use std::path::Path;

fn laws() -> Vec<Law> {
    let pl = PowerLaw { c_ext: 1300.0, c_comp: 700.0, n: 0.8, v_eps: 1e-3 };
    vec![
        Law::Spring { k: 3.2e4, l0: 0.01 },
        Law::Damper { c: 514.0 },
        Law::Polynomial { terms: vec![(1, 100.04), (3, -8255.13), (5, 2.23e10)] },
        Law::BoucWen { a: 2.1e5, gamma: 8449.0, beta: -121.7, n: 1.0, kappa: 1.0 },
        Law::BoucWen { a: 5e4, gamma: 0.8, beta: -1.1, n: 1.7, kappa: 1e3 },
        Law::Kernel {
            a: vec![79811.91, -79676.07, 500.0],
            alpha: vec![0.45, 1.0, 7.0],
            on_dynamic_deflection: true,
            u_ref: -0.03,
        },
        Law::Maxwell { k: 4e4, c: 1500.0 },
        Law::PowerDamper(pl.clone()),
        Law::SeriesDamper { kb: 1.5e5, damper: pl },
        Law::Friction { f0: 25.0, v_eps: 0.005, model: FrictionModel::Regularized },
        Law::EndStop { u_min: -0.05, u_max: 0.05, k: 1e6, c: 300.0 },
        Law::Contact { gap: 0.0, k: 5e4, c: 200.0 },
        Law::Foam(FoamColumn {
            area: 0.04,
            thickness: 0.1,
            mu: vec![7000.0, 1500.0],
            alpha: vec![4.0, -2.0],
            beta: vec![0.0, 0.1],
            g: vec![0.25, 0.15],
            tau: vec![0.02, 0.2],
            friction: None,
        }),
        Law::Jenkins { k: 2.0e4, f0: 40.0 },
        Law::Foam(FoamColumn {
            area: 0.04,
            thickness: 0.1,
            mu: vec![7000.0, 1500.0],
            alpha: vec![4.0, -2.0],
            beta: vec![0.0, 0.1],
            g: vec![0.25],
            tau: vec![0.02],
            friction: Some(ColumnFriction { modulus: 3000.0, yield_stress: 150.0 }),
        }),
    ]
}

fn max_rel_err(a: f64, fd: f64, scale: f64) -> f64 {
    (a - fd).abs() / scale.max(a.abs()).max(1e-300)
}

/// Checks `sys`'s Jacobian at `(t, y)` against central differences of its right-hand
/// side, each entry within 1e-6 of its row's largest entry.
fn assert_jacobian_matches_fd(name: &str, sys: &dyn OdeSystem, t: f64, y: &[f64]) {
    let n = sys.dim();
    let mut jac = vec![0.0; n * n];
    sys.jacobian(t, y, &mut jac);
    for c in 0..n {
        let h = 1e-6 * y[c].abs().max(1e-4);
        let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
        yp[c] += h;
        ym[c] -= h;
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        sys.rhs(t, &yp, &mut fp);
        sys.rhs(t, &ym, &mut fm);
        for r in 0..n {
            let fd = (fp[r] - fm[r]) / (2.0 * h);
            let an = jac[r * n + c];
            // Scale: the row's largest entry, so tiny cross terms are judged fairly.
            let row_scale = (0..n).map(|k| jac[r * n + k].abs()).fold(1e-12, f64::max);
            assert!((an - fd).abs() <= 1e-6 * row_scale, "{name}: d f{r}/d y{c}: analytic {an} fd {fd}");
        }
    }
}

#[test]
fn element_partials_match_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    for law in laws() {
        let nz = law.n_states();
        // Sliders in each phase; the others ignore it.
        let phases: &[FrictionPhase] = if law.is_slider() {
            &[FrictionPhase::Stick, FrictionPhase::Slip(1), FrictionPhase::Slip(-1)]
        } else {
            &[FrictionPhase::Slip(1)]
        };
        for (trial, &phase) in (0..50 * phases.len()).zip(phases.iter().cycle()) {
            let u: f64 = rng.random_range(-0.08..0.08);
            let v: f64 = rng.random_range(-0.6..0.6);
            // Keep away from kinks, where one-sided derivatives legitimately differ.
            if v.abs() < 5e-3 || (u.abs() - 0.05).abs() < 1e-3 || u.abs() < 1e-3 {
                continue;
            }
            let z: Vec<f64> = (0..nz)
                .map(|_| {
                    rng.random_range(-300.0..300.0)
                        * if matches!(
                            law,
                            Law::Maxwell { .. } | Law::SeriesDamper { .. } | Law::Kernel { .. } | Law::Jenkins { .. }
                        ) {
                            1e-4
                        } else {
                            1.0
                        }
                })
                .collect();
            let mut j = LocalJac::new(nz);
            law.jacobian(u, v, &z, phase, &mut j);
            let eval = |u: f64, v: f64, z: &[f64]| {
                let mut dz = vec![0.0; nz];
                let f = law.eval(u, v, z, &mut dz, phase);
                (f, dz)
            };
            let (f0, g0) = eval(u, v, &z);
            let fscale = f0.abs().max(1.0);
            let check = |name: &str, an: f64, fd: f64, scale: f64| {
                let e = max_rel_err(an, fd, scale);
                assert!(e < 1e-6, "{law:?} trial {trial}: {name} analytic {an} fd {fd} rel {e:e}");
            };
            let hu = 1e-6 * u.abs().max(1e-3);
            let hv = 1e-6 * v.abs().max(1e-3);
            let (fp, gp) = eval(u + hu, v, &z);
            let (fm, gm) = eval(u - hu, v, &z);
            check("f_u", j.f_u, (fp - fm) / (2.0 * hu), fscale / u.abs().max(1e-3));
            for k in 0..nz {
                check("g_u", j.g_u[k], (gp[k] - gm[k]) / (2.0 * hu), g0[k].abs().max(1.0) / u.abs().max(1e-3));
            }
            let (fp, gp) = eval(u, v + hv, &z);
            let (fm, gm) = eval(u, v - hv, &z);
            check("f_v", j.f_v, (fp - fm) / (2.0 * hv), fscale / v.abs().max(1e-3));
            for k in 0..nz {
                check("g_v", j.g_v[k], (gp[k] - gm[k]) / (2.0 * hv), g0[k].abs().max(1.0) / v.abs().max(1e-3));
            }
            for c in 0..nz {
                let hz = 1e-6 * z[c].abs().max(1e-6);
                let mut zp = z.clone();
                zp[c] += hz;
                let mut zm = z.clone();
                zm[c] -= hz;
                let (fp, gp) = eval(u, v, &zp);
                let (fm, gm) = eval(u, v, &zm);
                check("f_z", j.f_z[c], (fp - fm) / (2.0 * hz), fscale / z[c].abs().max(1e-6));
                for k in 0..nz {
                    check(
                        "g_z",
                        j.g_z[k * nz + c],
                        (gp[k] - gm[k]) / (2.0 * hz),
                        g0[k].abs().max(1.0) / z[c].abs().max(1e-6),
                    );
                }
            }
        }
    }
}

/// The assembled Jacobian of every bundled model (plus a stick/slip model) against
/// finite differences of the right-hand side at random states.
#[test]
fn model_jacobians_match_finite_differences() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for name in ["suspension-seat", "suspension-seat-linear", "bus-seat", "wan-schimmels-4dof", "pilot-cushion-5dof"] {
        let model = Model::load(&root.join(format!("{name}.toml"))).unwrap();
        let prep = prepare(&model, &RunOptions { duration: Some(2.0), ..Default::default() }).unwrap();
        let sys = &prep.system;
        let n = sys.dim();
        for _ in 0..10 {
            let y: Vec<f64> = prep.start.iter().map(|v| v + rng.random_range(-0.01..0.01)).collect();
            let y: Vec<f64> = y
                .iter()
                .enumerate()
                .map(|(i, v)| if i % 2 == 1 && i < n { v + rng.random_range(-0.3..0.3) } else { *v })
                .collect();
            let t = rng.random_range(0.0..2.0);
            assert_jacobian_matches_fd(name, sys, t, &y);
        }
    }
}

/// While a stick/slip friction element is stuck, its force is the constraint force
/// that keeps the relative acceleration zero; the Jacobian includes its derivatives.
/// Two masses stuck to each other through friction, on springs and dampers to a
/// moving base, checked against finite differences of the right-hand side.
#[test]
fn stuck_friction_jacobian_matches_finite_differences() {
    let text = r#"
[model]
gravity = 9.81
[nodes.base]
kind = "base"
[nodes.seat]
mass = 25.0
[nodes.driver]
mass = 55.0
[elements.k1]
type = "spring"
a = "seat"
b = "base"
k = 13900.0
[elements.c1]
type = "damper"
a = "seat"
b = "base"
c = 300.0
[elements.k2]
type = "polynomial"
a = "driver"
b = "seat"
k1 = 60000.0
k3 = 1e7
[elements.slip]
type = "friction"
a = "driver"
b = "seat"
f0 = 1e5
model = "stick_slip"
[excitations.floor]
node = "base"
quantity = "displacement"
signal = "harmonic"
amplitude = 0.01
frequency = 3.0
[output]
duration = 1.0
"#;
    let model = Model::parse("stuck.toml", text, Path::new(".")).unwrap();
    let mut prep = prepare(&model, &RunOptions::default()).unwrap();
    let y0 = prep.start.clone();
    prep.system.init_phases(0.0, &y0);
    assert_eq!(prep.system.phases()[3], FrictionPhase::Stick);
    let sys = &prep.system;
    let n = sys.dim();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..5 {
        let mut y = prep.start.clone();
        for v in y.iter_mut() {
            *v += rng.random_range(-0.01..0.01);
        }
        let t = rng.random_range(0.0..1.0);
        assert_jacobian_matches_fd("stuck", sys, t, &y);
        // Stuck: both masses have the same acceleration.
        let mut f = vec![0.0; n];
        sys.rhs(t, &y, &mut f);
        assert!((f[1] - f[3]).abs() < 1e-9 * f[1].abs().max(1.0));
    }
}
