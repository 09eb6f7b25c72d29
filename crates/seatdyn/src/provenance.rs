//! What produced a result set: the seatdyn version, the command line, the input files
//! with their SHA-256 digests, and when the run started and finished (UTC). Written
//! into the set's `summary.json` (or its main JSON file) under `"provenance"`, and
//! used by `identify --resume` to refuse a checkpoint whose inputs changed.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// An input a result depends on: a file (by the path given to the job) or a table
/// held in memory (the Python module's arrays), with its size and SHA-256.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Input {
    /// The path given to the job, or the table's name.
    pub name: String,
    /// Size, bytes (of a table: 8 per value).
    pub bytes: u64,
    /// SHA-256 digest, lower-case hex.
    pub sha256: String,
}

impl Input {
    /// Reads and digests the file at `path` (streamed: a large record is not held).
    pub fn file(path: &Path) -> std::io::Result<Input> {
        let mut h = Sha256::new();
        let bytes = std::io::copy(&mut std::fs::File::open(path)?, &mut h)?;
        Ok(Input { name: path.display().to_string(), bytes, sha256: hex(&h.finalize()) })
    }

    /// Digests `data`, named `name`.
    pub fn data(name: &str, data: &[u8]) -> Input {
        Input { name: name.to_string(), bytes: data.len() as u64, sha256: hex(&Sha256::digest(data)) }
    }

    /// A table of named columns (name -> samples), digested from its names and the
    /// bit patterns of its values in order.
    pub fn table<'a>(name: &str, columns: impl IntoIterator<Item = (&'a String, &'a Vec<f64>)>) -> Input {
        let mut h = Sha256::new();
        let mut bytes = 0u64;
        for (col, values) in columns {
            h.update((col.len() as u64).to_le_bytes());
            h.update(col.as_bytes());
            h.update((values.len() as u64).to_le_bytes());
            for v in values {
                h.update(v.to_bits().to_le_bytes());
            }
            bytes += 8 * values.len() as u64;
        }
        Input { name: name.to_string(), bytes, sha256: hex(&h.finalize()) }
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The command line of this process, its arguments shell-quoted where they need it.
pub fn command_line() -> String {
    std::env::args().map(|a| shell_quote(&a)).collect::<Vec<_>>().join(" ")
}

fn shell_quote(a: &str) -> String {
    let plain = !a.is_empty() && a.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if plain {
        a.to_string()
    } else {
        format!("'{}'", a.replace('\'', "'\\''"))
    }
}

/// `t` as an ISO 8601 UTC timestamp to the second (`2026-12-17T19:30:05Z`).
pub fn utc(t: SystemTime) -> String {
    let secs = t.duration_since(UNIX_EPOCH).map(|d| d.as_secs() as i64).unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let (y, m, d) = civil_from_days(days);
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem / 60 % 60, rem % 60)
}

/// Proleptic Gregorian date of the day `days` after 1970-01-01 (the era arithmetic of
/// a 400-year cycle of 146 097 days, with years starting in March).
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

/// What produced a result set, filled in as the job runs.
#[derive(Debug, Clone)]
pub struct Provenance {
    pub command: String,
    pub started: SystemTime,
    pub inputs: Vec<Input>,
}

impl Provenance {
    pub fn new() -> Provenance {
        Provenance { command: command_line(), started: SystemTime::now(), inputs: vec![] }
    }

    /// Adds the file at `path` (read and digested now); a file that cannot be read is
    /// left out: the job that needs it reports that itself.
    pub fn input_file(&mut self, path: &Path) {
        if let Ok(i) = Input::file(path) {
            self.add(i);
        }
    }

    /// Adds `input`; one inside a set being written is named by its published path.
    pub fn add(&mut self, mut input: Input) {
        input.name = crate::staging::shown(Path::new(&input.name));
        if !self.inputs.iter().any(|i| i.name == input.name) {
            self.inputs.push(input);
        }
    }

    /// The `"provenance"` record of a set holding `files`, finished now.
    pub fn record(&self, files: &[String]) -> ProvenanceRecord {
        ProvenanceRecord {
            seatdyn: env!("CARGO_PKG_VERSION").to_string(),
            command: self.command.clone(),
            started: utc(self.started),
            finished: utc(SystemTime::now()),
            inputs: self.inputs.clone(),
            files: files.to_vec(),
        }
    }
}

