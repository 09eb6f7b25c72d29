//! Measured records from CSV: a header row of column names, then one sample per row.
//! The time column must increase uniformly; every value must be a finite number.

use crate::error::ModelError;
use std::path::Path;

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
}

/// Reads the named columns of a CSV file (header row, one sample per row, every
/// requested cell a finite number) without any condition on their values.
pub fn load_raw(path: &Path, columns: &[&str]) -> Result<Vec<Vec<f64>>, ModelError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| ModelError::new(&file, None, None, format!("cannot read the record: {e}")))?;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (hl, header) = lines.next().ok_or_else(|| ModelError::new(&file, None, None, "the record is empty"))?;
    let names: Vec<&str> = header.split(',').map(|s| s.trim().trim_matches('"')).collect();
    let find = |c: &str| {
        names.iter().position(|n| *n == c).ok_or_else(|| {
            ModelError::new(
                &file,
                Some(hl + 1),
                Some(c),
                format!("no column `{c}` in the header (columns: {})", names.join(", ")),
            )
        })
    };
    let idx: Vec<usize> = columns.iter().map(|c| find(c)).collect::<Result<_, _>>()?;
    let mut cols: Vec<Vec<f64>> = vec![vec![]; columns.len()];
    for (ln, line) in lines {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != names.len() {
            return Err(ModelError::new(
                &file,
                Some(ln + 1),
                None,
                format!("expected {} columns, found {}", names.len(), cells.len()),
            ));
        }
        for (k, &ci) in idx.iter().enumerate() {
            let s = cells[ci].trim();
            match s.parse::<f64>() {
                Ok(x) if x.is_finite() => cols[k].push(x),
                _ => {
                    return Err(ModelError::new(
                        &file,
                        Some(ln + 1),
                        Some(columns[k]),
                        format!("expected a finite number, found `{s}`"),
                    ))
                }
            }
        }
    }
    Ok(cols)
}

/// Reads `columns` against `time_column` from the CSV file at `path`. Every row must
/// have as many cells as the header, every requested cell a finite number, and the
/// time column must increase uniformly (relative tolerance 1e-6 on the step).
pub fn load_columns(path: &Path, time_column: &str, columns: &[&str]) -> Result<Table, ModelError> {
    let file = path.display().to_string();
    let mut all = vec![time_column];
    all.extend_from_slice(columns);
    let mut raw = load_raw(path, &all)?;
    let t = raw.remove(0);
    let cols = raw;
    if t.len() < 4 {
        return Err(ModelError::new(
            &file,
            None,
            None,
            format!("a record needs at least 4 samples, found {}", t.len()),
        ));
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    if dt.is_nan() || dt <= 0.0 {
        return Err(ModelError::new(&file, None, Some(time_column), "time must increase"));
    }
    for k in 1..t.len() {
        let step = t[k] - t[k - 1];
        if (step - dt).abs() > 1e-6 * dt + 1e-9 * t[k].abs() {
            return Err(ModelError::new(
                &file,
                None,
                Some(time_column),
                format!(
                    "time is not uniformly sampled: step {step} s before t = {} (row {}), mean step {dt} s",
                    t[k],
                    k + 1
                ),
            ));
        }
    }
    Ok(Table { t0: t[0], dt, columns: cols })
}
