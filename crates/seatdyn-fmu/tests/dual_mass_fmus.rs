//! The dual mass oscillator of the OMSimulator test suite split into
//! two seatdyn models (examples/cosim/dual-mass), each exported as an FMU by
//! `seatdyn fmu`, loaded by the importer (seatdyn-fmi) and coupled by seatdyn's master.
//! Reference: the same convergence orders with the communication step H as the
//! in-process test of the master (seatdyn-cosim/tests/dual_mass.rs), a coupling error
//! falling as H^(p+1) for extrapolation degree p = 0, 1, 2, and the monolithic model
//! (the same masses, springs and dampers in one file) run by `simulate`.

use seatdyn::jobs::fmu::{export, FmuArgs};
use seatdyn_cosim::{run, Scheme, Settings};
use seatdyn_fmi::{Fmu, FmuUnit, UnitSpec};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cosim/dual-mass")
}

/// The `seatdyn_fmu` cdylib cargo built beside this test.
fn library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    [deps.join("libseatdyn_fmu.so"), deps.join("../libseatdyn_fmu.so")]
        .into_iter()
        .find(|p| p.is_file())
        .expect("libseatdyn_fmu.so beside the test binary")
}

/// `half` exported by `seatdyn fmu` into the temporary folder, under a name with `tag`.
fn exported(half: &str, tag: &str) -> PathBuf {
    let out = std::env::temp_dir().join(format!("seatdyn-dual-mass-{half}-{tag}-{}.fmu", std::process::id()));
    export(FmuArgs {
        model: examples().join(format!("{half}.toml")),
        inputs: vec![],
        set: vec![],
        step: 1e-3,
        library: Some(library()),
        out: out.clone(),
    })
    .unwrap();
    out
}

/// The two halves exported and loaded once.
fn fmus() -> &'static (Fmu, Fmu) {
    static FMUS: OnceLock<(Fmu, Fmu)> = OnceLock::new();
    FMUS.get_or_init(|| {
        let load = |half: &str| {
            let out = exported(half, "pair");
            let fmu = Fmu::load(&out).unwrap();
            std::fs::remove_file(&out).unwrap();
            fmu
        };
        (load("half1"), load("half2"))
    })
}

const T_END: f64 = 8.0;

/// The first mass's velocity at T_END in the monolithic model (output at 100 Hz).
fn monolithic_v1() -> f64 {
    let path = examples().join("mono.toml");
    let model = Model::parse("mono.toml", &std::fs::read_to_string(&path).unwrap(), &examples()).unwrap();
    let mut prep = prepare(&model, &RunOptions { duration: Some(T_END + 0.5), ..RunOptions::default() }).unwrap();
    let v1 = prep.run(&mut |_| {}).unwrap().channel("m1.v").unwrap();
    v1[(T_END * 100.0).round() as usize]
}

/// The two halves instantiated, each passed its input's first and second derivatives.
fn halves() -> (FmuUnit, FmuUnit) {
    let (fmu1, fmu2) = fmus();
    let spec = |name: &str, input: &str, output: &str| UnitSpec {
        instance_name: name.into(),
        inputs: vec![input.into()],
        outputs: vec![output.into()],
        input_derivatives: Some(2),
        ..UnitSpec::default()
    };
    (
        FmuUnit::new(fmu1, &spec("half1", "coupling", "m1.v")).unwrap(),
        FmuUnit::new(fmu2, &spec("half2", "m1_motion", "m1.f")).unwrap(),
    )
}

/// (max coupling error for t >= 1 s, |v1 - v1_monolithic| at T_END).
fn cosim(scheme: Scheme, degree: usize, step: f64) -> (f64, f64) {
    let (mut a, mut b) = halves();
    let log = run(&mut a, &mut b, &Settings::fixed(scheme, degree, step), T_END, |_| {}).unwrap();
    let coupling = log.iter().filter(|r| r.t >= 1.0).map(|r| r.error).fold(0.0, f64::max);
    let end = log.last().unwrap();
    assert!((end.t - T_END).abs() < 1e-9);
    (coupling, (end.outputs_1[0] - monolithic_v1()).abs())
}

