//! The measured records of an identification or validation file (`[[records]]`): each
//! record's input replaces one model excitation, its measured column is compared with a
//! model channel over a time window.

use crate::objective::{PsdMisfit, TransmissibilityMisfit};
use seatdyn::failure::{bad, Failure};
use seatdyn::provenance::Input;
use seatdyn::report::{emit, Figure, Line};
use seatdyn_model::doc::Reader;
use seatdyn_model::model::ExcitationSource;
use seatdyn_model::records::{table_columns, RecordFile};
use seatdyn_model::simulate::{excitation_track, prepare, RunOptions};
use seatdyn_model::units::Dim;
use seatdyn_model::Model;
use seatdyn_signal::interp::Interpolation;
use seatdyn_signal::spectral::WelchConfig;
use seatdyn_signal::{Signal, Track};
use std::collections::BTreeMap;
use std::path::Path;

/// Records held in memory instead of CSV files: a `[[records]]` entry whose `file`
/// is a key here reads its columns (name -> samples) from this table (the Python
/// module's numpy arrays).
pub type Tables = BTreeMap<String, BTreeMap<String, Vec<f64>>>;

/// Where records are read from: tables in memory first, else CSV files relative to
/// `dir` (the identification file's folder).
pub struct Sources<'a> {
    pub dir: &'a Path,
    pub tables: &'a Tables,
}

/// The PSD comparison settings (`psd_band`, `psd_nperseg`, `psd_overlap`,
/// `psd_scale` of `[identify]`).
#[derive(Debug, Clone, Copy)]
pub struct PsdSpec {
    pub band: (f64, f64),
    pub nperseg: usize,
    pub overlap: f64,
    pub log: bool,
}

/// One measured record, loaded once.
pub struct Record {
    pub name: String,
    /// The model with this record's input as its excitation, and that input's track
    /// (built once: it does not depend on the fitted parameters).
    pub model: Model,
    pub input: BTreeMap<String, Track>,
    pub output: String,
    pub dt: f64,
    /// Time of the record's first sample, s.
    pub t0: f64,
    pub measured: Vec<f64>,
    /// The PSD objective at this record's rate and the measured band PSD, when used.
    pub psd: Option<(PsdMisfit, Vec<f64>)>,
    /// The transmissibility objective and the measured |T| over its band, when used,
    /// with the record's input over the window.
    pub transmissibility: Option<(TransmissibilityMisfit, Vec<f64>)>,
    pub input_window: Vec<f64>,
    /// Sample range compared.
    pub range: (usize, usize),
    /// The file (or in-memory table) the record was read from, with its digest.
    pub origin: Input,
}

/// A frequency band `key = [f_lo, f_hi]` (Hz, 0 <= f_lo < f_hi) of table `t`, if given.
pub fn band(t: &Reader, key: &str) -> Result<Option<(f64, f64)>, Failure> {
    match t.numbers(key)? {
        None => Ok(None),
        Some(b) if b.len() == 2 && b[0] >= 0.0 && b[1] > b[0] => Ok(Some((b[0], b[1]))),
        Some(_) => Err(t.err(key, "expected [f_lo, f_hi] in Hz with 0 <= f_lo < f_hi").into()),
    }
}

/// Simulates the record's model with parameters `x`; the output channel over the window.
pub fn simulate(paths: &[String], x: &[f64], rec: &Record) -> Result<Vec<f64>, String> {
    simulate_with(paths, x, rec, None)
}

/// [`simulate`] with the integration tolerance `rtol` instead of the model's.
pub fn simulate_with(paths: &[String], x: &[f64], rec: &Record, rtol: Option<f64>) -> Result<Vec<f64>, String> {
    let mut m = rec.model.clone();
    for (p, v) in paths.iter().zip(x) {
        m.set(p, *v, None).map_err(|e| e.to_string())?;
    }
    let opts = RunOptions {
        duration: Some(rec.range.1 as f64 * rec.dt),
        fs: Some(1.0 / rec.dt),
        prebuilt: rec.input.clone(),
        rtol,
        ..RunOptions::default()
    };
    let mut prep = prepare(&m, &opts).map_err(|e| e.to_string())?;
    let out = prep.run(&mut |_| {}).map_err(|e| e.to_string())?;
    let y = out.channel(&rec.output).ok_or_else(|| format!("no model channel `{}`", rec.output))?;
    Ok(y[rec.range.0..rec.range.1.min(y.len())].to_vec())
}