/// The `"provenance"` object of a result set's main JSON file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProvenanceRecord {
    /// The seatdyn version that wrote the set.
    pub seatdyn: String,
    /// The command line (shell-quoted), or the Python call.
    pub command: String,
    /// When the job started and finished, UTC (ISO 8601).
    pub started: String,
    pub finished: String,
    pub inputs: Vec<Input>,
    /// The files of the set, sorted.
    pub files: Vec<String>,
}

/// What a checkpoint's `NAME.inputs.json` holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct CheckpointInputs {
    inputs: Vec<Input>,
}

impl Default for Provenance {
    fn default() -> Self {
        Provenance::new()
    }
}

/// The inputs a checkpoint was written from, kept beside it (`NAME.inputs.json`), so
/// that a resume can refuse one whose record or model file changed since.
pub fn inputs_file(checkpoint: &Path) -> PathBuf {
    let mut s = checkpoint.as_os_str().to_owned();
    s.push(".inputs.json");
    PathBuf::from(s)
}

/// Compares `now` with the inputs recorded for `checkpoint`: `Err` names the first
/// input that changed, appeared or is missing.
pub fn check_inputs(checkpoint: &Path, now: &[Input]) -> Result<(), String> {
    let file = inputs_file(checkpoint);
    let text = std::fs::read_to_string(&file)
        .map_err(|e| format!("cannot resume: {} (the record of the checkpoint's inputs): {e}", file.display()))?;
    let v: CheckpointInputs =
        serde_json::from_str(&text).map_err(|e| format!("cannot resume: {}: {e}", file.display()))?;
    let then: Vec<(String, String)> = v.inputs.into_iter().map(|i| (i.name, i.sha256)).collect();
    for i in now {
        match then.iter().find(|(n, _)| *n == i.name) {
            Some((_, d)) if *d == i.sha256 => {}
            Some(_) => return Err(format!("cannot resume: {} changed since the checkpoint was written", i.name)),
            None => return Err(format!("cannot resume: the checkpoint was not written from {}", i.name)),
        }
    }
    if let Some((n, _)) = then.iter().find(|(n, _)| !now.iter().any(|i| i.name == *n)) {
        return Err(format!("cannot resume: the checkpoint was written from {n}, which this run does not read"));
    }
    Ok(())
}

/// Records `inputs` for `checkpoint` (atomically).
pub fn write_inputs(checkpoint: &Path, inputs: &[Input]) -> std::io::Result<()> {
    let v = CheckpointInputs { inputs: inputs.to_vec() };
    crate::output::write_atomic(&inputs_file(checkpoint), serde_json::to_string_pretty(&v).expect("json").as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    /// Reference: FIPS 180-2 appendix B.1, SHA-256("abc").
    #[test]
    fn sha256_of_abc() {
        assert_eq!(
            Input::data("abc", b"abc").sha256,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    /// Reference: `date -u -d @...`: 0 is 1970-01-01T00:00:00Z; 951 782 400 is
    /// 2000-02-29 (a leap day of a century leap year); 4 107 542 399 is
    /// 2100-02-28T23:59:59Z (2100 is not a leap year).
    #[test]
    fn utc_timestamps() {
        let at = |s| utc(UNIX_EPOCH + Duration::from_secs(s));
        assert_eq!(at(0), "1970-01-01T00:00:00Z");
        assert_eq!(at(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(at(951_868_800), "2000-03-01T00:00:00Z");
        assert_eq!(at(4_107_542_399), "2100-02-28T23:59:59Z");
        assert_eq!(at(4_107_542_400), "2100-03-01T00:00:00Z");
    }

    #[test]
    fn shell_quoting() {
        assert_eq!(shell_quote("x2.mass=70"), "x2.mass=70");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
    }

    #[test]
    fn changed_inputs_are_named() {
        let dir = std::env::temp_dir().join(format!("seatdyn-prov-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ck = dir.join("checkpoint.json");
        let a = Input::data("a.csv", b"1,2");
        let b = Input::data("model.toml", b"x");
        write_inputs(&ck, &[a.clone(), b.clone()]).unwrap();
        assert!(check_inputs(&ck, &[a.clone(), b.clone()]).is_ok());
        let e = check_inputs(&ck, &[Input::data("a.csv", b"1,3"), b.clone()]).unwrap_err();
        assert!(e.contains("a.csv changed"), "{e}");
        let e = check_inputs(&ck, std::slice::from_ref(&a)).unwrap_err();
        assert!(e.contains("model.toml"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
