//! Universal File Format dataset 58 (function at nodal DOF): the time histories and
//! frequency response functions that modal and vibration test systems export, in its
//! ASCII form and its binary form (58b). Other datasets in the file are skipped.
//!
//! Layout (I-DEAS / SDRC definition): the dataset opens with a `    -1` line and
//! `    58` (`    58b` plus byte order, float format, header line count and byte count
//! for the binary form); records 1-5 are free text (record 1 names the function),
//! record 6 the function type (1 time response, 4 frequency response, ...) and the
//! response and reference node and direction, record 7 the ordinate type (2/4 real
//! single/double, 5/6 complex single/double), the number of points, even spacing and
//! the first abscissa and its increment, records 8-11 the axes, record 12 the data
//! (fixed-width E fields: 13 characters single, 20 double; uneven spacing interleaves
//! the abscissa), and a closing `    -1`.

use crate::error::ModelError;
use std::path::Path;

/// One dataset 58.
#[derive(Debug, Clone, PartialEq)]
pub struct Function {
    /// Record 1 (trimmed): the function's name.
    pub name: String,
    /// 1 time response, 2 auto spectrum, 3 cross spectrum, 4 frequency response, ...
    pub kind: u32,
    pub response_node: i64,
    pub response_direction: i64,
    pub reference_node: i64,
    pub reference_direction: i64,
    /// Abscissa of every point (s or Hz).
    pub x: Vec<f64>,
    /// Real part of the ordinate (the ordinate of a real function).
    pub re: Vec<f64>,
    /// Imaginary part, for a complex function.
    pub im: Option<Vec<f64>>,
}

impl Function {
    /// The first abscissa and the increment when the spacing is even.
    pub fn even_step(&self) -> Option<(f64, f64)> {
        let n = self.x.len();
        if n < 2 {
            return None;
        }
        let dx = (self.x[n - 1] - self.x[0]) / (n - 1) as f64;
        let even = self.x.windows(2).all(|w| ((w[1] - w[0]) - dx).abs() <= 1e-6 * dx.abs());
        even.then_some((self.x[0], dx))
    }
}

/// The most points a function may declare (beyond, a damaged count would plan an
/// allocation of many gigabytes).
const MAX_POINTS: i64 = 50_000_000;

fn err(file: &str, line: Option<usize>, msg: impl Into<String>) -> ModelError {
    ModelError::new(file, line, None, msg.into())
}

/// Lines of `bytes` from `pos`, with their 1-based line numbers, tracking positions.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Cursor<'a> {
    fn next_line(&mut self) -> Option<(usize, &'a str)> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let rest = &self.bytes[self.pos..];
        let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        let raw = &rest[..end];
        self.pos += (end + 1).min(rest.len());
        self.line += 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        Some((self.line, std::str::from_utf8(raw).unwrap_or("")))
    }
}

/// A fixed-column field of `line` (characters `from..to`, clipped), trimmed.
fn field(line: &str, from: usize, to: usize) -> &str {
    let to = to.min(line.len());
    if from >= to || !line.is_char_boundary(from) || !line.is_char_boundary(to) {
        return "";
    }
    line[from..to].trim()
}

fn int(file: &str, ln: usize, line: &str, from: usize, to: usize, what: &str) -> Result<i64, ModelError> {
    let f = field(line, from, to);
    f.parse().map_err(|_| err(file, Some(ln), format!("dataset 58: {what}: expected an integer, found `{f}`")))
}

fn real(file: &str, ln: usize, s: &str, what: &str) -> Result<f64, ModelError> {
    let v: f64 = s
        .trim()
        .replace(['D', 'd'], "e")
        .parse()
        .map_err(|_| err(file, Some(ln), format!("dataset 58: {what}: expected a number, found `{}`", s.trim())))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(err(file, Some(ln), format!("dataset 58: {what}: expected a finite number, found `{}`", s.trim())))
    }
}

/// Reads every dataset 58 of the file at `path`.
pub fn read(path: &Path) -> Result<Vec<Function>, ModelError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| err(&file, None, format!("cannot read the UFF file: {e}")))?;
    parse(&file, &bytes)
}

