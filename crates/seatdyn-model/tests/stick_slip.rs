//! Event-driven stick/slip friction against the closed-form mass-on-belt solution
//! (spring k to a wall, Coulomb friction F0 to a belt at constant speed v_b, equal
//! static and kinetic friction): slip from rest, x = F0/k (1 - cos wt) until the mass
//! reaches the belt speed; stick, x = x1 + v_b (t - t1) until k x = F0; slip again,
//! x = F0/k + v_b/w sin(w (t - t2)).

#![allow(clippy::needless_range_loop)]

use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use seatdyn_solve::Method;
use std::path::Path;

const MODEL: &str = r#"
[model]
gravity = 0.0
[nodes.wall]
kind = "fixed"
[nodes.belt]
kind = "base"
[nodes.mass]
mass = 1.0
[elements.spring]
type = "spring"
a = "mass"
b = "wall"
k = 100.0
[elements.friction]
type = "friction"
a = "mass"
b = "belt"
f0 = 5.0
model = "stick_slip"
[excitations.drive]
node = "belt"
quantity = "velocity"
signal = "constant"
value = 0.3
[initial]
"mass.x" = 0.0
[output]
fs = 1000.0
duration = 0.6
"#;

fn exact(t: f64) -> (f64, f64) {
    let (m, k, f0, vb): (f64, f64, f64, f64) = (1.0, 100.0, 5.0, 0.3);
    let w = (k / m).sqrt();
    let t1 = (vb * k / (f0 * w)).asin() / w;
    let x1 = f0 / k * (1.0 - (w * t1).cos());
    let t2 = t1 + (f0 / k - x1) / vb;
    if t <= t1 {
        (f0 / k * (1.0 - (w * t).cos()), f0 / k * w * (w * t).sin())
    } else if t <= t2 {
        (x1 + vb * (t - t1), vb)
    } else {
        (f0 / k + vb / w * (w * (t - t2)).sin(), vb * (w * (t - t2)).cos())
    }
}

#[test]
fn mass_on_belt_matches_closed_form() {
    for method in [Method::Dopri5, Method::Dop853, Method::Radau5] {
        let model = Model::parse("belt.toml", MODEL, Path::new(".")).unwrap();
        let opts = RunOptions { method: Some(method), rtol: Some(1e-12), atol: Some(1e-14), ..Default::default() };
        let mut prep = prepare(&model, &opts).unwrap();
        let out = prep.run(&mut |_| {}).unwrap();
        assert!(out.stats.events >= 2, "{method:?}: stick and release events, got {}", out.stats.events);
        let x = out.channel("mass.x").unwrap();
        let v = out.channel("mass.v").unwrap();
        let f = out.channel("friction.f").unwrap();
        let mut worst: f64 = 0.0;
        for i in 0..x.len() {
            let t = i as f64 / 1000.0;
            let (xe, ve) = exact(t);
            worst = worst.max((x[i] - xe).abs() / 0.05).max((v[i] - ve).abs() / 0.5);
        }
        assert!(worst < 1e-7, "{method:?}: relative error {worst:e}");
        // While stuck, the friction force is the holding force -k x (|f| <= F0).
        let i = 130; // t = 0.13 s lies in the stick phase (0.064 s to 0.198 s)
        assert!((f[i] + 100.0 * x[i]).abs() < 1e-9, "stuck force {} vs {}", f[i], -100.0 * x[i]);
        assert!(f[i].abs() <= 5.0);
        // Sliding, the force is F0 against the relative motion (belt faster: -F0).
        assert!((f[30] + 5.0).abs() < 1e-12 && (f[400] + 5.0).abs() < 1e-12);
    }
}
