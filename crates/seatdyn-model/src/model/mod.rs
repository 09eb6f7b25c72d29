//! The model: nodes, connectors, excitations and run settings, read from a TOML file.
//!
//! ```toml
//! [model]
//! name = "SDOF"
//! gravity = 9.81            # m/s^2, acts downwards on every mass
//! [nodes.base]
//! kind = "base"             # prescribed motion (an excitation drives it)
//! [nodes.seat]
//! mass = 70.0               # kg
//! [elements.cushion]
//! type = "polynomial"
//! a = "seat"                # upper node
//! b = "base"                # lower node
//! k1 = 100.04
//! k3 = { value = -8.25513, unit = "kN/m^3" }
//! [excitations.floor]
//! node = "base"
//! quantity = "acceleration"
//! signal = "random"
//! rms = 1.0
//! ```
//!
//! Every number is addressable by a dotted path `<name>.<field>` (`cushion.k3`,
//! `seat.mass`, `floor.rms`, `model.gravity`, `solver.rtol`).

mod excitations;
mod laws;

use crate::doc::{Reader, Source};
use crate::elements::{ColumnFriction, FoamColumn, FrictionModel, Law, PowerLaw};
use crate::error::ModelError;
use crate::ogden::OgdenConvention;
use crate::road::{Road, VehicleRef};
use crate::units::Dim;
use excitations::{parse_excitation, signal_fields};
use laws::{law_fields, parse_law};
use seatdyn_signal::fdint::Band;
use seatdyn_signal::interp::Interpolation;
use seatdyn_signal::standard::Iso7096;
use seatdyn_signal::{Quantity, Signal};
use seatdyn_solve::Method;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a node is.
#[derive(Debug, Clone, PartialEq)]
pub enum NodeKind {
    /// A body of this mass, kg.
    Mass(f64),
    /// A moving base whose motion an excitation prescribes (at rest if none does).
    Base,
    /// Fixed ground.
    Fixed,
}

#[derive(Debug, Clone)]
pub struct Node {
    pub name: String,
    pub kind: NodeKind,
    /// Constant external force, N, positive up (a preload).
    pub preload: f64,
}

#[derive(Debug, Clone)]
pub struct Element {
    pub name: String,
    pub a: usize,
    pub b: usize,
    pub law: Law,
}

/// Where an excitation's signal comes from.
#[derive(Debug, Clone)]
pub enum ExcitationSource {
    Generated(Signal),
    /// An ISO 8608 road, resolved into its signal when a run is prepared
    /// ([`crate::vehicle::road_signal`]).
    Road(Road),
    /// A CSV record, loaded when the run starts (`file` may come from `--input`).
    Record {
        file: Option<PathBuf>,
        column: String,
        time_column: String,
        /// The record's sampling rate, Hz, for a file of samples without a time
        /// column (a MAT-file of one vector); `None`: the times of `time_column`.
        sample_rate: Option<f64>,
        interpolation: Interpolation,
        scale: f64,
    },
    /// A value set from outside at each communication step (an FMU input, a
    /// [`crate::simulate`] stepper's input); 0 when nothing sets it, or a record given
    /// with `--input NAME=FILE` (column NAME against `t`).
    Input,
}

#[derive(Debug, Clone)]
pub struct Excitation {
    pub name: String,
    pub node: usize,
    pub quantity: Quantity,
    pub source: ExcitationSource,
    /// Pass band for frequency-domain integration of sampled motion, Hz.
    pub band: Band,
    /// Sampling rate for generated sampled signals, Hz.
    pub fs: f64,
    /// Whether the file gave `fs`; if not, the rate follows the signal's parameters
    /// when parameter changes change them ([`default_rate`]), as if the file had said so.
    pub fs_given: bool,
}

