//! The command line as a user meets it: the README's commands, bad input, and
//! interrupted runs.

#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_seatdyn"))
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A JSON file a command wrote.
/// The unit `summary.json` gives for `channel`.
fn summary_unit(dir: &Path, channel: &str) -> String {
    read_json(dir.join("summary.json"))["channels"][channel]["unit"].as_str().unwrap_or_default().to_string()
}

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

/// Study 1: with the elastic polynomial alone the static balance
/// k1 d + k3 d^3 + k5 d^5 = (m_c2 + m0) g gives d = 0.0315 m for Table 1.
#[test]
fn equilibrium_gives_study1_static_cushion_deflection() {
    let out = exe().arg("equilibrium").arg(repo().join("models/suspension-seat.toml")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find(|l| l.trim_start().starts_with("cushion ")).expect("cushion line");
    let u: f64 = line.split_whitespace().last().unwrap().parse().unwrap();
    assert!((u + 0.0315).abs() < 1e-4, "cushion deflection {u} m");
    // Independent check of the same root by bisection on the polynomial.
    let p = |d: f64| 100.04 * d - 8255.13 * d.powi(3) + 2.23e10 * d.powi(5) - 70.0 * 9.81;
    let (mut lo, mut hi) = (0.0, 0.1);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if p(mid) > 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    assert!((u + lo).abs() < 1e-9, "Newton {u} vs bisection {lo}");
}

#[test]
fn simulate_writes_results_and_check_lists_paths() {
    let dir = tmpdir("sim");
    let out = exe()
        .args(["simulate"])
        .arg(repo().join("models/suspension-seat.toml"))
        .args(["--duration", "5", "--set", "floor.rms=1.5", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    // Every column carries its SI unit (the readers match the name without it).
    assert_eq!(header[0], "t [s]");
    for c in ["x2.a [m/s^2]", "x2.x [m]", "cushion.f [N]", "bouc_wen.r [N]"] {
        assert!(header.contains(&c), "{c} not in {header:?}");
    }
    assert_eq!(summary_unit(&dir, "x2.a"), "m/s^2");
    assert_eq!(lines.count(), 5 * 256, "samples at t = n/256 for 5 s");
    let summary = read_json(dir.join("summary.json"));
    let rms = summary["channels"]["base.a"]["rms"].as_f64().unwrap();
    // The random generator is periodic over its 60 s; 5 s of it has an r.m.s. near 1.5.
    assert!((rms - 1.5).abs() < 0.3, "base r.m.s. {rms}");
    assert!(summary["solver"]["steps_accepted"].as_u64().unwrap() > 100);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("<svg") && html.contains("suspension-seat"));

    let out = exe().arg("check").arg(repo().join("models/pilot-cushion-5dof.toml")).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("cushion.k3") && text.contains("cushion.beta1") && text.contains("kN/mm^3"));
    // Elements and nodes in the file's words and units, not the program's debug forms.
    for debug in ["{ ", "Mass(", "Base", "Spring", "Acceleration"] {
        assert!(!text.contains(debug), "`{debug}` in\n{text}");
    }
    let suspension = exe().arg("check").arg(repo().join("models/suspension-seat.toml")).output().unwrap();
    let text = String::from_utf8_lossy(&suspension.stdout);
    assert!(text.contains("spring         x1 -> base  k = 32300.36 N/m, l0 = 0 m"), "{text}");
    assert!(text.contains("mass 70 kg") && text.contains("random acceleration on base"), "{text}");
}

/// `--set` with a file unit: the pilot cushion's beta1 is given in kN/mm^3.
#[test]
fn set_uses_the_files_unit_or_an_explicit_one() {
    let m = repo().join("models/pilot-cushion-5dof.toml");
    let run = |set: &str| {
        let out = exe().arg("check").arg(&m).output().unwrap();
        assert!(out.status.success());
        let out = exe().args(["equilibrium"]).arg(&m).args(["--set", set]).output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).to_string())
    };
    assert_eq!(run("cushion.beta1=0.5").0, Some(0));
    assert_eq!(run("cushion.k3=0.5kN/mm^3").0, Some(0));
    let (code, err) = run("cushion.k3=0.5kN/mm^2");
    assert_eq!(code, Some(2));
    assert!(err.contains("needs N/m^3"), "{err}");
    let (code, err) = run("cushion.k9=1");
    assert_eq!(code, Some(2));
    assert!(err.contains("unknown parameter path"), "{err}");
}

const GOOD: &str = r#"[model]
name = "ok"
[nodes.base]
kind = "base"
[nodes.seat]
mass = 70.0
[elements.cushion]
type = "spring"
a = "seat"
b = "base"
k = 50000.0
[excitations.floor]
node = "base"
quantity = "acceleration"
signal = "random"
rms = 1.0
f_lo = 0.5
f_hi = 20.0
duration = 2.0
"#;

/// Malformed model files: each gives one clear message naming the file, the line and
/// the field, and exit code 2; none panics.
#[test]
fn malformed_models_give_clear_errors() {
    let dir = tmpdir("bad");
    // (description, file text, expected line, text the message must contain)
    let cases: Vec<(&str, String, usize, &str)> = vec![
        ("syntax", GOOD.replace("k = 50000.0", "k = = 5"), 11, "TOML syntax error"),
        ("missing field", GOOD.replace("k = 50000.0\n", ""), 7, "missing field `k`"),
        ("wrong type", GOOD.replace("k = 50000.0", "k = \"stiff\""), 11, "expected a number"),
        ("unknown element", GOOD.replace("type = \"spring\"", "type = \"sprung\""), 8, "unknown element type `sprung`"),
        ("unknown node", GOOD.replace("b = \"base\"", "b = \"floor\""), 10, "unknown node `floor`"),
        ("negative mass", GOOD.replace("mass = 70.0", "mass = -70.0"), 6, "must be > 0 kg"),
        ("zero mass", GOOD.replace("mass = 70.0", "mass = 0"), 6, "must be > 0 kg"),
        ("nan", GOOD.replace("k = 50000.0", "k = nan"), 11, "finite number"),
        ("inf", GOOD.replace("rms = 1.0", "rms = inf"), 16, "finite number"),
        (
            "unit typo",
            GOOD.replace("k = 50000.0", "k = { value = 50, unit = \"kN/nm\" }"),
            11,
            "unknown unit symbol `nm`",
        ),
        ("unit dimension", GOOD.replace("k = 50000.0", "k = { value = 50, unit = \"kN/m^2\" }"), 11, "needs N/m"),
        ("unit missing", GOOD.replace("k = 50000.0", "k = { value = 50 }"), 11, "needs `unit`"),
        ("duplicate name", GOOD.replace("[elements.cushion]", "[elements.seat]"), 7, "duplicate name `seat`"),
        ("duplicate key", GOOD.replace("k = 50000.0", "k = 50000.0\nk = 1.0"), 12, "TOML syntax error"),
        ("unknown field", GOOD.replace("k = 50000.0", "k = 50000.0\nstiffness = 3"), 12, "unknown field `stiffness`"),
        (
            "foam alpha 0",
            GOOD.replace("type = \"spring\"", "type = \"hyperfoam\"")
                .replace("k = 50000.0", "area = 0.1\nthickness = 0.08\nmu1 = 5e3\nalpha1 = 0.0"),
            14,
            "nonzero exponent",
        ),
        (
            "foam prony sum",
            GOOD.replace("type = \"spring\"", "type = \"hyperfoam\"").replace(
                "k = 50000.0",
                "area = 0.1\nthickness = 0.08\nmu1 = 5e3\nalpha1 = 4.0\ng1 = 0.6\ntau1 = 0.1\ng2 = 0.5\ntau2 = 1.0",
            ),
            15,
            "sum to 1.1",
        ),
        (
            "foam negative mu",
            GOOD.replace("type = \"spring\"", "type = \"hyperfoam\"")
                .replace("k = 50000.0", "area = 0.1\nthickness = 0.08\nmu1 = -5e3\nalpha1 = 4.0"),
            13,
            "must be > 0",
        ),
        (
            "unknown quantity",
            GOOD.replace("quantity = \"acceleration\"", "quantity = \"jerk\""),
            14,
            "unknown quantity `jerk`",
        ),
        ("unknown signal", GOOD.replace("signal = \"random\"", "signal = \"noise\""), 15, "unknown signal `noise`"),
        ("bad band", GOOD.replace("f_lo = 0.5", "f_lo = 30.0"), 18, "0 <= f_lo < f_hi"),
        (
            "force on base",
            GOOD.replace("quantity = \"acceleration\"", "quantity = \"force\""),
            14,
            "prescribe its displacement",
        ),
        ("same nodes", GOOD.replace("b = \"base\"", "b = \"seat\""), 10, "two different nodes"),
        ("unknown node kind", GOOD.replace("kind = \"base\"", "kind = \"ground\""), 4, "unknown node kind `ground`"),
        ("mass on base", GOOD.replace("kind = \"base\"", "kind = \"base\"\nmass = 3"), 5, "has no mass"),
        ("bad method", format!("{GOOD}[solver]\nmethod = \"euler\"\n"), 21, "unknown method `euler`"),
        ("negative rtol", format!("{GOOD}[solver]\nrtol = -1e-6\n"), 21, "must be > 0"),
        (
            "bouc-wen exponent",
            GOOD.replace(
                "type = \"spring\"\na = \"seat\"\nb = \"base\"\nk = 50000.0",
                "type = \"bouc_wen\"\na = \"seat\"\nb = \"base\"\nA = 1e4\ngamma = 1\nbeta = 1\nn = 0.5",
            ),
            14,
            "must be >= 1, found 0.5",
        ),
        ("no nodes", "[model]\nname = \"x\"\n".to_string(), 1, "missing table [nodes]"),
        (
            "record without file",
            GOOD.replace(
                "signal = \"random\"\nrms = 1.0\nf_lo = 0.5\nf_hi = 20.0\nduration = 2.0",
                "signal = \"record\"",
            ),
            13,
            "--input floor=FILE",
        ),
        // Issue 29: structural nonsense once accepted.
        (
            "empty node name",
            GOOD.replace("[nodes.seat]", "[nodes.\"\"]").replace("a = \"seat\"", "a = \"\""),
            5,
            "a node needs a name",
        ),
        ("blank element name", GOOD.replace("[elements.cushion]", "[elements.\" \"]"), 7, "an element needs a name"),
        (
            "no free node",
            GOOD.replace("mass = 70.0", "kind = \"fixed\"").replace("kind = \"base\"", "kind = \"fixed\""),
            3,
            "nothing is free to move",
        ),
        (
            "negative sample rate",
            GOOD.replace(
                "signal = \"random\"\nrms = 1.0\nf_lo = 0.5\nf_hi = 20.0\nduration = 2.0",
                "signal = \"record\"\nfile = \"r.mat\"\nsample_rate = -5.0",
            ),
            17,
            "expected a sampling rate > 0 Hz",
        ),
        (
            "sample rate and time column",
            GOOD.replace(
                "signal = \"random\"\nrms = 1.0\nf_lo = 0.5\nf_hi = 20.0\nduration = 2.0",
                "signal = \"record\"\nfile = \"r.mat\"\ntime_column = \"t\"\nsample_rate = 750.0",
            ),
            18,
            "not both",
        ),
    ];
    assert!(cases.len() >= 20);
    for (what, text, line, needle) in cases {
        let f = dir.join(format!("{}.toml", what.replace(' ', "_")));
        std::fs::write(&f, &text).unwrap();
        let out = exe().arg("simulate").arg(&f).arg("--out").arg(dir.join("o")).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{what}: exit code, stderr: {err}");
        assert!(!err.contains("panicked"), "{what}: panicked: {err}");
        assert!(err.contains(needle), "{what}: message lacks `{needle}`: {err}");
        let loc = format!("{}:{line}:", f.display());
        if what != "record without file" {
            assert!(err.contains(&loc), "{what}: message lacks location `{loc}`: {err}");
        }
        assert_eq!(err.trim().lines().count(), 1, "{what}: one message: {err}");
    }
}

