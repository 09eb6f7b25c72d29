//! Differential evolution: known minima, thread-count independence, bit-identical
//! resume after an interruption, and recovery of a 3-DOF model's parameters.

use seatdyn_identify::de::{minimize, DeSettings};
use seatdyn_identify::{Parameter, Space};
use std::path::Path;

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2).map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2)).sum()
}

fn space(n: usize) -> Space {
    Space::new((0..n).map(|i| Parameter { path: format!("x{i}"), lo: -2.0, hi: 3.0, log: false }).collect()).unwrap()
}

fn tight(seed: u64) -> DeSettings {
    DeSettings { tol: 1e-12, atol: 1e-16, max_generations: 3000, seed, ..DeSettings::default() }
}

/// Reference: the Rosenbrock function's minimum at (1, ..., 1), cost 0.
#[test]
fn finds_the_rosenbrock_minimum() {
    for n in [2, 4] {
        let r = minimize(&rosenbrock, &space(n), &tight(3), None, false, &mut |_| {}).unwrap();
        assert!(r.x.iter().all(|v| (v - 1.0).abs() < 1e-3), "{n}: {:?} ({})", r.x, r.reason);
        assert!(r.cost < 1e-8);
    }
}

#[test]
fn identical_on_one_and_two_threads() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            minimize(
                &rosenbrock,
                &space(3),
                &DeSettings { max_generations: 60, seed: 9, ..DeSettings::default() },
                None,
                false,
                &mut |_| {},
            )
            .unwrap()
        })
    };
    assert_eq!(run(1), run(2));
}

/// An objective that dies in the middle of generation 7 leaves the checkpoint of
/// generation 6; resuming from it ends with bit-identical results.
#[test]
fn resume_after_interruption_is_bit_identical() {
    let dir = std::env::temp_dir().join(format!("seatdyn-de-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ck = dir.join("de.json");
    let s = DeSettings { max_generations: 40, seed: 5, ..DeSettings::default() };
    let sp = space(3);
    let full = minimize(&rosenbrock, &sp, &s, None, false, &mut |_| {}).unwrap();
    // np = 45; generation 7 evaluations are 46*... die after 45 + 6*45 + 20 evaluations.
    let count = std::sync::atomic::AtomicUsize::new(0);
    let dying = |x: &[f64]| {
        if count.fetch_add(1, std::sync::atomic::Ordering::SeqCst) == 45 + 6 * 45 + 20 {
            panic!("killed");
        }
        rosenbrock(x)
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let died = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        pool.install(|| minimize(&dying, &sp, &s, Some(&ck), false, &mut |_| {}))
    }));
    assert!(died.is_err(), "the run should have been interrupted");
    let text = std::fs::read_to_string(&ck).unwrap();
    assert!(text.contains("\"generation\":6"), "checkpoint after generation 6");
    let resumed = minimize(&rosenbrock, &sp, &s, Some(&ck), true, &mut |_| {}).unwrap();
    assert_eq!(resumed, full);
    // Resuming with other settings is refused.
    let other = DeSettings { seed: 6, ..s.clone() };
    assert!(minimize(&rosenbrock, &sp, &other, Some(&ck), true, &mut |_| {}).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A linear 3-DOF chain driven by random base motion: the stiffnesses and one damping
/// are identified from its noise-free top-mass acceleration (r.m.s. misfit) within
/// 1e-3 of the true values.
#[test]
fn recovers_a_three_dof_model() {
    use seatdyn_model::simulate::{prepare, RunOptions};
    use seatdyn_model::Model;
    let text = r#"
[model]
gravity = 0.0
[nodes.base]
kind = "base"
[nodes.m1]
mass = 20.0
[nodes.m2]
mass = 15.0
[nodes.m3]
mass = 50.0
[elements.k1]
type = "spring"
a = "m1"
b = "base"
k = 40000.0
[elements.c1]
type = "damper"
a = "m1"
b = "base"
c = 600.0
[elements.k2]
type = "spring"
a = "m2"
b = "m1"
k = 25000.0
[elements.c2]
type = "damper"
a = "m2"
b = "m1"
c = 300.0
[elements.k3]
type = "spring"
a = "m3"
b = "m2"
k = 60000.0
[elements.c3]
type = "damper"
a = "m3"
b = "m2"
c = 900.0
[excitations.floor]
node = "base"
quantity = "acceleration"
signal = "random"
rms = 1.0
f_lo = 0.5
f_hi = 30.0
duration = 4.0
seed = 2
[solver]
method = "dop853"
rtol = 1e-10
atol = 1e-12
[output]
fs = 128.0
"#;
    let model = Model::parse("chain.toml", text, Path::new(".")).unwrap();
    let simulate = |m: &Model| -> Vec<f64> {
        let mut p = prepare(m, &RunOptions::default()).unwrap();
        p.run(&mut |_| {}).unwrap().channel("m3.a").unwrap()
    };
    let measured = simulate(&model);
    let paths = ["k1.k", "k2.k", "c3.c"];
    let truth = [40000.0, 25000.0, 900.0];
    let sp = Space::new(
        paths
            .iter()
            .zip(truth)
            .map(|(p, t)| Parameter { path: p.to_string(), lo: t * 0.5, hi: t * 2.0, log: true })
            .collect(),
    )
    .unwrap();
    let cost = |x: &[f64]| -> f64 {
        let mut m = model.clone();
        for (p, v) in paths.iter().zip(x) {
            m.set(p, *v, None).unwrap();
        }
        let y = simulate(&m);
        (y.iter().zip(&measured).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / y.len() as f64).sqrt()
    };
    let s = DeSettings { tol: 1e-10, atol: 1e-12, max_generations: 300, seed: 11, ..DeSettings::default() };
    let r = minimize(&cost, &sp, &s, None, false, &mut |_| {}).unwrap();
    for ((got, want), p) in r.x.iter().zip(truth).zip(paths) {
        assert!((got - want).abs() < 1e-3 * want, "{p}: {got} vs {want} ({}, cost {:e})", r.reason, r.cost);
    }
}
