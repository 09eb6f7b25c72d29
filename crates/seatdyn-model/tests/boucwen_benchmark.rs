//! The Bouc-Wen hysteretic benchmark (Noel & Schoukens 2016): simulating the published
//! system on the official test inputs must reproduce the official test outputs (made
//! with a 15 kHz Newmark scheme). Data: the benchmark's own MAT-files, vendored in
//! data/boucwen (its README gives the source and citation).

use seatdyn_model::mat;
use seatdyn_model::records::{load_column, Record};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use std::io::Write;
use std::path::Path;

const FS: f64 = 750.0;

fn data(name: &str) -> Vec<f64> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/boucwen").join(format!("{name}.mat"));
    mat::load_vector(&p, Some(name)).unwrap()
}

/// Runs the benchmark model on the force input `u` (N at 750 Hz) and returns `mass.x`.
fn simulate(u: &[f64]) -> Vec<f64> {
    let mut opts = RunOptions::default();
    opts.records.insert("u".into(), Record::at_rate("test input", FS, u).unwrap());
    let mut prep = prepare(&model(), &opts).unwrap();
    prep.run(&mut |_| {}).unwrap().channel("mass.x").unwrap()
}

fn model() -> Model {
    Model::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/boucwen-benchmark.toml")).unwrap()
}

fn rmse(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

/// The MAT-file reader against independent references: the sine-sweep input is
/// u = 40 sin(2 pi (18 t + t^2 / 12)) at t = n / 750 (the benchmark's definition; the
/// file holds it to about 1e-9 N), and the first multisine samples are those of the
/// benchmark's CSV export (`t,u,y` rows).
#[test]
fn mat_files_hold_the_published_signals() {
    let u = data("uval_sinesweep");
    assert_eq!(u.len(), 153_000);
    let worst = u
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let t = k as f64 / FS;
            (v - 40.0 * (2.0 * std::f64::consts::PI * (18.0 * t + t * t / 12.0)).sin()).abs()
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-8, "{worst:e} N");
    let (um, ym) = (data("uval_multisine"), data("yval_multisine"));
    assert_eq!((um.len(), ym.len()), (8192, 8192));
    assert_eq!((um[0], ym[0]), (-10.8634531806735, 0.0001899147452880088));
    assert_eq!((um[1], ym[1]), (26.257577184709955, 0.000570313028664923));
}

/// The same record through the MAT-file and through a CSV file written from it
/// (shortest round-trip floats) gives the same run, bit for bit.
#[test]
fn mat_and_csv_records_give_the_same_run() {
    let u = data("uval_multisine");
    let csv = std::env::temp_dir().join(format!("seatdyn-bw-csv-{}.csv", std::process::id()));
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&csv).unwrap());
        writeln!(f, "t,u").unwrap();
        for (k, v) in u.iter().enumerate() {
            writeln!(f, "{:?},{v:?}", k as f64 / FS).unwrap();
        }
    }
    let from_csv = load_column(&csv, "t", "u").unwrap();
    assert_eq!(from_csv.values, u);
    let mut opts = RunOptions::default();
    opts.inputs.insert("u".into(), csv.clone());
    let mut prep = prepare(&model(), &opts).unwrap();
    let via_csv = prep.run(&mut |_| {}).unwrap().channel("mass.x").unwrap();
    std::fs::remove_file(&csv).ok();
    assert_eq!(via_csv, simulate(&u));
}

/// Multisine test: three periods of the periodic input, the last compared with the
/// official steady-state period.
#[test]
fn multisine_test_output_reproduced() {
    let (u, y) = (data("uval_multisine"), data("yval_multisine"));
    let n = u.len();
    let periods = 3;
    let three: Vec<f64> = (0..periods * n).map(|k| u[k % n]).collect();
    let sim = simulate(&three);
    assert_eq!(sim.len(), periods * n);
    let e = rmse(&sim[(periods - 1) * n..], &y);
    eprintln!("multisine test RMSE {e:.3e} m");
    assert!(e < 5e-7, "multisine RMSE {e:e} m");
}

/// Sine-sweep test: the whole record from rest.
#[test]
fn sinesweep_test_output_reproduced() {
    let (u, y) = (data("uval_sinesweep"), data("yval_sinesweep"));
    let sim = simulate(&u);
    assert_eq!(sim.len(), 153_000);
    let e = rmse(&sim, &y);
    eprintln!("sine-sweep test RMSE {e:.3e} m");
    assert!(e < 5e-6, "sine-sweep RMSE {e:e} m");
}
