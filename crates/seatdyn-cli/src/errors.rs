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

/// Every long flag of the command line without its dashes (`max-steps`), from clap's
/// own description of the commands.
pub fn long_flags() -> std::collections::BTreeSet<String> {
    use clap::CommandFactory;
    let mut out = std::collections::BTreeSet::new();
    let mut stack = vec![crate::Cli::command()];
    while let Some(c) = stack.pop() {
        out.extend(c.get_arguments().filter_map(|a| a.get_long()).map(str::to_string));
        stack.extend(c.get_subcommands().cloned());
    }
    out
}

/// `text` with every other argument it names in backquotes (`` `f_min` ``) written as
/// the command line's flag (`` `--f-min` ``), when the command line has that flag.
fn flags_in(text: &str) -> String {
    let known = long_flags();
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find('`') {
        let Some(j) = rest[i + 1..].find('`') else { break };
        let word = &rest[i + 1..i + 1 + j];
        let as_flag = flag(word);
        let named = !word.is_empty()
            && word.chars().all(|c| c.is_ascii_lowercase() || c == '_')
            && known.contains(&as_flag[2..]);
        out.push_str(&rest[..i + 1]);
        out.push_str(if named { &as_flag } else { word });
        out.push('`');
        rest = &rest[i + 2 + j..];
    }
    out.push_str(rest);
    out
}

/// The message the command line prints for `f`; `rate_hint` says how the command
/// takes a record's sampling rate, when the library refused a MAT-file without a time
/// vector for the want of one.
pub fn message(f: &Failure, rate_hint: Option<&str>) -> String {
    let text = f.render(flag);
    let text = if f.location.as_ref().is_some_and(|l| l.argument.is_some()) { flags_in(&text) } else { text };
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
        // Another argument the message names is named by its flag too; a value is not.
        let f = seatdyn::bad_argument("f_max", "`0.01`: expected a finite frequency above `f_min` (0.1 Hz)");
        assert_eq!(message(&f, None), "--f-max `0.01`: expected a finite frequency above `--f-min` (0.1 Hz)");
        let f = seatdyn::bad_argument("output", "`x2`: no such node (nodes: base, seat)");
        assert_eq!(message(&f, None), "--output `x2`: no such node (nodes: base, seat)");
        // A failure that is not an argument's keeps the library's text.
        assert_eq!(message(&seatdyn::bad("the record has no samples"), None), "the record has no samples");
    }
}
