//! The Bouc-Wen hysteretic benchmark (Noel & Schoukens 2016): simulating the published
//! system on the official test inputs must reproduce the official test outputs (made
//! with a 15 kHz Newmark scheme). Data: ../shared/data/boucwen (references.md).

#![allow(clippy::needless_range_loop)]

use seatdyn_model::records::load_column;
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use std::io::Write;
use std::path::{Path, PathBuf};

fn data_dir() -> PathBuf {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/boucwen");
    assert!(d.is_dir(), "benchmark data missing at {} (shared/ must sit beside the repository)", d.display());
    d
}

fn model() -> Model {
    Model::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/boucwen-benchmark.toml")).unwrap()
}

fn rmse(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

/// Multisine test: three periods of the periodic input, the last compared with the
/// official steady-state period.
#[test]
fn multisine_test_output_reproduced() {
    let d = data_dir();
    let u = load_column(&d.join("test_multisine.csv"), "t", "u").unwrap();
    let y = load_column(&d.join("test_multisine.csv"), "t", "y").unwrap();
    let n = u.values.len();
    assert_eq!(n, 8192);
    let periods = 3;
    let tmp = std::env::temp_dir().join(format!("seatdyn-bw-ms-{}.csv", std::process::id()));
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp).unwrap());
        writeln!(f, "t,u").unwrap();
        for k in 0..periods * n {
            writeln!(f, "{:e},{:e}", k as f64 / 750.0, u.values[k % n]).unwrap();
        }
    }
    let m = model();
    let mut opts = RunOptions::default();
    opts.inputs.insert("u".into(), tmp.clone());
    let mut prep = prepare(&m, &opts).unwrap();
    let out = prep.run(&mut |_| {}).unwrap();
    std::fs::remove_file(&tmp).ok();
    let sim = out.channel("mass.x").unwrap();
    assert_eq!(sim.len(), periods * n);
    let last = &sim[(periods - 1) * n..];
    let e = rmse(last, &y.values);
    eprintln!("multisine test RMSE {e:.3e} m");
    assert!(e < 5e-7, "multisine RMSE {e:e} m");
}

/// Sine-sweep test: the whole record from rest.
#[test]
fn sinesweep_test_output_reproduced() {
    let d = data_dir();
    let f = d.join("test_sinesweep.csv");
    let y = load_column(&f, "t", "y").unwrap();
    let m = model();
    let mut opts = RunOptions::default();
    opts.inputs.insert("u".into(), f.clone());
    let mut prep = prepare(&m, &opts).unwrap();
    let out = prep.run(&mut |_| {}).unwrap();
    let sim = out.channel("mass.x").unwrap();
    assert_eq!(sim.len(), 153_000);
    let e = rmse(&sim, &y.values);
    eprintln!("sine-sweep test RMSE {e:.3e} m");
    assert!(e < 5e-6, "sine-sweep RMSE {e:e} m");
}