/// Reads the record tables `key` (`records`, or `validation` for held-out records) of
/// `root` (paths relative to `dir`) against `model`, with the PSD of each measured
/// output when `psd` is given and its transmissibility from the input when
/// `transmissibility` is (its `log` flag is not used).
pub fn read_records(
    from: &Sources,
    root: &Reader,
    key: &str,
    fname: &str,
    model: &Model,
    psd: Option<&PsdSpec>,
    transmissibility: Option<&PsdSpec>,
) -> Result<Vec<Record>, Failure> {
    let mut records = vec![];
    for (i, r) in root.tables(key)?.iter().enumerate() {
        let name = r.req_string("file")?;
        let (input, measured) = (r.req_string("input")?, r.req_string("measured")?);
        let tcol = r.string("time_column")?.unwrap_or_else(|| "t".into());
        let wanted = [input.as_str(), measured.as_str()];
        let (tab, origin) = match from.tables.get(&name) {
            Some(t) => {
                let label = format!("table `{name}`");
                (table_columns(&label, t, &tcol, &wanted)?, Input::table(&label, t))
            }
            None => {
                let f = RecordFile::read(&from.dir.join(&name))?;
                (f.columns(&tcol, &wanted)?, Input::data(&f.path.display().to_string(), &f.bytes))
            }
        };
        let n = tab.columns[0].len();
        // The window is in the record's own time (its time column); the run starts at
        // the record's first sample.
        let t_end = tab.t0 + (n - 1) as f64 * tab.dt;
        let range = match r.numbers("window")? {
            Some(w) if w.len() == 2 && w[0] < w[1] => {
                let half = 0.5 * tab.dt;
                if w[0] < tab.t0 - half || w[1] > t_end + half {
                    let msg = format!(
                        "the window [{}, {}] s is not inside the record ({} to {t_end:.3} s)",
                        w[0], w[1], tab.t0
                    );
                    return Err(r.err("window", msg).into());
                }
                let k = |t: f64| ((t - tab.t0) / tab.dt).round() as usize;
                (k(w[0]), (k(w[1]) + 1).min(n))
            }
            Some(_) => return Err(r.err("window", "expected [start, end] in s with start < end").into()),
            None => (0, n),
        };
        let excitation = r.req_string("excitation")?;
        let mut rec_model = model.clone();
        // Settings of this record alone (a load case: the driver's mass, a preload).
        if let Some(set) = r.table("set")? {
            for k in set.keys() {
                let v = set.req_number(&k, Dim::NONE)?.si;
                rec_model.set(&k, v, None).map_err(|e| set.err(&k, e.message))?;
            }
        }
        // The model's own interpolation when it already reads a record there (a force
        // record may be band-limited), else cubic (quintic Hermite for motion).
        let interpolation = model
            .excitations
            .iter()
            .find(|x| x.name == excitation)
            .and_then(|x| match &x.source {
                ExcitationSource::Record { interpolation, .. } => Some(*interpolation),
                ExcitationSource::Generated(_) | ExcitationSource::Road(_) | ExcitationSource::Input => None,
            })
            .unwrap_or(Interpolation::Cubic);
        let signal = Signal::Record { t0: 0.0, dt: tab.dt, values: tab.columns[0].clone(), interpolation };
        rec_model.replace_signal(&excitation, signal)?;
        let x = rec_model.excitations.iter_mut().find(|x| x.name == excitation).expect("replaced above");
        if let Some(b) = band(r, "band")? {
            (x.band.f_lo, x.band.f_hi) = b;
        }
        if let Some(p) = r.boolean("pad")? {
            x.band.pad = p;
        }
        let measured = tab.columns[1][range.0..range.1].to_vec();
        let psd = psd.map(|p| PsdMisfit {
            config: WelchConfig {
                nperseg: Some(p.nperseg),
                noverlap: Some((p.overlap * p.nperseg as f64).round() as usize),
                ..WelchConfig::new(1.0 / tab.dt)
            },
            band: p.band,
            log: p.log,
        });
        let psd = match psd {
            Some(p) => {
                let reference = p.reference(&measured).map_err(|m| r.err_table(format!("PSD objective: {m}")))?;
                Some((p, reference))
            }
            None => None,
        };
        let input_window = tab.columns[0][range.0..range.1].to_vec();
        let transmissibility = match transmissibility {
            Some(p) => {
                let m = TransmissibilityMisfit {
                    config: WelchConfig {
                        nperseg: Some(p.nperseg),
                        noverlap: Some((p.overlap * p.nperseg as f64).round() as usize),
                        ..WelchConfig::new(1.0 / tab.dt)
                    },
                    band: p.band,
                };
                let reference = m
                    .modulus(&input_window, &measured)
                    .map_err(|e| r.err_table(format!("transmissibility objective: {e}")))?;
                Some((m, reference))
            }
            None => None,
        };
        let name = r.string("name")?.unwrap_or_else(|| format!("record {}", i + 1));
        let output = r.req_string("output")?;
        r.finish(&[
            "name",
            "file",
            "time_column",
            "excitation",
            "input",
            "output",
            "measured",
            "window",
            "band",
            "pad",
            "set",
        ])?;
        let track = excitation_track(&rec_model, &excitation, &RunOptions::default())?;
        let input = BTreeMap::from([(excitation.clone(), track)]);
        records.push(Record {
            psd,
            transmissibility,
            input_window,
            name,
            model: rec_model,
            input,
            output,
            dt: tab.dt,
            t0: tab.t0,
            measured,
            range,
            origin,
        });
    }
    if records.is_empty() {
        return Err(bad(format!("{fname}: no [[{key}]]")));
    }
    Ok(records)
}

