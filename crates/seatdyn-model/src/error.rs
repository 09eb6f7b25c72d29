//! The one error type of the model crate: where (file, line, field path) and what.

use std::fmt;

/// A problem with a model file or with an argument of a call (a run option, a
/// parameter change), located as precisely as known.
///
/// An argument is named as the library names it, snake_case as the Python keyword
/// (`max_steps`, `set` for parameter changes, `inputs` for records); each front end
/// shows it in its own words (`--max-steps` on the command line).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError {
    /// The file the problem is in (empty for an argument's problem).
    pub file: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// Dotted field path (`elements.cushion.k3`), when the problem belongs to a field.
    pub field: Option<String>,
    /// The argument the problem is in, when it is not in a file.
    pub argument: Option<String>,
    /// What is wrong and what would be right.
    pub message: String,
}

impl ModelError {
    pub fn new(file: &str, line: Option<usize>, field: Option<&str>, message: impl Into<String>) -> Self {
        ModelError {
            file: file.to_string(),
            line,
            field: field.map(str::to_string),
            argument: None,
            message: message.into(),
        }
    }

    /// A problem with the argument `name` of a call (for a parameter change or a
    /// record, `field` is the parameter path or the excitation).
    pub fn argument(name: &str, field: Option<&str>, message: impl Into<String>) -> Self {
        ModelError {
            file: String::new(),
            line: None,
            field: field.map(str::to_string),
            argument: Some(name.to_string()),
            message: message.into(),
        }
    }

    /// The message with the argument named by `name_of` (the command line's flag).
    pub fn render(&self, name_of: impl Fn(&str) -> String) -> String {
        match &self.argument {
            Some(a) => ModelError { argument: Some(name_of(a)), ..self.clone() }.to_string(),
            None => self.to_string(),
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.argument {
            // `--method `x`: expected ...`: a quoted value follows the name directly.
            Some(a) if self.field.is_none() && self.message.starts_with('`') => {
                return write!(f, "{a} {}", self.message)
            }
            Some(a) => write!(f, "{a}")?,
            None => write!(f, "{}", self.file)?,
        }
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
