//! Standard excitations through model files: ISO 7096 classes and ISO 8608 roads.

#![allow(clippy::needless_range_loop)]

use seatdyn_model::linear::{Input, Kind, Linear, Response};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use seatdyn_signal::spectral::{welch, WelchConfig};
use seatdyn_signal::standard::{iso8608_temporal_psd, Iso7096};
use std::path::Path;

fn models() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

fn seat_on(excitation: &str) -> String {
    format!(
        r#"
[model]
gravity = 9.81
[nodes.floor]
kind = "base"
[nodes.seat]
mass = 70.0
[elements.k]
type = "spring"
a = "seat"
b = "floor"
k = 30000.0
[elements.c]
type = "damper"
a = "seat"
b = "floor"
c = 900.0
[excitations.input]
node = "floor"
{excitation}
[output]
fs = 200.0
"#
    )
}

/// An EM6 input (ISO 7096) on a seat floor: the floor acceleration's r.m.s. is the
/// class target within 2 %.
#[test]
fn iso7096_input_through_a_model() {
    let text =
        seat_on("quantity = \"acceleration\"\nsignal = \"iso7096\"\nclass = \"EM6\"\nduration = 61.44\nseed = 4");
    let model = Model::parse("em6.toml", &text, &models()).unwrap();
    let mut prep = prepare(&model, &RunOptions::default()).unwrap();
    let out = prep.run(&mut |_| {}).unwrap();
    let a = out.channel("floor.a").unwrap();
    let rms = (a.iter().map(|v| v * v).sum::<f64>() / a.len() as f64).sqrt();
    let target = Iso7096(6).target_rms();
    assert!((rms - target).abs() < 0.02 * target, "{rms} vs {target}");
}

/// Reference: the ISO 8608 temporal PSD Gd(n0) (n/n0)^-2 / V and, through the
/// quarter-car, |H(f)|^2 times it, with H the model's exact transmissibility. The
/// generated floor acceleration's power in each one-third-octave band from 1 to 20 Hz
/// (Welch, 0.1 Hz bins) follows the product within 10 %, and on average within 3 %
/// (random phases: the estimate scatters; bands average it).
#[test]
fn iso8608_road_through_the_quarter_car() {
    let text = seat_on(
        "quantity = \"acceleration\"\nsignal = \"iso8608\"\nclass = \"C\"\nspeed = 20.0\nduration = 600.0\nseed = 9\nvehicle = \"quarter-car.toml\"",
    );
    let model = Model::parse("road.toml", &text, &models()).unwrap();
    let mut prep = prepare(&model, &RunOptions { duration: Some(600.0), ..Default::default() }).unwrap();
    let out = prep.run(&mut |_| {}).unwrap();
    let a = out.channel("floor.a").unwrap();
    let s = welch(&a, &WelchConfig { nperseg: Some(2048), ..WelchConfig::new(out.fs) }).unwrap();
    let car = Model::load(&models().join("quarter-car.toml")).unwrap();
    let cp = prepare(&car, &RunOptions { duration: Some(1.0), ..Default::default() }).unwrap();
    let lin = Linear::new(&cp.system, 0.0, &cp.start);
    let h = lin.frequency_response(
        Input::Base(car.node("road").unwrap()),
        Response::Node(car.node("body").unwrap()),
        Kind::Transmissibility { reference: None },
        &s.f,
    );
    let want: Vec<f64> = s
        .f
        .iter()
        .zip(&h)
        .map(|(f, h)| {
            h.unwrap().norm_sqr() * iso8608_temporal_psd(256e-6, 20.0, *f) * (2.0 * std::f64::consts::PI * f).powi(4)
        })
        .collect();
    let (mut sum, mut count) = (0.0, 0);
    for band in 0..=13 {
        let fc = 10f64.powf(band as f64 / 10.0);
        let (lo, hi) = (fc / 10f64.powf(0.05), fc * 10f64.powf(0.05));
        let (mut got, mut exp) = (0.0, 0.0);
        for i in 0..s.f.len() {
            if s.f[i] >= lo && s.f[i] < hi {
                got += s.p[i];
                exp += want[i];
            }
        }
        let ratio = got / exp;
        assert!((ratio - 1.0).abs() < 0.10, "band {fc:.2} Hz: ratio {ratio}");
        sum += ratio;
        count += 1;
    }
    assert!((sum / count as f64 - 1.0).abs() < 0.03, "mean ratio {}", sum / count as f64);
}

