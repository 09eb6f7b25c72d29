//! Records and the commands that read them: spectra, transmissibility, FRF, comfort,
//! cushion loops, MAT and UFF files, co-simulation files.

use super::*;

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
