//! Linear SDOF and 2-DOF models run through model files and every integrator, against
//! closed-form solutions: the damped free response, and the harmonic base-excited
//! response (steady state from the complex frequency response plus the homogeneous
//! solution that meets the initial conditions). For 2-DOF the homogeneous part is the
//! matrix exponential (scaling and squaring of a Taylor series, independent of the
//! integrators).

#![allow(clippy::needless_range_loop)]

use seatdyn_model::simulate::{prepare, Output, RunOptions};
use seatdyn_model::Model;
use seatdyn_solve::Method;
use std::path::Path;

mod common;

const METHODS: [Method; 3] = [Method::Dopri5, Method::Dop853, Method::Radau5];

fn run(text: &str, method: Method) -> Output {
    let model = Model::parse("test.toml", text, Path::new(".")).unwrap();
    let opts = RunOptions { method: Some(method), rtol: Some(1e-13), atol: Some(1e-15), ..Default::default() };
    let mut prep = prepare(&model, &opts).unwrap();
    prep.run(&mut |_| {}).unwrap()
}

fn assert_close(name: &str, got: &[f64], want: &[f64], tol: f64) {
    let scale = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let err = got.iter().zip(want).fold(0.0f64, |a, (g, w)| a.max((g - w).abs()));
    assert!(err <= tol * scale, "{name}: max error {err:e} vs scale {scale:e} (relative {:e})", err / scale);
}

const SDOF: &str = r#"
[model]
gravity = 0.0
[nodes.base]
kind = "base"
[nodes.m]
mass = 70.0
[elements.k]
type = "spring"
a = "m"
b = "base"
k = 60000.0
[elements.c]
type = "damper"
a = "m"
b = "base"
c = 400.0
[output]
fs = 500.0
duration = 3.0
"#;

/// Free response of a damped SDOF from x(0) = 0.01 m.
#[test]
fn sdof_free_response() {
    let text = format!("{SDOF}\n[initial]\n\"m.x\" = 0.01\n");
    let (m, k, c): (f64, f64, f64) = (70.0, 60000.0, 400.0);
    let wn = (k / m).sqrt();
    let z = c / (2.0 * (k * m).sqrt());
    let wd = wn * (1.0 - z * z).sqrt();
    for method in METHODS {
        let out = run(&text, method);
        let x = out.channel("m.x").unwrap();
        let want: Vec<f64> = (0..x.len())
            .map(|i| {
                let t = i as f64 / 500.0;
                0.01 * (-z * wn * t).exp() * ((wd * t).cos() + z * wn / wd * (wd * t).sin())
            })
            .collect();
        assert_close(&format!("{method:?} free"), &x, &want, 1e-8);
    }
}

/// Harmonic base displacement X sin(w t), started from the static equilibrium (mass at
/// rest at 0 while the base moves with velocity X w at t = 0).
#[test]
fn sdof_harmonic_base_excitation() {
    let (xa, f) = (0.005, 4.0);
    let text = format!(
        "{SDOF}\n[excitations.floor]\nnode = \"base\"\nquantity = \"displacement\"\nsignal = \"harmonic\"\namplitude = {xa}\nfrequency = {f}\n"
    );
    let (m, k, c): (f64, f64, f64) = (70.0, 60000.0, 400.0);
    let w = 2.0 * std::f64::consts::PI * f;
    // H = (k + i c w) / (k - m w^2 + i c w)
    let (nr, ni) = (k, c * w);
    let (dr, di) = (k - m * w * w, c * w);
    let den = dr * dr + di * di;
    let (hr, hi) = ((nr * dr + ni * di) / den, (ni * dr - nr * di) / den);
    let (mag, ph) = ((hr * hr + hi * hi).sqrt(), hi.atan2(hr));
    let xp = |t: f64| xa * mag * (w * t + ph).sin();
    let vp = |t: f64| xa * mag * w * (w * t + ph).cos();
    let wn = (k / m).sqrt();
    let z = c / (2.0 * (k * m).sqrt());
    let wd = wn * (1.0 - z * z).sqrt();
    let a0 = 0.0 - xp(0.0);
    let b0 = (0.0 - vp(0.0) + z * wn * a0) / wd;
    for method in METHODS {
        let out = run(&text, method);
        let x = out.channel("m.x").unwrap();
        let want: Vec<f64> = (0..x.len())
            .map(|i| {
                let t = i as f64 / 500.0;
                xp(t) + (-z * wn * t).exp() * (a0 * (wd * t).cos() + b0 * (wd * t).sin())
            })
            .collect();
        assert_close(&format!("{method:?} harmonic"), &x, &want, 1e-8);
        // The base channels are the prescribed motion.
        let xb = out.channel("base.x").unwrap();
        let ab = out.channel("base.a").unwrap();
        for i in (0..xb.len()).step_by(97) {
            let t = i as f64 / 500.0;
            assert!((xb[i] - xa * (w * t).sin()).abs() < 1e-15);
            assert!((ab[i] + xa * w * w * (w * t).sin()).abs() < 1e-12);
        }
    }
}

// ---- 2-DOF chain: base - k1,c1 - m1 - k2,c2 - m2 ----

/// The shared chain without gravity, sampled at 400 Hz for 2 s.
fn two_dof() -> String {
    format!("{}[output]\nfs = 400.0\nduration = 2.0\n", common::two_dof_chain(0.0))
}

