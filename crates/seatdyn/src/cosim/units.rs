//! The units a co-simulation file joins: a seatdyn model (advanced by
//! [`crate::stepper::Stepper`]; its inputs are the excitations declared
//! `signal = "input"`, its outputs the `timeseries.csv` channels), an imported FMI
//! 2.0 FMU, or study 2's FE cushion carrying a seated mass on its plate
//! ([`crate::rig::SeatedCushionUnit`]: input `platform`, m; outputs `force`, N, the
//! dynamic force on the platform, positive up, and `plate`, m, the seated mass's
//! displacement). Each names its variables with their units so that a connection's
//! unit conversion can be checked.

use crate::fe_rig::Setup;
use crate::rig::SeatedCushionUnit;
use crate::stepper::{Snapshot, Stepper};
use seatdyn_cosim::{input_rates, Subsystem};
use seatdyn_fmi::{Causality, Fmu, FmuUnit, Type, UnitSpec};

/// A variable a unit offers: its name and unit ("" when the unit is not declared).
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub unit: String,
}

/// What a unit offers before it is connected.
pub enum Candidate {
    Model(Box<Stepper>),
    Fmu(Fmu),
    /// The FE cushion of a study-2 file's setup with `mass` (kg) of weight `weight` (N)
    /// on its plate.
    SeatedCushion {
        setup: Box<Setup>,
        mass: f64,
        weight: f64,
    },
}

const CUSHION_OUTPUTS: [(&str, &str); 2] = [("force", "N"), ("plate", "m")];

impl Candidate {
    /// The inputs it offers.
    pub fn inputs(&self) -> Vec<Variable> {
        match self {
            Candidate::Model(s) => {
                s.ports().iter().map(|p| Variable { name: p.name.clone(), unit: p.unit().to_string() }).collect()
            }
            Candidate::Fmu(f) => real_variables(f, &[Causality::Input]),
            Candidate::SeatedCushion { .. } => vec![Variable { name: "platform".into(), unit: "m".into() }],
        }
    }

    /// The outputs it offers.
    pub fn outputs(&self) -> Vec<Variable> {
        match self {
            Candidate::Model(s) => {
                let (names, units) = s.channels();
                names.iter().zip(units).map(|(n, u)| Variable { name: n.clone(), unit: u.to_string() }).collect()
            }
            Candidate::Fmu(f) => real_variables(f, &[Causality::Output, Causality::Local]),
            Candidate::SeatedCushion { .. } => {
                CUSHION_OUTPUTS.iter().map(|(n, u)| Variable { name: n.to_string(), unit: u.to_string() }).collect()
            }
        }
    }
}

/// The seated cushion with a chosen subset of its outputs.
pub struct CushionPick {
    inner: SeatedCushionUnit,
    picks: Vec<usize>,
}

impl Subsystem for CushionPick {
    fn n_inputs(&self) -> usize {
        1
    }

    fn n_outputs(&self) -> usize {
        self.picks.len()
    }

    fn time(&self) -> f64 {
        self.inner.time()
    }

    fn outputs(&self, out: &mut [f64]) {
        let mut all = [0.0; 2];
        self.inner.outputs(&mut all);
        for (o, &p) in out.iter_mut().zip(&self.picks) {
            *o = all[p];
        }
    }

    fn advance(&mut self, h: f64, inputs: &dyn Fn(f64, &mut [f64])) -> Result<(), String> {
        self.inner.advance(h, inputs)
    }
}

fn real_variables(f: &Fmu, causality: &[Causality]) -> Vec<Variable> {
    f.description()
        .variables
        .iter()
        .filter(|v| v.kind == Type::Real && causality.contains(&v.causality))
        .map(|v| Variable { name: v.name.clone(), unit: v.unit.clone().unwrap_or_default() })
        .collect()
}

/// A model advanced step by step with chosen inputs and outputs. The inputs over a
/// step are passed with their first and second derivatives, so the model sees the
/// master's polynomial exactly.
pub struct ModelUnit {
    stepper: Stepper,
    ports: Vec<usize>,
    channels: Vec<usize>,
    last: Vec<f64>,
}

