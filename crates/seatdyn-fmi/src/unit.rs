//! An FMU instance as a co-simulation unit of seatdyn's master
//! ([`seatdyn_cosim::Subsystem`]): Real inputs and outputs chosen by name, parameters
//! and start values set before initialization.
//!
//! Over a communication step from `t` the master's input polynomial (its extrapolation
//! or interpolation, degree <= 2) is passed as the value at `t` and, when the FMU can
//! interpolate inputs, its first and second derivatives at `t`
//! (`fmi2SetRealInputDerivatives`), taken exactly from the polynomial's values at `t`,
//! `t + h/2` and `t + h`. After the step the inputs are set to their values at `t + h`,
//! so that direct feed-through outputs see the end of the step.

use crate::description::{Causality, Type, Variability, Variable};
use crate::instance::{FmiError, Fmu, FmuState, Instance, Step, Value};
use seatdyn_cosim::{input_rates, Subsystem};

/// How to instantiate and connect one FMU.
#[derive(Debug, Clone, Default)]
pub struct UnitSpec {
    /// The instance name passed to `fmi2Instantiate`.
    pub instance_name: String,
    /// Real inputs, in the order the master passes them.
    pub inputs: Vec<String>,
    /// Real outputs (causality output or local), in the order the master reads them.
    pub outputs: Vec<String>,
    /// Values set before initialization (parameters and start values), by name.
    pub start_values: Vec<(String, String)>,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// The FMU's internal tolerance (`fmi2SetupExperiment`), if any.
    pub tolerance: Option<f64>,
    /// Orders of input derivatives to pass (0, 1 or 2); `None`: 1 when the FMU can
    /// interpolate inputs, else 0.
    pub input_derivatives: Option<usize>,
}

/// Parses `text` as a value of `var`'s type (booleans as true/false or 1/0).
pub fn parse_value(var: &Variable, text: &str) -> Result<Value, String> {
    let t = text.trim();
    let bad = || format!("`{}` = \"{text}\": expected a {} value", var.name, var.kind);
    Ok(match var.kind {
        Type::Real => Value::Real(t.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(bad)?),
        Type::Integer | Type::Enumeration => Value::Integer(t.parse::<i32>().map_err(|_| bad())?),
        Type::Boolean => Value::Boolean(match t {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(bad()),
        }),
        Type::String => Value::String(text.to_string()),
    })
}

/// A running FMU instance with its connections.
pub struct FmuUnit {
    instance: Instance,
    inputs: Vec<u32>,
    outputs: Vec<u32>,
    t: f64,
    derivatives: usize,
    last_outputs: Vec<f64>,
    /// The state a master's step rejection returns to (one slot, reused).
    rollback: Option<FmuState>,
}

impl FmuUnit {
    /// Instantiates `fmu`, sets the start values, initialises it and reads its
    /// initial outputs.
    pub fn new(fmu: &Fmu, spec: &UnitSpec) -> Result<FmuUnit, FmiError> {
        let usage = |message: String| FmiError::Usage { fmu: fmu.file().display().to_string(), message };
        let real = |name: &str, want: &[Causality], role: &str| -> Result<u32, FmiError> {
            let v = fmu.variable(name)?;
            if v.kind != Type::Real {
                return Err(usage(format!("{role} `{name}` is {}; a co-simulation connection needs a Real", v.kind)));
            }
            if !want.contains(&v.causality) {
                return Err(usage(format!(
                    "`{name}` (modelDescription.xml line {}) has causality {:?}; an {role} needs {}",
                    v.line,
                    v.causality,
                    want.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>().join(" or ")
                )));
            }
            Ok(v.value_reference)
        };
        let inputs =
            spec.inputs.iter().map(|n| real(n, &[Causality::Input], "input")).collect::<Result<Vec<_>, _>>()?;
        let outputs = spec
            .outputs
            .iter()
            .map(|n| real(n, &[Causality::Output, Causality::Local], "output"))
            .collect::<Result<Vec<_>, _>>()?;
        let cs = fmu.description().co_simulation.as_ref().expect("checked at load");
        let derivatives = match spec.input_derivatives {
            None => usize::from(cs.can_interpolate_inputs),
            Some(d) if d > 2 => return Err(usage(format!("input derivatives of order {d}: at most 2 are passed"))),
            Some(d) if d > 0 && !cs.can_interpolate_inputs => {
                return Err(usage("input derivatives asked for, but the FMU cannot interpolate inputs".into()))
            }
            Some(d) => d,
        };
        let mut starts = Vec::new();
        for (name, text) in &spec.start_values {
            let v = fmu.variable(name)?;
            if v.variability == Variability::Constant || matches!(v.causality, Causality::CalculatedParameter) {
                return Err(usage(format!("`{name}` is {:?} {:?}: it cannot be set", v.variability, v.causality)));
            }
            starts.push((v.clone(), parse_value(v, text).map_err(usage)?));
        }
        let name = if spec.instance_name.is_empty() { &fmu.description().model_name } else { &spec.instance_name };
        let mut instance = Instance::new(fmu, name)?;
        for (v, value) in &starts {
            instance.set(v, value)?;
        }
        instance.enter_initialization(spec.start_time, spec.stop_time, spec.tolerance)?;
        instance.exit_initialization()?;
        let mut unit = FmuUnit {
            instance,
            last_outputs: vec![0.0; outputs.len()],
            inputs,
            outputs,
            t: spec.start_time,
            derivatives,
            rollback: None,
        };
        unit.read_outputs()?;
        Ok(unit)
    }

