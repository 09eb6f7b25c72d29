//! Measured records from CSV: a header row of column names, then one sample per row.
//! The time column must increase uniformly; every value must be a finite number.

use crate::error::ModelError;
use std::path::Path;

/// How the refusal of a MAT-file record without a time vector ends: the record's
/// sampling rate must be given, which each front end says how to do.
/// The start of the refusal of a run whose record excitation names no file and was
/// given none: each front end says how to give one.
pub const NEEDS_RECORD: &str = "this excitation reads a record, and the run has none for it";
pub const NEEDS_SAMPLE_RATE: &str = "a MAT-file without a time vector needs the record's sampling rate (Hz)";

/// One channel of a uniformly sampled record.
#[derive(Debug, Clone)]
pub struct Record {
    pub t0: f64,
    pub dt: f64,
    pub values: Vec<f64>,
}

impl Record {
    /// Duration covered by the samples, s.
    pub fn duration(&self) -> f64 {
        self.dt * (self.values.len().saturating_sub(1)) as f64
    }
}

/// Reads `column` against `time_column` from the CSV file at `path`.
pub fn load_column(path: &Path, time_column: &str, column: &str) -> Result<Record, ModelError> {
    let mut t = load_columns(path, time_column, &[column])?;
    Ok(Record { t0: t.t0, dt: t.dt, values: t.columns.remove(0) })
}

/// Several channels of one uniformly sampled record.
#[derive(Debug, Clone)]
pub struct Table {
    pub t0: f64,
    pub dt: f64,
    /// One vector per requested column, in the order asked.
    pub columns: Vec<Vec<f64>>,
    /// The unit of each column where the record gives one (`seat.a [m/s^2]` in the
    /// header, or a units row).
    pub units: Vec<Option<String>>,
}

/// How a delimited record is written: its field delimiter and whether numbers use a
/// decimal comma (as spreadsheets in many locales export them with `;`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dialect {
    pub delimiter: u8,
    pub decimal_comma: bool,
}

impl Dialect {
    /// The delimiter of a header line: a tab or `;` when the line has one (outside
    /// quotes), else `,`; decimal commas when the delimiter is not `,` and a cell of
    /// the first rows after the header (`data`) reads like `1,5`.
    fn detect<'a>(header: &str, data: impl Iterator<Item = &'a str>) -> Dialect {
        let outside_quotes = |line: &str, c: char| {
            let mut quoted = false;
            line.chars()
                .filter(|&ch| {
                    if ch == '"' {
                        quoted = !quoted;
                    }
                    !quoted && ch == c
                })
                .count()
        };
        let delimiter = if outside_quotes(header, '\t') > 0 {
            b'\t'
        } else if outside_quotes(header, ';') > 0 {
            b';'
        } else {
            b','
        };
        let mut data = data;
        let decimal_comma = delimiter != b','
            && data.any(|d| {
                d.split(delimiter as char).any(|c| {
                    let c = c.trim().trim_matches('"');
                    c.contains(',') && c.replace(',', ".").parse::<f64>().is_ok()
                })
            });
        Dialect { delimiter, decimal_comma }
    }

    /// A cell as a number in this dialect.
    fn number(&self, cell: &str) -> Option<f64> {
        let c = cell.trim();
        if self.decimal_comma {
            c.replace(',', ".").parse().ok()
        } else {
            c.parse().ok()
        }
    }
}

/// Reads the named columns of a delimited record without any condition on their
/// values. The file has a header row of column names, optionally a units row after it
/// (a row with no number in it, such as `s,m/s^2`), then one sample per row, every
/// requested cell a finite number. Fields are separated by `,`, `;` or tabs (detected
/// from the header) and may be quoted; with `;` or tabs, decimal commas are read too.
/// Lines starting with `#` and blank lines are skipped.
pub fn load_raw(path: &Path, columns: &[&str]) -> Result<Vec<Vec<f64>>, ModelError> {
    RecordFile::read(path)?.raw(columns)
}