/// Parses UFF bytes (`file` names them in errors).
pub fn parse(file: &str, bytes: &[u8]) -> Result<Vec<Function>, ModelError> {
    let mut c = Cursor { bytes, pos: 0, line: 0 };
    let mut out = vec![];
    while let Some((_, l)) = c.next_line() {
        if l.trim() != "-1" {
            continue;
        }
        let Some((ln, head)) = c.next_line() else { break };
        let kind = field(head, 0, 6);
        if kind == "58" || kind == "58b" || head.trim_start().starts_with("58b") {
            out.push(dataset(file, &mut c, ln, head)?);
        } else {
            // Another dataset: skip to its closing -1.
            while let Some((_, l)) = c.next_line() {
                if l.trim() == "-1" {
                    break;
                }
            }
        }
    }
    if out.is_empty() {
        return Err(err(file, None, "no dataset 58 (function at nodal DOF) in the UFF file"));
    }
    Ok(out)
}

fn dataset(file: &str, c: &mut Cursor, head_line: usize, head: &str) -> Result<Function, ModelError> {
    let binary = head.trim_start().starts_with("58b");
    // 58b: byte order (1 little, 2 big), float format (2 IEEE), header lines and a
    // byte count. The count is not trusted: writers get it wrong for complex data
    // (pyuff 2.5 counts one value a point); the layout of record 7 decides.
    let little = if binary {
        let rest = head.trim_start().trim_start_matches("58b");
        let nums: Vec<i64> = rest.split_whitespace().filter_map(|s| s.parse().ok()).collect();
        if nums.len() < 2 || nums[1] != 2 {
            return Err(err(
                file,
                Some(head_line),
                "dataset 58b: expected the byte order and the IEEE float format (2)",
            ));
        }
        nums[0] == 1
    } else {
        true
    };
    let mut rec = vec![];
    for _ in 0..11 {
        let (ln, l) = c.next_line().ok_or_else(|| err(file, Some(head_line), "dataset 58: the header ends early"))?;
        rec.push((ln, l));
    }
    let name = rec[0].1.trim().to_string();
    let (l6, r6) = rec[5];
    let kind = int(file, l6, r6, 0, 5, "function type")?;
    // (I5, I10, I5, I10, 1X, A10, I10, I4, 1X, A10, I10, I4)
    let response_node = int(file, l6, r6, 41, 51, "response node").unwrap_or(0);
    let response_direction = int(file, l6, r6, 51, 55, "response direction").unwrap_or(0);
    let reference_node = int(file, l6, r6, 66, 76, "reference node").unwrap_or(0);
    let reference_direction = int(file, l6, r6, 76, 80, "reference direction").unwrap_or(0);
    let (l7, r7) = rec[6];
    let ord = int(file, l7, r7, 0, 10, "ordinate data type")?;
    let n = int(file, l7, r7, 10, 20, "number of points")?;
    let even = int(file, l7, r7, 20, 30, "abscissa spacing")? == 1;
    let x0 = real(file, l7, field(r7, 30, 43), "abscissa minimum")?;
    let dx = real(file, l7, field(r7, 43, 56), "abscissa increment")?;
    let (complex, double) = match ord {
        2 => (false, false),
        4 => (false, true),
        5 => (true, false),
        6 => (true, true),
        o => return Err(err(file, Some(l7), format!("dataset 58: ordinate data type {o}: expected 2, 4, 5 or 6"))),
    };
    if !(1..=MAX_POINTS).contains(&n) {
        return Err(err(file, Some(l7), format!("dataset 58: {n} points: expected 1 to {}", MAX_POINTS)));
    }
    let n = n as usize;
    let per_point = usize::from(!even) + if complex { 2 } else { 1 };
    // Widths of the values of one point: an uneven abscissa is always single (13).
    let w = if double { 20 } else { 13 };
    let widths: Vec<usize> = (0..per_point).map(|k| if !even && k == 0 { 13 } else { w }).collect();
    let values: Vec<f64> = if binary {
        let size = if double { 8 } else { 4 };
        // An uneven abscissa in 58b is written at the ordinate's precision.
        let count = n * per_point;
        let start = c.pos;
        let end = start + count * size;
        if end > c.bytes.len() {
            return Err(err(file, Some(head_line), "dataset 58b: the binary data ends early"));
        }
        let raw = &c.bytes[start..end];
        c.pos = end;
        let mut v = Vec::with_capacity(count);
        for ch in raw.chunks_exact(size) {
            let x = match (double, little) {
                (true, true) => f64::from_le_bytes(ch.try_into().expect("8 bytes")),
                (true, false) => f64::from_be_bytes(ch.try_into().expect("8 bytes")),
                (false, true) => f32::from_le_bytes(ch.try_into().expect("4 bytes")) as f64,
                (false, false) => f32::from_be_bytes(ch.try_into().expect("4 bytes")) as f64,
            };
            if !x.is_finite() {
                return Err(err(file, Some(head_line), "dataset 58b: a value is not a finite number"));
            }
            v.push(x);
        }
        // The closing -1 (after the data, perhaps on the same line).
        while let Some((_, l)) = c.next_line() {
            if l.trim().ends_with("-1") {
                break;
            }
        }
        v
    } else {
        let mut v = Vec::with_capacity(n * per_point);
        let mut k = 0usize;
        loop {
            let (ln, l) =
                c.next_line().ok_or_else(|| err(file, None, format!("dataset 58 `{name}`: no closing -1")))?;
            if l.trim() == "-1" {
                break;
            }
            let mut at = 0;
            while at < l.trim_end().len() {
                let width = widths[k % per_point];
                let cell = field(l, at, at + width);
                if cell.is_empty() {
                    break;
                }
                v.push(real(file, ln, cell, "data")?);
                k += 1;
                at += width;
            }
        }
        v
    };
    if values.len() != n * per_point {
        return Err(err(
            file,
            Some(head_line),
            format!("dataset 58 `{name}`: {} values for {n} points of {per_point}", values.len()),
        ));
    }
    let col = |j: usize| -> Vec<f64> { values.iter().skip(j).step_by(per_point).copied().collect() };
    let x = if even { (0..n).map(|k| x0 + k as f64 * dx).collect() } else { col(0) };
    let first = usize::from(!even);
    let re = col(first);
    let im = complex.then(|| col(first + 1));
    Ok(Function {
        name,
        kind: kind as u32,
        response_node,
        response_direction,
        reference_node,
        reference_direction,
        x,
        re,
        im,
    })
}

