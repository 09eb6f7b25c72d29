//! The importer against third-party FMUs: the Modelica Association's FMI 2.0
//! Reference FMUs (tests/fixtures/reference-fmus, BSD licence). References: each FMU's
//! own method in closed form (forward Euler at its fixed step), FMPy's values, and the
//! producer's reference output `extra/org.fmi-standard.fmi-ls-ref/*_out.csv` in the FMU.

use seatdyn_cosim::Subsystem;
use seatdyn_fmi::{FmiError, Fmu, FmuUnit, Instance, Step, UnitSpec, Value};
use std::io::Read;
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/reference-fmus").join(format!("{name}.fmu"))
}

fn unit(name: &str, outputs: &[&str], starts: &[(&str, &str)]) -> FmuUnit {
    let fmu = Fmu::load(&fixture(name)).unwrap();
    let spec = UnitSpec {
        outputs: outputs.iter().map(|s| s.to_string()).collect(),
        start_values: starts.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect(),
        ..UnitSpec::default()
    };
    FmuUnit::new(&fmu, &spec).unwrap()
}

/// Steps a unit without inputs to `t_end` at `h`; rows (t, outputs).
fn run(u: &mut FmuUnit, h: f64, t_end: f64) -> Vec<(f64, Vec<f64>)> {
    let mut out = vec![0.0; u.n_outputs()];
    u.outputs(&mut out);
    let mut rows = vec![(u.time(), out.clone())];
    let n = (t_end / h).round() as usize;
    for k in 1..=n {
        u.advance(k as f64 * h - u.time(), &|_, _| {}).unwrap();
        u.outputs(&mut out);
        rows.push((u.time(), out.clone()));
    }
    rows
}

/// The producer's reference output in the FMU: header and rows of numbers (booleans 0/1).
fn reference_csv(name: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let file = std::fs::File::open(fixture(name)).unwrap();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut text = String::new();
    zip.by_name(&format!("extra/org.fmi-standard.fmi-ls-ref/{name}_out.csv"))
        .unwrap()
        .read_to_string(&mut text)
        .unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|f| f.parse::<f64>().unwrap_or(f64::NAN)).collect()).collect();
    (header, rows)
}

#[test]
fn dahlquist_is_forward_euler_of_its_closed_form() {
    // x' = -k x with k = 1, x(0) = 1; the FMU steps forward Euler at h = 0.1, so
    // x_n = (1 - k h)^n exactly, and e^(-t) within Euler's global error
    // e^(-t) (1 - e^(-t (h/2 + h^2))).
    let mut u = unit("Dahlquist", &["x"], &[]);
    let h = 0.1;
    for (n, (t, y)) in run(&mut u, h, 10.0).iter().enumerate() {
        let euler = (1.0 - h).powi(n as i32);
        assert!((y[0] - euler).abs() <= 1e-12 * euler.max(1e-300), "t = {t}: {} vs (1 - h)^n = {euler}", y[0]);
        let exact = (-t).exp();
        let bound = exact * (1.0 - (-t * (h / 2.0 + h * h)).exp()) + 1e-15;
        assert!((y[0] - exact).abs() <= bound, "t = {t}: {} vs e^-t = {exact} (bound {bound:e})", y[0]);
    }
    // A changed parameter is seen: k = 2 gives (1 - 0.2)^n.
    let mut u = unit("Dahlquist", &["x"], &[("k", "2")]);
    let rows = run(&mut u, h, 1.0);
    assert!((rows[10].1[0] - 0.8f64.powi(10)).abs() < 1e-12);
}

#[test]
fn van_der_pol_at_two_seconds_matches_fmpy() {
    // FMPy 0.3.32, Co-Simulation at the default step 0.01 s: x0 = 0.33410789,
    // x1 = -1.82006896 at t = 2 s (values printed to 8 digits).
    let mut u = unit("VanDerPol", &["x0", "x1"], &[]);
    let rows = run(&mut u, 0.01, 2.0);
    let (t, y) = rows.last().unwrap();
    assert!((t - 2.0).abs() < 1e-12);
    assert!((y[0] - 0.33410789).abs() < 1e-8, "x0 = {}", y[0]);
    assert!((y[1] - -1.82006896).abs() < 1e-8, "x1 = {}", y[1]);
    // And the whole trajectory matches the producer's reference output.
    let (header, reference) = reference_csv("VanDerPol");
    assert_eq!(header, ["time", "x0", "x1"]);
    let mut u = unit("VanDerPol", &["x0", "x1"], &[]);
    let rows = run(&mut u, 0.01, 20.0);
    assert_eq!(rows.len(), reference.len());
    for ((t, y), r) in rows.iter().zip(&reference) {
        assert!((t - r[0]).abs() < 1e-9 && (y[0] - r[1]).abs() < 1e-9 && (y[1] - r[2]).abs() < 1e-9, "t = {t}");
    }
}

#[test]
fn bouncing_ball_events_match_the_reference_output() {
    let (header, reference) = reference_csv("BouncingBall");
    assert_eq!(header, ["time", "h", "v"]);
    let mut u = unit("BouncingBall", &["h", "v"], &[]);
    let rows = run(&mut u, 0.01, 3.0);
    assert_eq!(rows.len(), reference.len());
    let mut bounces = 0;
    for (k, ((t, y), r)) in rows.iter().zip(&reference).enumerate() {
        assert!((t - r[0]).abs() < 1e-9, "row {k}");
        assert!((y[0] - r[1]).abs() < 1e-9 && (y[1] - r[2]).abs() < 1e-9, "t = {t}: {y:?} vs {r:?}");
        assert!(y[0] >= -1e-9, "t = {t}: the ball is below the floor ({})", y[0]);
        if k > 0 && rows[k - 1].1[1] < 0.0 && y[1] > 0.0 {
            bounces += 1;
        }
    }
    // The events inside steps happened: the ball bounced and came to rest.
    assert!(bounces >= 3, "{bounces} bounces");
}