/// Requested columns, the file line of every sample (none for a UFF or MAT-file) and
/// the unit of each column where the file gives one.
struct Rows {
    columns: Vec<Vec<f64>>,
    lines: Option<Vec<usize>>,
    units: Vec<Option<String>>,
}

/// A record file read into memory once, so that what is parsed is exactly what is
/// digested for provenance (a file changed between two reads cannot slip through).
#[derive(Debug, Clone)]
pub struct RecordFile {
    pub path: std::path::PathBuf,
    pub bytes: Vec<u8>,
}

impl RecordFile {
    pub fn read(path: &Path) -> Result<RecordFile, ModelError> {
        let bytes = std::fs::read(path).map_err(|e| {
            ModelError::new(&path.display().to_string(), None, None, format!("cannot read the record: {e}"))
        })?;
        Ok(RecordFile { path: path.to_path_buf(), bytes })
    }

    /// [`load_raw`] of this file.
    pub fn raw(&self, columns: &[&str]) -> Result<Vec<Vec<f64>>, ModelError> {
        self.rows(columns).map(|r| r.columns)
    }

    /// [`load_columns`] of this file; a MAT-file without a time vector is refused with
    /// a message ending in [`NEEDS_SAMPLE_RATE`].
    pub fn columns(&self, time_column: &str, columns: &[&str]) -> Result<Table, ModelError> {
        let mut all = vec![time_column];
        all.extend_from_slice(columns);
        let Rows { columns: mut raw, lines, mut units } = self.rows(&all).map_err(|e| {
            // A MAT-file holds no time axis unless it has a time vector: say what to give.
            let no_time = e.field.as_deref() == Some(time_column) && e.message.starts_with("no numeric variable");
            if crate::mat::is_mat(&self.path) && no_time {
                ModelError { message: format!("{}; {NEEDS_SAMPLE_RATE}", e.message), ..e }
            } else {
                e
            }
        })?;
        let t = raw.remove(0);
        units.remove(0);
        let dt = uniform_step(&self.path.display().to_string(), time_column, &t, lines.as_deref())?;
        Ok(Table { t0: t[0], dt, columns: raw, units })
    }

    /// [`load_columns_at`] of this file.
    pub fn columns_at(&self, fs: f64, columns: &[&str]) -> Result<Table, ModelError> {
        if !(fs.is_finite() && fs > 0.0) {
            return Err(ModelError::argument("fs", None, format!("{fs}: expected a sampling rate > 0 Hz")));
        }
        let Rows { columns: cols, units, .. } = self.rows(columns)?;
        enough_samples(&self.path.display().to_string(), cols.first().map_or(0, Vec::len))?;
        Ok(Table { t0: 0.0, dt: 1.0 / fs, columns: cols, units })
    }

    /// The requested columns with the file line of every sample; no lines for a UFF
    /// file, whose time histories are read as the columns `t` and one per function.
    fn rows(&self, columns: &[&str]) -> Result<Rows, ModelError> {
        let file = self.path.display().to_string();
        if crate::uff::is_uff(&self.path) {
            let (names, cols) = crate::uff::time_columns(&file, &self.bytes)?;
            let mut out = vec![];
            for c in columns {
                let i = names.iter().position(|n| header_matches(n, c)).ok_or_else(|| {
                    ModelError::new(
                        &file,
                        None,
                        Some(c),
                        format!("no function `{c}` in the UFF file (functions: {})", names[1..].join(", ")),
                    )
                })?;
                out.push(cols[i].clone());
            }
            return Ok(Rows { columns: out, lines: None, units: vec![None; columns.len()] });
        }
        if crate::mat::is_mat(&self.path) {
            // A MAT-file's columns are its vector variables, all of one length.
            let mut out: Vec<Vec<f64>> = vec![];
            for c in columns {
                let v = crate::mat::vector(&file, &self.bytes, Some(c))?;
                if let Some(first) = out.first().filter(|f| f.len() != v.len()) {
                    let m = format!(
                        "has {} samples, `{}` has {}: one record, one length",
                        v.len(),
                        columns[0],
                        first.len()
                    );
                    return Err(ModelError::new(&file, None, Some(c), m));
                }
                out.push(v);
            }
            return Ok(Rows { columns: out, lines: None, units: vec![None; columns.len()] });
        }
        let text = std::str::from_utf8(&self.bytes)
            .map_err(|e| ModelError::new(&file, None, None, format!("cannot read the record: not UTF-8 text ({e})")))?;
        delimited_rows(&file, text, columns)
    }
}