/// The time histories (function type 1) of a UFF file as record columns: `t` (s, from
/// the first one's abscissa), then one column per function named by its record 1, or
/// `NODE:DIRECTION` of its response when record 1 is empty. They must share their
/// sampling.
pub fn time_columns(file: &str, bytes: &[u8]) -> Result<(Vec<String>, Vec<Vec<f64>>), ModelError> {
    let time: Vec<Function> = parse(file, bytes)?.into_iter().filter(|f| f.kind == 1 && f.im.is_none()).collect();
    let first = time.first().ok_or_else(|| err(file, None, "no time history (dataset 58, function type 1)"))?;
    let mut names = vec!["t".to_string()];
    let mut cols = vec![first.x.clone()];
    for f in &time {
        if f.x.len() != first.x.len() || f.x.iter().zip(&first.x).any(|(a, b)| (a - b).abs() > 1e-9 * (1.0 + b.abs())) {
            return Err(err(
                file,
                None,
                format!("`{}` is not sampled like `{}`: one record, one time base", f.name, first.name),
            ));
        }
        let name =
            if f.name.is_empty() { format!("{}:{}", f.response_node, f.response_direction) } else { f.name.clone() };
        names.push(name);
        cols.push(f.re.clone());
    }
    Ok((names, cols))
}

/// Whether `path` names a UFF file (`.uff`, `.unv`, `.uf`).
pub fn is_uff(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| ["uff", "unv", "uf"].contains(&e.to_ascii_lowercase().as_str()))
}
