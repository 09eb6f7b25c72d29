//! `modelDescription.xml` of an FMI 2.0 FMU: what the importer needs of it (the
//! Co-Simulation capabilities, the scalar variables with their types, units and start
//! values, the default experiment). Errors name the line and the attribute.

use std::collections::HashMap;
use std::fmt;

/// What a model description lacks or gets wrong, at a line of the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("modelDescription.xml:{line}: {message}")]
pub struct DescriptionError {
    pub line: u32,
    pub message: String,
}

/// A variable's causality (FMI 2.0, section 2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// A variable's variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// A variable's base type (an enumeration is exchanged as an integer).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl fmt::Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Type::Real => "Real",
            Type::Integer => "Integer",
            Type::Boolean => "Boolean",
            Type::String => "String",
            Type::Enumeration => "Enumeration",
        })
    }
}

/// One `ScalarVariable`.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub kind: Type,
    /// The start value as written (parsed by the setter for the type).
    pub start: Option<String>,
    /// The unit, from the variable or its declared type (Real only).
    pub unit: Option<String>,
    pub description: Option<String>,
    /// The line of the file that declares it.
    pub line: u32,
}

/// The `CoSimulation` element's capability flags.
#[derive(Debug, Clone, PartialEq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub can_handle_variable_step: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_get_and_set_state: bool,
    pub can_serialize_state: bool,
    pub needs_execution_tool: bool,
    pub only_once_per_process: bool,
}

/// `DefaultExperiment`, each field as given.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// The parts of a model description the importer uses.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub generation_tool: Option<String>,
    /// `None` if the FMU offers Model Exchange only.
    pub co_simulation: Option<CoSimulation>,
    pub default_experiment: DefaultExperiment,
    pub variables: Vec<Variable>,
    pub log_categories: Vec<String>,
}

/// The child elements of `n` called `tag`.
fn children<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Vec<roxmltree::Node<'a, 'i>> {
    n.children().filter(|c| c.is_element() && c.tag_name().name() == tag).collect()
}

