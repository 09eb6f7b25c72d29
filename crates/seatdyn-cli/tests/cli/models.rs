//! Model files and parameter changes: equilibrium, simulate, check, `--set`, and the
//! refusals of malformed models and arguments.

use super::*;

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
        (
            "bad method",
            format!("{GOOD}[solver]\nmethod = \"euler\"\n"),
            21,
            "`euler`: expected dopri5, dop853 or radau5",
        ),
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
