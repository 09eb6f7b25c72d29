//! The full seat of study 2's outlook: a lumped suspension and occupant (a
//! seatdyn-model system) co-simulated with the FE cushion between seat pan and
//! occupant, against the monolithic lumped model whose cushion is the `hyperfoam`
//! column element (exact for the glued block with beta = 0).

use seatdyn_cosim::{Scheme, Settings};
use seatdyn_fe::mesh::block;
use seatdyn_fe::{Analysis, Cushion, Indenter, Support};
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use std::path::Path;

const SEAT: &str = r#"
[model]
gravity = 9.81
[nodes.base]
kind = "base"
[nodes.pan]
mass = 10.0
[nodes.occupant]
mass = 50.0
[elements.suspension]
type = "spring"
a = "pan"
b = "base"
k = 20000.0
[elements.suspension_damper]
type = "damper"
a = "pan"
b = "base"
c = 600.0
[excitations.vibration]
node = "base"
quantity = "displacement"
signal = "harmonic"
amplitude = 0.003
frequency = 2.0
[solver]
rtol = 1e-11
atol = 1e-14
[output]
fs = 256.0
duration = 1.0
"#;

/// The cushion as the column element (monolithic) ...
const COLUMN: &str = r#"
[elements.cushion]
type = "hyperfoam"
a = "occupant"
b = "pan"
area = 0.16
thickness = 0.08
mu1 = 7000.0
alpha1 = 4.0
mu2 = 1500.0
alpha2 = -2.0
g1 = 0.25
tau1 = 0.02
g2 = 0.15
tau2 = 0.2
"#;

/// The pan alone (the seat without its occupant), the cushion a force on it: the
/// constant `cushion_load` carries the occupant's weight, the input `cushion` what the
/// FE cushion adds.
fn pan_alone() -> String {
    let seat = SEAT.replace("[nodes.occupant]\nmass = 50.0\n", "");
    assert_ne!(seat, SEAT);
    format!(
        "{seat}[excitations.cushion_load]\nnode = \"pan\"\nquantity = \"force\"\nsignal = \"constant\"\nvalue = -490.5\n\
         [excitations.cushion]\nnode = \"pan\"\nquantity = \"force\"\nsignal = \"input\"\n"
    )
}

/// The full seat as the full-seat study couples it: the occupant rides on the FE
/// cushion's plate (seatdyn::rig::SeatedCushionUnit), the pan is a seatdyn model
/// stepped with a force input (seatdyn::cosim::units::ModelUnit), the two joined by the
/// network master. Reference: the monolithic model with the column element.
#[test]
fn the_seated_fe_cushion_on_a_stepped_pan_matches_the_monolithic_model() {
    use seatdyn::cosim::units::ModelUnit as SteppedModel;
    use seatdyn::rig::SeatedCushionUnit;
    use seatdyn::stepper::Stepper;
    use seatdyn_cosim::{run_network, Link, Subsystem};

    let (mass, weight) = (50.0, 50.0 * 9.81);
    let mono = Model::parse("seat.toml", &format!("{SEAT}{COLUMN}"), Path::new(".")).unwrap();
    let out = prepare(&mono, &RunOptions::default()).unwrap().run(&mut |_| {}).unwrap();
    let x_mono = out.channel("occupant.x").unwrap();

    let pan = Model::parse("pan.toml", &pan_alone(), Path::new(".")).unwrap();
    let mut stepper = Stepper::new(&pan).unwrap();
    let px = stepper.channels().0.iter().position(|c| c == "pan.x").unwrap();
    let origin = stepper.outputs()[px];
    let mut seat = SteppedModel::new(stepper, vec![0], vec![px]);
    let (foam, prony) = seatdyn_fe::testing::study_foam();
    let mut c =
        Cushion::new(&block(0.4, 0.4, 0.08, 0.1).unwrap(), foam, prony, Support::Glued, Analysis::QuasiStatic).unwrap();
    for k in 1..=6 {
        c.step(20.0, 0.0, Indenter::Force(weight * k.min(4) as f64 / 4.0)).unwrap();
    }
    let mut fe = SeatedCushionUnit::new(c, mass, weight, Some(origin), 4, 0.0);
    let links = [Link { from: (0, 0), to: (1, 0), gain: 1.0 }, Link { from: (1, 0), to: (0, 0), gain: 1.0 }];
    let mut occupant = vec![];
    let mut units: [&mut dyn Subsystem; 2] = [&mut seat, &mut fe];
    run_network(&mut units, &links, &[0, 1], &Settings::fixed(Scheme::GaussSeidel, 2, 1.0 / 1024.0), 1.0, |r| {
        occupant.push(r.outputs[1][1])
    })
    .unwrap();
    let amplitude = x_mono.iter().fold(0.0f64, |m, v| m.max((v - x_mono[0]).abs()));
    let mut worst: f64 = 0.0;
    for (i, x) in x_mono.iter().enumerate().skip(1) {
        worst = worst.max((occupant[4 * i - 1] - (x - x_mono[0])).abs());
    }
    // Measured 2.7e-6 of the motion: the Newmark plate against the ODE, and the coupling.
    assert!(worst < 1e-5 * amplitude, "largest difference {worst:e} m of {amplitude:e} m");
}

