//! Typed results: a run's `summary.json` and a channel's comfort figures are written
//! from their structs and read back into them without loss, and the JSON keeps the
//! field names the result files always had.

use seatdyn::comfort::{channel_figures, ComfortFigures};
use seatdyn::model::simulate::RunOptions;
use seatdyn::model::Model;
use seatdyn::run::{simulate, RunSummary};
use seatdyn::signal::weighting::Weighting;
use std::path::Path;

fn models() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

#[test]
fn a_run_summary_reads_back_as_written() {
    let model = Model::load(&models().join("suspension-seat-linear.toml")).unwrap();
    let run = simulate(&model, &RunOptions { duration: Some(4.0), ..Default::default() }, &mut |_, _| {}).unwrap();
    let json = serde_json::to_value(&run.summary).unwrap();
    let back: RunSummary = serde_json::from_value(json.clone()).unwrap();
    assert_eq!(serde_json::to_value(&back).unwrap(), json);
    // The fields of summary.json as the Python module and the reports read them.
    for key in ["model", "model_file", "duration_s", "fs_hz", "samples", "solver", "equilibrium", "channels", "comfort"]
    {
        assert!(json.get(key).is_some(), "summary.json lacks {key}");
    }
    let mass = &json["comfort"]["mass.a"];
    assert_eq!(mass["weighting"], "Wk");
    assert!(mass["seat_percent"].as_f64().unwrap() > 0.0, "{mass}");
    assert_eq!(mass["units"]["vdv"], "m/s^1.75");
    // Reference: the channel's r.m.s. from its samples.
    let x = run.output.channel("mass.x").unwrap();
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    assert_eq!(back.channels["mass.x"].rms, rms);
}

#[test]
fn comfort_figures_of_a_channel_at_rest_read_back_as_written() {
    // A channel at rest: a_w = 0, and the ratios over it are 0 (not NaN).
    let (_, f) = channel_figures(&[0.0; 512], 256.0, Weighting::Wk, "fft", 1.0, None).unwrap();
    assert_eq!((f.aw, f.mtvv_over_aw, f.vdv_over_aw_t4, f.crest_factor), (0.0, 0.0, 0.0, 0.0));
    let json = serde_json::to_value(&f).unwrap();
    assert!(json.get("seat_percent").is_none(), "no reference, no SEAT: {json}");
    let back: ComfortFigures = serde_json::from_value(json).unwrap();
    assert_eq!(back, f);
    // With a floor channel: SEAT = a_w(seat) / a_w(floor), the floor's a_w kept.
    let floor: Vec<f64> = (0..2048).map(|k| (k as f64 * 0.3).sin()).collect();
    let seat: Vec<f64> = floor.iter().map(|v| 0.5 * v).collect();
    let (_, f) = channel_figures(&seat, 256.0, Weighting::Wk, "fft", 1.0, Some(&floor)).unwrap();
    assert!((f.seat_percent.unwrap() - 50.0).abs() < 1e-9, "{f:?}");
    let back: ComfortFigures = serde_json::from_value(serde_json::to_value(&f).unwrap()).unwrap();
    assert_eq!(back, f);
}

/// Writes `figures` as JSON and reads it back: the struct is unchanged, and its JSON
/// has the `keys` the result files always had.
fn reads_back<T>(figures: &T, keys: &[&str]) -> serde_json::Value
where
    T: serde::Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug,
{
    let json = serde_json::to_value(figures).unwrap();
    let text = serde_json::to_string_pretty(&json).unwrap();
    let back: T = serde_json::from_str(&text).unwrap();
    assert_eq!(&back, figures, "{text}");
    for key in keys {
        assert!(json.get(key).is_some(), "lacks {key}: {text}");
    }
    json
}

#[test]
fn the_dynamics_figures_read_back_as_written() {
    use seatdyn::jobs::continuation::{periodic_orbit, Guess};
    use seatdyn::jobs::dynamics::{exponents, orbits, section, Forcing};
    let model = Model::load(&models().join("duffing.toml")).unwrap();
    let f = Forcing { transient: 20, ..Forcing::default() };
    // All exponents: their sum is the flow's divergence, under `sum_per_s`.
    let all = exponents(&model, &f, None, 20).unwrap();
    let json = reads_back(&all.figures, &["model", "period_s", "exponents_per_s", "states", "sum_per_s"]);
    // Reference: the sum of the exponents the struct holds.
    assert_eq!(json["sum_per_s"].as_f64().unwrap(), all.result.exponents.iter().sum::<f64>());
    // Fewer: the key names the partial sum, and reads back as such.
    let one = exponents(&model, &f, Some(1), 20).unwrap();
    let json = reads_back(&one.figures, &["sum_of_1_largest_per_s"]);
    assert!(json.get("sum_per_s").is_none(), "{json}");
    assert_eq!(one.figures.sum.count, Some(1));
    let s = section(&model, &f, "mass", 16, 0.0, true).unwrap();
    reads_back(&s.figures, &["regime", "period_k", "largest_exponent_per_s", "dominant_frequencies_hz"]);
    let b = orbits(&model, &f, "forcing.amplitude", &[0.2, 0.3], "mass", "fresh", 8, false).unwrap();
    let json = reads_back(&b.figures, &["parameter", "channel", "regimes", "seconds"]);
    assert_eq!(json["regimes"][1]["parameter"], 0.3);
    let o = periodic_orbit(&model, &Forcing::default(), 1, &Guess::Settled).unwrap();
    let json = reads_back(&o.figures, &["state", "sections", "amplitude", "multipliers", "stable", "residual"]);
    // The state by name, as orbit.json has always given it.
    assert_eq!(
        json["state"]["mass.x"].as_f64().unwrap(),
        o.orbit.state[o.states.iter().position(|n| n == "mass.x").unwrap()]
    );
}
