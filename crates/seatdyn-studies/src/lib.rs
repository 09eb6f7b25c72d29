//! The seed studies end to end (`seatdyn study NAME`, `seatdyn.study(NAME)`): each
//! study file runs every step of its study through the `seatdyn` library and writes
//! one report. [`bundle`] holds the study files, models and data built in, so that an
//! installed binary runs them without a checkout. The modules shared by several
//! studies (records, fits, responses) sit below the studies that use them.

pub mod boucwen;
pub mod bundle;
pub mod bus_seat;
pub mod cushion_calibration;
pub mod cushion_stiffness;
pub mod full_seat;
pub mod glued_block;
pub mod magnitude_fit;
pub mod pilot_continuation;
pub mod pilot_cushion;
pub mod seat_response;
pub mod stiffness_trends;
pub mod suspension_calibration;
pub mod suspension_seat;
pub mod synthetic;

use seatdyn::jobs::Findings;
use seatdyn::jobs::{bad, failed, Failure};
use seatdyn::result_set::ResultSet;
use seatdyn_model::doc::Reader;
use std::path::{Path, PathBuf};

/// Finds a study file: a path as given, else `studies/NAME.toml` in the current
/// folder, else the bundled copy ([`crate::bundle`]); says on stderr which it took.
pub fn locate(name: &str) -> Result<PathBuf, Failure> {
    let direct = PathBuf::from(name);
    let local = PathBuf::from("studies").join(format!("{name}.toml"));
    let found = if direct.is_file() {
        direct
    } else if local.is_file() {
        local
    } else if crate::bundle::studies().contains(&name) {
        let p = crate::bundle::root()?.join("studies").join(format!("{name}.toml"));
        seatdyn::progress::note(&format!("study file: {} (the copy built into seatdyn)", p.display()));
        return Ok(p);
    } else {
        return Err(bad(format!(
            "no study `{name}`: give a study file, or one of the bundled studies: {}",
            crate::bundle::studies().join(", ")
        )));
    };
    seatdyn::progress::note(&format!("study file: {}", found.display()));
    Ok(found)
}

pub use seatdyn::inputs::need;

/// A study's model table: the model file (absolute, for the identification files a
/// study writes elsewhere), the model, the excitation a record drives and the output.
pub struct StudyModel {
    pub path: PathBuf,
    pub model: seatdyn_model::Model,
    pub excitation: String,
    pub output: String,
}

/// The model file named by `key` of table `t` (relative to the study file's folder
/// `dir`), made absolute for the identification files a study writes elsewhere.
pub fn model_file(t: &Reader, dir: &Path, key: &str) -> Result<PathBuf, Failure> {
    let rel = t.req_string(key)?;
    std::path::absolute(dir.join(rel)).map_err(|e| t.err(key, e.to_string()).into())
}

/// Creates the output folder `out` and returns it absolute.
pub fn output_folder(out: &Path) -> Result<PathBuf, Failure> {
    std::fs::create_dir_all(out).map_err(|e| bad(format!("cannot create output folder {}: {e}", out.display())))?;
    std::path::absolute(out).map_err(|e| bad(format!("{}: {e}", out.display())))
}

/// Reads `[table]` with the model path under `key` and `excitation`, `output`.
pub fn study_model(root: &Reader, dir: &Path, file: &str, table: &str, key: &str) -> Result<StudyModel, Failure> {
    let t = need(root, file, table)?;
    let path = model_file(&t, dir, key)?;
    let model = seatdyn_model::Model::load(&path)?;
    Ok(StudyModel { path, model, excitation: t.req_string("excitation")?, output: t.req_string("output")? })
}

/// Writes one of a study's output files (atomically).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    seatdyn::output::write_atomic(path, bytes).map_err(|e| failed(format!("cannot write {}: {e}", path.display())))
}

/// The fitted parameters of an identification: their paths, values and the whole
/// figures of its `result.json`.
pub fn fitted(found: &Findings) -> (Vec<String>, Vec<f64>, &serde_json::Value) {
    let v = &found.figures;
    let paths = v["parameters"].as_array().into_iter().flatten().map(|s| s.as_str().unwrap_or("").to_string());
    let values = v["values"].as_array().into_iter().flatten().map(|x| x.as_f64().unwrap_or(f64::NAN));
    (paths.collect(), values.collect(), v)
}

/// A study file's kind: its `[study] kind`, else its file name without `.toml` (the
/// bundled studies are named by their kind), so that a copied and renamed study runs.
fn kind(file: &Path) -> Result<String, Failure> {
    let (src, _) = seatdyn::jobs::read_source(file, "study file")?;
    let root = src.root();
    if let Some(k) = root.table("study")?.map(|t| t.string("kind")).transpose()?.flatten() {
        return Ok(k);
    }
    Ok(file.file_stem().and_then(|s| s.to_str()).unwrap_or("").to_string())
}

/// Runs the study named by its file: the report text and the figures of its
/// `summary.json`.
///
/// The whole folder is one result set ([`ResultSet`]): the study writes into a staging
/// folder, its nested identifications and validations included, and the set replaces
/// `out` only when the study has finished. What must survive a kill (study 2's
/// finished cases) is kept in `out` itself.
pub fn run(name: &str, out: &Path, png: bool) -> Result<Findings, Failure> {
    let file = locate(name)?;
    let kind = kind(&file)?;
    let stem = kind.as_str();
    let mut set = ResultSet::begin(out)?;
    set.provenance.input_file(&file);
    let staging = set.dir().to_path_buf();
    let found = match stem {
        "suspension-seat" => suspension_seat::run(&file, &staging, png),
        "pilot-cushion-chaos" => pilot_cushion::run(&file, &staging, png),
        "cushion-dynamic-stiffness" => cushion_stiffness::run(&file, &staging, &set.dest().join("cases"), png),
        "bus-seat" => bus_seat::run(&file, &staging, png),
        "boucwen-benchmark" => boucwen::run(&file, &staging, png),
        "full-seat" => full_seat::run(&file, &staging, png),
        _ => Err(bad(format!(
            "{}: unknown study kind `{stem}`: give `kind` in the file's [study] table (known: suspension-seat, cushion-dynamic-stiffness, bus-seat, pilot-cushion-chaos, boucwen-benchmark, full-seat)",
            file.display()
        ))),
    }?;
    let dest = set.publish()?;
    seatdyn::progress::note(&format!("wrote {}", dest.display()));
    Ok(found)
}
