//! The one error type of the model crate: where (file, line, field path) and what.

use std::fmt;

/// A problem with a model file or a parameter change, located as precisely as known.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError {
    /// The file the problem is in (or `--set` for command-line changes).
    pub file: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// Dotted field path (`elements.cushion.k3`), when the problem belongs to a field.
    pub field: Option<String>,
    /// What is wrong and what would be right.
    pub message: String,
}

impl ModelError {
    pub fn new(file: &str, line: Option<usize>, field: Option<&str>, message: impl Into<String>) -> Self {
        ModelError { file: file.to_string(), line, field: field.map(str::to_string), message: message.into() }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        write!(f, ": ")?;
        if let Some(p) = &self.field {
            write!(f, "field `{p}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for ModelError {}
