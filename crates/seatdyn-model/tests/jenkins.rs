//! The Jenkins element (spring in series with a Coulomb slider) and an Iwan model made
//! of several, driven through a prescribed harmonic extension, against the closed
//! form of elastic-perfectly-plastic hysteresis: the force follows the play operator
//! of the extension, the steady loop encloses 4 f0 (A - f0/k), and the secant
//! stiffness above yield is (f0 + k_inf A) / A, falling with amplitude.

use seatdyn_fe::testing::play;
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use std::f64::consts::PI;
use std::path::Path;

const K1: f64 = 5.0e4;
const F1: f64 = 60.0;
const K2: f64 = 2.0e4;
const F2: f64 = 150.0;
const K_INF: f64 = 1.0e4;
const FREQ: f64 = 2.0;

fn model(amplitude: f64) -> Model {
    let text = format!(
        r#"
[nodes.platform]
kind = "base"
[nodes.frame]
kind = "fixed"
[elements.slider1]
type = "jenkins"
a = "platform"
b = "frame"
k = {K1}
f0 = {F1}
[elements.slider2]
type = "jenkins"
a = "platform"
b = "frame"
k = {K2}
f0 = {F2}
[elements.spring]
type = "spring"
a = "platform"
b = "frame"
k = {K_INF}
[excitations.drive]
node = "platform"
quantity = "displacement"
signal = "harmonic"
amplitude = {amplitude}
frequency = {FREQ}
[solver]
rtol = 1e-10
atol = 1e-14
# No mass: the sliders' travel is the only state, constant while stuck, so nothing
# else would keep the steps short enough to see each reversal of the drive.
max_step = 2e-3
[output]
fs = 20000.0
duration = 1.5
"#
    );
    Model::parse("iwan.toml", &text, Path::new(".")).unwrap()
}

struct Run {
    u: Vec<f64>,
    f1: Vec<f64>,
    f2: Vec<f64>,
    total: Vec<f64>,
}

fn run(amplitude: f64) -> Run {
    let mut prep = prepare(&model(amplitude), &RunOptions::default()).unwrap();
    let out = prep.run(&mut |_| {}).unwrap();
    let f1 = out.channel("slider1.f").unwrap();
    let f2 = out.channel("slider2.f").unwrap();
    let fs = out.channel("spring.f").unwrap();
    let u: Vec<f64> = (0..f1.len()).map(|i| amplitude * (2.0 * PI * FREQ * i as f64 / out.fs).sin()).collect();
    let total = (0..f1.len()).map(|i| f1[i] + f2[i] + fs[i]).collect();
    Run { u, f1, f2, total }
}

#[test]
fn jenkins_force_is_the_play_operator() {
    // Reference: the play operator of the exact extension, sample by sample, for both
    // sliders (they stop at the same instants: one event switches both); the slip and
    // stick events are located, so the force is right to the tolerance.
    let r = run(0.01);
    for (f, k, f0) in [(&r.f1, K1, F1), (&r.f2, K2, F2)] {
        let want = play(k, f0, &r.u);
        for (i, (f, w)) in f.iter().zip(&want).enumerate() {
            assert!((f - w).abs() < 1e-6 * f0, "slider f0 = {f0}, sample {i}: {f} vs {w}");
        }
    }
}

#[test]
fn loop_area_and_secant_follow_the_closed_form() {
    // Reference: over a steady cycle of amplitude A each slipping element dissipates
    // 4 f0 (A - f0/k) and a stuck one nothing; the peak force is the spring's k_inf A
    // plus each element's f0 (slipping) or k A (stuck). The trapezoidal sum over
    // 10 000 samples a cycle is within 1e-8 of the area.
    let mut last_secant = f64::INFINITY;
    for a in [0.002, 0.005, 0.01, 0.03] {
        let r = run(a);
        let per_cycle = (20000.0 / FREQ) as usize;
        let start = r.u.len() - 1 - per_cycle;
        let area: f64 = (start..r.u.len() - 1)
            .map(|i| 0.5 * (r.total[i] + r.total[i + 1]) * (r.u[i + 1] - r.u[i]))
            .sum::<f64>()
            .abs();
        let dissipation = |k: f64, f0: f64| if k * a > f0 { 4.0 * f0 * (a - f0 / k) } else { 0.0 };
        let closed = dissipation(K1, F1) + dissipation(K2, F2);
        assert!((area - closed).abs() < 1e-6 * closed.max(1e-3), "A = {a}: loop area {area} vs {closed}");
        let peak = |k: f64, f0: f64| (k * a).min(f0);
        let range = r.total[start..].iter().cloned().fold(f64::MIN, f64::max)
            - r.total[start..].iter().cloned().fold(f64::MAX, f64::min);
        let secant = range / (2.0 * a);
        let closed_secant = (peak(K1, F1) + peak(K2, F2) + K_INF * a) / a;
        assert!((secant - closed_secant).abs() < 1e-6 * closed_secant, "A = {a}: {secant} vs {closed_secant}");
        assert!(secant < last_secant, "the secant stiffness falls with amplitude");
        last_secant = secant;
    }
}
