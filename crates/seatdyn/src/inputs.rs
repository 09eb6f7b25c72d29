//! Input files and parameter changes, as every job, analysis and study reads them: a
//! TOML input file parsed with its folder, a model loaded with its changes
//! (`PATH=VALUE[unit]`), a parameters file applied, a required table of a file.

use crate::failure::{bad, bad_argument, Failure};
use seatdyn_model::doc::{Reader, Source};
use seatdyn_model::Model;
use std::path::{Path, PathBuf};

/// The integration method named by the argument `method`.
pub fn method_arg(name: &str) -> Result<seatdyn_solve::Method, Failure> {
    name.parse().map_err(|e: seatdyn_solve::UnknownMethod| bad_argument("method", e.to_string()))
}

/// The frequency weighting named by the argument `weighting`.
pub fn weighting_arg(name: &str) -> Result<seatdyn_signal::weighting::Weighting, Failure> {
    name.parse().map_err(|e: seatdyn_signal::weighting::UnknownWeighting| bad_argument("weighting", e.to_string()))
}

/// Splits `PATH=VALUE[unit]`.
pub fn parse_set(s: &str) -> Result<(String, f64, Option<String>), Failure> {
    let (path, rest) = s.split_once('=').ok_or_else(|| bad_argument("set", format!("`{s}`: expected PATH=VALUE")))?;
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
    let v: f64 = num.parse().map_err(|_| bad_argument("set", format!("`{s}`: `{num}` is not a number")))?;
    let unit = unit.trim();
    Ok((path.trim().to_string(), v, if unit.is_empty() { None } else { Some(unit.to_string()) }))
}

pub fn load(model: &Path, set: &[String]) -> Result<Model, Failure> {
    let mut m = Model::load(model)?;
    apply_set(&mut m, set)?;
    Ok(m)
}

/// Applies parameter changes `PATH=VALUE[unit]`.
pub fn apply_set(m: &mut Model, set: &[String]) -> Result<(), Failure> {
    for s in set {
        let (p, v, u) = parse_set(s)?;
        m.set(&p, v, u.as_deref())?;
    }
    Ok(())
}

/// Applies a parameters file (`"PATH" = VALUE` per line, as an identification's
/// `best.toml`): each value in the unit the model file gave that path, as parameter changes and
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
    let fname = crate::staging::shown(file);
    let text = std::fs::read_to_string(file).map_err(|e| bad(format!("{fname}: cannot read the {what}: {e}")))?;
    let dir = file.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
    Ok((Source::parse(&fname, &text)?, dir))
}

/// The table `[key]` of an input file, or the error naming the file and the table.
pub fn need<'a>(root: &Reader<'a>, file: &str, key: &str) -> Result<Reader<'a>, Failure> {
    root.table(key)?.ok_or_else(|| bad(format!("{file}: missing table [{key}]")))
}
