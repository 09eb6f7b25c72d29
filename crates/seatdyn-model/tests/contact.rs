//! Unilateral contact and end stops, located by events, against closed forms for a
//! mass with no other force: an elastic impact on a linear contact spring lasts half a
//! period of the contact oscillator, pi / w with w = sqrt(k / m), and returns the
//! incoming speed; between two end stops the motion is periodic with period
//! 2 (u_max - u_min) / v0 + 2 pi / w.

use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use seatdyn_solve::Method;
use std::path::Path;

fn run(text: &str, method: Method) -> seatdyn_model::simulate::Output {
    let model = Model::parse("contact.toml", text, Path::new(".")).unwrap();
    let opts = RunOptions { method: Some(method), rtol: Some(1e-11), atol: Some(1e-13), ..Default::default() };
    let mut prep = prepare(&model, &opts).unwrap();
    prep.run(&mut |_| {}).unwrap()
}

/// The mass starts 0.01 m above a contact spring moving down at 0.5 m/s: contact from
/// t1 = 0.02 s to t1 + pi/w, then it leaves upwards at 0.5 m/s (lift-off).
#[test]
fn elastic_impact_on_unilateral_contact() {
    let text = r#"
[model]
gravity = 0.0
[nodes.ground]
kind = "fixed"
[nodes.occupant]
mass = 2.0
[elements.cushion]
type = "contact"
a = "occupant"
b = "ground"
gap = 0.0
k = 8000.0
[initial]
"occupant.x" = 0.01
"occupant.v" = -0.5
[output]
fs = 10000.0
duration = 0.2
"#;
    let w = (8000.0f64 / 2.0).sqrt();
    let (t1, v0) = (0.02, 0.5);
    let t2 = t1 + std::f64::consts::PI / w;
    let exact = |t: f64| -> f64 {
        if t <= t1 {
            0.01 - v0 * t
        } else if t <= t2 {
            -(v0 / w) * (w * (t - t1)).sin()
        } else {
            v0 * (t - t2)
        }
    };
    for method in [Method::Dopri5, Method::Dop853, Method::Radau5] {
        let out = run(text, method);
        let x = out.channel("occupant.x").unwrap();
        let f = out.channel("cushion.f").unwrap();
        for (i, xi) in x.iter().enumerate() {
            let t = i as f64 / 10000.0;
            assert!((xi - exact(t)).abs() < 1e-8, "{method:?} t = {t}: {xi} vs {}", exact(t));
            // The contact only pushes (f <= 0 is compression) and is free after lift-off.
            assert!(f[i] <= 0.0);
            if t > t2 + 1e-3 {
                assert_eq!(f[i], 0.0);
            }
        }
        assert!(out.stats.events >= 2, "{method:?}: contact closing and opening events");
    }
}

/// A free mass bouncing between two stiff end stops.
#[test]
fn end_stops_bounce_with_the_closed_form_period() {
    let text = r#"
[model]
gravity = 0.0
[nodes.base]
kind = "fixed"
[nodes.seat]
mass = 10.0
[elements.stops]
type = "end_stop"
a = "seat"
b = "base"
u_min = -0.02
u_max = 0.02
k = 1e6
[initial]
"seat.v" = 0.4
[output]
fs = 20000.0
duration = 0.5
"#;
    let w = (1e6f64 / 10.0).sqrt();
    let period = 2.0 * 0.04 / 0.4 + 2.0 * std::f64::consts::PI / w;
    for method in [Method::Dopri5, Method::Dop853, Method::Radau5] {
        let out = run(text, method);
        let v = out.channel("seat.v").unwrap();
        let x = out.channel("seat.x").unwrap();
        // After one period the state repeats (elastic stops conserve energy).
        let k = (period * 20000.0).round() as usize;
        let dt_off = k as f64 / 20000.0 - period;
        // x moves at +0.4 m/s at t = 0 and at t = period: compare with that offset.
        assert!((x[k] - (0.0 + 0.4 * dt_off)).abs() < 1e-7, "{method:?}: x after a period {}", x[k]);
        assert!((v[k] - 0.4).abs() < 1e-7, "{method:?}: v after a period {}", v[k]);
        // Penetration into the stop: v0 / w beyond the limit.
        let max_x = x.iter().cloned().fold(f64::MIN, f64::max);
        assert!((max_x - (0.02 + 0.4 / w)).abs() < 1e-7, "{method:?}: max {max_x}");
        assert!(out.stats.events >= 4);
    }
}
