//! Reading a TOML file field by field with line numbers: every value the model takes
//! is looked up through a [`Reader`], which knows the file, the line of each key, the
//! dotted path, and which keys were used (so an unknown key is reported, not ignored).

use crate::error::ModelError;
use crate::units::{parse_unit, to_si, Dim};
use std::cell::RefCell;
use std::ops::Range;
use toml_edit::{Item, TableLike, Value};

/// A parsed file and its line index.
pub struct Source {
    pub file: String,
    line_starts: Vec<usize>,
    doc: toml_edit::Document<String>,
}

impl Source {
    /// Parses `text` (the contents of `file`); a syntax error names its line.
    pub fn parse(file: &str, text: &str) -> Result<Source, ModelError> {
        let mut line_starts = vec![0];
        for (i, b) in text.bytes().enumerate() {
            if b == b'\n' {
                line_starts.push(i + 1);
            }
        }
        match toml_edit::Document::parse(text.to_string()) {
            Ok(doc) => Ok(Source { file: file.to_string(), line_starts, doc }),
            Err(e) => {
                let line = e.span().map(|s| line_of(&line_starts, s.start));
                let msg = e.message().trim().to_string();
                Err(ModelError::new(file, line, None, format!("TOML syntax error: {msg}")))
            }
        }
    }

    fn line(&self, span: Option<Range<usize>>) -> Option<usize> {
        span.map(|s| line_of(&self.line_starts, s.start))
    }

    /// The top-level table.
    pub fn root(&self) -> Reader<'_> {
        Reader { src: self, table: self.doc.as_table(), path: String::new(), line: Some(1), used: RefCell::default() }
    }
}

fn line_of(starts: &[usize], pos: usize) -> usize {
    match starts.binary_search(&pos) {
        Ok(i) => i + 1,
        Err(i) => i,
    }
}

/// A number read from the file, converted to SI.
#[derive(Debug, Clone)]
pub struct Number {
    pub si: f64,
    /// The unit the file gave and its factor to SI (`None`: the value was in SI).
    pub unit: Option<(String, f64)>,
}

/// One table of the file.
pub struct Reader<'a> {
    src: &'a Source,
    table: &'a dyn TableLike,
    path: String,
    line: Option<usize>,
    used: RefCell<Vec<String>>,
}

fn type_name(item: &Item) -> &'static str {
    match item {
        Item::None => "nothing",
        Item::Value(Value::String(_)) => "a string",
        Item::Value(Value::Integer(_)) => "an integer",
        Item::Value(Value::Float(_)) => "a number",
        Item::Value(Value::Boolean(_)) => "a boolean",
        Item::Value(Value::Datetime(_)) => "a date",
        Item::Value(Value::Array(_)) => "an array",
        Item::Value(Value::InlineTable(_)) => "an inline table",
        Item::Table(_) => "a table",
        Item::ArrayOfTables(_) => "an array of tables",
    }
}

impl<'a> Reader<'a> {
    /// Dotted path of `key` in this table.
    pub fn path_of(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// Line of `key` (or of the table if the key is absent).
    pub fn line_of(&self, key: &str) -> Option<usize> {
        self.table.get_key_value(key).and_then(|(k, v)| self.src.line(k.span().or_else(|| v.span()))).or(self.line)
    }

    /// An error about `key` of this table.
    pub fn err(&self, key: &str, msg: impl Into<String>) -> ModelError {
        ModelError::new(&self.src.file, self.line_of(key), Some(&self.path_of(key)), msg)
    }

    /// An error about this table as a whole.
    pub fn err_table(&self, msg: impl Into<String>) -> ModelError {
        let field = if self.path.is_empty() { None } else { Some(self.path.as_str()) };
        ModelError::new(&self.src.file, self.line, field, msg)
    }

    /// A required field that is absent: located at this table, named by its path.
    fn err_missing(&self, key: &str, what: &str) -> ModelError {
        ModelError::new(
            &self.src.file,
            self.line,
            Some(&self.path_of(key)),
            format!("missing field `{key}` ({what}) in this table"),
        )
    }

    fn get(&self, key: &str) -> Option<&'a Item> {
        let it = self.table.get(key)?;
        self.used.borrow_mut().push(key.to_string());
        Some(it)
    }

    pub fn has(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    /// Keys in file order.
    pub fn keys(&self) -> Vec<String> {
        self.table.iter().map(|(k, _)| k.to_string()).collect()
    }

    /// A sub-table (header or inline).
    pub fn table(&self, key: &str) -> Result<Option<Reader<'a>>, ModelError> {
        let Some(item) = self.get(key) else { return Ok(None) };
        let Some(t) = item.as_table_like() else {
            return Err(self.err(key, format!("expected a table, found {}", type_name(item))));
        };
        Ok(Some(Reader {
            src: self.src,
            table: t,
            path: self.path_of(key),
            line: self.line_of(key),
            used: RefCell::default(),
        }))
    }

