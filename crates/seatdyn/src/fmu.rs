//! FMI 2.0 Co-Simulation export: how a seatdyn model appears as an FMU. The FMU's
//! variables (inputs, outputs and parameters, in value-reference order), its
//! `modelDescription.xml`, and the resources its binary reads back at instantiation
//! (`resources/model.toml`, the model file as given, and `resources/fmu.toml`, the
//! excitations made inputs and the parameter values set at export). The binary itself
//! is the `seatdyn-fmu` crate, which steps the model with [`crate::stepper::Stepper`].

use crate::failure::{bad, Failure};
use crate::provenance::Input;
use crate::report::escape;
use seatdyn_model::doc::Source;
use seatdyn_model::model::ExcitationSource;
use seatdyn_model::{Model, System};
use std::fmt::Write as _;
use std::path::Path;

/// The FMU's model identifier: the name of its shared library
/// (`binaries/linux64/seatdyn_fmu.so`) and of nothing else.
pub const MODEL_IDENTIFIER: &str = "seatdyn_fmu";

/// What a variable of the FMU is.
#[derive(Debug, Clone, PartialEq)]
pub enum Role {
    /// Input `k` of the stepper (an excitation declared or made `signal = "input"`).
    Input(usize),
    /// Output channel `k` (as `timeseries.csv` names and orders them).
    Output(usize),
    /// A parameter path of the model (`cushion.k3`), fixed after initialization.
    Parameter(String),
}

/// One scalar variable of the FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub role: Role,
    /// SI unit (`m/s^2`), when known.
    pub unit: Option<&'static str>,
    /// The start value of an input (0) or a parameter (the model's value).
    pub start: Option<f64>,
}

/// The FMU's variables in value-reference order: inputs, outputs, then parameters.
/// Names must be unique: a parameter path equal to a channel name is refused.
pub fn variables(model: &Model) -> Result<Vec<Variable>, Failure> {
    let mut vars = vec![];
    let inputs = model.excitations.iter().filter(|x| matches!(x.source, ExcitationSource::Input));
    for (k, x) in inputs.enumerate() {
        let unit = crate::stepper::quantity_unit(x.quantity);
        vars.push((x.name.clone(), Role::Input(k), Some(unit), Some(0.0)));
    }
    let system = System::new(model, vec![], vec![]);
    for (k, (n, u)) in system.channel_names().into_iter().zip(system.channel_units()).enumerate() {
        vars.push((n, Role::Output(k), Some(u), None));
    }
    for (path, value) in model.clone().param_list() {
        vars.push((path.clone(), Role::Parameter(path), None, Some(value)));
    }
    let mut seen = std::collections::BTreeSet::new();
    for (name, ..) in &vars {
        if !seen.insert(name.clone()) {
            return Err(bad(format!(
                "{}: two FMU variables would be named `{name}`: rename the node, element or excitation",
                model.file
            )));
        }
    }
    Ok(vars
        .into_iter()
        .enumerate()
        .map(|(i, (name, role, unit, start))| Variable { name, value_reference: i as u32, role, unit, start })
        .collect())
}

/// The text of `resources/fmu.toml`: the excitations made inputs and the parameter
/// values set at export (SI, whatever unit the model file uses), read back by [`load`].
pub fn config_text(inputs: &[String], parameters: &[(String, f64)]) -> String {
    let mut s = String::from("# Written by `seatdyn fmu`: read by the FMU when it is instantiated.\n[inputs]\n");
    for i in inputs {
        let _ = writeln!(s, "{i:?} = true");
    }
    s.push_str("\n[parameters]\n");
    for (p, v) in parameters {
        let _ = writeln!(s, "{p:?} = {v:e}");
    }
    s
}

/// The model an FMU's `resources` folder describes: `model.toml` with `fmu.toml`
/// applied (its inputs made inputs, its parameters set).
pub fn load(resources: &Path) -> Result<Model, Failure> {
    let mut model = Model::load(&resources.join("model.toml"))?;
    let config = resources.join("fmu.toml");
    let text = std::fs::read_to_string(&config).map_err(|e| bad(format!("{}: {e}", config.display())))?;
    apply_config(&mut model, &config.display().to_string(), &text)?;
    Ok(model)
}

