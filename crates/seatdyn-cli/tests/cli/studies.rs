//! The seed studies from the command line (smoke runs; the full ones are `#[ignore]`d).

use super::*;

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

/// `seatdyn study boucwen-benchmark` with three estimation periods (one left out): the
/// grey-box fit reaches a test RMSE below 1e-5 m on both official test sets
/// (data/boucwen, the benchmark's MAT-files; the goal, published black-box results about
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
