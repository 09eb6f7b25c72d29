//! Stepped sine against the exact FRF of a linear model, and its thread-count
//! independence.

use nalgebra::Complex;
use seatdyn_model::linear::{Input, Kind, Linear, Response};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::sine::{stepped_sine, SineSettings};
use seatdyn_model::Model;
use std::path::Path;

fn linear_model() -> Model {
    Model::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/suspension-seat-linear.toml")).unwrap()
}

/// Reference: the exact transmissibility of the linearized model (itself checked against
/// the closed form). The settled stepped sine agrees to 1e-4 and shows no distortion.
#[test]
fn stepped_sine_of_a_linear_model_matches_the_exact_frf() {
    let model = linear_model();
    let freqs = [0.7, 2.0, 4.0, 5.3, 8.0, 15.0];
    let pts = stepped_sine(&model, "floor", 1.0, "base.a", "mass.a", &freqs, &SineSettings::default()).unwrap();
    let prep = prepare(&model, &RunOptions { duration: Some(1.0), ..Default::default() }).unwrap();
    let lin = Linear::new(&prep.system, 0.0, &prep.start);
    let exact = lin.frequency_response(
        Input::Base(model.node("base").unwrap()),
        Response::Node(model.node("mass").unwrap()),
        Kind::Transmissibility { reference: None },
        &freqs,
    );
    for (p, e) in pts.iter().zip(exact) {
        let e: Complex<f64> = e.unwrap();
        assert!(p.settled, "{} Hz not settled after {} cycles", p.f, p.cycles);
        assert!((p.gain - e).norm() < 1e-4 * e.norm(), "{} Hz: {} vs {e}", p.f, p.gain);
        assert!(p.thd < 1e-5, "{} Hz: THD {}", p.f, p.thd);
    }
}

/// The same frequencies on 1 and 2 threads give bit-identical results.
#[test]
fn stepped_sine_is_thread_count_independent() {
    let model = Model::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/suspension-seat.toml")).unwrap();
    let freqs = [1.5, 3.0, 6.0];
    let s = SineSettings { cycles_min: 8, cycles_max: 16, ..Default::default() };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| stepped_sine(&model, "floor", 1.0, "base.a", "x2.a", &freqs, &s).unwrap())
    };
    let (a, b) = (run(1), run(2));
    for (p, q) in a.iter().zip(&b) {
        assert_eq!(p.gain, q.gain);
        assert_eq!(p.thd, q.thd);
    }
    // The nonlinear seat distorts: its output has harmonics.
    assert!(a.iter().any(|p| p.thd > 1e-3));
}
