//! The command line's words stay in this crate (issue 29): no library crate depends on
//! clap or writes a clap attribute, and no library or Python-module source names one
//! of the command line's flags in its code (doc comments and test modules aside), so
//! that a Python user never reads `--duration` in an exception; and no library crate
//! prints (its progress and log lines go to the observer a front end installs).

use crate::errors::long_flags;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Every long flag of the command line (`--max-steps`).
fn flags() -> BTreeSet<String> {
    long_flags().into_iter().map(|l| format!("--{l}")).collect()
}

/// The source files of the library crates and of the Python module.
fn library_sources(crates: &Path) -> Vec<PathBuf> {
    let mut files = vec![];
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(crates)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().is_some_and(|n| n != "seatdyn-cli"))
        .flat_map(|p| [p.join("src"), p.join("python")])
        .collect();
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten() {
            let p = e.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "rs" || x == "py" || x == "pyi") {
                files.push(p);
            }
        }
    }
    files
}

/// The lines of `text` that are code: before its test module, without comments.
fn code_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let end = text.find("#[cfg(test)]").unwrap_or(text.len());
    text[..end].lines().enumerate().filter(|(_, l)| {
        let t = l.trim_start();
        !(t.starts_with("//") || t.starts_with('#') && !t.starts_with("#["))
    })
}

/// Whether `line` names `flag` (not as the start of a longer word).
fn names(line: &str, flag: &str) -> bool {
    line.match_indices(flag)
        .any(|(i, _)| !line[i + flag.len()..].starts_with(|c: char| c.is_ascii_alphanumeric() || c == '-' || c == '_'))
}

#[test]
fn no_library_crate_speaks_the_command_line() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let flags = flags();
    assert!(flags.contains("--max-steps") && flags.contains("--set") && flags.len() > 60, "{flags:?}");
    let mut found = vec![];
    let sources = library_sources(crates);
    assert!(sources.len() > 100, "{} sources", sources.len());
    for file in &sources {
        let text = std::fs::read_to_string(file).unwrap();
        for (k, line) in code_lines(&text) {
            let clap = ["clap::", "#[arg(", "#[command("].iter().any(|w| line.contains(w));
            let flag = flags.iter().find(|f| names(line, f));
            if clap || flag.is_some() {
                found.push(format!("{}:{}: {}", file.display(), k + 1, line.trim()));
            }
        }
    }
    for manifest in std::fs::read_dir(crates).unwrap().map(|e| e.unwrap().path().join("Cargo.toml")) {
        let text = std::fs::read_to_string(&manifest).unwrap_or_default();
        if !manifest.starts_with(crates.join("seatdyn-cli")) && text.lines().any(|l| l.trim_start().starts_with("clap"))
        {
            found.push(format!("{}: depends on clap", manifest.display()));
        }
    }
    assert!(found.is_empty(), "{} library lines speak the command line:\n{}", found.len(), found.join("\n"));
}

/// The front ends, which print; every other crate is library.
const FACES: [&str; 3] = ["seatdyn-cli", "seatdyn-py", "seatdyn-fmu"];

#[test]
fn no_library_crate_prints() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let mut found = vec![];
    let sources = library_sources(crates);
    let library = sources.iter().filter(|f| !FACES.iter().any(|c| f.starts_with(crates.join(c))));
    let mut files = 0;
    for file in library.filter(|f| f.extension().is_some_and(|x| x == "rs")) {
        files += 1;
        let text = std::fs::read_to_string(file).unwrap();
        for (k, line) in code_lines(&text) {
            if ["println!(", "print!(", "eprint!(", "dbg!("].iter().any(|m| line.contains(m)) {
                found.push(format!("{}:{}: {}", file.display(), k + 1, line.trim()));
            }
        }
    }
    assert!(files > 100, "{files} library files");
    assert!(found.is_empty(), "{} library lines print:\n{}", found.len(), found.join("\n"));
}

#[test]
fn the_check_finds_a_flag_and_ignores_longer_words() {
    assert!(names("bad(\"--set `x`\")", "--set"));
    assert!(!names("give --settle", "--set"));
    assert!(!names("--max-steps-of", "--max-steps"));
    let lines: Vec<_> = code_lines("a\n// --set\nb\n#[cfg(test)]\nc --set").map(|(_, l)| l).collect();
    assert_eq!(lines, ["a", "b"]);
}
