//! The stepper (a model advanced one communication step at a time, inputs set from
//! outside; the engine of the FMU export) against closed forms and against the same
//! model run whole by `simulate`.

use seatdyn::model::simulate::{prepare, RunOptions};
use seatdyn::model::Model;
use seatdyn::stepper::Stepper;
use std::path::Path;

/// The README's one-degree-of-freedom seat (examples/identify/one-dof.toml: 60 kg on
/// 20 kN/m and 600 N s/m over a floor) with its floor excitation replaced by `floor`,
/// the excitation `force` added, and tight tolerances.
fn model(floor: &str, force: &str) -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/identify");
    let text = std::fs::read_to_string(dir.join("one-dof.toml")).unwrap();
    let (head, tail) = text.split_once("signal = \"random\"").unwrap();
    let rest = tail.split_once("[output]").unwrap().1;
    let text = format!("{head}{floor}\n{force}\n[solver]\nrtol = 1e-10\natol = 1e-12\n[output]{rest}");
    let text = text.replace("fs = 200.0", "fs = 256.0");
    Model::parse("one-dof.toml", &text, &dir).unwrap()
}

const PUSH: &str = "[excitations.push]\nnode = \"body\"\nquantity = \"force\"\nsignal = \"input\"";

/// Reference: the step response of a damped oscillator, x = F/k (1 - e^(-z w t)
/// (cos wd t + z / sqrt(1 - z^2) sin wd t)), for a force of 100 N held from t = 0, and
/// the static sag under gravity before it.
#[test]
fn a_held_force_input_gives_the_closed_form_step_response() {
    let m = model("signal = \"input\"", PUSH);
    let mut s = Stepper::new(&m).unwrap();
    let names: Vec<&str> = s.ports().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["floor_motion", "push"]);
    assert_eq!((s.ports()[0].unit(), s.ports()[1].unit()), ("m/s^2", "N"));
    let x = s.channels().0.iter().position(|c| c == "body.x").unwrap();
    let (k, c, mass, f) = (20000.0f64, 600.0f64, 60.0f64, 100.0f64);
    let w = (k / mass).sqrt();
    let z = c / (2.0 * (k * mass).sqrt());
    let wd = w * (1.0 - z * z).sqrt();
    // From the static equilibrium under gravity (the sag m g / k below the unloaded
    // length): the response is measured from there.
    let x0 = s.outputs()[x];
    assert!((x0 + mass * 9.81 / k).abs() < 1e-12, "{x0}");
    s.set_input(1, f, &[]).unwrap();
    let mut worst = 0.0f64;
    for n in 1..=512 {
        s.step(1.0 / 256.0).unwrap();
        let t = n as f64 / 256.0;
        let exact = f / k * (1.0 - (-z * w * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin()));
        worst = worst.max((s.outputs()[x] - x0 - exact).abs());
        assert!((s.time() - t).abs() < 1e-12);
    }
    assert!(worst < 1e-8 * f / k, "worst error {worst:e} m");
}

/// A force input on a node that has another force excitation leaves that one in
/// place. Reference: superposition. A constant 40 N push shifts the static equilibrium
/// to -(m g - 40) / k; an input of 60 N then gives the step response to 60 N (were the
/// constant force replaced, it would be the response to 20 N).
#[test]
fn a_force_input_beside_another_force_on_its_node_adds_to_it() {
    let shove = "[excitations.shove]\nnode = \"body\"\nquantity = \"force\"\nsignal = \"constant\"\nvalue = 40.0";
    let m = model("signal = \"input\"", &format!("{shove}\n{PUSH}"));
    let mut s = Stepper::new(&m).unwrap();
    assert_eq!(s.ports().iter().map(|p| p.name.as_str()).collect::<Vec<_>>(), ["floor_motion", "push"]);
    let x = s.channels().0.iter().position(|c| c == "body.x").unwrap();
    let (k, c, mass, f) = (20000.0f64, 600.0f64, 60.0f64, 60.0f64);
    let x0 = s.outputs()[x];
    assert!((x0 + (mass * 9.81 - 40.0) / k).abs() < 1e-12, "{x0}");
    s.set_input(1, f, &[]).unwrap();
    let (w, z) = ((k / mass).sqrt(), c / (2.0 * (k * mass).sqrt()));
    let wd = w * (1.0 - z * z).sqrt();
    for n in 1..=256 {
        s.step(1.0 / 256.0).unwrap();
        let t = n as f64 / 256.0;
        let exact = f / k * (1.0 - (-z * w * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin()));
        assert!((s.outputs()[x] - x0 - exact).abs() < 1e-8 * f / k, "t = {t}");
    }
}

