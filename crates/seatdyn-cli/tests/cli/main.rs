//! The command line as a user meets it: the README's commands, bad input, and
//! interrupted runs.

#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};
use std::process::Command;

mod dynamics;
mod identify;
mod models;
mod readme;
mod records;
mod studies;

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_seatdyn"))
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The unit `summary.json` gives for `channel`.
fn summary_unit(dir: &Path, channel: &str) -> String {
    read_json(dir.join("summary.json"))["channels"][channel]["unit"].as_str().unwrap_or_default().to_string()
}

/// A JSON file a command wrote.
fn read_json(path: impl AsRef<Path>) -> serde_json::Value {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seatdyn-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Sends SIGINT (Ctrl-C) to process `pid`.
fn sigint(pid: u32) {
    let ok = Command::new("kill").args(["-INT", &pid.to_string()]).status().unwrap();
    assert!(ok.success(), "kill -INT {pid}");
}

fn result_values(dir: &Path) -> Vec<f64> {
    read_json(dir.join("result.json"))["values"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}
