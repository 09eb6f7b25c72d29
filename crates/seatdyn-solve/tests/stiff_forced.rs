//! Radau IIA on a stiff, harmonically forced mechanical model (study 4's pilot on a light
//! cushion mass: an overdamped mode near -8300 1/s, forcing at 10 Hz), against scipy.

use seatdyn_solve::{integrate, Method, OdeSystem, Options, Stats};

const M: [f64; 5] = [8.3, 30.5, 12.7, 18.5, 0.25];
/// Springs and dampers `(a, b, k N/m, c N s/m)` between the masses (0-based).
const LINKS: [(usize, usize, f64, f64); 5] =
    [(0, 1, 325e3, 400.0), (1, 2, 183e3, 4850.0), (2, 3, 162e3, 4550.0), (1, 3, 90e3, 2100.0), (3, 4, 190e3, 2100.0)];
/// Cushion to ground: F = K1 z + K3 z^3; force 100 N at 10 Hz on the cushion mass.
const K1: f64 = 0.21e6;
const K3: f64 = 0.25e12;

struct Pilot;

impl OdeSystem for Pilot {
    fn dim(&self) -> usize {
        10
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        let (z, v) = y.split_at(5);
        let mut f = [0.0; 5];
        for &(a, b, k, c) in &LINKS {
            let s = k * (z[a] - z[b]) + c * (v[a] - v[b]);
            f[a] -= s;
            f[b] += s;
        }
        f[4] += -K1 * z[4] - K3 * z[4].powi(3) + 100.0 * (2.0 * std::f64::consts::PI * 10.0 * t).sin();
        d[..5].copy_from_slice(v);
        for i in 0..5 {
            d[5 + i] = f[i] / M[i];
        }
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        j.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..5 {
            j[i * 10 + 5 + i] = 1.0;
        }
        for &(a, b, k, c) in &LINKS {
            for (r, s) in [(a, -1.0), (b, 1.0)] {
                j[(5 + r) * 10 + a] += s * k / M[r];
                j[(5 + r) * 10 + b] -= s * k / M[r];
                j[(5 + r) * 10 + 5 + a] += s * c / M[r];
                j[(5 + r) * 10 + 5 + b] -= s * c / M[r];
            }
        }
        j[9 * 10 + 4] -= (K1 + 3.0 * K3 * y[4] * y[4]) / M[4];
    }
}

/// Reference: scipy 1.x `solve_ivp(method="Radau", rtol=1e-6, atol=1e-12, jac=exact)`
/// takes 3183 steps over 4 s from rest; the end state is scipy DOP853 at rtol 1e-13.
/// Radau must take no more steps than scipy's (it took four times as many while the
/// error estimate used the last stage's derivative instead of f(t + h, y_new)), reach
/// the reference state within the tolerance, and reuse its factorizations.
#[test]
fn radau_on_stiff_forced_model_matches_scipy_step_count_and_state() {
    let reference: [f64; 10] = [
        -0.00013989625744271963,
        -0.00012778956458047615,
        -0.00015523440165236485,
        -0.0002009748236096593,
        -0.0001907065316199446,
        -0.017036831925689153,
        -0.015430629645316283,
        -0.01251910976625434,
        -0.007222762758972992,
        0.011656287233070878,
    ];
    let opts = Options { rtol: 1e-6, atol: 1e-12, dense_output: false, ..Options::default() };
    let (mut t, mut y, mut h, mut s) = (0.0, vec![0.0; 10], 0.0, Stats::default());
    integrate(&Pilot, Method::Radau5, &mut t, &mut y, 4.0, &opts, &mut h, &mut s, |_| {}).unwrap();
    assert!(s.steps_accepted <= 3183, "{s:?}");
    for i in 0..10 {
        // Relative to the largest displacement (or velocity) of the model.
        let group = &reference[(i / 5) * 5..(i / 5) * 5 + 5];
        let scale = group.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!((y[i] - reference[i]).abs() < 2e-6 * scale, "state {i}: {} vs {}", y[i], reference[i]);
    }
    assert!(s.lu_decompositions < s.steps_accepted, "factorizations reused: {s:?}");
    assert!(s.jacobian_evals * 3 < s.steps_accepted, "Jacobian reused: {s:?}");
}