/// The rate a generated signal is sampled at when its table gives no `fs`, Hz: 20
/// samples a period of the highest sweep frequency; 8 a period of a random band's upper
/// edge, at least 256 Hz; 256 Hz for ISO 7096; as a random band for an ISO 8608 road.
/// `None`: the rate chosen when the file was read stays.
pub fn default_rate(source: &ExcitationSource) -> Option<f64> {
    match source {
        ExcitationSource::Generated(Signal::Sweep { f0, f1, .. }) => Some(f0.max(*f1) * 20.0),
        ExcitationSource::Generated(Signal::Random { f_hi, .. }) => Some((f_hi * 8.0).max(256.0)),
        ExcitationSource::Generated(Signal::Iso7096 { .. }) => Some(256.0),
        ExcitationSource::Road(r) => Some((8.0 * r.f_hi).max(256.0)),
        _ => None,
    }
}

/// The range of relative tolerances an integration can honour: below about 100 times
/// the double-precision epsilon no step meets it; 1 or more is no tolerance at all.
pub const MIN_RTOL: f64 = 1e-14;
pub const MAX_RTOL: f64 = 1.0;

#[derive(Debug, Clone)]
pub struct SolverSettings {
    pub method: Method,
    pub rtol: f64,
    pub atol: f64,
    pub max_step: f64,
    /// Largest number of attempted steps of a run (`[solver] max_steps`); by default
    /// `simulate::DEFAULT_STEPS` plus `simulate::STEPS_PER_SAMPLE` per output sample.
    pub max_steps: Option<u64>,
}

#[derive(Debug, Clone)]
pub struct OutputSettings {
    /// Output sampling rate, Hz.
    pub fs: f64,
    /// Run length, s (defaults to the length of the input records).
    pub duration: Option<f64>,
}

/// A complete model.
#[derive(Debug, Clone)]
pub struct Model {
    pub name: String,
    pub description: String,
    pub file: String,
    pub dir: PathBuf,
    /// m/s^2, downwards.
    pub gravity: f64,
    pub nodes: Vec<Node>,
    pub elements: Vec<Element>,
    pub excitations: Vec<Excitation>,
    pub solver: SolverSettings,
    pub output: OutputSettings,
    /// Given initial values (`[initial]`): `(channel, value)`, e.g. `("seat.x", 0.01)`;
    /// when present the run starts from them instead of the static equilibrium.
    pub initial: Option<Vec<(String, f64)>>,
    /// Units the file used per parameter path: `(unit, factor to SI)`.
    pub units: BTreeMap<String, (String, f64)>,
    /// Dimension and bound of every numeric parameter, by path (checks `--set`).
    pub meta: BTreeMap<String, ParamMeta>,
    /// Alternative parameter names: `cushion.beta1` -> `cushion.k3`.
    pub aliases: BTreeMap<String, String>,
}

const ELEMENT_TYPES: &[&str] = &[
    "spring",
    "damper",
    "polynomial",
    "bouc_wen",
    "kernel",
    "maxwell",
    "power_damper",
    "series_damper",
    "friction",
    "end_stop",
    "contact",
    "jenkins",
    "hyperfoam",
];

fn stiffness() -> Dim {
    Dim::FORCE.per(Dim::LENGTH)
}
fn damping() -> Dim {
    Dim::FORCE.per(Dim::VELOCITY)
}
fn power_coefficient(n: f64) -> Dim {
    Dim::FORCE.per(Dim::VELOCITY.pow(n))
}

/// The values a numeric parameter accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    Any,
    Positive,
    NonNegative,
    AtLeast(f64),
}

impl Bound {
    /// Checks `v` (SI); the message names the SI unit `unit`.
    pub fn check(self, v: f64, unit: &str) -> Result<(), String> {
        let u = if unit.contains("dimensionless") { String::new() } else { format!(" {unit}") };
        match self {
            Bound::Positive if v <= 0.0 => Err(format!("must be > 0{u}, found {v}")),
            Bound::NonNegative if v < 0.0 => Err(format!("must be >= 0{u}, found {v}")),
            Bound::AtLeast(lo) if v < lo => Err(format!("must be >= {lo}{u}, found {v}")),
            _ => Ok(()),
        }
    }
}

/// What the model knows about a numeric parameter: its dimension and its bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamMeta {
    pub dim: Dim,
    pub bound: Bound,
}

struct Ctx<'a> {
    units: &'a mut BTreeMap<String, (String, f64)>,
    meta: &'a mut BTreeMap<String, ParamMeta>,
}