    fn read_outputs(&mut self) -> Result<(), FmiError> {
        self.instance.get_real(&self.outputs, &mut self.last_outputs)
    }

    /// The instance, for values beyond the connected ones.
    pub fn instance(&mut self) -> &mut Instance {
        &mut self.instance
    }

    /// Saves the state (with the unit's time) to roll a step back.
    pub fn save(&mut self) -> Result<(FmuState, f64), FmiError> {
        Ok((self.instance.get_state()?, self.t))
    }

    /// Returns to a [`FmuUnit::save`]d state.
    pub fn restore(&mut self, saved: &(FmuState, f64)) -> Result<(), FmiError> {
        self.instance.set_state(&saved.0)?;
        self.t = saved.1;
        self.read_outputs()
    }

    fn step(&mut self, h: f64, inputs: &dyn Fn(f64, &mut [f64])) -> Result<(), FmiError> {
        let n = self.inputs.len();
        let t = self.t;
        let (u0, d1, d2) = input_rates(inputs, t, h, n);
        self.instance.set_real(&self.inputs, &u0)?;
        if n > 0 && self.derivatives > 0 {
            self.instance.set_real_input_derivatives(&self.inputs, 1, &d1)?;
            if self.derivatives > 1 {
                self.instance.set_real_input_derivatives(&self.inputs, 2, &d2)?;
            }
        }
        if let Step::Discarded { terminated, reached, log } = self.instance.do_step(t, h)? {
            let why = if terminated { "the FMU ended the simulation" } else { "the FMU discarded the step" };
            return Err(FmiError::Usage {
                fmu: self.instance.fmu().file().display().to_string(),
                message: format!("{why} at t = {reached} s (step from {t} s by {h} s){log}"),
            });
        }
        self.t = t + h;
        if n > 0 {
            let mut u1 = vec![0.0; n];
            inputs(self.t, &mut u1);
            self.instance.set_real(&self.inputs, &u1)?;
        }
        self.read_outputs()
    }
}

impl Subsystem for FmuUnit {
    fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn outputs(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.last_outputs);
    }

    fn advance(&mut self, h: f64, inputs: &dyn Fn(f64, &mut [f64])) -> Result<(), String> {
        self.step(h, inputs).map_err(|e| e.to_string())
    }

    /// The FMU's state in the unit's one rollback slot, when the FMU can save it.
    fn save(&mut self) -> Option<Box<dyn std::any::Any>> {
        let cs = self.instance.fmu().description().co_simulation.as_ref()?;
        if !cs.can_get_and_set_state {
            return None;
        }
        let saved = match self.rollback.take() {
            Some(mut s) => self.instance.update_state(&mut s).map(|_| s),
            None => self.instance.get_state(),
        };
        self.rollback = Some(saved.ok()?);
        Some(Box::new((self.t, self.last_outputs.clone())))
    }

    fn restore(&mut self, saved: &dyn std::any::Any) -> Result<(), String> {
        let (t, outputs) = saved.downcast_ref::<(f64, Vec<f64>)>().ok_or("a state of another unit")?;
        let state = self.rollback.as_ref().ok_or("no saved state")?;
        self.instance.set_state(state).map_err(|e| e.to_string())?;
        self.t = *t;
        self.last_outputs.clone_from(outputs);
        Ok(())
    }
}

impl Drop for FmuUnit {
    fn drop(&mut self) {
        if let Some(s) = self.rollback.take() {
            let _ = self.instance.free_state(s);
        }
    }
}