    /// An array of tables (`[[key]]`), one reader per table, named `key[i]`; an
    /// absent key gives none.
    pub fn tables(&self, key: &str) -> Result<Vec<Reader<'a>>, ModelError> {
        let Some(item) = self.get(key) else { return Ok(vec![]) };
        let Some(arr) = item.as_array_of_tables() else {
            return Err(self.err(key, format!("expected an array of tables [[{key}]], found {}", type_name(item))));
        };
        Ok(arr
            .iter()
            .enumerate()
            .map(|(i, t)| Reader {
                src: self.src,
                table: t,
                path: format!("{}[{i}]", self.path_of(key)),
                line: self.src.line(t.span()).or_else(|| self.line_of(key)),
                used: RefCell::default(),
            })
            .collect())
    }

    /// A number in SI, or `{ value = .., unit = ".." }` converted from `unit` after
    /// checking it has dimension `dim`. Must be finite.
    pub fn number(&self, key: &str, dim: Dim) -> Result<Option<Number>, ModelError> {
        let Some(item) = self.get(key) else { return Ok(None) };
        let plain = |v: &Value| -> Option<f64> {
            match v {
                Value::Float(f) => Some(*f.value()),
                Value::Integer(i) => Some(*i.value() as f64),
                _ => None,
            }
        };
        let (value, unit) = match item {
            Item::Value(v) if plain(v).is_some() => (plain(v).unwrap(), None),
            _ => {
                match item.as_table_like() {
                    Some(t) => {
                        for (k, _) in t.iter() {
                            if k != "value" && k != "unit" {
                                return Err(self.err(key, format!("unknown key `{k}` in a value with unit (use `{{ value = 0.25, unit = \"kN/mm^3\" }}`)")));
                            }
                        }
                        let v = t.get("value").and_then(|i| i.as_value()).and_then(plain).ok_or_else(|| {
                        self.err(key, "a value with a unit needs a numeric `value` (e.g. `{ value = 0.25, unit = \"kN/mm^3\" }`)")
                    })?;
                        let u = t.get("unit").and_then(|i| i.as_str()).ok_or_else(|| {
                            self.err(
                                key,
                                format!("a value with a unit needs `unit` as a string, in a unit of {}", dim.si_name()),
                            )
                        })?;
                        (v, Some(u.to_string()))
                    }
                    None => {
                        return Err(self.err(
                            key,
                            format!(
                                "expected a number (SI: {}) or {{ value = .., unit = \"..\" }}, found {}",
                                dim.si_name(),
                                type_name(item)
                            ),
                        ))
                    }
                }
            }
        };
        if !value.is_finite() {
            return Err(self.err(key, format!("expected a finite number, found {value}")));
        }
        match unit {
            None => Ok(Some(Number { si: value, unit: None })),
            Some(u) => {
                let si = to_si(value, &u, dim).map_err(|m| self.err(key, m))?;
                let (factor, _) = parse_unit(&u).map_err(|m| self.err(key, m))?;
                Ok(Some(Number { si, unit: Some((u, factor)) }))
            }
        }
    }

    /// A required number.
    pub fn req_number(&self, key: &str, dim: Dim) -> Result<Number, ModelError> {
        self.number(key, dim)?.ok_or_else(|| self.err_missing(key, &format!("a number in {}", dim.si_name())))
    }

    /// A string.
    pub fn string(&self, key: &str) -> Result<Option<String>, ModelError> {
        let Some(item) = self.get(key) else { return Ok(None) };
        match item.as_str() {
            Some(s) => Ok(Some(s.to_string())),
            None => Err(self.err(key, format!("expected a string, found {}", type_name(item)))),
        }
    }

    pub fn req_string(&self, key: &str) -> Result<String, ModelError> {
        self.string(key)?.ok_or_else(|| self.err_missing(key, "a string"))
    }

    pub fn boolean(&self, key: &str) -> Result<Option<bool>, ModelError> {
        let Some(item) = self.get(key) else { return Ok(None) };
        item.as_bool()
            .map(Some)
            .ok_or_else(|| self.err(key, format!("expected true or false, found {}", type_name(item))))
    }

    /// A non-negative integer.
    pub fn integer(&self, key: &str) -> Result<Option<u64>, ModelError> {
        let Some(item) = self.get(key) else { return Ok(None) };
        match item.as_integer() {
            Some(i) if i >= 0 => Ok(Some(i as u64)),
            _ => Err(self.err(key, format!("expected a non-negative integer, found {}", type_name(item)))),
        }
    }

    /// An array of numbers (SI, no units).
    pub fn numbers(&self, key: &str) -> Result<Option<Vec<f64>>, ModelError> {
        let Some(item) = self.get(key) else { return Ok(None) };
        let Some(arr) = item.as_array() else {
            return Err(self.err(key, format!("expected an array of numbers, found {}", type_name(item))));
        };
        let mut out = vec![];
        for v in arr.iter() {
            let x = match v {
                Value::Float(f) => *f.value(),
                Value::Integer(i) => *i.value() as f64,
                _ => return Err(self.err(key, "expected an array of numbers")),
            };
            if !x.is_finite() {
                return Err(self.err(key, format!("expected finite numbers, found {x}")));
            }
            out.push(x);
        }
        Ok(Some(out))
    }

    /// An array of strings.
    pub fn strings(&self, key: &str) -> Result<Option<Vec<String>>, ModelError> {
        let Some(item) = self.get(key) else { return Ok(None) };
        let Some(arr) = item.as_array() else {
            return Err(self.err(key, format!("expected an array of strings, found {}", type_name(item))));
        };
        arr.iter()
            .map(|v| v.as_str().map(str::to_string).ok_or_else(|| self.err(key, "expected an array of strings")))
            .collect::<Result<Vec<_>, _>>()
            .map(Some)
    }

    /// Fails on any key not read; `known` lists what would have been accepted (a known
    /// key left unread is one the other settings of the table make meaningless).
    pub fn finish(&self, known: &[&str]) -> Result<(), ModelError> {
        let used = self.used.borrow();
        for (k, _) in self.table.iter() {
            if !used.iter().any(|u| u == k) {
                if known.contains(&k) {
                    return Err(self.err(k, format!("`{k}` has no effect with the other settings of this table")));
                }
                let hint =
                    if known.is_empty() { String::new() } else { format!(" (known here: {})", known.join(", ")) };
                return Err(self.err(k, format!("unknown field `{k}`{hint}")));
            }
        }
        Ok(())
    }
}
