//! Study files: each of the seed studies as one command that runs every step and
//! writes one report (`seatdyn study NAME`).

pub mod bus_seat;
pub mod cushion_stiffness;
pub mod foam_fit;
pub mod pilot_cushion;
pub mod suspension_seat;

use crate::commands::{bad, Failure};
use seatdyn_model::doc::Reader;
use std::path::{Path, PathBuf};

/// Finds a study file: a path as given, or `studies/NAME.toml` in the current folder
/// or in the source tree this binary was built from.
pub fn locate(name: &str) -> Result<PathBuf, Failure> {
    let direct = PathBuf::from(name);
    if direct.is_file() {
        return Ok(direct);
    }
    let candidates = [
        PathBuf::from("studies").join(format!("{name}.toml")),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../studies").join(format!("{name}.toml")),
    ];
    candidates.into_iter().find(|p| p.is_file()).ok_or_else(|| {
        bad(format!("no study `{name}`: give a study file or one of: suspension-seat, cushion-dynamic-stiffness, bus-seat, pilot-cushion-chaos"))
    })
}

/// The table `[key]` of a study file, or the error naming the file and the table.
pub fn need<'a>(root: &Reader<'a>, file: &str, key: &str) -> Result<Reader<'a>, Failure> {
    root.table(key)?.ok_or_else(|| bad(format!("{file}: missing table [{key}]")))
}

/// Runs the study named by its file.
pub fn run(name: &str, out: &Path, png: bool) -> Result<(), Failure> {
    let file = locate(name)?;
    let stem = file.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    match stem {
        "suspension-seat" => suspension_seat::run(&file, out, png),
        "pilot-cushion-chaos" => pilot_cushion::run(&file, out, png),
        "cushion-dynamic-stiffness" => cushion_stiffness::run(&file, out, png),
        "bus-seat" => bus_seat::run(&file, out, png),
        _ => Err(bad(format!(
            "{}: unknown study kind `{stem}` (known: suspension-seat, cushion-dynamic-stiffness, bus-seat, pilot-cushion-chaos)",
            file.display()
        ))),
    }
}
