//! Exact frequency responses of linearized models against closed forms, and H1 from a
//! simulated random run against the exact response.

use nalgebra::Complex;
use seatdyn_model::linear::{Input, Kind, Linear, Response};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use seatdyn_signal::spectral::{frequency_response, WelchConfig};
use std::path::Path;

mod common;

type C64 = Complex<f64>;

fn models() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

fn freqs() -> Vec<f64> {
    (0..200).map(|k| 0.1 * 10f64.powf(k as f64 / 199.0 * 2.5)).collect()
}

fn rel(a: C64, b: C64) -> f64 {
    (a - b).norm() / b.norm()
}

/// Reference: the closed form of study 1's linear comparison model (Stein et al.):
/// T(w) = (k_s + K_m) / (k_s + K_m - w^2 M), K_m = i w c k / (k + i w c).
#[test]
fn linear_suspension_model_matches_closed_form() {
    let model = Model::load(&models().join("suspension-seat-linear.toml")).unwrap();
    let prep = prepare(&model, &RunOptions { duration: Some(1.0), ..Default::default() }).unwrap();
    let lin = Linear::new(&prep.system, 0.0, &prep.start);
    let base = model.node("base").unwrap();
    let mass = model.node("mass").unwrap();
    let t = lin.frequency_response(
        Input::Base(base),
        Response::Node(mass),
        Kind::Transmissibility { reference: None },
        &freqs(),
    );
    let mut model = model;
    let params: std::collections::BTreeMap<String, f64> = model.param_list().into_iter().collect();
    let (m, ks, k, c) = (params["mass.mass"], params["k_s.k"], params["maxwell.k"], params["maxwell.c"]);
    assert_eq!(m, 64.6);
    for (f, h) in freqs().iter().zip(t) {
        let w = 2.0 * std::f64::consts::PI * f;
        let iw = C64::new(0.0, w);
        let km = iw * c * k / (k + iw * c);
        let exact = (ks + km) / (ks + km - w * w * m);
        let h = h.unwrap();
        assert!(rel(h, exact) < 1e-10, "f = {f}: {h} vs {exact}");
    }
}

/// Reference: the 2x2 complex equations of motion of the chain solved by Cramer's
/// rule: [-w^2 m1 + z1 + z2, -z2; -z2, -w^2 m2 + z2] X = [z1; 0] X0, z = k + i w c.
/// Also the apparent mass at the base, F / a0 = -(z1 (1 - X1)) / w^2... computed from
/// the same solution: F = z1 (X0 - X1).
#[test]
fn two_dof_chain_matches_closed_form() {
    let model = Model::parse("2dof.toml", &common::two_dof_chain(9.81), Path::new(".")).unwrap();
    let prep = prepare(&model, &RunOptions { duration: Some(1.0), ..Default::default() }).unwrap();
    let lin = Linear::new(&prep.system, 0.0, &prep.start);
    let (base, m1n, m2n) = (model.node("base").unwrap(), model.node("m1").unwrap(), model.node("m2").unwrap());
    let fr = freqs();
    let t2 =
        lin.frequency_response(Input::Base(base), Response::Node(m2n), Kind::Transmissibility { reference: None }, &fr);
    let t1 =
        lin.frequency_response(Input::Base(base), Response::Node(m1n), Kind::Transmissibility { reference: None }, &fr);
    let am = lin.frequency_response(Input::Base(base), Response::DrivingForce, Kind::ApparentMass, &fr);
    let (m1, m2, k1, c1, k2, c2) = (14.6, 70.0, 32300.0, 514.0, 50000.0, 677.6);
    for i in 0..fr.len() {
        let w = 2.0 * std::f64::consts::PI * fr[i];
        let iw = C64::new(0.0, w);
        let (z1, z2) = (k1 + iw * c1, k2 + iw * c2);
        let (a11, a12, a22) = (z1 + z2 - w * w * m1, -z2, z2 - w * w * m2);
        let det = a11 * a22 - a12 * a12;
        let x1 = z1 * a22 / det;
        let x2 = -a12 * z1 / det;
        let f = z1 * (1.0 - x1);
        let amass = f / (iw * iw);
        assert!(rel(t1[i].unwrap(), x1) < 1e-10 && rel(t2[i].unwrap(), x2) < 1e-10, "f = {}", fr[i]);
        assert!(rel(am[i].unwrap(), amass) < 1e-10, "apparent mass at f = {}", fr[i]);
    }
    // At low frequency the apparent mass tends to the total mass.
    assert!((am[0].unwrap().re - (m1 + m2)).abs() < 0.01 * (m1 + m2));
}

