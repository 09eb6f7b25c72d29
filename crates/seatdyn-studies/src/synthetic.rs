//! Synthetic "measured" records for the identification studies (1 and 3), made so that
//! an identification replays them exactly as they were made: the response is computed
//! by the identification's own record pipeline (`jobs::records`) from the sampled
//! input, with the model's documented parameters, and white noise is then added to it.
//! A fit to noise-free records returns the true values to the integration tolerance.

use super::write_file;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use seatdyn::jobs::{failed, read_source, Failure};
use seatdyn::output::csv_header;
use seatdyn_fit::records::{read_records, simulate, Record, Sources, Tables};
use seatdyn_model::Model;
use std::fmt::Write as _;
use std::path::Path;

/// One record to make: its name (the file stem) and the sampled input.
pub struct Case {
    pub name: String,
    pub input: Vec<f64>,
}

/// What drives the model and what is measured.
pub struct Channels<'a> {
    /// The model file (written into the generated identification file).
    pub model_path: &'a Path,
    /// The model excitation the input column drives.
    pub excitation: &'a str,
    /// The input column's name (also the record's input channel, e.g. `floor.a`).
    pub input: &'a str,
    /// The model channel recorded as the measured response (e.g. `driver.a`).
    pub output: &'a str,
    /// Sampling rate, Hz.
    pub fs: f64,
    /// `pad` of the records (false for a periodic input).
    pub pad: bool,
}

/// The white measurement noise added to a synthetic record's output.
#[derive(Debug, Clone, Copy)]
pub enum Noise {
    /// This fraction of the true output's standard deviation (of its dynamic part: a
    /// force record carries a static preload).
    OfStd(f64),
    /// This r.m.s., in the output's unit.
    Absolute(f64),
}

/// Writes, for every case, `{name}-input.csv` (columns `t`, input), `truth.toml` (the
/// generating records) and `{name}.csv` (columns `t`, input, output) whose output is the
/// true response plus white `noise` (seeded by `seed`; the draws run through the cases
/// in order).
pub fn noisy_records(
    out: &Path,
    model: &Model,
    ch: &Channels,
    cases: &[Case],
    noise: Noise,
    seed: u64,
) -> Result<(), Failure> {
    let mut gen = format!("[identify]\nmodel = {:?}\n", ch.model_path.display().to_string());
    for case in cases {
        let unit = |c: &str| model.channel_unit(c).unwrap_or_default();
        let mut csv = csv_header([("t", "s"), (ch.input, unit(ch.input))]);
        for (i, v) in case.input.iter().enumerate() {
            let _ = writeln!(csv, "{:e},{v:e}", i as f64 / ch.fs);
        }
        write_file(&out.join(format!("{}-input.csv", case.name)), csv.as_bytes())?;
        let _ = write!(
            gen,
            "\n[[records]]\nname = \"{0}\"\nfile = \"{0}-input.csv\"\nexcitation = \"{1}\"\ninput = \"{2}\"\noutput = \"{3}\"\nmeasured = \"{2}\"\npad = {4}\n",
            case.name, ch.excitation, ch.input, ch.output, ch.pad
        );
    }
    let gen_file = out.join("truth.toml");
    write_file(&gen_file, gen.as_bytes())?;
    let records = generated_records(&gen_file, model)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for (case, rec) in cases.iter().zip(&records) {
        let y = simulate(&[], &[], rec).map_err(|m| failed(format!("{}: {m}", case.name)))?;
        let scale = match noise {
            Noise::OfStd(fraction) => {
                let mean = y.iter().sum::<f64>() / y.len() as f64;
                fraction * (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / y.len() as f64).sqrt()
            }
            Noise::Absolute(rms) => rms,
        };
        let unit = |c: &str| model.channel_unit(c).unwrap_or_default();
        let mut csv = csv_header([("t", "s"), (ch.input, unit(ch.input)), (ch.output, unit(ch.output))]);
        for (i, (u, v)) in case.input.iter().zip(&y).enumerate() {
            let e: f64 = StandardNormal.sample(&mut rng);
            let _ = writeln!(csv, "{:e},{u:e},{:e}", i as f64 / ch.fs, v + scale * e);
        }
        write_file(&out.join(format!("{}.csv", case.name)), csv.as_bytes())?;
    }
    Ok(())
}

/// The `[[records]]` of an identification file the study wrote, for `model`.
pub(crate) fn generated_records(file: &Path, model: &Model) -> Result<Vec<Record>, Failure> {
    let (src, dir) = read_source(file, "generated file")?;
    read_records(&Sources { dir: &dir, tables: &Tables::new() }, &src.root(), "records", &src.file, model, None, None)
}

/// `[[key]]` tables of records `{name}.csv` for an identification file: the input
/// column drives `excitation`, model channel `output` is compared with the column
/// `measured`, over `window` (s) if given.
pub fn records_block(key: &str, names: &[&str], ch: &Channels, measured: &str, window: Option<[f64; 2]>) -> String {
    let mut s = String::new();
    for name in names {
        let _ = write!(
            s,
            "\n[[{key}]]\nname = \"{name}\"\nfile = \"{name}.csv\"\nexcitation = \"{}\"\ninput = \"{}\"\noutput = \"{}\"\nmeasured = \"{}\"\npad = {}\n",
            ch.excitation, ch.input, ch.output, measured, ch.pad
        );
        if let Some(w) = window {
            let _ = writeln!(s, "window = [{:?}, {:?}]", w[0], w[1]);
        }
    }
    s
}

/// An identification file: the template's text with `model` and `records` added to its
/// `[identify]` table (the template's other tables kept).
pub fn identification_text(template: &str, template_name: &str, model: &Path, records: &str) -> Result<String, String> {
    let header = template.find("[identify]").ok_or_else(|| format!("{template_name} has no [identify] table"))?;
    let body = &template[header + "[identify]".len()..];
    Ok(format!("{}[identify]\nmodel = {:?}{body}\n{records}", &template[..header], model.display().to_string()))
}