#[test]
fn stair_counts_the_seconds() {
    let (_, reference) = reference_csv("Stair");
    let fmu = Fmu::load(&fixture("Stair")).unwrap();
    let counter = fmu.variable("counter").unwrap().clone();
    let mut i = Instance::new(&fmu, "stair").unwrap();
    i.enter_initialization(0.0, Some(10.0), None).unwrap();
    i.exit_initialization().unwrap();
    // The counter reaches its maximum 10 at t = 9 s and the FMU then asks the
    // simulation to end (fmi2Discard, fmi2Terminated), where the reference output stops.
    let h = 0.2;
    let mut t = 0.0;
    let mut rows = vec![(t, i.get(&counter).unwrap())];
    loop {
        let step = i.do_step(t, h).unwrap();
        t = rows.len() as f64 * h;
        rows.push((t, i.get(&counter).unwrap()));
        if let Step::Discarded { terminated, .. } = step {
            assert!(terminated);
            break;
        }
        assert!(t < 10.5, "no termination by t = {t}");
    }
    assert_eq!(rows.len(), reference.len());
    for ((t, c), r) in rows.iter().zip(&reference) {
        assert!((t - r[0]).abs() < 1e-9);
        assert_eq!(*c, Value::Integer(r[1] as i32), "t = {t}");
    }
}

#[test]
fn feedthrough_passes_every_type() {
    let fmu = Fmu::load(&fixture("Feedthrough")).unwrap();
    let var = |n: &str| fmu.variable(n).unwrap().clone();
    let mut i = Instance::new(&fmu, "feed").unwrap();
    i.enter_initialization(0.0, None, None).unwrap();
    i.exit_initialization().unwrap();
    let cases = [
        ("Float64_continuous_input", "Float64_continuous_output", Value::Real(-3.25e-7)),
        ("Float64_discrete_input", "Float64_discrete_output", Value::Real(1e300)),
        ("Int32_input", "Int32_output", Value::Integer(-2_147_483_648)),
        ("Boolean_input", "Boolean_output", Value::Boolean(true)),
        ("String_input", "String_output", Value::String("seat, \"cushion\" \u{e9}".into())),
        ("Enumeration_input", "Enumeration_output", Value::Integer(2)),
    ];
    for (input, _, value) in &cases {
        i.set(&var(input), value).unwrap();
    }
    i.do_step(0.0, 0.1).unwrap();
    for (_, output, value) in &cases {
        assert_eq!(&i.get(&var(output)).unwrap(), value, "{output}");
    }
    // A value of the wrong type is refused before the FMU sees it, naming the variable.
    let e = i.set(&var("Int32_input"), &Value::Real(1.5)).unwrap_err();
    assert!(matches!(e, FmiError::Usage { .. }) && e.to_string().contains("Int32_input"), "{e}");
}

#[test]
fn resource_finds_its_file() {
    // resources/y.txt starts with 'a': y = 97.
    let fmu = Fmu::load(&fixture("Resource")).unwrap();
    let y = fmu.variable("y").unwrap().clone();
    let mut i = Instance::new(&fmu, "resource").unwrap();
    i.enter_initialization(0.0, None, None).unwrap();
    i.exit_initialization().unwrap();
    i.do_step(0.0, 1.0).unwrap();
    assert_eq!(i.get(&y).unwrap(), Value::Integer(97));
}

#[test]
fn state_rollback_repeats_a_step_exactly() {
    let mut u = unit("VanDerPol", &["x0", "x1"], &[]);
    run(&mut u, 0.01, 0.5);
    let saved = u.save().unwrap();
    let mut first = vec![0.0; 2];
    u.advance(0.25, &|_, _| {}).unwrap();
    u.outputs(&mut first);
    u.restore(&saved).unwrap();
    assert!((u.time() - 0.5).abs() < 1e-12);
    let mut again = vec![0.0; 2];
    u.advance(0.25, &|_, _| {}).unwrap();
    u.outputs(&mut again);
    assert_eq!(first, again);
}

#[test]
fn instances_of_one_fmu_run_on_two_threads() {
    let fmu = Fmu::load(&fixture("VanDerPol")).unwrap();
    let spec = UnitSpec { outputs: vec!["x0".into()], ..UnitSpec::default() };
    let ends: Vec<f64> = std::thread::scope(|s| {
        let jobs: Vec<_> = (0..2)
            .map(|k| {
                let (fmu, mut spec) = (fmu.clone(), spec.clone());
                spec.instance_name = format!("vdp{k}");
                s.spawn(move || {
                    let mut u = FmuUnit::new(&fmu, &spec).unwrap();
                    run(&mut u, 0.01, 2.0).last().unwrap().1[0]
                })
            })
            .collect();
        jobs.into_iter().map(|j| j.join().unwrap()).collect()
    });
    assert!((ends[0] - 0.33410789).abs() < 1e-8 && ends[0] == ends[1], "{ends:?}");
}