/// A road's speed is a parameter like any other (the parse keeps the road's
/// description; the run's preparation resolves it): the model parsed at 20 m/s with its
/// speed changed to 10 m/s gives the floor motion of the model parsed at 10 m/s, sample
/// for sample. Reference: the same model file with the other speed.
#[test]
fn a_road_speed_changed_as_a_parameter_is_the_road_at_that_speed() {
    let road = |speed: f64| {
        seat_on(&format!(
            "quantity = \"acceleration\"\nsignal = \"iso8608\"\nclass = \"C\"\nspeed = {speed:?}\nduration = 20.0\nseed = 2\nvehicle = \"quarter-car.toml\""
        ))
    };
    let floor = |model: &Model| {
        let mut prep = prepare(model, &RunOptions::default()).unwrap();
        prep.run(&mut |_| {}).unwrap().channel("floor.a").unwrap()
    };
    let mut changed = Model::parse("road.toml", &road(20.0), &models()).unwrap();
    let fast = floor(&changed);
    assert_eq!(changed.set("input.speed", 10.0, Some("m/s")).unwrap(), 10.0);
    let slow = floor(&changed);
    assert_eq!(slow, floor(&Model::parse("road.toml", &road(10.0), &models()).unwrap()));
    // Slower over the same road: less power in the floor acceleration (for a class's
    // displacement PSD Gd(n0) (n / n0)^-2 at speed V, the acceleration PSD grows with V).
    let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    assert!(rms(&slow) < 0.9 * rms(&fast), "{} vs {}", rms(&slow), rms(&fast));
    assert!(changed.set("input.speed", -1.0, None).is_err(), "a negative speed is refused");
}

/// A vehicle's transfer is kept between preparations, by the file's text: the same
/// file gives the same numbers bit for bit; a changed file (the tyre twice as stiff)
/// is solved anew (its transfer differs by far more than rounding above the body
/// mode); restoring the text gives the first numbers again.
#[test]
fn a_vehicle_transfer_follows_the_vehicle_file() {
    use seatdyn_model::road::VehicleRef;
    use seatdyn_model::vehicle::floor_power_transfer;
    let dir = std::env::temp_dir().join(format!("seatdyn-vehicle-cache-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("car.toml");
    let car = std::fs::read_to_string(models().join("quarter-car.toml")).unwrap();
    std::fs::write(&file, &car).unwrap();
    let v = VehicleRef { file: file.clone(), input: "road".into(), output: "body".into(), line: None };
    let f: Vec<f64> = (1..=400).map(|i| 0.1 * i as f64).collect();
    let first = floor_power_transfer(&v, &f).unwrap();
    assert_eq!(floor_power_transfer(&v, &f).unwrap(), first);
    let stiffer = car.replacen("k = 200000.0", "k = 400000.0", 1);
    assert_ne!(stiffer, car);
    std::fs::write(&file, &stiffer).unwrap();
    let changed = floor_power_transfer(&v, &f).unwrap();
    let largest_change =
        first.iter().zip(&changed).map(|(a, b)| ((b - a) / a.abs().max(1e-300)).abs()).fold(0.0, f64::max);
    assert!(largest_change > 0.1, "the stiffer tyre changed |H|^2 by at most {largest_change}");
    std::fs::write(&file, &car).unwrap();
    assert_eq!(floor_power_transfer(&v, &f).unwrap(), first);
    std::fs::remove_dir_all(&dir).ok();
}
