//! The cost of the FMI layer: study 1's seat (models/suspension-seat.toml, its floor
//! acceleration made an input) driven at 1/256 s communication steps for 60 s with the
//! same input samples, (a) through the library's stepper directly and (b) as the
//! exported FMU (`seatdyn fmu`) loaded by seatdyn's importer (fmi2SetReal, fmi2DoStep,
//! fmi2GetReal of every output each step). The difference per step is what the FMU
//! adds beyond the integration. Best of five; prints `name seconds_per_step`.
//!
//! usage: fmu_bench MODEL FMU

use seatdyn::model::Model;
use seatdyn::stepper::Stepper;
use seatdyn_fmi::{Causality, Fmu, Instance};
use std::time::Instant;

const FS: f64 = 256.0;
const DURATION: f64 = 60.0;

/// A deterministic multisine floor acceleration (0.5-25 Hz, about 1 m/s^2 r.m.s.).
fn input(t: f64) -> f64 {
    (1..=20).map(|k| (2.0 * std::f64::consts::PI * 1.23 * k as f64 * t + k as f64).sin() * 0.32).sum()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (model_path, fmu_path) = (&args[1], &args[2]);
    let n = (DURATION * FS) as usize;
    let h = 1.0 / FS;
    let u: Vec<f64> = (0..n).map(|k| input(k as f64 * h)).collect();

    let mut model = Model::load(model_path.as_ref()).expect("model");
    model.make_input("floor").expect("floor input");
    let mut best_direct = f64::INFINITY;
    let mut check_direct = 0.0;
    for _ in 0..5 {
        let mut s = Stepper::new(&model).expect("stepper");
        let t0 = Instant::now();
        for &uk in &u {
            s.set_input(0, uk, &[]).expect("input");
            s.step(h).expect("step");
            check_direct += s.outputs()[0];
        }
        best_direct = best_direct.min(t0.elapsed().as_secs_f64());
    }

    let fmu = Fmu::load(fmu_path.as_ref()).expect("fmu");
    let md = fmu.description();
    let input_vr = md.variable("floor").expect("input floor").value_reference;
    let outputs: Vec<u32> =
        md.variables.iter().filter(|v| v.causality == Causality::Output).map(|v| v.value_reference).collect();
    let mut y = vec![0.0; outputs.len()];
    let mut best_fmu = f64::INFINITY;
    let mut check_fmu = 0.0;
    for k in 0..5 {
        let mut i = Instance::new(&fmu, &format!("bench{k}")).expect("instance");
        i.enter_initialization(0.0, None, None).expect("init");
        i.exit_initialization().expect("init");
        let t0 = Instant::now();
        for (j, &uk) in u.iter().enumerate() {
            i.set_real(&[input_vr], &[uk]).expect("input");
            i.do_step(j as f64 * h, h).expect("step");
            i.get_real(&outputs, &mut y).expect("outputs");
            check_fmu += y[0];
        }
        best_fmu = best_fmu.min(t0.elapsed().as_secs_f64());
    }
    let (a, b) = (best_direct / n as f64, best_fmu / n as f64);
    println!("stepper_per_step {a:.3e}  ({n} steps of 1/256 s, the library directly)");
    println!(
        "fmu_per_step {b:.3e}  (the exported FMU through seatdyn's importer, {} outputs read a step)",
        outputs.len()
    );
    println!("fmi_overhead_per_step {:.3e}  (fmu - stepper; goal: under 5e-6 s)", b - a);
    println!("same_numbers {}", (check_direct - check_fmu).abs() <= 1e-9 * check_direct.abs().max(1.0));
}