#[test]
fn two_exported_fmus_couple_with_the_orders_of_their_extrapolation() {
    for scheme in [Scheme::GaussSeidel, Scheme::Jacobi] {
        for degree in 0..=2 {
            let (c1, g1) = cosim(scheme, degree, 0.004);
            let (c2, g2) = cosim(scheme, degree, 0.002);
            let slope = (c1 / c2).log2();
            let expect = degree as f64 + 1.0;
            assert!(
                (slope - expect).abs() < 0.25,
                "{scheme:?} degree {degree}: coupling-error slope {slope:.3} (errors {c1:e}, {c2:e})"
            );
            // The solution converges to the monolithic one at the same order: with the
            // input's second derivative passed to the FMU (with the first alone, degree 2
            // falls back to a global order 2).
            let global = (g1 / g2).log2();
            assert!(
                (global - expect).abs() < 0.3 && g2 < 1e-3,
                "{scheme:?} degree {degree}: global error {g1:e} -> {g2:e}, slope {global:.3}"
            );
        }
    }
}

/// `seatdyn cosim` with half1 as its exported FMU and half2 as its model file gives
/// the numbers of the file that runs both as models: the FMU path adds no error.
#[test]
fn a_cosim_file_mixing_an_exported_fmu_and_a_model_matches_the_models_alone() {
    use seatdyn::cosim::{load, run};
    let fmu = exported("half1", "cosim");
    let text = std::fs::read_to_string(examples().join("dual-mass.toml")).unwrap();
    let mixed = text.replacen(
        "kind = \"model\"\nfile = \"half1.toml\"",
        &format!("kind = \"fmu\"\nfile = \"{}\"\ninput_derivatives = 2", fmu.display()),
        1,
    );
    assert_ne!(mixed, text);
    let path = examples().join(format!(".test-mixed-{}.toml", std::process::id()));
    std::fs::write(&path, mixed).unwrap();
    let mut plan = load(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    std::fs::remove_file(&fmu).unwrap();
    assert_eq!(plan.info[0].kind, "fmu");
    let with_fmu = run(&mut plan, &mut |_, _| {}).unwrap();
    let mut models = load(&examples().join("dual-mass.toml")).unwrap();
    let alone = run(&mut models, &mut |_, _| {}).unwrap();
    assert_eq!(with_fmu.names, alone.names);
    let worst = with_fmu.data.iter().zip(&alone.data).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-12, "largest difference {worst:e}");
}

/// Step rejection through FMUs: with an error target, a step whose coupling error is
/// above twice the target is rolled back (fmi2GetFMUstate / fmi2SetFMUstate on both
/// FMUs) and taken again shorter. Steps are rejected, none accepted above the limit,
/// and the run still ends on the monolithic solution.
#[test]
fn fmus_roll_back_rejected_steps() {
    use seatdyn_cosim::{run_network, Link, Subsystem};
    let (mut a, mut b) = halves();
    let target = 2e-6;
    let settings = Settings {
        error_target: Some(target),
        min_step: 1e-5,
        max_step: 0.05,
        reject_above: Some(2.0),
        ..Settings::fixed(Scheme::GaussSeidel, 1, 0.05)
    };
    let links = [Link { from: (0, 0), to: (1, 0), gain: 1.0 }, Link { from: (1, 0), to: (0, 0), gain: 1.0 }];
    let mut worst: f64 = 0.0;
    let mut end = (0.0, 0.0);
    let mut units: [&mut dyn Subsystem; 2] = [&mut a, &mut b];
    let rejected = run_network(&mut units, &links, &[0, 1], &settings, T_END, |r| {
        if r.step > 1.0001e-5 {
            worst = worst.max(r.max_error());
        }
        end = (r.t, r.outputs[0][0]);
    })
    .unwrap();
    assert!(rejected > 0, "no step was rejected");
    assert!(worst <= 2.0 * target, "worst accepted coupling error {worst:e}");
    assert!((end.0 - T_END).abs() < 1e-12);
    assert!((end.1 - monolithic_v1()).abs() < 1e-3, "{} vs {}", end.1, monolithic_v1());
}
