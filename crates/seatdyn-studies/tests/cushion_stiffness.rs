//! Study 2's dynamic-stiffness pipeline (preload, co-simulated random test, H1) on a
//! glued block, against the closed form: a glued block with beta = 0 deforms
//! homogeneously, so about the relaxed preload state lambda0 its small-amplitude
//! dynamic stiffness is
//! `K(w) = (A/h) [g_inf S0(lambda0) + lambda0 S0'(lambda0) G*(w)]`,
//! `G*(w) = g_inf + sum g_n i w tau_n / (1 + i w tau_n)`,
//! with `S0(lambda) = sum (2 mu/alpha)(lambda^(alpha-2) - lambda^(-2))` the elastic
//! second Piola-Kirchhoff stress of uniaxial strain.

use nalgebra::Complex;
use seatdyn::fe_rig::{run_case, Case, Setup};
use seatdyn_cosim::Scheme;
use seatdyn_fe::mesh::block;

#[test]
fn small_amplitude_dynamic_stiffness_matches_linear_viscoelasticity() {
    let (a, h) = (0.2 * 0.2, 0.08);
    let (foam, prony) = seatdyn_fe::testing::study_foam();
    let setup = Setup {
        friction: seatdyn_fe::Friction::default(),
        mesh: block(0.2, 0.2, h, 0.04).unwrap(),
        foam: foam.clone(),
        prony: prony.clone(),
        sprung: None,
        preload_steps: 4,
        preload_step_time: 5.0,
        duration: 32.0,
        fade_in: 2.0,
        fs: 256.0,
        band: (0.5, 25.0),
        seed: 3,
        scheme: Scheme::GaussSeidel,
        extrapolation: 2,
        fe_substeps: 1,
        rtol: 1e-9,
        nperseg: 1024,
    };
    let r = run_case(&setup, Case { preload: 200.0, magnitude: 0.02 }).unwrap();
    let lam = 1.0 - r.deflection / h;
    let s0 =
        |l: f64| foam.terms().iter().map(|t| 2.0 * t.mu / t.alpha * (l.powf(t.alpha - 2.0) - l.powi(-2))).sum::<f64>();
    let ds0 = (s0(lam + 1e-6) - s0(lam - 1e-6)) / 2e-6;
    let g_inf = prony.long_term();
    let mut worst: f64 = 0.0;
    for (i, &f) in r.f.iter().enumerate().filter(|(_, &f)| (2.0..=20.0).contains(&f)) {
        let w = 2.0 * std::f64::consts::PI * f;
        let g_star = prony.terms().iter().fold(Complex::new(g_inf, 0.0), |acc, p| {
            let iwt = Complex::new(0.0, w * p.tau);
            acc + p.g * iwt / (1.0 + iwt)
        });
        let k = (a / h) * (g_inf * s0(lam) + lam * ds0 * g_star);
        let dev = (r.modulus[i] - k.norm()).abs() / k.norm();
        let dphase = (r.phase[i] - k.arg().to_degrees()).abs();
        // Random-estimation scatter with 15 segments is below 1 %.
        assert!(
            dev < 0.02 && dphase < 1.0,
            "{f} Hz: |K| {} vs {}, phase {} vs {} deg",
            r.modulus[i],
            k.norm(),
            r.phase[i],
            k.arg().to_degrees()
        );
        assert!(r.coherence[i] > 0.998, "{f} Hz: coherence {}", r.coherence[i]);

        worst = worst.max(dev);
    }
    // The pipeline is not trivially exact: the estimate carries random error.
    assert!(worst > 0.0);
}

/// The study file's setup (its foam, Prony terms, friction networks, rig and
/// tolerances) on `mesh`, for `duration` s.
fn study_setup(mesh: seatdyn_fe::Mesh, duration: f64) -> Setup {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../studies/cushion-dynamic-stiffness.toml");
    let mut setup = seatdyn::fe_rig::load_setup(&file).unwrap();
    setup.mesh = mesh;
    setup.duration = duration;
    setup
}

#[test]
fn the_glued_block_is_exact_on_any_mesh() {
    // Reference: the glued, zero-Poisson block deforms homogeneously (uniaxial strain
    // and zero lateral stress solve the equilibrium exactly, and linear tetrahedra hold
    // that field), so two meshes of it must give the same dynamic stiffness up to the
    // Newton tolerance, with the study's friction networks slipping and sticking.
    use seatdyn_studies::cushion_stiffness::{modulus_deviation, FIT_BAND};
    let case = Case { preload: 600.0, magnitude: 0.5 };
    let run = |size: f64| {
        let mut setup = study_setup(block(0.4, 0.4, 0.08, size).unwrap(), 8.0);
        setup.nperseg = 256;
        run_case(&setup, case).unwrap()
    };
    let (a, b) = (run(0.1), run(0.05));
    assert!((a.deflection / b.deflection - 1.0).abs() < 1e-6, "{} vs {} m", a.deflection, b.deflection);
    let dev = modulus_deviation(&a, &b, FIT_BAND);
    assert!(dev < 1e-5, "|K| differs by {dev:e}");
}

#[test]
#[ignore = "4.6k and 37k elements, 60 s each: about 20 minutes on 2 cores (cargo test --release -p seatdyn --test cushion_stiffness -- --ignored)"]
fn a_contoured_cushion_converges_at_the_default_mesh_size() {
    // Mesh convergence where the field is not homogeneous: a seat cushion (55 mm at the
    // centre, bolsters 15 mm higher, a 5 mm front roll) at the study's element size
    // (0.025 m, 4 608 tet4) and at the source's (0.0125 m, 36 864 tet4): static
    // deflection and |K| over 2-20 Hz within 1 %.
    use seatdyn_studies::cushion_stiffness::{modulus_deviation, FIT_BAND};
    let case = Case { preload: 600.0, magnitude: 0.5 };
    let seat = |size: f64| seatdyn_fe::mesh::seat_cushion(0.4, 0.4, 0.055, 0.015, 0.005, size).unwrap();
    let coarse = run_case(&study_setup(seat(0.025), 60.0), case).unwrap();
    let fine = run_case(&study_setup(seat(0.0125), 60.0), case).unwrap();
    assert!((coarse.deflection / fine.deflection - 1.0).abs() < 0.01, "{} vs {} m", coarse.deflection, fine.deflection);
    let dev = modulus_deviation(&coarse, &fine, FIT_BAND);
    assert!(dev < 0.01, "|K| differs by {:.2} %", 100.0 * dev);
}
