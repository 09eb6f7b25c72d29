//! The error every job and study returns: a message, the exit code it maps to on the
//! command line (2: bad input, 1: the run failed), and, for a problem in an input file,
//! where it is (file, line, field) so that the Python layer can raise it with those
//! attributes.

use seatdyn_model::ModelError;

/// A failure and the exit code it maps to (2: bad input, 1: the run failed).
#[derive(Debug, Clone)]
pub struct Failure {
    pub code: u8,
    pub message: String,
    /// The located input-file problem behind this failure, when there is one.
    pub location: Option<Box<ModelError>>,
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Self {
        Failure { code: 2, message: e.to_string(), location: Some(Box::new(e)) }
    }
}

/// The failure of work stopped on request (`seatdyn_solve::cancel`): exit code 130,
/// as a shell gives a program ended by SIGINT.
pub fn interrupted() -> Failure {
    Failure { code: 130, message: "interrupted".into(), location: None }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Failure {}

/// A bad argument `name` of a job (exit code 2), named as the library names it,
/// snake_case as the Python keyword; the command line shows its flag instead.
pub fn bad_argument(name: &str, message: impl Into<String>) -> Failure {
    ModelError::argument(name, None, message).into()
}

impl Failure {
    /// The message with an argument named by `name_of` (the command line's flag): the
    /// library's text where the failure is not an argument's.
    pub fn render(&self, name_of: impl Fn(&str) -> String) -> String {
        match &self.location {
            Some(loc) if loc.argument.is_some() => self.message.replacen(&loc.to_string(), &loc.render(name_of), 1),
            _ => self.message.clone(),
        }
    }
}

/// Bad input (exit code 2).
pub fn bad(msg: impl Into<String>) -> Failure {
    Failure { code: 2, message: msg.into(), location: None }
}

/// A run that failed (exit code 1): a diverging model, a result that cannot be written.
pub fn failed(msg: impl Into<String>) -> Failure {
    Failure { code: 1, message: msg.into(), location: None }
}