/// The same full seat written as a co-simulation file (`seatdyn cosim`): the pan a
/// model unit, the cushion a `fe-cushion` unit with the occupant on its plate, read from
/// a study-2 cushion file. Reference: the monolithic model with the column element.
#[test]
fn the_full_seat_as_a_cosim_file_matches_the_monolithic_model() {
    let dir = std::env::temp_dir().join(format!("seatdyn-full-seat-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("pan.toml"), pan_alone()).unwrap();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cushion = std::fs::read_to_string(repo.join("studies/cushion-dynamic-stiffness.toml"))
        .unwrap()
        .replace("element_size = 0.025", "element_size = 0.1")
        .replace("fe_substeps = 1", "fe_substeps = 4")
        // The column below carries the foam of seatdyn_fe::testing::study_foam, without
        // friction networks (those are checked against the FE in tests/foam_column.rs).
        .replace("mu = [8000.0, 200.0]", "mu = [7000.0, 1500.0]")
        .replace("alpha = [2.0, -1.0]", "alpha = [4.0, -2.0]")
        .replace("friction_modulus", "# friction_modulus")
        .replace("friction_yield", "# friction_yield");
    std::fs::write(dir.join("cushion.toml"), cushion).unwrap();
    let file = dir.join("seat.toml");
    std::fs::write(
        &file,
        "[cosim]\nduration = 1.0\nstep = 0.0009765625\nextrapolation = 2\n\
         [units.pan]\nkind = \"model\"\nfile = \"pan.toml\"\n\
         [units.cushion]\nkind = \"fe-cushion\"\nfile = \"cushion.toml\"\nseated_mass = 50.0\n\
         [[connections]]\nfrom = \"pan.pan.x\"\nto = \"cushion.platform\"\n\
         [[connections]]\nfrom = \"cushion.force\"\nto = \"pan.cushion\"\n\
         [output]\nchannels = [\"cushion.plate\"]\n",
    )
    .unwrap();
    let mut plan = seatdyn::cosim::load(&file).unwrap();
    assert_eq!(plan.connections[1].conversion, "same unit");
    let r = seatdyn::cosim::run(&mut plan, &mut |_, _| {}).unwrap();
    let plate = r.channel("cushion.plate").unwrap();

    let mono = Model::parse("seat.toml", &format!("{SEAT}{COLUMN}"), Path::new(".")).unwrap();
    let x_mono =
        prepare(&mono, &RunOptions::default()).unwrap().run(&mut |_| {}).unwrap().channel("occupant.x").unwrap();
    let amplitude = x_mono.iter().fold(0.0f64, |m, v| m.max((v - x_mono[0]).abs()));
    let worst = x_mono.iter().enumerate().map(|(i, x)| (plate[4 * i] - (x - x_mono[0])).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-5 * amplitude, "largest difference {worst:e} m of {amplitude:e} m");
    // An fe-cushion without its seated mass is refused at its table.
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&file, text.replace("seated_mass = 50.0\n", "")).unwrap();
    let e = seatdyn::cosim::load(&file).err().unwrap().message;
    assert!(e.contains("seated_mass"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