/// Reference: SDOF closed forms. Base input: apparent mass m (k + i w c) / (k - w^2 m +
/// i w c), impedance i w times it, dynamic stiffness -w^2 times it. Force input: the
/// dynamic stiffness F / x is k - w^2 m + i w c. Modes: f_n = sqrt(k/m) / 2 pi,
/// zeta = c / (2 sqrt(k m)).
#[test]
fn sdof_driving_point_quantities_and_mode() {
    let text = r#"
[model]
gravity = 9.81
[nodes.base]
kind = "base"
[nodes.m]
mass = 75.0
[elements.k]
type = "spring"
a = "m"
b = "base"
k = 80000.0
[elements.c]
type = "damper"
a = "m"
b = "base"
c = 1200.0
"#;
    let model = Model::parse("sdof.toml", text, Path::new(".")).unwrap();
    let prep = prepare(&model, &RunOptions { duration: Some(1.0), ..Default::default() }).unwrap();
    let lin = Linear::new(&prep.system, 0.0, &prep.start);
    let (base, mn) = (model.node("base").unwrap(), model.node("m").unwrap());
    let fr = freqs();
    let (m, k, c) = (75.0, 80000.0, 1200.0);
    let am = lin.frequency_response(Input::Base(base), Response::DrivingForce, Kind::ApparentMass, &fr);
    let imp = lin.frequency_response(Input::Base(base), Response::DrivingForce, Kind::Impedance, &fr);
    let ds = lin.frequency_response(Input::Base(base), Response::DrivingForce, Kind::DynamicStiffness, &fr);
    let fds = lin.frequency_response(Input::Force(mn), Response::DrivingForce, Kind::DynamicStiffness, &fr);
    for i in 0..fr.len() {
        let w = 2.0 * std::f64::consts::PI * fr[i];
        let iw = C64::new(0.0, w);
        let exact = m * (k + iw * c) / (k - w * w * m + iw * c);
        assert!(rel(am[i].unwrap(), exact) < 1e-10);
        assert!(rel(imp[i].unwrap(), iw * exact) < 1e-10);
        assert!(rel(ds[i].unwrap(), -w * w * exact) < 1e-10);
        assert!(rel(fds[i].unwrap(), k - w * w * m + iw * c) < 1e-10);
    }
    let modes = lin.modes();
    assert_eq!(modes.len(), 1);
    let fnat = (k / m).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((modes[0].natural_frequency - fnat).abs() < 1e-10 * fnat);
    assert!((modes[0].damping_ratio - c / (2.0 * (k * m).sqrt())).abs() < 1e-10);
    assert_eq!(modes[0].shape.len(), 1);
    assert!((modes[0].shape[0].1 - C64::new(1.0, 0.0)).norm() < 1e-12);
}

/// Reference: the exact FRF above. H1 (Welch, Hann, 2048-sample segments, 37
/// averages) of a 300 s random run of the same linear model, excited over 0.2-120 Hz so
/// that every analysed bin carries input power, must agree within 3 % wherever the
/// coherence exceeds 0.95. (With the model's own 0.5-25 Hz input, bins above 25 Hz keep
/// a high coherence but a leakage-biased H1: the test would then measure the window,
/// not the estimator.)
#[test]
fn h1_of_a_random_run_agrees_with_the_exact_frf() {
    let mut model = Model::load(&models().join("suspension-seat-linear.toml")).unwrap();
    model.set("floor.duration", 300.0, None).unwrap();
    model.set("floor.f_lo", 0.2, None).unwrap();
    model.set("floor.f_hi", 120.0, None).unwrap();
    let mut prep = prepare(&model, &RunOptions::default()).unwrap();
    let out = prep.run(&mut |_| {}).unwrap();
    let lin = Linear::new(&prep.system, 0.0, &prep.start);
    let x = out.channel("base.a").unwrap();
    let y = out.channel("mass.a").unwrap();
    let r = frequency_response(&x, &y, &WelchConfig { nperseg: Some(2048), ..WelchConfig::new(out.fs) }).unwrap();
    let h1 = r.h1();
    let coh = r.coherence();
    let (base, mass) = (model.node("base").unwrap(), model.node("mass").unwrap());
    let exact = lin.frequency_response(
        Input::Base(base),
        Response::Node(mass),
        Kind::Transmissibility { reference: None },
        &r.f,
    );
    let mut checked = 0;
    for i in 1..r.f.len() {
        if coh[i] > 0.95 {
            let e = exact[i].unwrap();
            let d = (C64::new(h1[i].re, h1[i].im) - e).norm() / e.norm();
            assert!(d < 0.03, "f = {}: H1 {} vs exact {e} ({:.2} %)", r.f[i], h1[i], 100.0 * d);
            checked += 1;
        }
    }
    assert!(checked > 500, "only {checked} coherent bins");
}
