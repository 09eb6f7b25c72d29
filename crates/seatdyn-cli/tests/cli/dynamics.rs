//! The nonlinear dynamics commands: Lyapunov exponents, Poincare sections, orbit
//! diagrams, periodic orbits and their continuation, and the work they refuse.

use super::*;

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
