//! `seatdyn fmu MODEL --input NAME... --out seat.fmu`: exports a model as an FMI 2.0
//! Co-Simulation FMU for x86_64 Linux. The archive holds `modelDescription.xml`,
//! `binaries/linux64/seatdyn_fmu.so` (the `seatdyn-fmu` crate's library, found beside
//! the running executable or given with `--library`), and `resources/` (the model file
//! and `fmu.toml`: the excitations made inputs, the `--set` values). It is written to a
//! temporary file beside `--out` and renamed into place.

use super::{bad, bad_argument, failed, parse_set, Failure};
use crate::fmu::{config_text, guid, model_description, variables, Role, MODEL_IDENTIFIER};
use seatdyn_model::model::ExcitationSource;
use seatdyn_model::Model;
use std::io::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug)]
pub struct FmuArgs {
    /// Model file (TOML).
    pub model: PathBuf,
    /// Make an excitation an FMU input (its node and quantity kept, its signal dropped);
    /// excitations declared `signal = "input"` are inputs already.
    pub inputs: Vec<String>,
    /// Change a parameter's start value: PATH=VALUE, optionally with a unit.
    pub set: Vec<String>,
    /// The default experiment's communication step, s.
    pub step: f64,
    /// The FMU binary to pack (default: libseatdyn_fmu.so beside this executable).
    pub library: Option<PathBuf>,
    /// The FMU file to write.
    pub out: PathBuf,
}

/// The FMU binary named by `SEATDYN_FMU_LIBRARY`, else the one beside the running
/// executable (`target/release/libseatdyn_fmu.so` after `cargo build --release`).
fn default_library() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("SEATDYN_FMU_LIBRARY") {
        return Some(PathBuf::from(p));
    }
    let exe = std::env::current_exe().ok()?;
    let dir = exe.parent()?;
    let name = format!("lib{MODEL_IDENTIFIER}.so");
    [dir.join(&name), dir.join("..").join(&name)].into_iter().find(|p| p.is_file())
}

/// Writes the FMU; returns a summary of its variables.
pub fn export(a: FmuArgs) -> Result<String, Failure> {
    if !(a.step.is_finite() && a.step > 0.0) {
        return Err(bad_argument("step", format!("`{}`: expected a communication step > 0 s", a.step)));
    }
    let (file, model_text, dir) = Model::read(&a.model)?;
    let mut model = Model::parse(&file, &model_text, &dir)?;
    for name in &a.inputs {
        model.make_input(name).map_err(|e| bad_argument("input", format!("`{name}`: {}", e.message)))?;
    }
    let mut sets = vec![];
    for s in &a.set {
        let (p, v, u) = parse_set(s)?;
        let si = model.set(&p, v, u.as_deref())?;
        sets.push((p, si));
    }
    if let Some(x) = model.excitations.iter().find(|x| matches!(x.source, ExcitationSource::Record { .. })) {
        return Err(bad(format!(
            "{}: excitation `{}` reads a record file, which the FMU would not carry: make it one of the FMU's inputs (`{}`)",
            a.model.display(),
            x.name,
            x.name
        )));
    }
    let config = config_text(&a.inputs, &sets);
    let vars = variables(&model)?;
    let id = guid(&model_text, &config);
    let xml = model_description(&model, &vars, &id, a.step);
    let library = match &a.library {
        Some(p) => p.clone(),
        None => default_library().ok_or_else(|| {
            bad(format!(
                "no FMU binary lib{MODEL_IDENTIFIER}.so beside this executable: build the `seatdyn-fmu` crate (cargo, release profile), and give the FMU binary (`library`) or set SEATDYN_FMU_LIBRARY"
            ))
        })?,
    };
    let binary =
        std::fs::read(&library).map_err(|e| bad_argument("library", format!("`{}`: {e}", library.display())))?;
    let entries: [(&str, &[u8]); 4] = [
        ("modelDescription.xml", xml.as_bytes()),
        ("binaries/linux64/seatdyn_fmu.so", &binary),
        ("resources/model.toml", model_text.as_bytes()),
        ("resources/fmu.toml", config.as_bytes()),
    ];
    write_zip(&a.out, &entries).map_err(|e| failed(format!("cannot write {}: {e}", a.out.display())))?;
    let count = |f: fn(&Role) -> bool| vars.iter().filter(|v| f(&v.role)).count();
    let inputs: Vec<&str> = vars.iter().filter(|v| matches!(v.role, Role::Input(_))).map(|v| v.name.as_str()).collect();
    Ok(format!(
        "{}: FMI 2.0 Co-Simulation FMU {id}\n  inputs: {}\n  {} outputs, {} parameters\nwrote {}\n",
        model.name,
        if inputs.is_empty() { "none".to_string() } else { inputs.join(", ") },
        count(|r| matches!(r, Role::Output(_))),
        count(|r| matches!(r, Role::Parameter(_))),
        a.out.display()
    ))
}

/// Writes a zip archive of `entries` (deflated) to a temporary file beside `out`, then
/// renames it into place.
fn write_zip(out: &Path, entries: &[(&str, &[u8])]) -> std::io::Result<()> {
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut zip = zip::ZipWriter::new(&mut buf);
        let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        for (name, bytes) in entries {
            zip.start_file(*name, opts).map_err(std::io::Error::other)?;
            zip.write_all(bytes)?;
        }
        zip.finish().map_err(std::io::Error::other)?;
    }
    crate::output::write_atomic(out, &buf.into_inner())
}