/// Whether the header cell `cell` names `column`: the same text, or the text followed
/// by a unit in brackets (`seat.a [m/s^2]` names `seat.a`), as seatdyn writes its
/// headers.
pub fn header_matches(cell: &str, column: &str) -> bool {
    cell == column || strip_unit(cell) == column
}

/// The unit of a header cell written as `name [unit]`.
pub fn unit_of(cell: &str) -> Option<&str> {
    let name = strip_unit(cell);
    (name.len() < cell.len()).then(|| cell[name.len() + 2..cell.len() - 1].trim())
}

/// A header cell without its trailing ` [unit]`.
pub fn strip_unit(cell: &str) -> &str {
    match cell.strip_suffix(']').and_then(|c| c.rfind(" [").map(|i| &c[..i])) {
        Some(name) if !name.is_empty() => name,
        _ => cell,
    }
}

/// The requested columns of delimited text, with the file line of every sample.
fn delimited_rows(file: &str, text: &str, columns: &[&str]) -> Result<Rows, ModelError> {
    let mut content = text.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    let header = content.next().ok_or_else(|| ModelError::new(file, None, None, "the record is empty"))?;
    let dialect = Dialect::detect(header, content.take(3));
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(dialect.delimiter)
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut rows = reader.records();
    let mut next = |what: &str| -> Result<Option<(usize, csv::StringRecord)>, ModelError> {
        loop {
            match rows.next() {
                None => return Ok(None),
                Some(Ok(r)) if r.iter().all(|c| c.is_empty()) => continue,
                Some(Ok(r)) => return Ok(Some((r.position().map_or(0, |p| p.line() as usize), r))),
                Some(Err(e)) => return Err(ModelError::new(file, None, None, format!("{what}: {e}"))),
            }
        }
    };
    let (hl, names) = next("header")?.ok_or_else(|| ModelError::new(file, None, None, "the record is empty"))?;
    let names: Vec<String> = names.iter().map(str::to_string).collect();
    let find = |c: &str| -> Result<usize, ModelError> {
        let at: Vec<usize> = names.iter().enumerate().filter(|(_, n)| header_matches(n, c)).map(|(i, _)| i).collect();
        match at.as_slice() {
            [i] => Ok(*i),
            [] => Err(ModelError::new(
                file,
                Some(hl),
                Some(c),
                format!("no column `{c}` in the header (columns: {})", names.join(", ")),
            )),
            many => Err(ModelError::new(
                file,
                Some(hl),
                Some(c),
                format!(
                    "column `{c}` appears {} times (columns {}): rename them",
                    many.len(),
                    many.iter().map(|i| (i + 1).to_string()).collect::<Vec<_>>().join(", ")
                ),
            )),
        }
    };
    let idx: Vec<usize> = columns.iter().map(|c| find(c)).collect::<Result<_, _>>()?;
    // Units from the header (`seat.a [m/s^2]`), else from a units row below.
    let mut units: Vec<Option<String>> = idx.iter().map(|&i| unit_of(&names[i]).map(str::to_string)).collect();
    let mut cols: Vec<Vec<f64>> = vec![vec![]; columns.len()];
    let mut lines = vec![];
    let mut first = true;
    while let Some((ln, cells)) = next("row")? {
        if cells.len() != names.len() {
            return Err(ModelError::new(
                file,
                Some(ln),
                None,
                format!("expected {} columns, found {}", names.len(), cells.len()),
            ));
        }
        // A units row: right after the header, no cell a number.
        if std::mem::take(&mut first) && cells.iter().all(|c| dialect.number(c).is_none()) {
            for (u, &i) in units.iter_mut().zip(&idx) {
                if u.is_none() && !cells[i].is_empty() {
                    *u = Some(cells[i].to_string());
                }
            }
            continue;
        }
        lines.push(ln);
        for (k, &ci) in idx.iter().enumerate() {
            let s = &cells[ci];
            match dialect.number(s) {
                Some(x) if x.is_finite() => cols[k].push(x),
                _ => {
                    return Err(ModelError::new(
                        file,
                        Some(ln),
                        Some(columns[k]),
                        format!("expected a finite number, found `{s}`"),
                    ))
                }
            }
        }
    }
    Ok(Rows { columns: cols, lines: Some(lines), units })
}

