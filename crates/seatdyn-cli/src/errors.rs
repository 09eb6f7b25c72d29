//! Library failures in the command line's words: an argument named by its flag, and
//! how each command takes a record's sampling rate.

use seatdyn::model::records::{NEEDS_RECORD, NEEDS_SAMPLE_RATE};
use seatdyn::Failure;

/// The flag of the library's argument `name` (snake_case, as the Python keyword).
pub fn flag(name: &str) -> String {
    match name {
        // The command line takes one record or FMU input per `--input`.
        "inputs" => "--input".to_string(),
        other => format!("--{}", other.replace('_', "-")),
    }
}

/// The message the command line prints for `f`; `rate_hint` says how the command
/// takes a record's sampling rate, when the library refused a MAT-file without a time
/// vector for the want of one.
pub fn message(f: &Failure, rate_hint: Option<&str>) -> String {
    let text = f.render(flag);
    // A record excitation without a file: `--input NAME=FILE` gives one.
    let record = f.location.as_ref().filter(|l| l.message.starts_with(NEEDS_RECORD));
    if let Some(name) = record.and_then(|l| l.field.as_deref()?.strip_prefix("excitations.")) {
        return format!("{text}: give it with `--input {name}=FILE`");
    }
    match rate_hint {
        Some(how) if text.ends_with(NEEDS_SAMPLE_RATE) => format!("{text}: give it with {how}"),
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_are_named_by_their_flags() {
        assert_eq!(flag("max_steps"), "--max-steps");
        assert_eq!(flag("inputs"), "--input");
        let f = seatdyn::bad_argument("method", "`rk4`: expected dopri5, dop853 or radau5");
        assert_eq!(f.message, "method `rk4`: expected dopri5, dop853 or radau5");
        assert_eq!(message(&f, None), "--method `rk4`: expected dopri5, dop853 or radau5");
        let f = seatdyn::bad_argument("duration", "must be > 0 s, found -1.0");
        assert_eq!(message(&f, None), "--duration: must be > 0 s, found -1.0");
        // A failure that is not an argument's keeps the library's text.
        assert_eq!(message(&seatdyn::bad("the record has no samples"), None), "the record has no samples");
    }
}