impl ModelUnit {
    /// `ports` index [`Stepper::ports`], `channels` its output channels.
    pub fn new(mut stepper: Stepper, ports: Vec<usize>, channels: Vec<usize>) -> ModelUnit {
        let all = stepper.outputs();
        let last = channels.iter().map(|&c| all[c]).collect();
        ModelUnit { stepper, ports, channels, last }
    }

    /// Integration statistics so far.
    pub fn stats(&self) -> &seatdyn_solve::Stats {
        &self.stepper.stats
    }
}

impl Subsystem for ModelUnit {
    fn n_inputs(&self) -> usize {
        self.ports.len()
    }

    fn n_outputs(&self) -> usize {
        self.channels.len()
    }

    fn time(&self) -> f64 {
        self.stepper.time()
    }

    fn outputs(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.last);
    }

    fn advance(&mut self, h: f64, inputs: &dyn Fn(f64, &mut [f64])) -> Result<(), String> {
        let (u0, d1, d2) = input_rates(inputs, self.stepper.time(), h, self.ports.len());
        for (i, &p) in self.ports.iter().enumerate() {
            self.stepper.set_input(p, u0[i], &[d1[i], d2[i]]).map_err(|f| f.message)?;
        }
        self.stepper.step(h).map_err(|f| f.message)?;
        let all = self.stepper.outputs();
        for (o, &c) in self.last.iter_mut().zip(&self.channels) {
            *o = all[c];
        }
        Ok(())
    }

    fn save(&mut self) -> Option<Box<dyn std::any::Any>> {
        Some(Box::new((self.stepper.snapshot(), self.last.clone())))
    }

    fn restore(&mut self, saved: &dyn std::any::Any) -> Result<(), String> {
        let (snap, last) = saved.downcast_ref::<(Snapshot, Vec<f64>)>().ok_or("a state of another unit")?;
        self.stepper.restore(snap).map_err(|f| f.message)?;
        self.last.clone_from(last);
        Ok(())
    }
}

/// A connected unit.
pub enum Unit {
    Model(Box<ModelUnit>),
    Fmu(Box<FmuUnit>),
    Cushion(Box<CushionPick>),
}

impl Unit {
    /// Connects a candidate: `inputs` and `outputs` index its [`Candidate::inputs`]
    /// and [`Candidate::outputs`].
    pub fn connect(
        candidate: Candidate,
        name: &str,
        inputs: &[usize],
        outputs: &[usize],
        fmu_start: &[(String, String)],
        input_derivatives: Option<usize>,
    ) -> Result<Unit, String> {
        match candidate {
            Candidate::Model(stepper) => {
                Ok(Unit::Model(Box::new(ModelUnit::new(*stepper, inputs.to_vec(), outputs.to_vec()))))
            }
            Candidate::Fmu(fmu) => {
                let (ins, outs) = (
                    real_variables(&fmu, &[Causality::Input]),
                    real_variables(&fmu, &[Causality::Output, Causality::Local]),
                );
                let spec = UnitSpec {
                    instance_name: name.to_string(),
                    inputs: inputs.iter().map(|&i| ins[i].name.clone()).collect(),
                    outputs: outputs.iter().map(|&o| outs[o].name.clone()).collect(),
                    start_values: fmu_start.to_vec(),
                    input_derivatives,
                    ..UnitSpec::default()
                };
                FmuUnit::new(&fmu, &spec).map(|u| Unit::Fmu(Box::new(u))).map_err(|e| e.to_string())
            }
            Candidate::SeatedCushion { setup, mass, weight } => {
                if inputs.is_empty() {
                    return Err("its input `platform` is not connected".into());
                }
                let cushion = setup.preloaded(weight)?;
                let inner = SeatedCushionUnit::new(cushion, mass, weight, None, setup.fe_substeps, 0.0);
                Ok(Unit::Cushion(Box::new(CushionPick { inner, picks: outputs.to_vec() })))
            }
        }
    }

    pub fn as_subsystem(&mut self) -> &mut dyn Subsystem {
        match self {
            Unit::Model(m) => m.as_mut(),
            Unit::Fmu(f) => f.as_mut(),
            Unit::Cushion(c) => c.as_mut(),
        }
    }
}