/// Reads `columns` against `time_column` from the CSV file at `path`. Every row must
/// have as many cells as the header, every requested cell a finite number, and the
/// time column must increase uniformly (relative tolerance 1e-6 on the step).
pub fn load_columns(path: &Path, time_column: &str, columns: &[&str]) -> Result<Table, ModelError> {
    RecordFile::read(path)?.columns(time_column, columns)
}

/// Reads `columns` of a record sampled at `fs` Hz from its first row (a record with
/// no time column, or whose time column is to be ignored), with the cell checks of
/// [`load_columns`].
pub fn load_columns_at(path: &Path, fs: f64, columns: &[&str]) -> Result<Table, ModelError> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(ModelError::argument("fs", None, format!("{fs}: expected a sampling rate > 0 Hz")));
    }
    RecordFile::read(path)?.columns_at(fs, columns)
}

/// Reads `columns` of a record: against its `time_column`, or at `fs` Hz when given.
pub fn load_record(path: &Path, time_column: &str, fs: Option<f64>, columns: &[&str]) -> Result<Table, ModelError> {
    match fs {
        Some(fs) => load_columns_at(path, fs, columns),
        None => load_columns(path, time_column, columns),
    }
}

/// Takes `columns` against `time_column` from a table already in memory (column name
/// -> samples; `source` names it in errors), with the checks of [`load_columns`]: the
/// columns exist and have equal lengths, every sample is finite, and time increases
/// uniformly.
pub fn table_columns(
    source: &str,
    data: &std::collections::BTreeMap<String, Vec<f64>>,
    time_column: &str,
    columns: &[&str],
) -> Result<Table, ModelError> {
    let names: Vec<&str> = data.keys().map(String::as_str).collect();
    let get = |c: &str| {
        data.get(c).ok_or_else(|| {
            ModelError::new(source, None, Some(c), format!("no column `{c}` (columns: {})", names.join(", ")))
        })
    };
    let t = get(time_column)?;
    let mut cols = vec![];
    for c in columns {
        let x = get(c)?;
        if x.len() != t.len() {
            return Err(ModelError::new(
                source,
                None,
                Some(c),
                format!("{} samples, but the time column `{time_column}` has {}", x.len(), t.len()),
            ));
        }
        cols.push(x.clone());
    }
    for (c, x) in std::iter::once((time_column, t)).chain(columns.iter().copied().zip(&cols)) {
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::new(source, None, Some(c), format!("sample {k} is {}, not a finite number", x[k])));
        }
    }
    let dt = uniform_step(source, time_column, t, None)?;
    Ok(Table { t0: t[0], dt, units: vec![None; cols.len()], columns: cols })
}

/// A record needs at least 4 samples (a step, and room for interpolation).
fn enough_samples(source: &str, n: usize) -> Result<(), ModelError> {
    if n < 4 {
        return Err(ModelError::new(source, None, None, format!("a record needs at least 4 samples, found {n}")));
    }
    Ok(())
}