/// State matrix of the 2-DOF chain, state (x1, v1, x2, v2), and the base input matrix
/// (columns: base displacement, base velocity).
fn two_dof_matrices() -> ([[f64; 4]; 4], [[f64; 2]; 4]) {
    let (m1, m2, k1, c1, k2, c2) = (14.6, 70.0, 32300.0, 514.0, 50000.0, 677.6);
    let a = [
        [0.0, 1.0, 0.0, 0.0],
        [-(k1 + k2) / m1, -(c1 + c2) / m1, k2 / m1, c2 / m1],
        [0.0, 0.0, 0.0, 1.0],
        [k2 / m2, c2 / m2, -k2 / m2, -c2 / m2],
    ];
    let b = [[0.0, 0.0], [k1 / m1, c1 / m1], [0.0, 0.0], [0.0, 0.0]];
    (a, b)
}

fn mat_mul(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

/// exp(A t) by scaling and squaring with a 30-term Taylor series.
fn expm(a: &[[f64; 4]; 4], t: f64) -> [[f64; 4]; 4] {
    let norm: f64 = a.iter().map(|r| r.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max) * t.abs();
    let s = (norm.max(1e-300).log2().ceil().max(0.0) as i32) + 4;
    let scale = t / 2f64.powi(s);
    let mut term = [[0.0; 4]; 4];
    let mut sum = [[0.0; 4]; 4];
    for i in 0..4 {
        term[i][i] = 1.0;
        sum[i][i] = 1.0;
    }
    let mut at = *a;
    at.iter_mut().for_each(|r| r.iter_mut().for_each(|v| *v *= scale));
    for k in 1..30 {
        term = mat_mul(&term, &at);
        term.iter_mut().for_each(|r| r.iter_mut().for_each(|v| *v /= k as f64));
        for i in 0..4 {
            for j in 0..4 {
                sum[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..s {
        sum = mat_mul(&sum, &sum);
    }
    sum
}

fn apply(m: &[[f64; 4]; 4], x: &[f64; 4]) -> [f64; 4] {
    let mut y = [0.0; 4];
    for i in 0..4 {
        for j in 0..4 {
            y[i] += m[i][j] * x[j];
        }
    }
    y
}

#[test]
fn two_dof_free_response() {
    let text = format!("{}\n[initial]\n\"m1.x\" = 0.002\n\"m2.x\" = -0.01\n\"m2.v\" = 0.05\n", two_dof());
    let (a, _) = two_dof_matrices();
    let x0 = [0.002, 0.0, -0.01, 0.05];
    for method in METHODS {
        let out = run(&text, method);
        for (ch, idx) in [("m1.x", 0), ("m2.x", 2), ("m2.v", 3)] {
            let got = out.channel(ch).unwrap();
            let want: Vec<f64> = (0..got.len()).map(|i| apply(&expm(&a, i as f64 / 400.0), &x0)[idx]).collect();
            assert_close(&format!("{method:?} 2-DOF free {ch}"), &got, &want, 1e-8);
        }
    }
}

/// Harmonic base displacement: steady state from the complex response of the state
/// equations, homogeneous part by the matrix exponential.
#[test]
fn two_dof_harmonic_base_excitation() {
    let (xa, f) = (0.004, 6.5);
    let text = format!(
        "{}\n[excitations.floor]\nnode = \"base\"\nquantity = \"displacement\"\nsignal = \"harmonic\"\namplitude = {xa}\nfrequency = {f}\n",
        two_dof()
    );
    let (a, b) = two_dof_matrices();
    let w = 2.0 * std::f64::consts::PI * f;
    // Steady state X e^{iwt}: (i w I - A) X = B [1, i w] xa; solve the 8x8 real system.
    let mut m = [[0.0f64; 8]; 8];
    let mut r = [0.0f64; 8];
    for i in 0..4 {
        for j in 0..4 {
            m[i][j] = -a[i][j];
            m[i + 4][j + 4] = -a[i][j];
        }
        m[i][i + 4] = -w;
        m[i + 4][i] = w;
        r[i] = b[i][0] * xa; // real part of B u
        r[i + 4] = b[i][1] * w * xa; // imaginary part
    }
    // Gaussian elimination with partial pivoting.
    for k in 0..8 {
        let p = (k..8).max_by(|&x, &y| m[x][k].abs().partial_cmp(&m[y][k].abs()).unwrap()).unwrap();
        m.swap(k, p);
        r.swap(k, p);
        for i in k + 1..8 {
            let l = m[i][k] / m[k][k];
            for j in k..8 {
                m[i][j] -= l * m[k][j];
            }
            r[i] -= l * r[k];
        }
    }
    let mut xs = [0.0f64; 8];
    for i in (0..8).rev() {
        let s: f64 = (i + 1..8).map(|j| m[i][j] * xs[j]).sum();
        xs[i] = (r[i] - s) / m[i][i];
    }
    // Base displacement xa sin(wt) = Im(xa e^{iwt}): steady state = Im(X e^{iwt}).
    let steady = |t: f64| -> [f64; 4] {
        let (s, c) = (w * t).sin_cos();
        let mut y = [0.0; 4];
        for i in 0..4 {
            y[i] = xs[i] * s + xs[i + 4] * c;
        }
        y
    };
    let s0 = steady(0.0);
    let h0 = [-s0[0], -s0[1], -s0[2], -s0[3]];
    for method in METHODS {
        let out = run(&text, method);
        for (ch, idx) in [("m1.x", 0), ("m2.x", 2)] {
            let got = out.channel(ch).unwrap();
            let want: Vec<f64> = (0..got.len())
                .map(|i| {
                    let t = i as f64 / 400.0;
                    steady(t)[idx] + apply(&expm(&a, t), &h0)[idx]
                })
                .collect();
            assert_close(&format!("{method:?} 2-DOF harmonic {ch}"), &got, &want, 1e-8);
        }
    }
}
