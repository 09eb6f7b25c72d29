//! Jobs: what each command of the `seatdyn` binary does, one module each, as library
//! functions that the command line and the Python module both call. A job reads its
//! inputs, computes through the library, writes its result folder and returns the text
//! the command prints on stdout; it prints nothing itself (progress goes to stderr). The
//! option structs derive `clap::Args` only with the `cli` feature, which the binary
//! crate `seatdyn-cli` turns on.

pub mod comfort;
pub mod continuation;
pub mod cosim;
pub mod cushion;
pub mod dynamics;
pub mod fmu;
pub mod frf;
mod identifiability_report;
pub mod identify;
pub mod inspect;
pub mod records;
pub mod simulate;
pub mod spectrum;
pub mod validate;
pub mod work_size;

pub use crate::failure::{bad, failed, Failure};

/// Says `how` a command takes a record's sampling rate when the library refused a
/// MAT-file without a time vector for the want of one.
pub(crate) fn sample_rate_hint(how: &'static str) -> impl Fn(Failure) -> Failure {
    move |f| {
        if f.message.ends_with(seatdyn_model::records::NEEDS_SAMPLE_RATE) {
            Failure { message: format!("{}: give it with {how}", f.message), ..f }
        } else {
            f
        }
    }
}

/// What a job that fits, checks or studies gives back: the text the command prints
/// and the figures of the main JSON file it wrote (`result.json`, `validation.json`,
/// `cushion.json`, a study's `summary.json`), for callers that go on with them.
#[derive(Debug, Clone)]
pub struct Findings {
    pub text: String,
    pub figures: serde_json::Value,
    /// The plots of its report (SVG), for a study's page to show the key ones.
    pub plots: Vec<String>,
}
use seatdyn_model::doc::Source;
use seatdyn_model::Model;
use std::path::{Path, PathBuf};

/// Splits `PATH=VALUE[unit]`.
pub fn parse_set(s: &str) -> Result<(String, f64, Option<String>), Failure> {
    let (path, rest) = s.split_once('=').ok_or_else(|| bad(format!("--set `{s}`: expected PATH=VALUE")))?;
    let rest = rest.trim();
    if let Ok(v) = rest.parse::<f64>() {
        return Ok((path.trim().to_string(), v, None));
    }
    let split = rest
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '-'
                || c == '+'
                || ((c == 'e' || c == 'E') && i > 0 && !rest[i + 1..].starts_with(|d: char| d.is_alphabetic())))
        })
        .map(|(i, _)| i)
        .unwrap_or(rest.len());
    let (num, unit) = rest.split_at(split);
    let v: f64 = num.parse().map_err(|_| bad(format!("--set `{s}`: `{num}` is not a number")))?;
    let unit = unit.trim();
    Ok((path.trim().to_string(), v, if unit.is_empty() { None } else { Some(unit.to_string()) }))
}

pub fn load(model: &Path, set: &[String]) -> Result<Model, Failure> {
    let mut m = Model::load(model)?;
    apply_set(&mut m, set)?;
    Ok(m)
}

/// Applies `--set PATH=VALUE[unit]` changes.
pub fn apply_set(m: &mut Model, set: &[String]) -> Result<(), Failure> {
    for s in set {
        let (p, v, u) = parse_set(s)?;
        m.set(&p, v, u.as_deref())?;
    }
    Ok(())
}

/// Applies a parameters file (`"PATH" = VALUE` per line, as an identification's
/// `best.toml`): each value in the unit the model file gave that path, as `--set` and
/// identification take it; an unknown path or a value out of bounds is refused at its
/// line. Returns the values applied.
pub fn apply_params(m: &mut Model, file: &Path) -> Result<Vec<(String, f64)>, Failure> {
    let (src, _) = read_source(file, "parameters file")?;
    let root = src.root();
    let mut applied = vec![];
    for k in root.keys() {
        let v = root.req_number(&k, seatdyn_model::units::Dim::NONE)?.si;
        m.set(&k, v, None).map_err(|e| root.err(&k, e.message))?;
        applied.push((k, v));
    }
    Ok(applied)
}

/// Reads and parses a TOML input file (`what` names it in errors: "study file"); also
/// gives the folder its relative paths are taken from.
pub fn read_source(file: &Path, what: &str) -> Result<(Source, PathBuf), Failure> {
    let fname = crate::result_set::shown(file);
    let text = std::fs::read_to_string(file).map_err(|e| bad(format!("{fname}: cannot read the {what}: {e}")))?;
    let dir = file.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
    Ok((Source::parse(&fname, &text)?, dir))
}

/// A sampling rate for a message: at ten significant digits, so that the rate of a time
/// column written with rounded times (1 / 0.01 = 100.00000000000001) reads as 100.
pub fn rate(fs: f64) -> String {
    format!("{:.9e}", fs).parse::<f64>().map_or_else(|_| fs.to_string(), |v| v.to_string())
}