impl ModelDescription {
    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Reads a model description from its text.
    pub fn parse(text: &str) -> Result<ModelDescription, DescriptionError> {
        let doc = roxmltree::Document::parse(text)
            .map_err(|e| DescriptionError { line: e.pos().row, message: format!("not well-formed XML: {e}") })?;
        let root = doc.root_element();
        let at = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row;
        let err = |n: roxmltree::Node, message: String| DescriptionError { line: at(n), message };
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(err(
                root,
                format!("root element <{}>: expected <fmiModelDescription>", root.tag_name().name()),
            ));
        }
        let required = |n: roxmltree::Node, a: &str| {
            n.attribute(a)
                .map(str::to_string)
                .ok_or_else(|| err(n, format!("<{}> has no `{a}` attribute", n.tag_name().name())))
        };
        let fmi_version = required(root, "fmiVersion")?;
        if !fmi_version.starts_with("2.") {
            return Err(err(root, format!("fmiVersion = \"{fmi_version}\": this importer reads FMI 2.0")));
        }
        let flag = |n: roxmltree::Node, a: &str| -> Result<bool, DescriptionError> {
            match n.attribute(a) {
                None | Some("false") => Ok(false),
                Some("true") => Ok(true),
                Some(v) => Err(err(n, format!("`{a}` = \"{v}\": expected true or false"))),
            }
        };
        let real = |n: roxmltree::Node, a: &str| -> Result<Option<f64>, DescriptionError> {
            n.attribute(a)
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| err(n, format!("`{a}` = \"{v}\": expected a finite number")))
                })
                .transpose()
        };

        let co_simulation = match children(root, "CoSimulation").first() {
            None => None,
            Some(&cs) => Some(CoSimulation {
                model_identifier: required(cs, "modelIdentifier")?,
                can_handle_variable_step: flag(cs, "canHandleVariableCommunicationStepSize")?,
                can_interpolate_inputs: flag(cs, "canInterpolateInputs")?,
                max_output_derivative_order: match cs.attribute("maxOutputDerivativeOrder") {
                    None => 0,
                    Some(v) => v
                        .trim()
                        .parse()
                        .map_err(|_| err(cs, format!("`maxOutputDerivativeOrder` = \"{v}\": expected a count")))?,
                },
                can_get_and_set_state: flag(cs, "canGetAndSetFMUstate")?,
                can_serialize_state: flag(cs, "canSerializeFMUstate")?,
                needs_execution_tool: flag(cs, "needsExecutionTool")?,
                only_once_per_process: flag(cs, "canBeInstantiatedOnlyOncePerProcess")?,
            }),
        };
        let default_experiment = match children(root, "DefaultExperiment").first() {
            None => DefaultExperiment::default(),
            Some(&d) => DefaultExperiment {
                start_time: real(d, "startTime")?,
                stop_time: real(d, "stopTime")?,
                tolerance: real(d, "tolerance")?,
                step_size: real(d, "stepSize")?,
            },
        };
        // Declared types: name -> unit of a Real simple type.
        let mut declared: HashMap<String, Option<String>> = HashMap::new();
        for td in children(root, "TypeDefinitions") {
            for st in children(td, "SimpleType") {
                let name = required(st, "name")?;
                let unit = children(st, "Real").first().and_then(|r| r.attribute("unit")).map(str::to_string);
                declared.insert(name, unit);
            }
        }
        let log_categories = children(root, "LogCategories")
            .into_iter()
            .flat_map(|lc| children(lc, "Category"))
            .map(|c| required(c, "name"))
            .collect::<Result<Vec<_>, _>>()?;

        let mut variables = Vec::new();
        let mut seen: HashMap<String, u32> = HashMap::new();
        for mv in children(root, "ModelVariables") {
            for sv in children(mv, "ScalarVariable") {
                let name = required(sv, "name")?;
                if let Some(first) = seen.insert(name.clone(), at(sv)) {
                    return Err(err(sv, format!("variable `{name}` is declared twice (first on line {first})")));
                }
                let vr = required(sv, "valueReference")?;
                let value_reference = vr.trim().parse::<u32>().map_err(|_| {
                    err(sv, format!("`{name}`: valueReference = \"{vr}\": expected an unsigned integer"))
                })?;
                let causality = match sv.attribute("causality").unwrap_or("local") {
                    "parameter" => Causality::Parameter,
                    "calculatedParameter" => Causality::CalculatedParameter,
                    "input" => Causality::Input,
                    "output" => Causality::Output,
                    "local" => Causality::Local,
                    "independent" => Causality::Independent,
                    c => return Err(err(sv, format!("`{name}`: causality = \"{c}\" is not an FMI 2.0 causality"))),
                };
                let variability = match sv.attribute("variability").unwrap_or("continuous") {
                    "constant" => Variability::Constant,
                    "fixed" => Variability::Fixed,
                    "tunable" => Variability::Tunable,
                    "discrete" => Variability::Discrete,
                    "continuous" => Variability::Continuous,
                    v => return Err(err(sv, format!("`{name}`: variability = \"{v}\" is not an FMI 2.0 variability"))),
                };
                let typed = sv
                    .children()
                    .find(|c| c.is_element())
                    .ok_or_else(|| err(sv, format!("`{name}` has no type element (<Real/>, <Integer/>, ...)")))?;
                let kind = match typed.tag_name().name() {
                    "Real" => Type::Real,
                    "Integer" => Type::Integer,
                    "Boolean" => Type::Boolean,
                    "String" => Type::String,
                    "Enumeration" => Type::Enumeration,
                    t => return Err(err(typed, format!("`{name}`: type <{t}> is not an FMI 2.0 type"))),
                };
                let unit = typed
                    .attribute("unit")
                    .map(str::to_string)
                    .or_else(|| typed.attribute("declaredType").and_then(|d| declared.get(d).cloned().flatten()));
                variables.push(Variable {
                    name,
                    value_reference,
                    causality,
                    variability,
                    kind,
                    start: typed.attribute("start").map(str::to_string),
                    unit,
                    description: sv.attribute("description").map(str::to_string),
                    line: at(sv),
                });
            }
        }
        Ok(ModelDescription {
            fmi_version,
            model_name: required(root, "modelName")?,
            guid: required(root, "guid")?,
            generation_tool: root.attribute("generationTool").map(str::to_string),
            co_simulation,
            default_experiment,
            variables,
            log_categories,
        })
    }
}