/// The step of a uniformly increasing time column of at least 4 samples, or the error
/// naming `source`, `time_column` and the row (the file line of sample k when `lines`
/// is given, else the sample number). Instruments print rounded times (t = k/256 at 6
/// decimals), so a step may differ from the typical (median) step by up to 1 % of it;
/// a gap, a repeated or a reversed time differs by more and is refused at its row. The
/// step is the least-squares slope of t against k, and 1/N exactly when that is within
/// 1e-7 of the step of a whole rate of N Hz (the rate the logger was set to).
fn uniform_step(file: &str, time_column: &str, t: &[f64], lines: Option<&[usize]>) -> Result<f64, ModelError> {
    enough_samples(file, t.len())?;
    let n = t.len();
    if t[n - 1].is_nan() || t[n - 1] <= t[0] {
        return Err(ModelError::new(file, None, Some(time_column), "time must increase"));
    }
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mid = steps.len() / 2;
    let typical = *steps.select_nth_unstable_by(mid, f64::total_cmp).1;
    let refuse = |k: usize, what: String| {
        let (line, at) = match lines {
            Some(l) => (Some(l[k]), format!("line {}", l[k])),
            None => (None, format!("sample {}", k + 1)),
        };
        ModelError::new(
            file,
            line,
            Some(time_column),
            format!("time is not uniformly sampled: {what}, at t = {} ({at})", t[k]),
        )
    };
    for k in 1..n {
        let step = t[k] - t[k - 1];
        if step.is_nan() || (step - typical).abs() > 0.01 * typical {
            return Err(refuse(k, format!("a step of {step} s where the record steps {typical} s")));
        }
    }
    // Least squares t = t0 + k dt, in k centred on the middle of the record.
    let kc = (n - 1) as f64 / 2.0;
    let tm = t.iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, &tk) in t.iter().enumerate() {
        let x = k as f64 - kc;
        sxy += x * (tk - tm);
        sxx += x * x;
    }
    let mut dt = sxy / sxx;
    let rate = (1.0 / dt).round();
    if rate >= 1.0 && ((1.0 / rate) - dt).abs() <= 1e-7 * dt {
        dt = 1.0 / rate;
    }
    for (k, &tk) in t.iter().enumerate() {
        let drift = tk - (t[0] + k as f64 * dt);
        if drift.is_nan() || drift.abs() > 0.1 * dt {
            return Err(refuse(k, format!("{drift:e} s away from uniform sampling at {dt} s")));
        }
    }
    Ok(dt)
}

impl Record {
    /// A record from samples in memory: values `y` at times `t` (s, uniformly
    /// increasing). `source` names the record in errors (`inputs["floor"]`).
    pub fn from_samples(source: &str, t: &[f64], y: &[f64]) -> Result<Record, ModelError> {
        if t.len() != y.len() {
            return Err(ModelError::new(
                source,
                None,
                None,
                format!("{} times but {} values: give one time per value", t.len(), y.len()),
            ));
        }
        if let Some(k) = t.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::new(source, None, Some("t"), format!("time {k} is {}, not a finite number", t[k])));
        }
        let dt = uniform_step(source, "t", t, None)?;
        Record::checked(source, t[0], dt, y)
    }

    /// A record from samples in memory at rate `fs` (Hz) from t = 0.
    pub fn at_rate(source: &str, fs: f64, y: &[f64]) -> Result<Record, ModelError> {
        if !(fs.is_finite() && fs > 0.0) {
            return Err(ModelError::new(source, None, Some("fs"), format!("must be a finite rate > 0 Hz, found {fs}")));
        }
        enough_samples(source, y.len())?;
        Record::checked(source, 0.0, 1.0 / fs, y)
    }

    fn checked(source: &str, t0: f64, dt: f64, y: &[f64]) -> Result<Record, ModelError> {
        if let Some(k) = y.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::new(source, None, None, format!("value {k} is {}, not a finite number", y[k])));
        }
        Ok(Record { t0, dt, values: y.to_vec() })
    }
}