/// The parameter path of a file field: `elements.cushion.k3` -> `cushion.k3`.
fn param_path(file_path: &str) -> String {
    for p in ["elements.", "nodes.", "excitations."] {
        if let Some(rest) = file_path.strip_prefix(p) {
            return rest.to_string();
        }
    }
    file_path.to_string()
}

impl Ctx<'_> {
    /// Reads an optional number, checks its bound and registers the parameter (also
    /// when absent, so that `--set` can give it later).
    fn bounded(&mut self, r: &Reader, key: &str, dim: Dim, bound: Bound) -> Result<Option<f64>, ModelError> {
        let n = r.number(key, dim)?;
        let path = param_path(&r.path_of(key));
        if let Some(n) = &n {
            if let Some(u) = &n.unit {
                self.units.insert(path.clone(), u.clone());
            }
            bound.check(n.si, &dim.si_name()).map_err(|m| r.err(key, m))?;
        }
        self.meta.insert(path, ParamMeta { dim, bound });
        Ok(n.map(|n| n.si))
    }
    /// A required bounded number.
    fn req_bounded(&mut self, r: &Reader, key: &str, dim: Dim, bound: Bound) -> Result<f64, ModelError> {
        if !r.has(key) {
            r.req_number(key, dim)?;
        }
        Ok(self.bounded(r, key, dim, bound)?.expect("present"))
    }
    fn num(&mut self, r: &Reader, key: &str, dim: Dim) -> Result<Option<f64>, ModelError> {
        self.bounded(r, key, dim, Bound::Any)
    }
    fn req(&mut self, r: &Reader, key: &str, dim: Dim) -> Result<f64, ModelError> {
        self.req_bounded(r, key, dim, Bound::Any)
    }
    fn positive(&mut self, r: &Reader, key: &str, dim: Dim) -> Result<f64, ModelError> {
        self.req_bounded(r, key, dim, Bound::Positive)
    }
    fn opt_positive(&mut self, r: &Reader, key: &str, dim: Dim, default: f64) -> Result<f64, ModelError> {
        Ok(self.bounded(r, key, dim, Bound::Positive)?.unwrap_or(default))
    }
}

impl Model {
    /// Reads a model file.
    pub fn load(path: &Path) -> Result<Model, ModelError> {
        let (file, text, dir) = Model::read(path)?;
        Model::parse(&file, &text, &dir)
    }