/// Applies the file's `[fixed]` table to `model`.
pub fn apply_fixed(root: &Reader, fname: &str, model: &mut Model) -> Result<(), Failure> {
    if let Some(fx) = root.table("fixed")? {
        for k in fx.keys() {
            let v = fx.req_number(&k, Dim::NONE)?.si;
            model.set(&k, v, None).map_err(|e| bad(format!("{fname}: [fixed] {k}: {}", e.message)))?;
        }
    }
    Ok(())
}

/// The measured and the model trace over each other (a colour each, the model
/// dashed), then their difference: two figures; with `png`, also `NAME.png` and
/// `NAME-residual.png`.
pub fn overlay(
    title: &str,
    output: &str,
    t: &[f64],
    measured: &[f64],
    label: &str,
    y: &[f64],
    png: Option<&Path>,
) -> Result<Vec<String>, Failure> {
    let n = measured.len().min(y.len()).min(t.len());
    let residual: Vec<f64> = (0..n).map(|k| y[k] - measured[k]).collect();
    let both = emit(
        &Figure::new(
            title,
            "t (s)",
            output,
            vec![Line { label: "measured", x: t, y: measured }, Line { label, x: t, y }],
        )
        .paired(),
        png,
    )?;
    let residual_title = format!("{label} - measured");
    let residual_png = png
        .map(|p| p.with_file_name(format!("{}-residual.png", p.file_stem().and_then(|s| s.to_str()).unwrap_or("fit"))));
    let diff = emit(
        &Figure::new(&residual_title, "t (s)", output, vec![Line { label: "residual", x: &t[..n], y: &residual }]),
        residual_png.as_deref(),
    )?;
    Ok(vec![both, diff])
}