/// Reference: the model run whole (`simulate`) with the floor acceleration generated
/// as cos(2 pi 2 t). Fed that acceleration at the communication points, the stepper's
/// body acceleration converges to it: with the derivative given (the input linear over
/// each step) at second order in the step, with the value held at first order.
#[test]
fn a_base_acceleration_input_converges_to_the_whole_run() {
    let w = 2.0 * std::f64::consts::PI * 2.0;
    let whole = model("signal = \"harmonic\"\namplitude = 1.0\nfrequency = 2.0\nphase = 1.5707963267948966", "");
    let mut prep = prepare(&whole, &RunOptions { duration: Some(2.0), ..RunOptions::default() }).unwrap();
    let reference = prep.run(&mut |_| {}).unwrap().channel("body.a").unwrap();
    // `rates` derivatives of the input passed per step: 0 (held), 1 (slope) or 2
    // (slope and curvature).
    let error = |per_sample: usize, rates: usize| {
        let mut s = Stepper::new(&model("signal = \"input\"", "")).unwrap();
        let a = s.channels().0.iter().position(|c| c == "body.a").unwrap();
        let h = 1.0 / (256.0 * per_sample as f64);
        let mut worst = 0.0f64;
        for r in &reference[1..] {
            for _ in 0..per_sample {
                let t = s.time();
                let d = [-w * (w * t).sin(), -w * w * (w * t).cos()];
                s.set_input(0, (w * t).cos(), &d[..rates]).unwrap();
                s.step(h).unwrap();
            }
            worst = worst.max((s.outputs()[a] - r).abs());
        }
        worst
    };
    let (e1, e2, e4) = (error(1, 1), error(2, 1), error(4, 1));
    let order = |a: f64, b: f64| (a / b).log2();
    assert!(order(e1, e2) > 1.8 && order(e2, e4) > 1.8, "with slopes: {e1:e} {e2:e} {e4:e}");
    assert!(e4 < 1e-4, "{e4:e} m/s^2 against an amplitude of about 1");
    // With the curvature too, the input's Taylor polynomial is one order better.
    let (c1, c2) = (error(1, 2), error(2, 2));
    assert!(order(c1, c2) > 2.7 && c2 < e2 / 10.0, "with curvatures: {c1:e} {c2:e}");
    let (h1, h2) = (error(1, 0), error(2, 0));
    assert!((0.8..1.3).contains(&order(h1, h2)), "held: {h1:e} {h2:e}");
}

/// A step rolled back and taken again gives the same state bit for bit; bad inputs
/// and steps are refused with the port or the step named.
#[test]
fn a_step_rolls_back_exactly_and_bad_calls_are_refused() {
    let mut s = Stepper::new(&model("signal = \"input\"", PUSH)).unwrap();
    s.set_input(1, 50.0, &[10.0]).unwrap();
    s.step(0.01).unwrap();
    let snap = s.snapshot();
    s.step(0.01).unwrap();
    let first = s.outputs();
    s.restore(&snap).unwrap();
    assert_eq!(s.time(), 0.01);
    s.step(0.01).unwrap();
    assert_eq!(s.outputs(), first);
    assert!(s.set_input(1, f64::NAN, &[]).unwrap_err().message.contains("push"));
    assert!(s.set_input(7, 1.0, &[]).unwrap_err().message.contains("2 inputs"));
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(s.step(h).is_err(), "{h}");
    }
}

/// A stepper's state written as numbers and read back into a new stepper of the same
/// model (an FMU's serialized state) continues bit for bit as the original does; a
/// state of another model, or damaged, is refused.
#[test]
fn a_state_saved_as_numbers_continues_bit_for_bit_in_a_new_stepper() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for (file, input) in [("models/suspension-seat.toml", "floor"), ("models/bus-seat.toml", "floor_motion")] {
        let mut m = Model::load(&repo.join(file)).unwrap();
        m.make_input(input).unwrap();
        let drive = |s: &mut Stepper, k: usize| {
            let t = k as f64 / 256.0;
            s.set_input(0, (9.0 * t).sin(), &[9.0 * (9.0 * t).cos(), -81.0 * (9.0 * t).sin()]).unwrap();
            s.step(1.0 / 256.0).unwrap();
        };
        let mut a = Stepper::new(&m).unwrap();
        for k in 0..100 {
            drive(&mut a, k);
        }
        let saved = a.values();
        let mut b = Stepper::new(&m).unwrap();
        b.restore_values(&saved).unwrap();
        assert_eq!(a.outputs(), b.outputs(), "{file}: outputs right after the restore");
        for k in 100..200 {
            drive(&mut a, k);
            drive(&mut b, k);
            assert_eq!(a.outputs(), b.outputs(), "{file}: step {k}");
        }
        let mut cut = saved.clone();
        cut.pop();
        assert!(b.restore_values(&cut).is_err());
        let mut bad = saved.clone();
        bad[0] = f64::NAN;
        assert!(b.restore_values(&bad).is_err());
    }
    let seat = Stepper::new(&model("signal = \"input\"", "")).unwrap();
    let mut other = Stepper::new(&model("signal = \"input\"", PUSH)).unwrap();
    assert!(other.restore_values(&seat.values()).is_err());
}