/// Applies the text of an `fmu.toml` to `model`.
pub fn apply_config(model: &mut Model, file: &str, text: &str) -> Result<(), Failure> {
    let src = Source::parse(file, text)?;
    let root = src.root();
    if let Some(t) = root.table("inputs")? {
        for name in t.keys() {
            model.make_input(&name).map_err(|e| t.err(&name, e.message))?;
        }
    }
    if let Some(t) = root.table("parameters")? {
        for p in t.keys() {
            let v = t.req_number(&p, seatdyn_model::units::Dim::NONE)?.si;
            model.set_si(&p, v).map_err(|e| t.err(&p, e.message))?;
        }
    }
    root.finish(&["inputs", "parameters"])?;
    Ok(())
}

/// The FMU's GUID: a digest of the model text and the configuration, as
/// `{8-4-4-4-12}` hex digits. The binary computes it again from its resources and
/// refuses an importer that names another.
pub fn guid(model_text: &str, config_text: &str) -> String {
    let d = Input::data("fmu", format!("{model_text}\0{config_text}").as_bytes()).sha256;
    format!("{{{}-{}-{}-{}-{}}}", &d[0..8], &d[8..12], &d[12..16], &d[16..20], &d[20..32])
}

/// Exponents of kg, m and s of the SI units seatdyn's variables carry.
fn base_unit(unit: &str) -> Option<(i32, i32, i32)> {
    Some(match unit {
        "m" => (0, 1, 0),
        "m/s" => (0, 1, -1),
        "m/s^2" => (0, 1, -2),
        "N" => (1, 1, -2),
        "Pa" => (1, -1, -2),
        "m s" => (0, 1, 1),
        "s" => (0, 0, 1),
        _ => return None,
    })
}

/// `modelDescription.xml` of the FMU of `model` with these `vars` (FMI 2.0
/// Co-Simulation; `step` the default experiment's communication step, s).
pub fn model_description(model: &Model, vars: &[Variable], guid: &str, step: f64) -> String {
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{guid}\" description=\"seatdyn model {}\" generationTool=\"seatdyn {}\" generationDateAndTime=\"{}\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">",
        escape(&model.name),
        escape(&model.file),
        env!("CARGO_PKG_VERSION"),
        crate::provenance::utc(std::time::SystemTime::now()),
    );
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" needsExecutionTool=\"false\" canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"true\" maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"false\"/>"
    );
    let mut units: Vec<&str> = vars.iter().filter_map(|v| v.unit).collect();
    units.sort();
    units.dedup();
    x.push_str("  <UnitDefinitions>\n");
    for u in &units {
        let _ = write!(x, "    <Unit name=\"{}\">", escape(u));
        if let Some((kg, m, s)) = base_unit(u) {
            x.push_str("<BaseUnit");
            for (sym, e) in [("kg", kg), ("m", m), ("s", s)] {
                if e != 0 {
                    let _ = write!(x, " {sym}=\"{e}\"");
                }
            }
            x.push_str("/>");
        }
        x.push_str("</Unit>\n");
    }
    x.push_str("  </UnitDefinitions>\n");
    x.push_str("  <LogCategories>\n    <Category name=\"logStatusError\" description=\"Errors\"/>\n    <Category name=\"logStatusWarning\" description=\"Warnings\"/>\n    <Category name=\"logCalls\" description=\"Function calls\"/>\n  </LogCategories>\n");
    let _ = writeln!(x, "  <DefaultExperiment startTime=\"0\" stopTime=\"10\" stepSize=\"{step:e}\"/>");
    x.push_str("  <ModelVariables>\n");
    for v in vars {
        let (causality, variability, initial) = match v.role {
            Role::Input(_) => ("input", "continuous", None),
            Role::Output(_) => ("output", "continuous", Some("calculated")),
            Role::Parameter(_) => ("parameter", "fixed", Some("exact")),
        };
        let _ = write!(
            x,
            "    <ScalarVariable name=\"{}\" valueReference=\"{}\" causality=\"{causality}\" variability=\"{variability}\"",
            escape(&v.name),
            v.value_reference
        );
        if let Some(i) = initial {
            let _ = write!(x, " initial=\"{i}\"");
        }
        x.push_str("><Real");
        if let Some(s) = v.start {
            let _ = write!(x, " start=\"{s:e}\"");
        }
        if let Some(u) = v.unit {
            let _ = write!(x, " unit=\"{}\"", escape(u));
        }
        x.push_str("/></ScalarVariable>\n");
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let outputs: Vec<usize> =
        vars.iter().enumerate().filter(|(_, v)| matches!(v.role, Role::Output(_))).map(|(i, _)| i + 1).collect();
    for i in &outputs {
        let _ = writeln!(x, "      <Unknown index=\"{i}\"/>");
    }
    x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for i in &outputs {
        let _ = writeln!(x, "      <Unknown index=\"{i}\"/>");
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    x
}