/// Issue 29: a stepped sine of amplitude 0 (or NaN) has no gain to measure; it was
/// accepted and wrote a NaN peak modulus. Now refused with exit 2, nothing written.
#[test]
fn stepped_sine_of_zero_amplitude_is_refused() {
    let dir = tmpdir("sine0");
    let m = repo().join("models/suspension-seat.toml");
    for amp in ["0", "nan", "0,0.5"] {
        let out = exe()
            .args(["frf"])
            .arg(&m)
            .args(["--input", "base", "--output", "x2", "--method", "sine", "--amplitudes", amp, "--out"])
            .arg(dir.join("o"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "amplitudes {amp}: {err}");
        assert!(err.contains("non-zero amplitude"), "amplitudes {amp}: {err}");
        assert!(!dir.join("o").exists(), "amplitudes {amp}: a result folder was written");
    }
}

/// Issue 29: a MAT-file record without a time vector (the Bouc-Wen benchmark's
/// `uval_sinesweep.mat`, 750 Hz, Noel & Schoukens 2016) had no way to give its rate.
/// Without one it is refused with the hint; with `--input-rate` or the excitation's
/// `sample_rate` it runs, and both give the same samples.
#[test]
fn mat_record_without_time_takes_its_sample_rate() {
    let dir = tmpdir("matrate");
    let text = std::fs::read_to_string(repo().join("models/boucwen-benchmark.toml"))
        .unwrap()
        .replace("column = \"u\"", "column = \"uval_sinesweep\"");
    let by_flag = dir.join("flag.toml");
    std::fs::write(&by_flag, &text).unwrap();
    let by_field = dir.join("field.toml");
    std::fs::write(&by_field, text.replace("time_column = \"t\"", "sample_rate = 750.0")).unwrap();
    let mat = repo().join("data/boucwen/uval_sinesweep.mat");
    let run = |model: &Path, extra: &[&str], out: &str| {
        exe()
            .arg("simulate")
            .arg(model)
            .arg("--input")
            .arg(format!("u={}", mat.display()))
            .args(extra)
            .args(["--duration", "0.2", "--out"])
            .arg(dir.join(out))
            .output()
            .unwrap()
    };
    let refused = run(&by_flag, &[], "none");
    let err = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{err}");
    assert!(err.contains("sampling rate") && err.contains("--input-rate NAME=HZ"), "{err}");
    let a = run(&by_flag, &["--input-rate", "u=750"], "a");
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let b = run(&by_field, &[], "b");
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    let ta = std::fs::read(dir.join("a/timeseries.csv")).unwrap();
    assert_eq!(ta, std::fs::read(dir.join("b/timeseries.csv")).unwrap());
    // 0.2 s at the model's output rate, which follows the record's 750 Hz.
    assert_eq!(String::from_utf8_lossy(&ta).lines().count(), 1 + 150);
    for bad in ["u=0", "u=-750", "u=abc", "u", "nosuch=750"] {
        let r = run(&by_flag, &["--input-rate", bad], "bad");
        assert_eq!(r.status.code(), Some(2), "--input-rate {bad}: {}", String::from_utf8_lossy(&r.stderr));
    }
}

/// Issue 29: absurd work sizes are refused before any work, with the estimate (time
/// measured on the model, memory), from every dynamics command; sane sizes run.
#[test]
fn absurd_dynamics_work_is_refused_with_its_estimate() {
    let dir = tmpdir("worksize");
    let m = repo().join("models/pilot-cushion-5dof.toml");
    let cases: [&[&str]; 4] = [
        &[
            "bifurcation",
            "--param",
            "cushion.k1",
            "--from",
            "1",
            "--to",
            "2",
            "--steps",
            "100000000",
            "--channel",
            "m1",
        ],
        &["poincare", "--channel", "m1", "--points", "1000000000"],
        &["lyapunov", "--periods", "1000000000"],
        &["lyapunov", "--periods", "10", "--transient", "18446744073709551615"],
    ];
    for args in cases {
        let out = exe().arg(args[0]).arg(&m).args(&args[1..]).arg("--out").arg(dir.join("o")).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("forcing periods to integrate") && err.contains("ask for fewer"), "{args:?}: {err}");
        assert!(!err.contains("--"), "{args:?}: a flag in the library's message: {err}");
        assert!(!dir.join("o").exists(), "{args:?}: a result folder was written");
    }
}

/// Issue 29: the README sent readers, and `bench/run.sh` its runs, to `../shared`, which
/// a user's clone does not have. No file a user reads or runs may point outside the
/// repository (`.ci/run` also runs `bench/run.sh --quick` in a fresh clone).
#[test]
fn the_repository_stands_alone() {
    // (.ci/run names ../shared only to check that the fresh clone has none beside it.)
    let mut files = vec![repo().join("README.md"), repo().join("BENCHMARKS.md")];
    for dir in ["bench", "examples", "models", "studies", "tests"] {
        let mut stack = vec![repo().join(dir)];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().path()) {
                if e.is_dir() {
                    stack.push(e);
                } else if e.extension().is_some_and(|x| ["md", "sh", "py", "toml"].contains(&x.to_str().unwrap())) {
                    files.push(e);
                }
            }
        }
    }
    assert!(files.len() > 20, "{} files", files.len());
    let outside: Vec<String> = files
        .iter()
        .filter(|f| std::fs::read_to_string(f).unwrap_or_default().contains(&["..", "/shared"].concat()))
        .map(|f| f.display().to_string())
        .collect();
    assert!(outside.is_empty(), "files that point outside the repository: {outside:?}");
}

/// Sends SIGINT (Ctrl-C) to process `pid`.
fn sigint(pid: u32) {
    let ok = Command::new("kill").args(["-INT", &pid.to_string()]).status().unwrap();
    assert!(ok.success(), "kill -INT {pid}");
}

/// Issue 29: Ctrl-C stops long work at its next integration step: exit 130, the old
/// result folder left as it was, no staging folder left behind. (A run that ignored
/// SIGINT would run its 1e7 forcing periods, about a quarter of an hour, to the end.)
#[test]
fn sigint_stops_long_work_with_exit_130() {
    let dir = tmpdir("sigint");
    let m = repo().join("models/pilot-cushion-5dof.toml");
    let cases: [&[&str]; 3] = [
        &["lyapunov", "--periods", "10000000"],
        &["poincare", "--channel", "m1", "--points", "1000000"],
        &["simulate", "--duration", "3000", "--fs", "10"],
    ];
    for args in cases {
        let out = dir.join(args[0]);
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("old.txt"), "kept").unwrap();
        let mut child = exe()
            .arg(args[0])
            .arg(&m)
            .args(&args[1..])
            .arg("--out")
            .arg(&out)
            .stderr(std::process::Stdio::piped())
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1500));
        assert!(child.try_wait().unwrap().is_none(), "{args:?} ended before the signal");
        sigint(child.id());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(130), "{args:?}: {err}");
        assert!(err.contains("interrupted"), "{args:?}: {err}");
        let left: Vec<String> =
            std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
        assert_eq!(left, vec!["old.txt".to_string()], "{args:?}: the old folder changed");
        let staging = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with('.'))
            .count();
        assert_eq!(staging, 0, "{args:?}: a staging folder was left");
    }
}