    /// A model file's name (for messages), its text, and the folder its relative paths
    /// are taken from: what [`Model::parse`] takes.
    pub fn read(path: &Path) -> Result<(String, String, PathBuf), ModelError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::new(&file, None, None, format!("cannot read the model file: {e}")))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok((file, text, dir))
    }

    /// Parses model text; `file` names it in messages, `dir` resolves record paths.
    pub fn parse(file: &str, text: &str, dir: &Path) -> Result<Model, ModelError> {
        let src = Source::parse(file, text)?;
        let root = src.root();
        let mut units = BTreeMap::new();
        let mut meta = BTreeMap::new();
        let mut aliases = BTreeMap::new();
        let mut ctx = Ctx { units: &mut units, meta: &mut meta };

        let (mut name, mut description, mut gravity) = (String::new(), String::new(), 9.81);
        if let Some(m) = root.table("model")? {
            name = m.string("name")?.unwrap_or_default();
            description = m.string("description")?.unwrap_or_default();
            if let Some(g) = ctx.bounded(&m, "gravity", Dim::ACCELERATION, Bound::NonNegative)? {
                gravity = g;
            }
            m.finish(&["name", "description", "gravity"])?;
        }

        // Nodes.
        let nodes_t = root.table("nodes")?.ok_or_else(|| root.err_table("missing table [nodes]"))?;
        let mut nodes = vec![];
        for key in nodes_t.keys() {
            let t = nodes_t.table(&key)?.unwrap();
            check_name(&t, &key, "node")?;
            let kind_s = t.string("kind")?;
            let mass = ctx.bounded(&t, "mass", Dim::MASS, Bound::Positive)?;
            let kind = match (kind_s.as_deref(), mass) {
                (None | Some("mass"), Some(m)) => NodeKind::Mass(m),
                (None | Some("mass"), None) => {
                    return Err(t.err_table(
                        "a mass node needs `mass` (kg); use kind = \"base\" or \"fixed\" for a node without mass",
                    ))
                }
                (Some("base"), None) => NodeKind::Base,
                (Some("fixed"), None) => NodeKind::Fixed,
                (Some("base" | "fixed"), Some(_)) => return Err(t.err("mass", "a base or fixed node has no mass")),
                (Some(other), _) => {
                    return Err(t.err("kind", format!("unknown node kind `{other}` (expected mass, base or fixed)")))
                }
            };
            let preload = ctx.num(&t, "preload", Dim::FORCE)?.unwrap_or(0.0);
            t.finish(&["mass", "kind", "preload"])?;
            nodes.push(Node { name: key.clone(), kind, preload });
        }
        nodes_t.finish(&[])?;
        if nodes.is_empty() {
            return Err(nodes_t.err_table("a model needs at least one node"));
        }
        // A rig of base nodes alone is a model (prescribed motions drive its elements:
        // the cushion rig); fixed nodes alone give a run in which nothing happens.
        if nodes.iter().all(|n| matches!(n.kind, NodeKind::Fixed)) {
            return Err(nodes_t.err_table(
                "nothing is free to move: every node is fixed; a model needs a mass node (a node with `mass`, kg) or a base node whose prescribed motion drives its elements",
            ));
        }
        let node_index = |r: &Reader, key: &str| -> Result<usize, ModelError> {
            let n = r.req_string(key)?;
            nodes.iter().position(|x| x.name == n).ok_or_else(|| {
                let known: Vec<&str> = nodes.iter().map(|x| x.name.as_str()).collect();
                r.err(key, format!("unknown node `{n}` (nodes: {})", known.join(", ")))
            })
        };

        // Elements.
        let mut elements = vec![];
        if let Some(els) = root.table("elements")? {
            for key in els.keys() {
                let t = els.table(&key)?.unwrap();
                check_name(&t, &key, "element")?;
                if nodes.iter().any(|n| n.name == key) {
                    return Err(t.err_table(format!("duplicate name `{key}`: a node has it already")));
                }
                let a = node_index(&t, "a")?;
                let b = node_index(&t, "b")?;
                if a == b {
                    return Err(t.err("b", "an element must join two different nodes"));
                }
                let ty = t.req_string("type")?;
                if let Some(al) = t.table("aliases")? {
                    for k in al.keys() {
                        let target = al.req_string(&k)?;
                        if !t.has(&target) {
                            return Err(al.err(&k, format!("alias target `{target}` is not a field of this element")));
                        }
                        aliases.insert(format!("{key}.{k}"), format!("{key}.{target}"));
                    }
                    al.finish(&[])?;
                }
                let law = parse_law(&t, &ty, &mut ctx)?;
                elements.push(Element { name: key, a, b, law });
            }
            els.finish(&[])?;
        }

        // Excitations.
        let mut excitations = vec![];
        if let Some(exs) = root.table("excitations")? {
            for key in exs.keys() {
                let t = exs.table(&key)?.unwrap();
                check_name(&t, &key, "excitation")?;
                if nodes.iter().any(|n| n.name == key) || elements.iter().any(|e| e.name == key) {
                    return Err(t.err_table(format!("duplicate name `{key}`: a node or element has it already")));
                }
                excitations.push(parse_excitation(&t, &key, dir, &nodes, &node_index, &mut ctx)?);
            }
            exs.finish(&[])?;
        }
        for (i, e) in excitations.iter().enumerate() {
            if excitations[..i].iter().any(|o| {
                o.node == e.node
                    && (o.quantity == Quantity::Force) == (e.quantity == Quantity::Force)
                    && e.quantity != Quantity::Force
            }) {
                return Err(ModelError::new(
                    file,
                    None,
                    Some(&format!("excitations.{}", e.name)),
                    format!("node `{}` already has its motion prescribed", nodes[e.node].name),
                ));
            }
        }

        // Solver and output.
        let mut solver =
            SolverSettings { method: Method::Dopri5, rtol: 1e-6, atol: 1e-9, max_step: f64::INFINITY, max_steps: None };
        if let Some(s) = root.table("solver")? {
            if let Some(m) = s.string("method")? {
                solver.method = m.parse().map_err(|e: seatdyn_solve::UnknownMethod| s.err("method", e.to_string()))?;
            }
            solver.rtol = ctx.opt_positive(&s, "rtol", Dim::NONE, solver.rtol)?;
            solver.atol = ctx.opt_positive(&s, "atol", Dim::NONE, solver.atol)?;
            solver.max_step = ctx.opt_positive(&s, "max_step", Dim::TIME, solver.max_step)?;
            if !(MIN_RTOL..MAX_RTOL).contains(&solver.rtol) {
                return Err(s.err("rtol", format!("{:?}; expected {MIN_RTOL:e} <= rtol < {MAX_RTOL}", solver.rtol)));
            }
            solver.max_steps = s.integer("max_steps")?;
            if solver.max_steps == Some(0) {
                return Err(s.err("max_steps", "expected at least 1"));
            }
            s.finish(&["method", "rtol", "atol", "max_step", "max_steps"])?;
        }
        let mut output = OutputSettings { fs: 256.0, duration: None };
        if let Some(o) = root.table("output")? {
            output.fs = ctx.opt_positive(&o, "fs", Dim::FREQUENCY, 256.0)?;
            output.duration = ctx.bounded(&o, "duration", Dim::TIME, Bound::Positive)?;
            o.finish(&["fs", "duration"])?;
        }

        let initial = match root.table("initial")? {
            None => None,
            Some(it) => {
                let mut v = vec![];
                for k in it.keys() {
                    let x = it
                        .req_number(&k, Dim::NONE)
                        .or_else(|_| it.number(&k, Dim::NONE)?.ok_or_else(|| it.err(&k, "expected a number")));
                    let x = x?;
                    v.push((k, x.si));
                }
                it.finish(&[])?;
                Some(v)
            }
        };

        root.finish(&["model", "nodes", "elements", "excitations", "solver", "output", "initial"])?;
        let model = Model {
            name,
            description,
            file: file.to_string(),
            dir: dir.to_path_buf(),
            gravity,
            nodes,
            elements,
            excitations,
            solver,
            output,
            initial,
            units,
            meta,
            aliases,
        };
        model.check_initial()?;
        Ok(model)
    }

    fn check_initial(&self) -> Result<(), ModelError> {
        if let Some(init) = &self.initial {
            for (k, _) in init {
                let ok = self.nodes.iter().any(|n| {
                    matches!(n.kind, NodeKind::Mass(_))
                        && (k == &format!("{}.x", n.name) || k == &format!("{}.v", n.name))
                }) || self
                    .elements
                    .iter()
                    .any(|e| e.law.state_names().iter().any(|(s, _)| k == &format!("{}.{s}", e.name)));
                if !ok {
                    return Err(ModelError::new(&self.file, None, Some(&format!("initial.{k}")),
                        "an initial value must name a mass node's `x` or `v` (e.g. `\"seat.x\" = 0.01`) or an element state"));
                }
            }
        }
        Ok(())
    }

    /// The SI unit of the output channel `channel` (`seat.a` -> `m/s^2`, `cushion.f`
    /// -> `N`, `bw.r` -> `N`), as the time series writes it; `None` for a name that is
    /// no channel of this model.
    pub fn channel_unit(&self, channel: &str) -> Option<&'static str> {
        let (owner, q) = channel.rsplit_once('.')?;
        if self.node(owner).is_some() {
            return match q {
                "x" => Some("m"),
                "v" => Some("m/s"),
                "a" => Some("m/s^2"),
                "f" => Some("N"),
                _ => None,
            };
        }
        if let Some(e) = owner.strip_suffix(".node").and_then(|o| self.elements.iter().find(|e| e.name == o)) {
            return (q == "x" && matches!(e.law, Law::SeriesDamper { .. })).then_some("m");
        }
        let e = self.elements.iter().find(|e| e.name == owner)?;
        match q {
            "f" => Some("N"),
            "u" => Some("m"),
            _ => e.law.state_names().into_iter().find(|(s, _)| s == q).map(|(_, u)| u),
        }
    }

    /// Index of the node called `name`.
    pub fn node(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }

    /// All numeric parameters with their dotted paths, mutable.
    pub fn params_mut(&mut self) -> Vec<(String, &mut f64)> {
        let mut out: Vec<(String, &mut f64)> = vec![("model.gravity".into(), &mut self.gravity)];
        out.push(("solver.rtol".into(), &mut self.solver.rtol));
        out.push(("solver.atol".into(), &mut self.solver.atol));
        out.push(("output.fs".into(), &mut self.output.fs));
        for n in &mut self.nodes {
            if let NodeKind::Mass(m) = &mut n.kind {
                out.push((format!("{}.mass", n.name), m));
            }
            out.push((format!("{}.preload", n.name), &mut n.preload));
        }
        for e in &mut self.elements {
            for (f, v) in law_fields(&mut e.law) {
                out.push((format!("{}.{f}", e.name), v));
            }
        }
        for x in &mut self.excitations {
            match &mut x.source {
                ExcitationSource::Generated(s) => {
                    for (f, v) in signal_fields(s) {
                        out.push((format!("{}.{f}", x.name), v));
                    }
                }
                ExcitationSource::Road(r) => {
                    out.push((format!("{}.speed", x.name), &mut r.speed));
                    out.push((format!("{}.duration", x.name), &mut r.duration));
                }
                ExcitationSource::Record { scale, .. } => out.push((format!("{}.scale", x.name), scale)),
                ExcitationSource::Input => {}
            }
        }
        out
    }

    /// SI per `unit` for parameter `path` (resolved), checked against its dimension
    /// when the model knows it.
    fn factor_of(&self, path: &str, unit: &str) -> Result<f64, String> {
        match self.meta.get(path) {
            Some(m) => crate::units::unit_factor(unit, m.dim),
            None => Ok(crate::units::parse_unit(unit)?.0),
        }
    }

    /// The unit in which values of parameter `path` (or an alias) given without one are
    /// read (the file's, or the one [`Model::set_unit`] gave); `None` for SI.
    pub fn unit_of(&self, path: &str) -> Option<&str> {
        let path = self.aliases.get(path).map_or(path, String::as_str);
        self.units.get(path).map(|(u, _)| u.as_str())
    }

    /// Makes `unit` the unit in which values of parameter `path` (or an alias) given
    /// without one are read from now on (by [`Model::set`] with no unit, identification
    /// and sweeps), in place of the unit the file used; the value held is unchanged.
    pub fn set_unit(&mut self, path: &str, unit: &str) -> Result<(), ModelError> {
        let path = self.aliases.get(path).cloned().unwrap_or_else(|| path.to_string());
        let err = |m: String| ModelError::new("unit", None, Some(&path), m);
        let factor = self.factor_of(&path, unit).map_err(err)?;
        if !self.params_mut().iter().any(|(p, _)| *p == path) {
            return Err(err(format!("no parameter `{path}` in model `{}`", self.name)));
        }
        self.units.insert(path, (unit.to_string(), factor));
        Ok(())
    }

    /// Sets parameter `path` (or an alias) to `value`, given in `unit` if any, else in
    /// the unit the file used for it, else SI. Returns the SI value set.
    pub fn set(&mut self, path: &str, value: f64, unit: Option<&str>) -> Result<f64, ModelError> {
        let path = self.aliases.get(path).cloned().unwrap_or_else(|| path.to_string());
        let factor = match unit {
            Some(u) => self.factor_of(&path, u).map_err(|m| ModelError::argument("set", Some(&path), m))?,
            None => self.units.get(&path).map(|(_, f)| *f).unwrap_or(1.0),
        };
        if !value.is_finite() {
            return Err(ModelError::argument("set", Some(&path), format!("expected a finite number, found {value}")));
        }
        self.set_si(&path, value * factor)
    }

    /// Sets parameter `path` (or an alias) to `si`, in SI units whatever unit the file
    /// used (an FMU's parameters are SI). Returns the value set.
    pub fn set_si(&mut self, path: &str, si: f64) -> Result<f64, ModelError> {
        let path = self.aliases.get(path).cloned().unwrap_or_else(|| path.to_string());
        if !si.is_finite() {
            return Err(ModelError::argument("set", Some(&path), format!("expected a finite number, found {si}")));
        }
        if let Some(m) = self.meta.get(&path) {
            m.bound.check(si, &m.dim.si_name()).map_err(|e| ModelError::argument("set", Some(&path), e))?;
        }
        let mut params = self.params_mut();
        let known: Vec<String> = params.iter().map(|(p, _)| p.clone()).collect();
        match params.iter_mut().find(|(p, _)| *p == path) {
            Some((_, v)) => {
                **v = si;
                drop(params);
                for x in self.excitations.iter_mut().filter(|x| !x.fs_given) {
                    x.fs = default_rate(&x.source).unwrap_or(x.fs);
                }
                self.validate_values().map_err(|m| ModelError::argument("set", Some(&path), m))?;
                Ok(si)
            }
            None => Err(ModelError::argument(
                "set",
                Some(&path),
                format!("unknown parameter path (known: {})", known.join(", ")),
            )),
        }
    }

    /// Checks the relations between parameters that a parameter change could break (single
    /// values are checked against their bounds).
    fn validate_values(&self) -> Result<(), String> {
        if !(MIN_RTOL..MAX_RTOL).contains(&self.solver.rtol) {
            return Err(format!("solver.rtol {:?}: expected {MIN_RTOL:e} <= rtol < {MAX_RTOL}", self.solver.rtol));
        }
        for (name, v) in [
            ("output.fs", self.output.fs),
            ("solver.atol", self.solver.atol),
            ("solver.max_step", self.solver.max_step),
        ] {
            if v.is_nan() || v <= 0.0 {
                return Err(format!("{name} {v:?}: expected a value > 0"));
            }
        }
        for e in &self.elements {
            if let Law::EndStop { u_min, u_max, .. } = e.law {
                if u_min >= u_max {
                    return Err(format!("end stop `{}`: u_max must exceed u_min ({u_min} m)", e.name));
                }
            }
        }
        for x in &self.excitations {
            if let ExcitationSource::Generated(Signal::Random { f_lo, f_hi, .. }) = x.source {
                if f_lo >= f_hi {
                    return Err(format!("excitation `{}`: the band needs f_lo < f_hi", x.name));
                }
            }
        }
        Ok(())
    }

    /// Replaces the signal of excitation `name` (keeping its node and quantity).
    pub fn replace_signal(&mut self, name: &str, signal: Signal) -> Result<(), ModelError> {
        let file = self.file.clone();
        let x =
            self.excitations.iter_mut().find(|x| x.name == name).ok_or_else(|| {
                ModelError::new(&file, None, Some(&format!("excitations.{name}")), "no such excitation")
            })?;
        x.source = ExcitationSource::Generated(signal);
        Ok(())
    }

    /// Makes excitation `name` an input set from outside (`signal = "input"`), as an
    /// exported FMU's input: its node and quantity kept, its signal dropped.
    pub fn make_input(&mut self, name: &str) -> Result<(), ModelError> {
        let file = self.file.clone();
        let x =
            self.excitations.iter_mut().find(|x| x.name == name).ok_or_else(|| {
                ModelError::new(&file, None, Some(&format!("excitations.{name}")), "no such excitation")
            })?;
        x.source = ExcitationSource::Input;
        Ok(())
    }

    /// Parameter paths with SI values, for listings.
    pub fn param_list(&mut self) -> Vec<(String, f64)> {
        self.params_mut().into_iter().map(|(p, v)| (p, *v)).collect()
    }
}

/// Refuses a node, element or excitation name that would make nameless channels
/// (`.x`, `.f`): an empty name, or one of white space alone.
fn check_name(t: &Reader, name: &str, what: &str) -> Result<(), ModelError> {
    if name.trim().is_empty() {
        let article = if what.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" };
        return Err(t.err_table(format!(
            "{article} {what} needs a name: `{name}` would give channels without one (`{name}.x`); write [{what}s.NAME]"
        )));
    }
    Ok(())
}
