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

/// Study 4's occupant free to leave the cushion (models/pilot-cushion-contact.toml) at
/// F0 = 18.5 kN: the pelvis lifts off and lands every period with a relative speed of
/// about 0.24 m/s, so the damped contact's force jumps by c v on each landing. At one
/// landing near t = 10.18 s the crossing came closer than the resolution of t, and the
/// steps shrank towards it until the run failed ("step size below the floating-point
/// resolution of t"); the crossing must be passed and the run finished. Reference: the
/// static preload (70 kg, the contact compressed by m g / k4 at rest) and lift-off
/// itself (the contact's extension positive during the run).
#[test]
fn a_landing_closer_than_the_resolution_of_t_is_passed() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/pilot-cushion-contact.toml");
    let mut model = Model::load(&file).unwrap();
    model.set("rotor.amplitude", 18511.237041033524, None).unwrap();
    let opts = RunOptions { duration: Some(11.0), fs: Some(2000.0), ..Default::default() };
    let mut prep = prepare(&model, &opts).unwrap();
    // At rest the body's weight compresses the seat contact by m g / k.
    let body: f64 = 8.3 + 30.5 + 12.7 + 18.5;
    let (i4, ic) = (prep.system.state_index("m4.x").unwrap(), prep.system.state_index("mc.x").unwrap());
    let static_u = prep.start[i4] - prep.start[ic];
    assert!((static_u + body * 9.80665 / 190e3).abs() < 1e-9, "static extension {static_u}");
    let out = prep.run(&mut |_| {}).unwrap();
    let (x4, xc) = (out.channel("m4.x").unwrap(), out.channel("mc.x").unwrap());
    let lift = x4.iter().zip(&xc).map(|(a, b)| a - b).fold(f64::MIN, f64::max);
    assert!(lift > 1e-3, "the pelvis should leave the cushion: largest extension {lift} m");
}