/// Bad command-line values also exit with 2.
#[test]
fn bad_arguments_exit_2() {
    let m = repo().join("models/suspension-seat.toml");
    for args in [
        vec!["--set", "cushion.k3"],
        vec!["--set", "cushion.k3=abc"],
        vec!["--method", "euler"],
        vec!["--duration", "-1"],
        vec!["--input", "nosuch=file.csv"],
        vec!["--rtol", "0"],
        vec!["--duration", "1e300"],
        vec!["--set", "x2.mass=-3"],
        vec!["--set", "model.gravity=-1"],
        vec!["--set", "cushion_ve.alpha1=0"],
        vec!["--set", "x2.mass=nan"],
    ] {
        let out = exe().arg("simulate").arg(&m).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    let out = exe().args(["simulate", "no/such/model.toml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read the model file"));
}

/// Bad records: a missing column, non-uniform time and NaN samples name file and row.
#[test]
fn bad_records_give_clear_errors() {
    let dir = tmpdir("rec");
    let m = repo().join("models/boucwen-benchmark.toml");
    let cases = [
        ("nocol.csv", "t,x\n0,1\n1,2\n2,3\n3,4\n", "no column `u`"),
        ("nonuniform.csv", "t,u\n0,1\n1,2\n2.5,3\n3,4\n4,5\n", "not uniformly sampled"),
        ("nan.csv", "t,u\n0,1\n1,nan\n2,3\n3,4\n", "finite number"),
        ("short.csv", "t,u\n0,1\n1,2\n", "at least 4 samples"),
    ];
    for (name, text, needle) in cases {
        let f = dir.join(name);
        std::fs::write(&f, text).unwrap();
        let out = exe()
            .arg("simulate")
            .arg(&m)
            .arg("--input")
            .arg(format!("u={}", f.display()))
            .arg("--out")
            .arg(dir.join("o"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(needle) && err.contains(name), "{name}: {err}");
    }
}

/// `seatdyn spectrum` / `transmissibility` on bad records: a missing channel,
/// non-uniform time, NaN samples, and a record too short for the chosen segment.
#[test]
fn spectral_commands_reject_bad_records() {
    let dir = tmpdir("spec");
    let good: String = std::iter::once("t,a,b\n".to_string())
        .chain(
            (0..300).map(|k| format!("{},{},{}\n", k as f64 / 100.0, (k as f64 * 0.3).sin(), (k as f64 * 0.3).cos())),
        )
        .collect();
    std::fs::write(dir.join("good.csv"), &good).unwrap();
    std::fs::write(dir.join("jump.csv"), good.replace("\n1.5,", "\n1.52,")).unwrap();
    let nan_text: String = good
        .lines()
        .enumerate()
        .map(|(i, l)| if i == 7 { "0.06,NaN,1\n".to_string() } else { format!("{l}\n") })
        .collect();
    std::fs::write(dir.join("nan.csv"), nan_text).unwrap();
    let cases: Vec<(Vec<&str>, &str, &str)> = vec![
        (vec!["spectrum", "good.csv", "--channel", "zz"], "no column `zz`", "missing channel"),
        (vec!["transmissibility", "good.csv", "--input", "a", "--output", "q"], "no column `q`", "missing output"),
        (vec!["spectrum", "jump.csv", "--channel", "a"], "not uniformly sampled", "non-uniform time"),
        (vec!["spectrum", "nan.csv", "--channel", "a"], "finite number", "NaN sample"),
        (
            vec!["spectrum", "good.csv", "--channel", "a", "--nperseg", "1024"],
            "fewer than the segment length",
            "too short",
        ),
        (
            vec!["transmissibility", "good.csv", "--input", "a", "--output", "b", "--noverlap", "300"],
            "noverlap",
            "overlap",
        ),
        (vec!["spectrum", "good.csv", "--channel", "a", "--window", "kaiser"], "--window", "window"),
    ];
    for (args, needle, what) in cases {
        let mut cmd = exe();
        cmd.current_dir(&dir).args(&args).arg("--out").arg(dir.join("o"));
        let out = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{what}: {err}");
        assert!(err.contains(needle), "{what}: {err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
    }
    // The good record works and writes its files.
    let out = exe()
        .current_dir(&dir)
        .args(["transmissibility", "good.csv", "--input", "a", "--output", "b", "--nperseg", "128", "--out", "o"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("o/transmissibility.csv")).unwrap();
    assert!(csv.starts_with("f [Hz],modulus,phase [deg],re,im,coherence [-]\n"), "{}", &csv[..60]);
    assert_eq!(csv.lines().count(), 1 + 65);
    // The summary is the result, on stdout; the rate of times written as k / 100 is 100 Hz.
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(summary.contains("good.csv: b / a, estimator H1, fs 100 Hz,"), "{summary}");
}

/// `seatdyn frf` writes the exact response; its low-frequency transmissibility is 1 and
/// its apparent mass tends to the supported mass (64.6 kg). Bad arguments exit 2.
#[test]
fn frf_command_writes_the_exact_response() {
    let dir = tmpdir("frf");
    let m = repo().join("models/suspension-seat-linear.toml");
    let out = exe()
        .arg("frf")
        .arg(&m)
        .args(["--input", "base", "--output", "mass", "--out"])
        .arg(dir.join("t"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("t/frf.csv")).unwrap();
    let first: Vec<f64> = csv.lines().nth(1).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert!((first[0] - 0.1).abs() < 1e-12 && (first[1] - 1.0).abs() < 1e-3, "{first:?}");
    let out = exe()
        .arg("frf")
        .arg(&m)
        .args(["--input", "base", "--kind", "apparent-mass", "--out"])
        .arg(dir.join("a"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let csv = std::fs::read_to_string(dir.join("a/frf.csv")).unwrap();
    let first: Vec<f64> = csv.lines().nth(1).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert!((first[1] - 64.6).abs() < 0.1, "{first:?}");
    for args in [
        vec!["--input", "nosuch", "--output", "mass"],
        vec!["--input", "base"],
        vec!["--input", "base", "--output", "mass", "--kind", "mobility"],
        vec!["--input", "base", "--output", "mass", "--f-min", "10", "--f-max", "1"],
    ] {
        let out = exe().arg("frf").arg(&m).args(&args).arg("--out").arg(dir.join("x")).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    }
    let out = exe().arg("modes").arg(&m).output().unwrap();
    assert!(out.status.success() && String::from_utf8_lossy(&out.stdout).contains("damping ratio"));
    // The random-input estimate of the same model: its peak, sought where the estimate
    // is coherent (outside the excitation's band H1 is noise), lies at the exact FRF's
    // peak to within the 0.25 Hz resolution and has its height to within 5 %.
    let out = exe()
        .arg("frf")
        .arg(&m)
        .args(["--input", "base", "--output", "mass", "--method", "random", "--out"])
        .arg(dir.join("r"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let exact = read_json(dir.join("t/summary.json"));
    let random = read_json(dir.join("r/summary.json"));
    let (fe, he) = (exact["peak_frequency_hz"].as_f64().unwrap(), exact["peak_modulus"].as_f64().unwrap());
    let (fr, hr) = (
        random["curves"][0]["peak_frequency_hz"].as_f64().unwrap(),
        random["curves"][0]["peak_modulus"].as_f64().unwrap(),
    );
    assert!((fr - fe).abs() <= 0.25 && (hr / he - 1.0).abs() < 0.05, "random {fr} Hz {hr}, exact {fe} Hz {he}");
    // The nonlinear seat driven over 0.5-25 Hz: above the band the floor carries no
    // power and H1 reaches hundreds; the peak reported is the seat's, inside the band.
    let out = exe()
        .arg("frf")
        .arg(repo().join("models/suspension-seat.toml"))
        .args(["--input", "base", "--output", "x2", "--method", "random", "--out"])
        .arg(dir.join("n"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let peak = &read_json(dir.join("n/summary.json"))["curves"][0];
    let (f, h) = (peak["peak_frequency_hz"].as_f64().unwrap(), peak["peak_modulus"].as_f64().unwrap());
    assert!(f < 25.0 && h < 5.0, "peak {h} at {f} Hz");
}

/// `seatdyn comfort` on a sinusoidal record: a_w = |Wk(f)| A / sqrt 2 with the exact
/// weighting (|Wk(5 Hz)| = 1.039 in ISO 2631-1 Table 3); SEAT of a record against itself
/// is 100 %; bad arguments exit 2.
#[test]
fn comfort_command_figures() {
    let dir = tmpdir("comfort");
    let fs = 500.0;
    let text: String = std::iter::once("t,seat,floor\n".to_string())
        .chain((0..(fs as usize * 40)).map(|k| {
            let t = k as f64 / fs;
            format!(
                "{t},{},{}\n",
                2.0 * (2.0 * std::f64::consts::PI * 5.0 * t).sin(),
                2.0 * (2.0 * std::f64::consts::PI * 5.0 * t).sin()
            )
        }))
        .collect();
    std::fs::write(dir.join("sine.csv"), text).unwrap();
    let out = exe()
        .current_dir(&dir)
        .args(["comfort", "sine.csv", "--channel", "seat", "--reference", "floor", "--out", "o"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j = read_json(dir.join("o/comfort.json"));
    let aw = j["seat"]["aw"].as_f64().unwrap();
    assert!((aw - 1.039 * 2.0 / 2f64.sqrt()).abs() < 0.002, "a_w {aw}");
    assert!((j["seat"]["seat_percent"].as_f64().unwrap() - 100.0).abs() < 1e-9);
    for args in [
        vec!["--channel", "nosuch"],
        vec!["--channel", "seat", "--weighting", "Wz"],
        vec!["--channel", "seat", "--method", "iir"],
        vec!["--channel", "seat", "--tau", "0"],
    ] {
        let out =
            exe().current_dir(&dir).arg("comfort").arg("sine.csv").args(&args).args(["--out", "o"]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    }
}

/// Study 1's file with the calibration made quick: noise-free records, 10 s windows and
/// Levenberg-Marquardt from starts 10-20 % off (the default study: a global search on
/// noisy records, `study_suspension_seat_calibration_full`).
fn quick_study1(dir: &Path) -> PathBuf {
    let models = repo().join("models");
    let text = std::fs::read_to_string(repo().join("studies/suspension-seat.toml"))
        .unwrap()
        .replace("\"../models/", &format!("\"{}/", models.display()))
        .replace("noise = 0.02", "noise = 0.0")
        .replace("window = [2.0, 32.0]", "window = [2.0, 12.0]")
        .replace("suspension-seat-fit-nonlinear.toml", "fit-nonlinear.toml")
        .replace("suspension-seat-fit-linear.toml", "fit-linear.toml")
        .replace(
            "\"suspension-seat-fit-cushion.toml\"",
            &format!("\"{}\"", repo().join("studies/suspension-seat-fit-cushion.toml").display()),
        );
    let study = dir.join("suspension-seat.toml");
    std::fs::write(&study, text).unwrap();
    let param = |path: &str, lo: f64, hi: f64, start: f64| {
        format!("[[parameters]]\npath = \"{path}\"\nlo = {lo:?}\nhi = {hi:?}\nstart = {start:?}\n")
    };
    let nonlinear = format!(
        "[identify]\noptimizer = \"lm\"\nobjective = \"rms\"\n{}{}{}{}{}",
        param("suspension_spring.k", 1e4, 1e5, 36000.0),
        param("suspension_damper.c", 100.0, 3000.0, 450.0),
        param("bouc_wen.A", 5e4, 1e6, 250000.0),
        param("bouc_wen.gamma", 2000.0, 40000.0, 7000.0),
        param("bouc_wen.beta", -1500.0, 1500.0, -100.0)
    );
    std::fs::write(dir.join("fit-nonlinear.toml"), nonlinear).unwrap();
    let linear = format!(
        "[identify]\noptimizer = \"lm\"\ntime_weight = 0.0\ntransmissibility_weight = 1.0\ntransmissibility_band = [0.5, 20.0]\npsd_nperseg = 1024\npsd_overlap = 0.5\n{}{}{}",
        param("k_s.k", 5000.0, 2e5, 30000.0),
        param("maxwell.k", 1000.0, 4e5, 60000.0),
        param("maxwell.c", 200.0, 20000.0, 1500.0)
    );
    std::fs::write(dir.join("fit-linear.toml"), linear).unwrap();
    study
}

/// `seatdyn study suspension-seat` writes its report, curves and figures; its
/// calibration on noise-free records recovers the generating Table 1 suspension
/// parameters (reference: the values the records were made with) within 1e-3, the
/// Bouc-Wen submodel then reproduces every measured transmissibility within 0.1 %, and
/// the linear model's one transmissibility misses at least one magnitude by 10 times
/// more (its modulus is independent of the magnitude, the measured one is not).
#[test]
fn study_suspension_seat_writes_its_report() {
    let dir = tmpdir("study1");
    let study = quick_study1(&dir);
    let out = exe().args(["study"]).arg(&study).arg("--out").arg(dir.join("out")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in [
        "report.html",
        "seat_transmissibility.csv",
        "suspension_transmissibility.csv",
        "cushion_loops.csv",
        "linear_stepped_sine.csv",
        "figure1.svg",
        "figure4.svg",
        "figure7.svg",
        "calibration/transmissibility.csv",
        "calibration/nonlinear/best.toml",
        "calibration/linear/best.toml",
    ] {
        assert!(dir.join("out").join(f).is_file(), "{f}");
    }
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("preload 600 N") && text.contains("all settled: true"), "{text}");
    let csv = std::fs::read_to_string(dir.join("out/seat_transmissibility.csv")).unwrap();
    assert!(csv.starts_with("f [Hz],modulus_1 [-],phase_1 [deg],coherence_1 [-],modulus_1.5 [-]"), "{}", &csv[..80]);
    let summary = read_json(dir.join("out/calibration/summary.json"));
    for p in summary["nonlinear"]["parameters"].as_array().unwrap() {
        assert!(p["relative_error"].as_f64().unwrap().abs() < 1e-3, "{p}");
    }
    let rows = summary["transmissibility"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    let worst_linear = rows.iter().map(|r| r["linear_misfit"].as_f64().unwrap()).fold(0.0, f64::max);
    for r in rows {
        let nl = r["nonlinear_misfit"].as_f64().unwrap();
        assert!(nl < 4.3e-4, "{r}"); // log10(1.001): 0.1 % in modulus
        assert!(worst_linear > 10.0 * nl, "{r}");
    }
    // The cushion law refitted to its own noise-free loops (LM from starts up to 10 times
    // off): the loops are reproduced within 0.1 % of their force range, and the quintic
    // term that carries the preload within 1 %.
    let cushion = read_json(dir.join("out/calibration/cushion/summary.json"));
    for (name, misfit) in cushion["per_record"].as_object().unwrap() {
        assert!(misfit.as_f64().unwrap() < 1e-3, "{name}: {misfit}");
    }
    let k5 = cushion["parameters"].as_array().unwrap().iter().find(|p| p["path"] == "cushion.k5").unwrap();
    assert!(k5["relative_error"].as_f64().unwrap().abs() < 0.01, "{k5}");
    assert!(dir.join("out/figure8.svg").is_file());
    let out = exe().args(["study", "no-such-study"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    // A bad [calibration] table names the file, the table and the field.
    let bad = std::fs::read_to_string(&study).unwrap().replace("noise = 0.0", "noise = 1.5");
    std::fs::write(&study, bad).unwrap();
    let out = exe().args(["study"]).arg(&study).arg("--out").arg(dir.join("bad")).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("suspension-seat.toml") && err.contains("noise"), "{err}");
    let bad = std::fs::read_to_string(&study)
        .unwrap()
        .replace("noise = 1.5", "noise = 0.0")
        .replace("window = [2.0, 12.0]", "window = [2.0, 80.0]");
    std::fs::write(&study, bad).unwrap();
    let out = exe().args(["study"]).arg(&study).arg("--out").arg(dir.join("bad")).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("suspension-seat.toml") && err.contains("calibration.window"), "{err}");
}

/// The default study 1 calibration: a global search (CMA-ES, Nelder-Mead polish) on
/// records with 2 % noise, and the cushion law on its loops. Reference: the generating Table 1 values; k_s, c_s, A and
/// gamma within 1 %, the fit's objective no worse than theirs, the Bouc-Wen submodel
/// within 1 % of every measured transmissibility, the linear model at least 5 times
/// further off at its worst magnitude. Run with
/// `cargo test --release -p seatdyn --test cli -- --ignored`.
#[test]
#[ignore]
fn study_suspension_seat_calibration_full() {
    let dir = tmpdir("study1full");
    let out = exe().current_dir(repo()).args(["study", "suspension-seat", "--out"]).arg(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary = read_json(dir.join("calibration/summary.json"));
    for p in summary["nonlinear"]["parameters"].as_array().unwrap() {
        if p["path"] != "bouc_wen.beta" {
            assert!(p["relative_error"].as_f64().unwrap().abs() < 0.01, "{p}");
        }
    }
    let nl = &summary["nonlinear"];
    assert!(nl["objective"].as_f64().unwrap() <= nl["objective_at_truth"].as_f64().unwrap() * 1.001, "{nl}");
    let rows = summary["transmissibility"].as_array().unwrap();
    let worst_linear = rows.iter().map(|r| r["linear_misfit"].as_f64().unwrap()).fold(0.0, f64::max);
    for r in rows {
        let nl = r["nonlinear_misfit"].as_f64().unwrap();
        assert!(nl < 4.3e-3 && worst_linear > 5.0 * nl, "{r}");
    }
    // The cushion: loops within 1 % of their range (the noise alone is about 0.7 %), the
    // quintic term within 2 %, and the kernel reported undetermined by loops at one
    // frequency (at 5 Hz it acts as a damping c - (a1 + a2) / w^2 beside the damper).
    let cushion = read_json(dir.join("calibration/cushion/summary.json"));
    for (name, misfit) in cushion["per_record"].as_object().unwrap() {
        assert!(misfit.as_f64().unwrap() < 0.01, "{name}: {misfit}");
    }
    let k5 = cushion["parameters"].as_array().unwrap().iter().find(|p| p["path"] == "cushion.k5").unwrap();
    assert!(k5["relative_error"].as_f64().unwrap().abs() < 0.02, "{k5}");
    let redundant = cushion["redundant"].as_array().unwrap();
    assert!(redundant.iter().any(|p| p.as_str().unwrap().starts_with("cushion_ve.")), "{cushion}");
}

/// Study 4's pilot model integrated by its own method (Radau IIA, accuracy-limited
/// steps) and by DOP853 (stability-limited, far more accurate than asked): the section
/// points agree within the tolerance the classifier allows for `rtol`, and both runs
/// label the response period 1 (DOP853's scatter is 1e-12 of the amplitude, Radau's
/// about rtol; a classifier tolerance finer than rtol once labelled it period 2).
#[test]
fn pilot_orbit_radau_agrees_with_dop853() {
    let dir = tmpdir("pilot_methods");
    let m = repo().join("models/pilot-cushion-5dof.toml");
    let mut sections = vec![];
    for method in ["radau5", "dop853"] {
        let out = exe()
            .arg("bifurcation")
            .arg(&m)
            .args(["--method", method, "--param", "cushion.beta1", "--from", "0.4", "--to", "0.4", "--steps", "1"])
            .args(["--transient", "200", "--samples", "32", "--rtol", "1e-6", "--channel", "m1", "--out"])
            .arg(dir.join(method))
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let j = read_json(dir.join(method).join("bifurcation.json"));
        for r in j["regimes"].as_array().unwrap() {
            assert_eq!(r["regime"], "period-1", "{method}");
        }
        let csv = std::fs::read_to_string(dir.join(method).join("bifurcation.csv")).unwrap();
        let x: Vec<f64> = csv.lines().skip(1).map(|l| l.rsplit(',').next().unwrap().parse().unwrap()).collect();
        sections.push(x);
    }
    let amp = sections[1].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, b) in sections[0].iter().zip(&sections[1]) {
        assert!((a - b).abs() < 20.0 * 1e-6 * amp, "{a} vs {b}");
    }
}

/// The dynamics commands on the Duffing reference model: exponents sum to -delta,
/// the orbit diagram labels period 1 at the low end, bad arguments exit 2.
#[test]
fn dynamics_commands() {
    let dir = tmpdir("dyn");
    let m = repo().join("models/duffing.toml");
    let out = exe()
        .arg("lyapunov")
        .arg(&m)
        .args(["--transient", "50", "--periods", "200", "--out"])
        .arg(dir.join("l"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j = read_json(dir.join("l/lyapunov.json"));
    assert!((j["sum_per_s"].as_f64().unwrap() + 0.3).abs() < 1e-6);
    let out = exe()
        .arg("bifurcation")
        .arg(&m)
        .args([
            "--param",
            "forcing.amplitude",
            "--from",
            "0.2",
            "--to",
            "0.21",
            "--steps",
            "1",
            "--channel",
            "mass",
            "--samples",
            "16",
            "--out",
        ])
        .arg(dir.join("b"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("period-1"));
    let out = exe()
        .arg("poincare")
        .arg(&m)
        .args(["--channel", "mass", "--points", "20", "--out"])
        .arg(dir.join("p"))
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(dir.join("p/poincare.csv").is_file() && dir.join("p/poincare.html").is_file());
    for args in [
        vec!["bifurcation", "--param", "nosuch.k", "--from", "0", "--to", "1", "--channel", "mass"],
        vec!["bifurcation", "--param", "forcing.amplitude", "--from", "0", "--to", "1", "--channel", "nobody"],
        vec!["poincare", "--channel", "mass", "--phase", "1.5"],
        vec!["lyapunov", "--period", "-1"],
    ] {
        let out = exe().arg(args[0]).arg(&m).args(&args[1..]).arg("--out").arg(dir.join("x")).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    }
    // A model without a harmonic excitation needs --period.
    let out = exe()
        .arg("lyapunov")
        .arg(repo().join("models/suspension-seat.toml"))
        .arg("--out")
        .arg(dir.join("y"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--period: the model has no harmonic excitation"), "{err}");
}

/// `seatdyn orbit` and `seatdyn continue` on the double-well Duffing model: the orbit's
/// multipliers multiply to exp(-0.3 T) (Liouville), its orbit.json is a guess that
/// needs no Newton step, the continuation with two branch switches finds the cascade's
/// three period doublings within 1e-6 of scipy's values
/// (crates/seatdyn-dynamics/tests/fixtures/continuation_reference.json) and prints the
/// Feigenbaum ratio; bad arguments exit 2 naming what is wrong.
#[test]
fn orbit_and_continue_commands() {
    let dir = tmpdir("orbit");
    let m = repo().join("models/duffing.toml");
    let run = |args: &[&str], out: &str| exe().args(args).arg("--out").arg(dir.join(out)).output().unwrap();
    let model = m.to_str().unwrap();
    let out = run(&["orbit", model, "--set", "forcing.amplitude=0.25"], "o");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j = read_json(dir.join("o/orbit.json"));
    assert_eq!(j["stable"], true);
    let period = j["forcing_period_s"].as_f64().unwrap();
    let mods: Vec<f64> = j["multipliers"].as_array().unwrap().iter().map(|m| m["modulus"].as_f64().unwrap()).collect();
    assert!((mods[0] * mods[1] - (-0.3 * period).exp()).abs() < 1e-8, "{mods:?}");
    let guess = dir.join("o/orbit.json");
    let out = run(&["orbit", model, "--set", "forcing.amplitude=0.25", "--guess", guess.to_str().unwrap()], "o2");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(read_json(dir.join("o2/orbit.json"))["newton_iterations"], 0);
    let out = run(
        &[
            "continue",
            model,
            "--param",
            "forcing.amplitude",
            "--from",
            "0.25",
            "--to",
            "0.2915",
            "--doublings",
            "2",
            "--ds",
            "0.005",
            "--ds-max",
            "0.01",
            "--channel",
            "mass",
        ],
        "c",
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Feigenbaum ratio"), "{text}");
    let j = read_json(dir.join("c/bifurcations.json"));
    let reference = read_json(repo().join("crates/seatdyn-dynamics/tests/fixtures/continuation_reference.json"));
    let got: Vec<f64> =
        j["bifurcations"].as_array().unwrap().iter().map(|b| b["parameter"].as_f64().unwrap()).collect();
    let want: Vec<f64> = reference["duffing_period_doublings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["gamma"].as_f64().unwrap())
        .collect();
    assert_eq!(got.len(), 3, "{got:?}");
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() < 1e-6, "{g} vs scipy {w}");
    }
    assert_eq!(j["feigenbaum_ratios"].as_array().unwrap().len(), 1);
    let csv = std::fs::read_to_string(dir.join("c/branch.csv")).unwrap();
    assert!(csv.starts_with("branch,period_k,forcing.amplitude,stable"), "{}", &csv[..80]);
    assert!(dir.join("c/continuation.html").is_file() && dir.join("c/continuation.svg").is_file());
    // Refusals.
    let bad_guess = dir.join("bad.csv");
    std::fs::write(&bad_guess, "mass.x [m]\n1.0\n").unwrap();
    for (args, says) in [
        (vec!["orbit", model, "--period", "0"], "--period `0`"),
        (vec!["orbit", model, "--guess", "/nonexistent/orbit.json"], "--guess"),
        (vec!["orbit", model, "--guess", bad_guess.to_str().unwrap()], "mass.v"),
        (vec!["orbit", model, "--rtol", "0"], "--rtol"),
        (vec!["continue", model, "--param", "forcing.amplitude", "--from", "0.2", "--to", "0.2"], "--from"),
        (vec!["continue", model, "--param", "forcing.amplitude", "--from", "NaN", "--to", "0.2"], "--from"),
        (vec!["continue", model, "--param", "nosuch.k", "--from", "0.2", "--to", "0.3"], "nosuch.k"),
        (vec!["continue", model, "--param", "forcing.amplitude", "--from", "0.2", "--to", "0.3", "--ds", "-1"], "--ds"),
        (
            vec![
                "continue",
                model,
                "--param",
                "forcing.amplitude",
                "--from",
                "0.2",
                "--to",
                "0.3",
                "--doublings",
                "99",
            ],
            "--doublings",
        ),
    ] {
        let out = run(&args, "x");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `seatdyn cushion` on a sinusoidal Kelvin-Voigt loop recorded in mm and kN: the loss
/// factor is c w / k; the fit of the central line returns k; bad records exit 2.
#[test]
fn cushion_command() {
    let dir = tmpdir("cushion");
    let (k, c, freq, fs) = (40000.0, 300.0, 5.0, 2000.0);
    let w = 2.0 * std::f64::consts::PI * freq;
    let mut text = String::from("t,deflection,force\n");
    for i in 0..(fs as usize * 2) {
        let t = i as f64 / fs;
        let x = 0.02 + 0.004 * (w * t).sin();
        let f = k * x + c * 0.004 * w * (w * t).cos();
        text += &format!("{t},{},{}\n", x * 1e3, f / 1e3);
    }
    std::fs::write(dir.join("kv.csv"), &text).unwrap();
    let run = |extra: &[&str], file: &str| {
        exe().current_dir(&dir).args(["cushion", file]).args(extra).args(["--out", "o"]).output().unwrap()
    };
    let out = run(
        &[
            "--deflection-unit",
            "mm",
            "--force-unit",
            "kN",
            "--time",
            "t",
            "--frequency",
            "5",
            "--fit",
            "poly:0,1",
            "--preload",
            "800",
            "--thickness",
            "0.08",
        ],
        "kv.csv",
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j = read_json(dir.join("o/cushion.json"));
    let eta = j["dynamic"]["loss_factor"].as_f64().unwrap();
    assert!((eta - c * w / k).abs() < 1e-6 * (c * w / k), "loss factor {eta}");
    let k_fit = j["fits"][0]["coefficients_si"][1].as_f64().unwrap();
    assert!((k_fit - k).abs() < 1e-3 * k, "fitted stiffness {k_fit}");
    assert!((j["static_deflection_m"].as_f64().unwrap() - 0.02).abs() < 1e-4);
    // Bad records.
    std::fs::write(dir.join("back.csv"), text.replacen("\n0.001,", "\n-0.5,", 1)).unwrap();
    std::fs::write(dir.join("nan.csv"), text.replacen("\n0,20,", "\n0,nan,", 1)).unwrap();
    let one: String = std::iter::once("deflection,force\n".to_string())
        .chain((0..50).map(|i| format!("{},{}\n", i as f64 * 0.5, i as f64 * 10.0)))
        .collect();
    std::fs::write(dir.join("one.csv"), one).unwrap();
    for (file, extra, needle) in [
        ("back.csv", vec!["--deflection-unit", "mm", "--force-unit", "kN", "--time", "t"], "uniformly"),
        ("nan.csv", vec!["--deflection-unit", "mm", "--force-unit", "kN"], "finite number"),
        ("one.csv", vec!["--deflection-unit", "mm", "--force-unit", "N"], "loop needs a loading and an unloading"),
        ("kv.csv", vec!["--force-unit", "kN"], "--deflection-unit"),
        ("kv.csv", vec!["--deflection-unit", "mm", "--force-unit", "kg"], "dimension"),
    ] {
        let out = run(&extra, file);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{file}: {err}");
        assert!(err.contains(needle), "{file}: {err}");
    }
}

/// `seatdyn study boucwen-benchmark` with three estimation periods (one left out): the
/// grey-box fit reaches a test RMSE below 1e-5 m on both official test sets
/// (data/boucwen, the benchmark's MAT-files; the issue's goal, published black-box results about
/// 1.2e-5 m), and the report flags the benchmark's beta (seatdyn's `kappa`) with gamma
/// and delta as redundant (only beta*gamma and beta*delta enter the equations).
#[test]
fn study_boucwen_benchmark() {
    let dir = tmpdir("boucwen");
    let study = std::fs::read_to_string(repo().join("studies/boucwen-benchmark.toml"))
        .unwrap()
        .replace("periods = 5\n", "periods = 3\n")
        .replace("../models/", &format!("{}/models/", repo().display()))
        .replace("\"../data/", &format!("\"{}/data/", repo().display()));
    std::fs::write(dir.join("boucwen-benchmark.toml"), study).unwrap();
    let out =
        exe().arg("study").arg(dir.join("boucwen-benchmark.toml")).arg("--out").arg(dir.join("o")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j = read_json(dir.join("o/summary.json"));
    let (ms, sw) = (j["test_rmse"]["multisine"].as_f64().unwrap(), j["test_rmse"]["sinesweep"].as_f64().unwrap());
    assert!(ms < 1e-5 && sw < 1e-5, "test RMSE {ms:e} / {sw:e} m");
    let red: Vec<&str> = j["redundant"].as_array().unwrap().iter().filter_map(|v| v.as_str()).collect();
    assert!(red.contains(&"hysteresis.kappa"), "{red:?}");
    assert!(!red.contains(&"spring.k") && !red.contains(&"mass.mass"), "{red:?}");
}

/// The Bouc-Wen study checks its test data before any work: with the data folder
/// missing it exits 2 at once, naming the file it could not read.
#[test]
fn study_boucwen_benchmark_without_its_data_fails_first() {
    let dir = tmpdir("boucwen-nodata");
    let study = std::fs::read_to_string(repo().join("studies/boucwen-benchmark.toml"))
        .unwrap()
        .replace("../models/", &format!("{}/models/", repo().display()))
        .replace("\"../data/boucwen\"", "\"no-such-folder\"");
    std::fs::write(dir.join("boucwen-benchmark.toml"), study).unwrap();
    let out =
        exe().arg("study").arg(dir.join("boucwen-benchmark.toml")).arg("--out").arg(dir.join("o")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no-such-folder/uval_multisine.mat") && err.contains("cannot read"), "{err}");
    assert!(!dir.join("o/identify").exists(), "the identification must not have started");
}

/// `seatdyn study bus-seat` on short records and a small GA (2 islands x 6, one
/// generation) with the Levenberg-Marquardt polish: the synthetic records, the fit, the
/// identifiability report and the validation are written, and the true parameters
/// (the seat model's documented values, the reference) come back within the study's
/// 5 % from the noisy record. A window outside the record exits 2.
#[test]
fn study_bus_seat_smoke_and_bad_input() {
    let dir = tmpdir("study3");
    let study = std::fs::read_to_string(repo().join("studies/bus-seat.toml"))
        .unwrap()
        .replace("duration = 400.0 ", "duration = 50.0 ")
        .replace("window = [10.0, 130.0]", "window = [5.0, 45.0]")
        .replace("../models/", &format!("{}/models/", repo().display()));
    let fit = std::fs::read_to_string(repo().join("studies/bus-seat-fit.toml"))
        .unwrap()
        .replace("optimizer = \"miga\"", "optimizer = \"miga\"\nmax_generations = 1\nislands = 2\nisland_size = 6");
    std::fs::write(dir.join("bus-seat.toml"), &study).unwrap();
    std::fs::write(dir.join("bus-seat-fit.toml"), fit).unwrap();
    let out = exe().arg("study").arg(dir.join("bus-seat.toml")).arg("--out").arg(dir.join("o")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(dir.join("o/summary.json")).unwrap();
    let j: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(j["within_tolerance"], true, "{text}");
    assert_eq!(j["parameters"].as_array().unwrap().len(), 5);
    for f in ["half-laden.csv", "fully-laden.csv", "identify/result.json", "validate/validation.json", "report.html"] {
        assert!(dir.join("o").join(f).is_file(), "{f}");
    }
    std::fs::write(dir.join("bus-seat.toml"), study.replace("window = [5.0, 45.0]", "window = [5.0, 60.0]")).unwrap();
    let out = exe().arg("study").arg(dir.join("bus-seat.toml")).arg("--out").arg(dir.join("b")).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("field `fit.window`"), "{err}");
}

/// `seatdyn study pilot-cushion-chaos` on a reduced study file (few values, short
/// runs): every part of the report is written, from a renamed copy of the study file.
/// The full study is the ignored test below.
#[test]
fn study_pilot_cushion_smoke() {
    let dir = tmpdir("study4");
    let text = std::fs::read_to_string(repo().join("studies/pilot-cushion-chaos.toml")).unwrap();
    let small = text
        .replace("steps = 80 ", "steps = 2 ")
        .replace("transient = 300 ", "transient = 20 ")
        .replace("samples = 100", "samples = 8")
        .replace("diagnostics = [0.2, 0.52, 0.59]", "diagnostics = [0.59]")
        .replace("betas = [0.0, 0.2, 0.4, 0.6, 0.8]", "betas = [0.0, 0.8]")
        .replace("amplitudes = [100.0, 500.0, 1000.0, 2000.0, 3000.0]", "amplitudes = [100.0]")
        .replace("frequencies = [5.0, 7.5, 10.0, 12.5, 15.0]", "frequencies = [10.0]")
        .replace("transient = 200", "transient = 20")
        .replace("samples = 32", "samples = 8")
        .replace("to = 100000.0", "to = 1000.0")
        .replace("to = 40.0", "to = 12.0")
        .replace("to = 2000.0", "to = 200.0")
        .replace("to = 30000.0", "to = 1000.0")
        .replace("../models/", &format!("{}/models/", repo().display()));
    // A copied, renamed study file: its kind is in the file. Without `kind` and with a
    // name that is no study's, the refusal says what to write.
    let nameless = dir.join("my-copy-without-kind.toml");
    std::fs::write(&nameless, small.replace("kind = \"pilot-cushion-chaos\"", "")).unwrap();
    let out = exe().arg("study").arg(&nameless).arg("--out").arg(dir.join("n")).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.code() == Some(2) && err.contains("give `kind`"), "{err}");
    // A bad `[[continuation]]` table is refused before any computation, at its line.
    let bad = dir.join("bad-sweep.toml");
    std::fs::write(&bad, small.replace("scan = 6", "scan = 1e308")).unwrap();
    let out = exe().arg("study").arg(&bad).arg("--out").arg(dir.join("b")).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.code() == Some(2) && err.contains("bad-sweep.toml:") && err.contains("continuation[5].scan"),
        "{err}"
    );
    assert!(!dir.join("b").join("report.txt").exists());
    let file = dir.join("my-copy.toml");
    std::fs::write(&file, small).unwrap();
    let out = exe().arg("study").arg(&file).arg("--out").arg(dir.join("o")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(
        report.contains("kN/mm^3")
            && report.contains("Regime map")
            && report.contains("Wan & Schimmels")
            && report.contains("Where is the chaos?")
            && report.contains("rotor.frequency from 1 to 12")
            && report.contains("cushion damping (cushion_damping.c) from 0 to 200")
            && report.contains("SI reading of the cushion law")
            && report.contains("model pilot-cushion-contact")
            && report.contains("Wk a_w head"),
        "{report}"
    );
    for f in ["report.html", "orbit.csv", "lyapunov.csv", "report.txt"] {
        assert!(dir.join("o").join(f).is_file(), "{f}");
    }
}

/// The full study 4 (about 25 s in a release build, minutes in a debug one): with the
/// printed data the pilot model is period-1 over the whole beta1 sweep and the regime
/// map, with negative exponents, as an independent computation found. Run with
/// `cargo test --release -p seatdyn --test cli -- --ignored`.
#[test]
#[ignore]
fn study_pilot_cushion_full() {
    let dir = tmpdir("study4full");
    let out = exe().current_dir(repo()).args(["study", "pilot-cushion-chaos", "--out"]).arg(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(report.contains("period-1 at every value"), "{report}");
    assert!(report.contains("0 of 50 map cells leave period 1"), "{report}");
}

/// A one-mass seat model on a base-acceleration input, for `seatdyn identify`.
const ONE_DOF: &str = r#"[model]
name = "one-dof"
gravity = 9.81
[nodes.floor]
kind = "base"
[nodes.body]
mass = 60.0
[elements.spring]
type = "spring"
a = "body"
b = "floor"
k = 20000.0
[elements.damper]
type = "damper"
a = "body"
b = "floor"
c = 600.0
[excitations.floor_motion]
node = "floor"
quantity = "acceleration"
signal = "random"
rms = 1.0
f_lo = 0.5
f_hi = 20.0
duration = 10.0
seed = 3
[output]
fs = 200.0
"#;

const IDENTIFY: &str = r#"[identify]
model = "m.toml"
seed = 2
max_generations = 40
objective = "nrms"
[[parameters]]
path = "spring.k"
lo = 5000.0
hi = 50000.0
log = true
[[parameters]]
path = "damper.c"
lo = 100.0
hi = 3000.0
[[records]]
name = "random"
file = "rec.csv"
excitation = "floor_motion"
input = "floor.a"
output = "body.a"
measured = "body.a"
window = [2.0, 9.99]
pad = false
"#;

fn result_values(dir: &Path) -> Vec<f64> {
    read_json(dir.join("result.json"))["values"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// Identification against a record the model itself produced with k = 14 kN/m and
/// c = 450 N s/m (the reference: the generating parameters). The fit must recover
/// them, and a run killed part-way and resumed with `--resume` must end with the same
/// numbers, bit for bit, as the uninterrupted run (and so must a 1-thread run).
#[test]
fn identify_recovers_generating_parameters_and_resumes() {
    let dir = tmpdir("identify");
    std::fs::write(dir.join("m.toml"), ONE_DOF).unwrap();
    std::fs::write(dir.join("id.toml"), IDENTIFY).unwrap();
    let truth = dir.join("truth");
    let out = exe()
        .args(["simulate", "m.toml", "--set", "spring.k=14000", "--set", "damper.c=450", "--out"])
        .arg(&truth)
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::copy(truth.join("timeseries.csv"), dir.join("rec.csv")).unwrap();

    let full = dir.join("full");
    let out = exe().args(["identify", "id.toml", "--out"]).arg(&full).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let x = result_values(&full);
    assert!((x[0] / 14000.0 - 1.0).abs() < 1e-3, "k = {}", x[0]);
    assert!((x[1] / 450.0 - 1.0).abs() < 1e-3, "c = {}", x[1]);
    let best = std::fs::read_to_string(full.join("best.toml")).unwrap();
    assert!(best.contains("\"spring.k\" = ") && best.contains("\"damper.c\" = "), "{best}");

    // The island GA (Isight defaults, 30 generations) and the Nelder-Mead polish.
    let ga = IDENTIFY.replace(
        "max_generations = 40",
        "optimizer = \"miga\"\nmax_generations = 30\npolish = true\npolish_xatol = 1e-8\npolish_fatol = 1e-12",
    );
    std::fs::write(dir.join("ga.toml"), ga).unwrap();
    let out = exe().args(["identify", "ga.toml", "--out", "ga"]).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let g = result_values(&dir.join("ga"));
    assert!((g[0] / 14000.0 - 1.0).abs() < 1e-3 && (g[1] / 450.0 - 1.0).abs() < 1e-3, "MIGA + polish: {g:?}");

    // The PSD term alone (Welch, 256-sample segments, log misfit over 0.5-30 Hz)
    // also identifies k and c of a linear 1-DOF seat.
    let psd = IDENTIFY.replace(
        "objective = \"nrms\"",
        "time_weight = 0.0\npsd_weight = 1.0\npsd_band = [0.5, 30.0]\npsd_nperseg = 256",
    );
    std::fs::write(dir.join("psd.toml"), psd).unwrap();
    let out = exe().args(["identify", "psd.toml", "--out", "psd"]).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let p = result_values(&dir.join("psd"));
    assert!((p[0] / 14000.0 - 1.0).abs() < 1e-2 && (p[1] / 450.0 - 1.0).abs() < 1e-2, "PSD fit: {p:?}");

    // The transmissibility modulus alone (H1 from the record's input, 256-sample
    // segments, log misfit over 0.5-30 Hz) also identifies k and c.
    let tr = IDENTIFY.replace(
        "objective = \"nrms\"",
        "time_weight = 0.0\ntransmissibility_weight = 1.0\ntransmissibility_band = [0.5, 30.0]\npsd_nperseg = 256",
    );
    std::fs::write(dir.join("tr.toml"), tr).unwrap();
    let out = exe().args(["identify", "tr.toml", "--out", "tr"]).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let t = result_values(&dir.join("tr"));
    assert!((t[0] / 14000.0 - 1.0).abs() < 1e-2 && (t[1] / 450.0 - 1.0).abs() < 1e-2, "transmissibility fit: {t:?}");

    // CMA-ES (pycma defaults) from the middle of the box.
    let cma = IDENTIFY.replace("max_generations = 40", "optimizer = \"cmaes\"\ntolfun = 1e-12");
    std::fs::write(dir.join("cma.toml"), cma).unwrap();
    let out = exe().args(["identify", "cma.toml", "--out", "cma"]).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let c = result_values(&dir.join("cma"));
    assert!((c[0] / 14000.0 - 1.0).abs() < 1e-3 && (c[1] / 450.0 - 1.0).abs() < 1e-3, "CMA-ES: {c:?}");

    // Levenberg-Marquardt from start values a factor 1.5-3 off, with the
    // identifiability report: recovers the generating values, and the true values lie
    // inside the reported 95 % intervals (noise-free data: the intervals are tiny).
    let lm = IDENTIFY
        .replace("seed = 2\nmax_generations = 40", "optimizer = \"lm\"\nidentifiability = true\ndiff_step = 1e-4")
        .replace("log = true", "log = true\nstart = 8000.0")
        .replace("hi = 3000.0", "hi = 3000.0\nstart = 1500.0");
    std::fs::write(dir.join("lm.toml"), lm).unwrap();
    let out = exe().args(["identify", "lm.toml", "--out", "lm"]).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let l = result_values(&dir.join("lm"));
    assert!((l[0] / 14000.0 - 1.0).abs() < 1e-3 && (l[1] / 450.0 - 1.0).abs() < 1e-3, "LM: {l:?}");
    let j = read_json(dir.join("lm/result.json"));
    let ident = &j["identifiability"];
    assert!(ident["redundant"].as_array().unwrap().is_empty(), "{ident}");
    assert!(ident["condition_number"].as_f64().unwrap() < 1e3, "{ident}");
    assert_eq!(ident["at_optimum"], true, "{ident}");
    // The island GA stopped after 3 generations without a polish: the report says the
    // point is not the least-squares optimum (reference: the Gauss-Newton step, tested
    // against the normal equations in seatdyn-identify).
    let short = std::fs::read_to_string(dir.join("ga.toml")).unwrap().replace(
        "max_generations = 30\npolish = true\npolish_xatol = 1e-8\npolish_fatol = 1e-12",
        "max_generations = 3\nidentifiability = true",
    );
    std::fs::write(dir.join("short.toml"), short).unwrap();
    let out = exe().args(["identify", "short.toml", "--out", "short"]).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("NOT AT THE LEAST-SQUARES OPTIMUM"));
    let j = read_json(dir.join("short/result.json"));
    assert_eq!(j["identifiability"]["at_optimum"], false);
    // A second damper in parallel: only the sum of the two is determined, and the
    // report flags both (reference: the model's own structure).
    let two = ONE_DOF.replace(
        "[excitations",
        "[elements.damper2]\ntype = \"damper\"\na = \"body\"\nb = \"floor\"\nc = 300.0\n[excitations",
    );
    std::fs::write(dir.join("m2.toml"), two).unwrap();
    let red = std::fs::read_to_string(dir.join("lm.toml"))
        .unwrap()
        .replace("model = \"m.toml\"", "model = \"m2.toml\"")
        .replace(
            "[[records]]",
            "[[parameters]]\npath = \"damper2.c\"\nlo = 100.0\nhi = 3000.0\nstart = 200.0\n[[records]]",
        );
    std::fs::write(dir.join("red.toml"), red).unwrap();
    let out = exe().args(["identify", "red.toml", "--out", "red"]).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find(|l| l.contains("REDUNDANT")).unwrap_or_else(|| panic!("{text}"));
    assert!(line.contains("damper.c,") && line.contains("damper2.c") && !line.contains("spring.k"), "{text}");

    // Validation of the LM fit on a held-out "fully laden" record (80 kg, 1.5 m/s2
    // r.m.s., made by the model with the generating values): deviations at the level of
    // the integration tolerance; parameters 10 % off give deviations of percent order.
    let out = exe()
        .args(["simulate", "m.toml", "--set", "spring.k=14000", "--set", "damper.c=450"])
        .args(["--set", "body.mass=80", "--set", "floor_motion.rms=1.5", "--out", "valtruth"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::copy(dir.join("valtruth/timeseries.csv"), dir.join("val.csv")).unwrap();
    let v = std::fs::read_to_string(dir.join("lm.toml")).unwrap().replace("objective = \"nrms\"", "objective = \"nrms\"\npsd_band = [0.5, 20.0]")
        + "[[validation]]\nname = \"fully laden\"\nfile = \"val.csv\"\nexcitation = \"floor_motion\"\ninput = \"floor.a\"\noutput = \"body.a\"\nmeasured = \"body.a\"\nwindow = [2.0, 9.99]\npad = false\nset = { \"body.mass\" = 80.0 }\n";
    std::fs::write(dir.join("v.toml"), v).unwrap();
    let validation = |params: &str, out_dir: &str| -> serde_json::Value {
        let out = exe()
            .args(["validate", "v.toml", "--params", params, "--out", out_dir])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let j = read_json(dir.join(out_dir).join("validation.json"));
        j["records"][0].clone()
    };
    let good = validation("lm/best.toml", "val");
    assert!(good["time_max_abs_deviation"].as_f64().unwrap() < 1e-4, "{good}");
    assert!(good["psd_max_abs_deviation"].as_f64().unwrap() < 1e-3, "{good}");
    std::fs::write(dir.join("off.toml"), "\"spring.k\" = 15400.0\n\"damper.c\" = 450.0\n").unwrap();
    let off = validation("off.toml", "val_off");
    assert!(off["time_rms_deviation"].as_f64().unwrap() > 0.05, "{off}");
    std::fs::write(dir.join("badp.toml"), "\"spring.kk\" = 1.0\n").unwrap();
    let out =
        exe().args(["validate", "v.toml", "--params", "badp.toml", "--out", "vb"]).current_dir(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("badp.toml:1") && err.contains("spring.kk"), "{err}");

    // One worker thread gives the same numbers as the default pool.
    let one = dir.join("one-thread");
    let out = exe()
        .args(["identify", "id.toml", "--out"])
        .arg(&one)
        .env("RAYON_NUM_THREADS", "1")
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(result_values(&one), x, "1 thread against the default pool");

    // Kill a second run once its checkpoint shows generation 5, then resume it.
    let part = dir.join("part");
    let mut child = exe()
        .args(["identify", "id.toml", "--out"])
        .arg(&part)
        .current_dir(&dir)
        .stderr(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let ck = part.join("checkpoint.json");
    let generation = |ck: &Path| -> i64 {
        let Ok(text) = std::fs::read_to_string(ck) else { return -1 };
        serde_json::from_str::<serde_json::Value>(&text).ok().and_then(|v| v["generation"].as_i64()).unwrap_or(-1)
    };
    while generation(&ck) < 5 {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let _ = child.kill();
    let status = child.wait().unwrap();
    let killed_at = generation(&ck);
    assert!(!status.success() && killed_at < 40, "the run was not interrupted (generation {killed_at})");
    let out = exe().args(["identify", "id.toml", "--resume", "--out"]).arg(&part).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(result_values(&part), x, "resumed from generation {killed_at}");

    // Ctrl-C (SIGINT) stops a run at its next integration step with exit 130, keeps the
    // last generation's checkpoint (no penalty costs from the runs cut short reach it),
    // publishes no result, and the resumed run ends as the uninterrupted one.
    let part = dir.join("part-int");
    let mut child = exe()
        .args(["identify", "id.toml", "--out"])
        .arg(&part)
        .current_dir(&dir)
        .stderr(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let ck = part.join("checkpoint.json");
    while generation(&ck) < 3 && child.try_wait().unwrap().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    sigint(child.id());
    let status = child.wait().unwrap();
    let stopped_at = generation(&ck);
    assert_eq!(status.code(), Some(130), "SIGINT at generation {stopped_at}");
    assert!(!part.join("result.json").exists(), "a result was published after SIGINT");
    let out = exe().args(["identify", "id.toml", "--resume", "--out"]).arg(&part).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(result_values(&part), x, "resumed after SIGINT at generation {stopped_at}");

    // A resume after a record or the model changed would mix two problems: exit 2,
    // naming the file (the checkpoint keeps the SHA-256 of every input beside it).
    let resume =
        || exe().args(["identify", "id.toml", "--resume", "--out"]).arg(&part).current_dir(&dir).output().unwrap();
    let rec = std::fs::read_to_string(dir.join("rec.csv")).unwrap();
    // A column the fit does not read (floor.x of the fifth row) is enough.
    let mut rows: Vec<String> = rec.lines().map(str::to_string).collect();
    let mut fields: Vec<String> = rows[5].split(',').map(str::to_string).collect();
    fields[1] = format!("{}1", fields[1]);
    rows[5] = fields.join(",");
    std::fs::write(dir.join("rec.csv"), rows.join("\n") + "\n").unwrap();
    let out = resume();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("rec.csv changed"), "{err}");
    std::fs::write(dir.join("rec.csv"), &rec).unwrap();
    std::fs::write(dir.join("m.toml"), ONE_DOF.replace("c = 600.0", "c = 601.0")).unwrap();
    let out = resume();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("m.toml changed"), "{err}");
    std::fs::write(dir.join("m.toml"), ONE_DOF).unwrap();
    assert!(resume().status.success(), "the unchanged inputs resume again");

    // Bad input: exit code 2 and a message naming the file and the field.
    let bad = |from: &str, to: &str, file: &str, expect: &str| {
        let (name, text) = if file == "rec.csv" {
            let rec = std::fs::read_to_string(dir.join("rec.csv")).unwrap();
            let mut lines: Vec<String> = rec.lines().map(String::from).collect();
            let mut cells: Vec<String> = lines[6].split(',').map(String::from).collect();
            cells[3] = "nan".into();
            lines[6] = cells.join(",");
            std::fs::write(dir.join("recnan.csv"), lines.join("\n")).unwrap();
            ("bad.toml", IDENTIFY.replace("rec.csv", "recnan.csv"))
        } else {
            assert!(IDENTIFY.contains(from));
            ("bad.toml", IDENTIFY.replace(from, to))
        };
        std::fs::write(dir.join(name), text).unwrap();
        let out = exe().args(["identify", name, "--out", "bad"]).current_dir(&dir).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(expect), "expected `{expect}` in: {err}");
    };
    bad("path = \"spring.k\"", "path = \"spring.kk\"", "", "unknown parameter path");
    bad("lo = 5000.0", "lo = 60000.0", "", "lo < hi");
    bad("window = [2.0, 9.99]", "window = [20.0, 30.0]", "", "is not inside the record");
    bad("window = [2.0, 9.99]", "window = [2.0, 12.0]", "", "is not inside the record (0 to 9.995 s)");
    bad("objective = \"nrms\"", "objective = \"l2\"", "", "bad.toml:5: field `identify.objective`");
    bad("pad = false", "pads = false", "", "unknown field `pads`");
    bad("objective = \"nrms\"", "psd_weight = 1.0\npsd_nperseg = 100000", "", "fewer than the segment length");
    bad("", "", "rec.csv", "recnan.csv:7: field `floor.a`: expected a finite number");
    bad("objective = \"nrms\"", "objective = \"mae\"\noptimizer = \"lm\"", "", "need a sum of squares");
    bad("hi = 50000.0", "hi = 50000.0\nstart = 60000.0", "", "field `parameters[0].start`: 60000 is outside");
    bad("objective = \"nrms\"", "polish = true\npolish_method = \"newton\"", "", "unknown polish method");
    // Levenberg-Marquardt has iterations, not generations: the hint lists its own keys.
    bad("objective = \"nrms\"", "optimizer = \"lm\"", "", "unknown field `max_generations` (known here: model");
    bad("objective = \"nrms\"", "optimizer = \"lm\"", "", "max_iterations, diff_step, ftol, xtol)");
    // A polish tolerance without a polish is named as such, not as an unknown field.
    bad(
        "objective = \"nrms\"",
        "polish_xatol = 1e-8",
        "",
        "field `identify.polish_xatol`: `polish_xatol` has no effect",
    );
}

/// Study 2 on a coarse mesh and short records: the report and its files; then bad
/// cushion and foam data in the study file give one clear message and exit code 2.
#[test]
fn study_cushion_stiffness_smoke_and_bad_input() {
    let dir = tmpdir("study2");
    let text = std::fs::read_to_string(repo().join("studies/cushion-dynamic-stiffness.toml")).unwrap();
    let small = text
        .replace("element_size = 0.025 ", "element_size = 0.2 ")
        .replace("duration = 60.0 ", "duration = 8.0 ")
        .replace("resolution = 0.25 ", "resolution = 1.0 ");
    let file = dir.join("cushion-dynamic-stiffness.toml");
    std::fs::write(&file, &small).unwrap();
    let out = exe().arg("study").arg(&file).arg("--out").arg(dir.join("o")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = std::fs::read_to_string(dir.join("o/report.html")).unwrap();
    assert!(report.contains("Figure 2") && report.contains("Coupling error"), "report");
    let csv = std::fs::read_to_string(dir.join("o/dynamic-stiffness.csv")).unwrap();
    assert!(csv.starts_with("f [Hz],K_400N_0.25ms2 [N/m],phase_400N_0.25ms2 [deg]"), "{}", &csv[..80]);
    // The calibration at the test magnitudes, on targets the FE model made: every
    // parameter (hyperfoam, Prony, friction networks) back within 5 % of the study
    // file's [foam], and the FE validation within 3 % of the target over 2-20 Hz.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("o/summary.json")).unwrap()).unwrap();
    let fit = &summary["fit"];
    let fitted = fit["fitted"].as_array().unwrap();
    let truth = fit["target_parameters"].as_array().unwrap();
    assert_eq!(fitted.len(), 11, "{fit}");
    for (k, (a, b)) in fitted.iter().zip(truth).enumerate() {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        assert!((a / b - 1.0).abs() < 0.05, "parameter {}: fitted {a} vs {b}", fit["parameters"][k]);
    }
    assert!(fit["validation_max_relative_error"].as_f64().unwrap() < 0.03, "{fit}");
    assert!(report.contains("Trends (source Figure 3"), "report");
    // One thread gives the same numbers as the default pool: the cases, the trends and
    // the calibration (its differential evolution evaluates in parallel).
    let one = exe().arg("study").arg(&file).arg("--out").arg(dir.join("o1")).env("RAYON_NUM_THREADS", "1").output();
    let one = one.unwrap();
    assert!(one.status.success(), "{}", String::from_utf8_lossy(&one.stderr));
    assert_eq!(std::fs::read_to_string(dir.join("o1/dynamic-stiffness.csv")).unwrap(), csv, "1 thread");
    let summary_one: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("o1/summary.json")).unwrap()).unwrap();
    assert_eq!(summary_one["fit"], summary["fit"], "1 thread");
    assert_eq!(summary_one["trends"], summary["trends"], "1 thread");
    // Resuming: a second run into the same folder reuses every finished case and writes
    // the same numbers; a changed setting re-runs the cases.
    let again = exe().arg("study").arg(&file).arg("--out").arg(dir.join("o")).output().unwrap();
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success() && err.matches("reused").count() == 8, "{err}");
    assert_eq!(std::fs::read_to_string(dir.join("o/dynamic-stiffness.csv")).unwrap(), csv);
    std::fs::write(&file, small.replace("seed = 1\n", "seed = 2\n")).unwrap();
    let changed = exe().arg("study").arg(&file).arg("--out").arg(dir.join("o")).output().unwrap();
    assert!(String::from_utf8_lossy(&changed.stderr).matches("reused").count() == 0);
    std::fs::write(&file, &small).unwrap();

    let msh = dir.join("bad.msh");
    // One tet, inverted (nodes 2 and 1 swapped), with both faces named.
    std::fs::write(
        &msh,
        "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n2\n2 1 \"bottom\"\n2 2 \"top\"\n$EndPhysicalNames\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n$Elements\n3\n1 2 2 1 1 1 2 3\n2 2 2 2 1 2 3 4\n3 4 2 1 1 2 1 3 4\n$EndElements\n",
    )
    .unwrap();
    let no_top = dir.join("no-top.msh");
    std::fs::write(
        &no_top,
        "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 1 \"bottom\"\n$EndPhysicalNames\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n$Elements\n2\n1 2 2 1 1 1 2 3\n2 4 2 1 1 1 2 3 4\n$EndElements\n",
    )
    .unwrap();
    let gmsh = |m: &str| {
        small.replace("shape = \"block\" ", &format!("shape = \"gmsh\"\nmesh = \"{}\"\n#", dir.join(m).display()))
    };
    let cases: Vec<(String, &str)> = vec![
        (
            small.replace("alpha = [2.0, -1.0]", "alpha = [0.0, -1.0]"),
            "toml:31: field `foam.alpha`: hyperfoam term 1: alpha = 0",
        ),
        (
            small.replace("convention = \"abaqus\"", "convention = \"ansys\""),
            "toml:29: field `foam.convention`: convention `ansys`: expected \"abaqus\"",
        ),
        (
            small.replace("mu = [8000.0, 200.0]", "mu = [-8000.0, 200.0]"),
            "field `foam.mu`: hyperfoam term 1: mu = -8000",
        ),
        (small.replace("prony_g = [0.25, 0.15]", "prony_g = [0.75, 0.5]"), "sum to 1.25"),
        (small.replace("beta = [0.0, 0.0]", "beta = [0.0]"), "one value per term"),
        (
            small.replace("friction_yield = [24.0,", "friction_yield = [-24.0,"),
            "friction network 1: yield stress = -24",
        ),
        (small.replace("friction_yield = [24.0,", "friction_yield = ["), "one value per network"),
        (small.replace("fade_in = 2.0 ", "fade_in = nan "), "fade_in"),
        (small.replace("popsize = 6 ", "popsize = 1000000000000 "), "popsize"),
        (small.replace("friction_slip = [0.01, 0.04]", "friction_slip = [0.04, 0.01]"), "smallest < largest"),
        (gmsh("missing.msh"), "missing.msh"),
        (gmsh("bad.msh"), "inverted"),
        (gmsh("no-top.msh"), "no node set 'top'"),
    ];
    for (k, (text, expect)) in cases.iter().enumerate() {
        // The study file as given (its kind is in it).
        let f = dir.join(format!("bad{k}")).join("cushion-dynamic-stiffness.toml");
        std::fs::create_dir_all(f.parent().unwrap()).unwrap();
        std::fs::write(&f, text).unwrap();
        let out = exe().arg("study").arg(&f).arg("--out").arg(dir.join("x")).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "case {k}: {err}");
        assert!(err.contains(expect) && err.contains(&format!("bad{k}")), "case {k}: expected `{expect}` in: {err}");
    }
}

/// The README's first command is `cargo run --release -- simulate MODEL ...` from the
/// repository root. Cargo can only pick the binary if the workspace's default members
/// hold exactly one (reference: cargo's rule for `cargo run` without `--bin`), so this
/// checks that they do and that it is seatdyn; then runs the command's arguments on the
/// binary and finds the files the README promises.
#[test]
fn the_readme_main_command_runs() {
    let manifest = std::fs::read_to_string(repo().join("Cargo.toml")).unwrap();
    let line = manifest.lines().find(|l| l.starts_with("default-members")).expect("default-members");
    let list = &line[line.find('[').unwrap() + 1..line.find(']').unwrap()];
    let mut with_binaries = vec![];
    for member in list.split(',').map(|m| m.trim().trim_matches('"')) {
        let dirs: Vec<PathBuf> = match member.strip_suffix("/*") {
            Some(parent) => std::fs::read_dir(repo().join(parent)).unwrap().map(|e| e.unwrap().path()).collect(),
            None => vec![repo().join(member)],
        };
        for d in dirs {
            if d.join("src/main.rs").is_file() || d.join("src/bin").is_dir() {
                with_binaries.push(d.file_name().unwrap().to_string_lossy().into_owned());
            }
        }
    }
    assert_eq!(with_binaries, ["seatdyn-cli"], "default members with binaries: {with_binaries:?}");
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let block = readme.split("```sh\n").nth(1).unwrap();
    let command = block.lines().next().unwrap();
    let args: Vec<&str> =
        command.strip_prefix("cargo run --release -- ").expect("the first command is cargo run").split(' ').collect();
    let dir = tmpdir("readme");
    let mut cmd = exe();
    for a in &args {
        cmd.arg(if a.starts_with("out/") { dir.join(a).into_os_string() } else { a.into() });
    }
    let out = cmd.current_dir(repo()).output().unwrap();
    assert!(out.status.success(), "{command}: {}", String::from_utf8_lossy(&out.stderr));
    for f in ["timeseries.csv", "summary.json", "report.html"] {
        assert!(dir.join("out/suspension-seat").join(f).is_file(), "{f}");
    }
}

/// Issue 17, class 7: one run whichever way a value is given, and refusals where a
/// request could not mean what it says.
#[test]
fn one_run_however_a_value_is_given_and_requests_that_cannot_hold_are_refused() {
    let dir = tmpdir("consistent");
    let m = repo().join("models/suspension-seat.toml");
    let run = |args: &[&str], model: &Path, out: &str| {
        let o = exe()
            .arg("simulate")
            .arg(model)
            .args(["--duration", "2"])
            .args(args)
            .args(["--out", out])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(dir.join(out).join("timeseries.csv")).unwrap()
    };
    // `--set floor.f_hi=100` and a file that says `f_hi = 100` (the random signal's
    // sampling rate follows f_hi in both).
    let text = std::fs::read_to_string(&m).unwrap().replace("f_hi = 25.0", "f_hi = 100.0");
    let edited = dir.join("edited.toml");
    std::fs::write(&edited, text.replace("\"../", &format!("\"{}/", repo().display()))).unwrap();
    assert_eq!(run(&["--set", "floor.f_hi=100"], &m, "set"), run(&[], &edited, "file"));
    // `--params FILE` (best.toml's form) and `--set` give the same run.
    std::fs::write(dir.join("best.toml"), "\"suspension_spring.k\" = 30000.0\n\"x2.mass\" = 72.5\n").unwrap();
    assert_eq!(
        run(&["--params", "best.toml"], &m, "params"),
        run(&["--set", "suspension_spring.k=30000", "--set", "x2.mass=72.5"], &m, "sets")
    );
    std::fs::write(dir.join("bad.toml"), "\"x2.mass\" = 72.5\n\"x9.mass\" = 1.0\n").unwrap();
    let o =
        exe().arg("simulate").arg(&m).args(["--params", "bad.toml", "--out", "b"]).current_dir(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(2) && err.contains("bad.toml:2") && err.contains("x9.mass"), "{err}");
    // A record for a generated excitation would be ignored: refused.
    let o = exe()
        .arg("simulate")
        .arg(&m)
        .args(["--input", "floor=rec.csv", "--out", "i"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(2) && err.contains("generated (signal = \"random\")"), "{err}");
    // Apparent mass is a force over a motion: a node's motion is refused.
    let o = exe()
        .arg("frf")
        .arg(&m)
        .args(["--input", "base", "--output", "x2", "--kind", "apparent-mass", "--out", "f"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(2) && err.contains("`x2` is a motion"), "{err}");
}

/// The README's identification example runs as written (reference: the generating
/// k = 14 000 N/m and c = 450 N s/m of its record), and so do its validate and
/// `simulate --params` lines.
#[test]
fn the_readme_identification_example_runs() {
    let dir = tmpdir("readme-identify");
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let lines: Vec<&str> =
        readme.lines().filter(|l| l.starts_with("seatdyn ") && l.contains("examples/identify/")).collect();
    assert_eq!(lines.len(), 3, "{lines:?}");
    for line in lines {
        let args: Vec<&str> = line.split('#').next().unwrap().split_whitespace().skip(1).collect();
        let args: Vec<String> = args
            .iter()
            .map(|a| if a.starts_with("examples/") { repo().join(a).display().to_string() } else { a.to_string() })
            .collect();
        let out = exe().args(&args).current_dir(&dir).output().unwrap();
        assert!(out.status.success(), "{line}: {}", String::from_utf8_lossy(&out.stderr));
    }
    let x = result_values(&dir.join("out/fit"));
    assert!((x[0] / 14000.0 - 1.0).abs() < 1e-4 && (x[1] / 450.0 - 1.0).abs() < 1e-4, "{x:?}");
    let v = read_json(dir.join("out/val/validation.json"));
    assert!(v["records"][0]["time_max_abs_deviation"].as_f64().unwrap() < 1e-3, "{v}");
    assert!(dir.join("out/fitted/timeseries.csv").is_file());
}

/// An installed binary finds its studies wherever it runs: from a folder with no
/// `studies/`, the study file is the copy built into seatdyn (written to
/// SEATDYN_BUNDLE_DIR), byte for byte the repository's, and stderr says so.
#[test]
fn studies_are_found_from_any_folder() {
    let dir = tmpdir("bundle");
    std::fs::write(dir.join("a-file"), "not a folder").unwrap();
    let out = exe()
        .args(["study", "pilot-cushion-chaos", "--out", "a-file"])
        .env("SEATDYN_BUNDLE_DIR", dir.join("cache"))
        .current_dir(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("(the copy built into seatdyn)"), "{err}");
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("a-file: it is a file"), "{err}");
    let copy = std::fs::read_dir(dir.join("cache")).unwrap().next().unwrap().unwrap().path();
    for f in ["studies/pilot-cushion-chaos.toml", "models/pilot-cushion-5dof.toml", "data/boucwen/uval_multisine.mat"] {
        assert_eq!(std::fs::read(copy.join(f)).unwrap(), std::fs::read(repo().join(f)).unwrap(), "{f}");
    }
    let out = exe().args(["study", "no-such-study"]).current_dir(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.code() == Some(2) && err.contains("bus-seat") && err.contains("boucwen-benchmark"), "{err}");
}

/// `--fs` for records without a time column (a logger's `;`-separated export with
/// decimal commas): spectrum, transmissibility and comfort give the same numbers as
/// on the plain CSV with its time column (reference: that CSV).
#[test]
fn records_without_time_read_at_fs() {
    let dir = tmpdir("fs");
    let (mut plain, mut logger) = (String::from("t,a,b\n"), String::from("a;b\n"));
    for k in 0..4096 {
        let t = k as f64 / 256.0;
        let a = (2.0 * std::f64::consts::PI * 4.0 * t).sin() + 0.3 * (k as f64 * 1.7).sin();
        let b = 0.5 * (2.0 * std::f64::consts::PI * 4.0 * t + 0.3).sin() + 0.1 * (k as f64 * 0.9).cos();
        plain += &format!("{t:?},{a:?},{b:?}\n");
        logger += &format!("{};{}\n", format!("{a:?}").replace('.', ","), format!("{b:?}").replace('.', ","));
    }
    std::fs::write(dir.join("plain.csv"), plain).unwrap();
    std::fs::write(dir.join("logger.csv"), logger).unwrap();
    let run = |args: &[&str], out: &str| {
        let o = exe().args(args).args(["--out", out]).current_dir(&dir).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    };
    run(&["spectrum", "plain.csv", "--channel", "a", "--channel", "b"], "s1");
    run(&["spectrum", "logger.csv", "--fs", "256", "--channel", "a", "--channel", "b"], "s2");
    let csv = |p: &str| std::fs::read_to_string(dir.join(p)).unwrap();
    assert_eq!(csv("s1/spectrum.csv"), csv("s2/spectrum.csv"));
    run(&["transmissibility", "plain.csv", "--input", "a", "--output", "b"], "t1");
    run(&["transmissibility", "logger.csv", "--fs", "256", "--input", "a", "--output", "b"], "t2");
    assert_eq!(csv("t1/transmissibility.csv"), csv("t2/transmissibility.csv"));
    run(&["comfort", "plain.csv", "--channel", "a"], "c1");
    run(&["comfort", "logger.csv", "--fs", "256", "--channel", "a"], "c2");
    let figures = |p: &str| {
        let mut v = read_json(dir.join(p));
        v.as_object_mut().unwrap().remove("provenance");
        v
    };
    assert_eq!(figures("c1/comfort.json"), figures("c2/comfort.json"));
    let o = exe().args(["spectrum", "logger.csv", "--fs", "0", "--channel", "a"]).current_dir(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(2) && err.contains("--fs") && err.contains("> 0 Hz"), "{err}");
}

/// Units flow from one command to the next: `simulate` writes `body.a [m/s^2]`, and
/// `spectrum` and `transmissibility` read the channel by its bare name and write the
/// units of what they computed (reference: the PSD of a signal in m/s^2 is in
/// (m/s^2)^2/Hz; acceleration over acceleration is dimensionless).
#[test]
fn units_written_by_one_command_are_read_by_the_next() {
    let dir = tmpdir("units");
    let o = exe()
        .arg("simulate")
        .arg(repo().join("models/quarter-car.toml"))
        .args(["--duration", "8", "--out"])
        .arg(dir.join("sim"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ts = dir.join("sim/timeseries.csv");
    let run = |args: &[&str], out: &str| {
        let o = exe().args(args).arg(&ts).arg("--out").arg(dir.join(out)).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read_to_string(dir.join(out).join(format!("{}.csv", args[0]))).unwrap();
        csv.lines().next().unwrap().to_string()
    };
    assert_eq!(
        run(&["spectrum", "--channel", "body.a", "--channel", "body.x"], "spec"),
        "f [Hz],body.a [(m/s^2)^2/Hz],body.x [m^2/Hz]"
    );
    assert_eq!(
        run(&["transmissibility", "--input", "wheel.a", "--output", "body.a"], "tr"),
        "f [Hz],modulus [-],phase [deg],re [-],im [-],coherence [-]"
    );
    let j = read_json(dir.join("spec/summary.json"));
    assert_eq!(j["channels"]["body.a"]["unit"], "m/s^2");
}

/// MAT-file records, level 5 (the Bouc-Wen benchmark's own files) and version 7.3
/// (HDF5, written by hdf5storage), at `--fs`: spectrum and transmissibility give the
/// same results as on the plain CSV of the same numbers (reference: that CSV). Without
/// `--fs` or a time vector the refusal says so.
#[test]
fn mat_records_give_the_results_of_the_plain_csv() {
    let dir = tmpdir("matrec");
    let v73 = repo().join("crates/seatdyn-model/tests/fixtures/mat73/boucwen_v73.mat");
    let data = repo().join("data/boucwen");
    let read = |p: &std::path::Path, v: &str| seatdyn::model::mat::load_vector(p, Some(v)).unwrap();
    let (u, y) = (
        read(&data.join("uval_multisine.mat"), "uval_multisine"),
        read(&data.join("yval_multisine.mat"), "yval_multisine"),
    );
    let mut csv = String::from("t,uval_multisine,yval_multisine\n");
    for k in 0..u.len() {
        csv.push_str(&format!("{:?},{:?},{:?}\n", k as f64 / 750.0, u[k], y[k]));
    }
    std::fs::write(dir.join("bw.csv"), csv).unwrap();
    // The level-5 benchmark files hold one variable each: a record of two files is not
    // possible, so the v5 check is on the input channel's spectrum.
    let run = |f: &std::path::Path, out: &str, fs: bool| {
        let mut res = vec![];
        let mut cmds = vec![vec!["spectrum", "--channel", "uval_multisine"]];
        if f.ends_with("bw.csv") || f.ends_with("boucwen_v73.mat") {
            cmds.push(vec!["transmissibility", "--input", "uval_multisine", "--output", "yval_multisine"]);
        }
        for args in cmds {
            let mut c = exe();
            c.arg(args[0]).arg(f).args(&args[1..]).arg("--out").arg(dir.join(out).join(args[0]));
            if fs {
                c.args(["--fs", "750"]);
            }
            let o = c.output().unwrap();
            assert!(o.status.success(), "{}: {}", f.display(), String::from_utf8_lossy(&o.stderr));
            res.push(std::fs::read_to_string(dir.join(out).join(args[0]).join(format!("{}.csv", args[0]))).unwrap());
        }
        res
    };
    let plain = run(&dir.join("bw.csv"), "csv", true);
    assert_eq!(run(&v73, "v73", true), plain);
    assert_eq!(run(&data.join("uval_multisine.mat"), "v5", true)[0], plain[0]);
    let o = exe()
        .arg("spectrum")
        .arg(&v73)
        .args(["--channel", "uval_multisine", "--out"])
        .arg(dir.join("e"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.code() == Some(2) && err.contains("boucwen_v73.mat") && err.contains("give it with --fs"),
        "{err}"
    );
}

/// Records in Universal File Format 58, ASCII and binary, written by pyuff: spectrum
/// and transmissibility give the same results as on the plain CSV of the same numbers
/// (reference: that CSV).
#[test]
fn uff_records_give_the_results_of_the_plain_csv() {
    let dir = tmpdir("uff");
    let fx = repo().join("crates/seatdyn-model/tests/fixtures/uff");
    let run = |file: &str, out: &str| {
        let f = fx.join(file);
        for args in [
            vec!["spectrum", f.to_str().unwrap(), "--channel", "floor.a", "--channel", "seat.a", "--out"],
            vec!["transmissibility", f.to_str().unwrap(), "--input", "floor.a", "--output", "seat.a", "--out"],
        ] {
            let o = exe().args(&args).arg(dir.join(out).join(args[0])).output().unwrap();
            assert!(o.status.success(), "{file}: {}", String::from_utf8_lossy(&o.stderr));
        }
        let read = |p: &str| std::fs::read_to_string(dir.join(out).join(p)).unwrap();
        (read("spectrum/spectrum.csv"), read("transmissibility/transmissibility.csv"))
    };
    let csv = run("time.csv", "csv");
    assert_eq!(run("time_ascii.uff", "ascii"), csv);
    assert_eq!(run("time_binary.uff", "binary"), csv);
    let o = exe()
        .args(["spectrum"])
        .arg(fx.join("time_ascii.uff"))
        .args(["--channel", "x9.a", "--out"])
        .arg(dir.join("e"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.code() == Some(2) && err.contains("no function `x9.a`") && err.contains("floor.a, seat.a"),
        "{err}"
    );
}

/// `seatdyn cosim` on the bundled dual-mass example: its files, with units in the
/// headers and per-connection coupling errors in the summary; a bad file exits 2 with
/// its file:line:field.
#[test]
fn cosim_runs_the_example_and_refuses_a_bad_file() {
    let dir = tmpdir("cosim");
    let example = repo().join("examples/cosim/dual-mass/dual-mass.toml");
    let out = exe().args(["cosim"]).arg(&example).arg("--out").arg(dir.join("out")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("dual-mass: 2 units, 4000 steps") && stdout.ends_with('\n'), "{stdout}");
    let ts = std::fs::read_to_string(dir.join("out/timeseries.csv")).unwrap();
    assert!(ts.starts_with("t [s],half1.m1.x [m],half1.m1.v [m/s],half2.m2.x [m],half2.m1.f [N]\n"), "{ts:.200}");
    assert_eq!(ts.lines().count(), 4002);
    let coupling = std::fs::read_to_string(dir.join("out/coupling.csv")).unwrap();
    assert!(coupling.starts_with("t [s],half1.m1.v -> half2.m1_motion [m/s],half2.m1.f -> half1.coupling [N]\n"));
    let s = read_json(dir.join("out/summary.json"));
    let c = &s["connections"][1];
    assert_eq!(c["to"], "half1.coupling");
    assert!(c["coupling_error_max"].as_f64().unwrap() > 0.0 && c["extrapolated_steps"] == 4000);
    assert_eq!(s["master"]["scheme"], "gauss-seidel");
    let report = std::fs::read_to_string(dir.join("out/report.html")).unwrap();
    assert!(report.contains("coupling error") && report.contains("<svg"));

    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(&example).unwrap().replace("file = \"half1.toml\"", "file = \"half1.fmu\"");
    std::fs::write(
        &bad,
        text.replace("kind = \"model\"\nfile = \"half1.fmu\"", "kind = \"fmu\"\nfile = \"half1.fmu\""),
    )
    .unwrap();
    let out = exe().args(["cosim"]).arg(&bad).arg("--out").arg(dir.join("bad")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:15: field `units.half1.file`") && err.contains("half1.fmu"), "{err}");
    assert!(!dir.join("bad").exists());
}
