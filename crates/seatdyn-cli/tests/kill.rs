//! `kill -9` at 20 random points of `simulate`, `identify` and a study (issue 17,
//! class 5). After every kill the output folder must hold exactly one complete result
//! set (every file its manifest lists, with the listed SHA-256), and that set is either
//! the one before the kill or the one this run published; after the next complete run
//! no staging folder or temporary file of a killed run is left.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_seatdyn"))
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seatdyn-kill-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// SHA-256 of a file, by `sha256sum` (the reference outside seatdyn).
fn sha256sum(p: &Path) -> String {
    let out = Command::new("sha256sum").arg(p).output().expect("sha256sum");
    String::from_utf8_lossy(&out.stdout).split_whitespace().next().unwrap_or("").to_string()
}

/// The manifest of the one complete set in `dir`, after checking every file of it.
fn complete_set(dir: &Path, what: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join(".seatdyn-set.json"))
        .unwrap_or_else(|e| panic!("{what}: no complete set in {}: {e}", dir.display()));
    let m: serde_json::Value = serde_json::from_str(&text).unwrap();
    let digests = m["digests"].as_object().unwrap();
    assert!(!digests.is_empty(), "{what}: an empty manifest");
    for (rel, d) in digests {
        assert_eq!(sha256sum(&dir.join(rel)), d.as_str().unwrap(), "{what}: {rel} is not the set's");
    }
    m
}

/// Leftovers of killed runs: staging folders beside `dir`, `*.tmp` files in it.
fn leftovers(dir: &Path) -> Vec<String> {
    let name = dir.file_name().unwrap().to_string_lossy().to_string();
    let mut found = vec![];
    for e in std::fs::read_dir(dir.parent().unwrap()).unwrap().flatten() {
        let n = e.file_name().to_string_lossy().to_string();
        if n.starts_with(&format!(".{name}.partial-")) {
            found.push(n);
        }
    }
    fn walk(d: &Path, found: &mut Vec<String>) {
        for e in std::fs::read_dir(d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, found);
            } else if p.to_string_lossy().ends_with(".tmp") {
                found.push(p.display().to_string());
            }
        }
    }
    walk(dir, &mut found);
    found
}

/// Runs `command` once to completion (the old set), then 20 times killed after a
/// random fraction of 1.2 times that run's duration (a fixed-seed generator, so the
/// kill points are the same on every run of the test).
fn kill_trials(what: &str, dir: &Path, out: &Path, command: &dyn Fn() -> Command) {
    let started = Instant::now();
    let status = command().current_dir(dir).stdout(Stdio::null()).stderr(Stdio::null()).status().unwrap();
    assert!(status.success(), "{what}: the first run failed");
    let full = started.elapsed().as_secs_f64();
    let mut current = complete_set(out, what);
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let (mut old, mut new) = (0, 0);
    for trial in 0..20 {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        let fraction = (state >> 11) as f64 / (1u64 << 53) as f64;
        let mut child = command().current_dir(dir).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
        std::thread::sleep(Duration::from_secs_f64(fraction * 1.2 * full));
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        let set = complete_set(out, &format!("{what}, trial {trial}"));
        if set == current {
            old += 1;
        } else {
            assert!(set["finished"].as_str() >= current["finished"].as_str(), "{what}: an older set came back");
            new += 1;
            current = set;
        }
    }
    eprintln!("{what}: {full:.2} s a run; after 20 kills the old set {old} times, the new set {new} times");
    let status = command().current_dir(dir).stdout(Stdio::null()).stderr(Stdio::null()).status().unwrap();
    assert!(status.success(), "{what}: the run after the kills failed");
    complete_set(out, what);
    assert_eq!(leftovers(out), Vec::<String>::new(), "{what}: leftovers of killed runs");
}

#[test]
fn killed_simulate_leaves_the_old_or_the_new_set() {
    let dir = scratch("simulate");
    let out = dir.join("out");
    let model = repo().join("models/suspension-seat.toml");
    let command = || {
        let mut c = exe();
        c.arg("simulate").arg(&model).args(["--duration", "120", "--set", "floor.duration=120", "--out"]).arg(&out);
        c
    };
    kill_trials("simulate", &dir, &out, &command);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn killed_identify_leaves_the_old_or_the_new_set() {
    let dir = scratch("identify");
    // The README's identification example (a one-DOF seat fitted to its own record).
    for f in ["one-dof.toml", "identify.toml", "rec.csv"] {
        std::fs::copy(repo().join("examples/identify").join(f), dir.join(f)).unwrap();
    }
    let out = dir.join("fit");
    let command = || {
        let mut c = exe();
        c.args(["identify", "identify.toml", "--out"]).arg(&out);
        c
    };
    kill_trials("identify", &dir, &out, &command);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Study 4 on a small grid (its own study file, the same code path): the whole study
/// folder is one set.
#[test]
fn killed_study_leaves_the_old_or_the_new_set() {
    let dir = scratch("study");
    let models = repo().join("models").canonicalize().unwrap();
    let text = std::fs::read_to_string(repo().join("studies/pilot-cushion-chaos.toml")).unwrap();
    let mut small = String::new();
    for line in text.lines() {
        // The continuations at the end add run time, not writes.
        if line.starts_with("[[continuation]]") {
            break;
        }
        let key = line.split('=').next().unwrap_or("").trim();
        let line = match key {
            "model" => line.replace("../models", &models.display().to_string()),
            "steps" => "steps = 6".into(),
            "transient" => "transient = 40".into(),
            "samples" => "samples = 16".into(),
            "diagnostics" => "diagnostics = [0.2]".into(),
            "frequencies" if small.contains("[map]") => "frequencies = [5.0, 15.0]".into(),
            "frequencies" => "frequencies = [2.0, 8.0]".into(),
            "betas" => "betas = [0.0, 0.8]".into(),
            "amplitudes" => "amplitudes = [100.0, 3000.0]".into(),
            _ => line.to_string(),
        };
        small.push_str(&line);
        small.push('\n');
    }
    std::fs::write(dir.join("pilot-cushion-chaos.toml"), small).unwrap();
    let out = dir.join("study");
    let command = || {
        let mut c = exe();
        c.args(["study", "pilot-cushion-chaos.toml", "--out"]).arg(&out);
        c
    };
    kill_trials("study", &dir, &out, &command);
    std::fs::remove_dir_all(&dir).unwrap();
}
