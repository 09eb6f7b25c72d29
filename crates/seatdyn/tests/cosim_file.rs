//! Co-simulation files (`seatdyn cosim`). Reference: the dual mass oscillator in one
//! model (examples/cosim/dual-mass/mono.toml) run by `simulate`; the co-simulation of
//! its two halves must converge to it with the communication step. And bad files are
//! refused at their file:line:field.

use seatdyn::cosim::{load, run};
use seatdyn::model::simulate::{prepare, RunOptions};
use seatdyn::model::Model;
use std::path::{Path, PathBuf};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cosim/dual-mass")
}

/// The bundled example with its `[cosim]` step replaced, written beside the halves.
fn example_with(tag: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(examples().join("dual-mass.toml")).unwrap();
    let path = examples().join(format!(".test-{tag}-{}.toml", std::process::id()));
    std::fs::write(&path, edit(text)).unwrap();
    path
}

fn monolithic(channel: &str, t_end: f64) -> f64 {
    let model = Model::load(&examples().join("mono.toml")).unwrap();
    let mut prep = prepare(&model, &RunOptions { duration: Some(t_end + 0.5), ..RunOptions::default() }).unwrap();
    prep.run(&mut |_| {}).unwrap().channel(channel).unwrap()[(t_end * 100.0).round() as usize]
}

#[test]
fn the_split_dual_mass_converges_to_the_monolithic_model() {
    let v1 = monolithic("m1.v", 8.0);
    let x2 = monolithic("m2.x", 8.0);
    let mut errors = vec![];
    for step in ["0.004", "0.002"] {
        let path = example_with(&format!("step{step}"), |t| t.replace("step = 0.002", &format!("step = {step}")));
        let mut plan = load(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        let r = run(&mut plan, &mut |_, _| {}).unwrap();
        assert_eq!(*r.t.last().unwrap(), 8.0);
        let end = |c: &str| *r.channel(c).unwrap().last().unwrap();
        errors.push(((end("half1.m1.v") - v1).abs(), (end("half2.m2.x") - x2).abs()));
        // The force half2 reports on m1 is what half1 received (Gauss-Seidel: half1
        // advanced first, so that link was extrapolated and has an error; the other
        // was interpolated).
        assert_eq!(r.stats[0].steps, 0);
        assert!(r.stats[1].steps == r.steps && r.stats[1].max > 0.0);
    }
    let (e1, e2) = (errors[0], errors[1]);
    assert!(e2.0 < 1e-6 && e2.1 < 1e-6, "{errors:?}");
    // Global order 3 for quadratic extrapolation with input derivatives passed.
    assert!((e1.0 / e2.0).log2() > 2.5, "{errors:?}");
}

#[test]
fn a_jacobi_run_and_a_reversed_order_also_converge() {
    let v1 = monolithic("m1.v", 8.0);
    for (tag, edit) in
        [("jacobi", "scheme = \"jacobi\""), ("reversed", "scheme = \"gauss-seidel\"\norder = [\"half2\", \"half1\"]")]
    {
        let path = example_with(tag, |t| t.replace("scheme = \"gauss-seidel\"", edit));
        let mut plan = load(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        let r = run(&mut plan, &mut |_, _| {}).unwrap();
        let end = *r.channel("half1.m1.v").unwrap().last().unwrap();
        assert!((end - v1).abs() < 1e-5, "{tag}: {end} vs {v1}");
    }
}

/// Each bad file gives an error naming the file, the line and the field.
#[test]
fn bad_files_are_refused_at_their_line() {
    let cases: &[(&str, &str, &str, &str)] = &[
        ("scheme = \"gauss-seidel\"", "scheme = \"newton\"", ":10:", "expected gauss-seidel or jacobi"),
        ("extrapolation = 2", "extrapolation = 3", ":11:", "expected 0, 1 or 2"),
        ("duration = 8.0", "duration = -1.0", ":8:", "expected a time > 0 s"),
        ("step = 0.002", "step = 1e-300", ":9:", "communication steps"),
        ("to = \"half2.m1_motion\"", "to = \"half2.nothing\"", ":23:", "has no input `nothing` (inputs: m1_motion)"),
        ("from = \"half1.m1.v\"", "from = \"half3.m1.v\"", ":22:", "no unit `half3` (units: half1, half2)"),
        ("from = \"half1.m1.v\"", "from = \"half1.m1.x\"", ":23:", "different quantities"),
        ("to = \"half1.coupling\"", "to = \"half2.m1_motion\"", ":27:", "driven by connection 0 already"),
        (
            "kind = \"model\"\nfile = \"half1.toml\"",
            "kind = \"solver\"\nfile = \"half1.toml\"",
            ":14:",
            "expected model, fmu or fe-cushion",
        ),
        ("file = \"half2.toml\"", "file = \"missing.toml\"", ":19:", "missing.toml"),
        ("channels = [", "chanels = [", ":30:", "unknown field `chanels`"),
    ];
    for (from, to, line, expect) in cases {
        let path = example_with("bad", |t| {
            assert!(t.contains(from), "{from}");
            t.replacen(from, to, 1)
        });
        let e = match load(&path) {
            Ok(_) => panic!("{to}: accepted"),
            Err(e) => e,
        };
        std::fs::remove_file(&path).unwrap();
        let m = e.message;
        assert!(m.contains(".toml") && m.contains(line) && m.contains(expect), "{to}: {m}");
        assert_eq!(e.code, 2, "{m}");
    }
}

#[test]
fn a_unit_conversion_is_applied_and_an_explicit_gain_wins() {
    // The force in kN through a gain: half1 then sees a thousandth of the force, and
    // the run differs from the converged one.
    let path = example_with("gain", |t| t.replace("to = \"half1.coupling\"", "to = \"half1.coupling\"\ngain = 0.001"));
    let mut plan = load(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(plan.connections[1].gain, 0.001);
    assert_eq!(plan.connections[1].conversion, "given");
    assert_eq!(plan.connections[0].conversion, "same unit");
    let r = run(&mut plan, &mut |_, _| {}).unwrap();
    let end = *r.channel("half1.m1.v").unwrap().last().unwrap();
    assert!((end - monolithic("m1.v", 8.0)).abs() > 1e-3);
}

#[test]
fn an_error_target_adapts_the_step_and_rejects_steps_above_its_limit() {
    let path = example_with("adaptive", |t| {
        t.replace("extrapolation = 2", "extrapolation = 1\nerror_target = 1e-6\nmin_step = 1e-5\nreject_above = 2.0")
    });
    let mut plan = load(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    let r = run(&mut plan, &mut |_, _| {}).unwrap();
    assert!(
        r.rejected > 0 && r.max_step > 1.5 * r.min_step,
        "{} rejected, steps {} .. {}",
        r.rejected,
        r.min_step,
        r.max_step
    );
    let worst = r.errors[1].iter().copied().fold(0.0, f64::max);
    assert!(worst <= 2e-6, "{worst:e}");
    assert_eq!(*r.t.last().unwrap(), 8.0);
}
