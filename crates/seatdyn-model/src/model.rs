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

use crate::doc::{Reader, Source};
use crate::elements::{ColumnFriction, FoamColumn, FrictionModel, Law, PowerLaw};
use crate::error::ModelError;
use crate::ogden::OgdenConvention;
use crate::road::{Road, VehicleRef};
use crate::units::Dim;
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
                solver.method = Method::from_name(&m)
                    .ok_or_else(|| s.err("method", format!("unknown method `{m}` (dopri5, dop853, radau5)")))?;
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

/// Mutable numeric fields of a law, with their names in the file.
fn law_fields(law: &mut Law) -> Vec<(String, &mut f64)> {
    fn pl(p: &mut PowerLaw) -> Vec<(String, &mut f64)> {
        vec![
            ("c_ext".into(), &mut p.c_ext),
            ("c_comp".into(), &mut p.c_comp),
            ("n".into(), &mut p.n),
            ("v_eps".into(), &mut p.v_eps),
        ]
    }
    match law {
        Law::Spring { k, l0 } => vec![("k".into(), k), ("l0".into(), l0)],
        Law::Damper { c } => vec![("c".into(), c)],
        Law::Polynomial { terms } => terms.iter_mut().map(|(p, k)| (format!("k{p}"), k)).collect(),
        Law::BoucWen { a, gamma, beta, n, kappa } => {
            vec![
                ("A".into(), a),
                ("gamma".into(), gamma),
                ("beta".into(), beta),
                ("n".into(), n),
                ("kappa".into(), kappa),
            ]
        }
        Law::Kernel { a, alpha, .. } => {
            let mut v: Vec<(String, &mut f64)> = vec![];
            for (i, (ai, al)) in a.iter_mut().zip(alpha.iter_mut()).enumerate() {
                v.push((format!("a{}", i + 1), ai));
                v.push((format!("alpha{}", i + 1), al));
            }
            v
        }
        Law::Maxwell { k, c } => vec![("k".into(), k), ("c".into(), c)],
        Law::PowerDamper(p) => pl(p),
        Law::SeriesDamper { kb, damper } => {
            let mut v = vec![("kb".to_string(), kb)];
            v.extend(pl(damper));
            v
        }
        Law::Friction { f0, v_eps, .. } => vec![("f0".into(), f0), ("v_eps".into(), v_eps)],
        Law::EndStop { u_min, u_max, k, c } => {
            vec![("u_min".into(), u_min), ("u_max".into(), u_max), ("k".into(), k), ("c".into(), c)]
        }
        Law::Contact { gap, k, c } => vec![("gap".into(), gap), ("k".into(), k), ("c".into(), c)],
        Law::Jenkins { k, f0 } => vec![("k".into(), k), ("f0".into(), f0)],
        Law::Foam(col) => {
            let mut v: Vec<(String, &mut f64)> =
                vec![("area".into(), &mut col.area), ("thickness".into(), &mut col.thickness)];
            let terms = col.mu.iter_mut().zip(col.alpha.iter_mut()).zip(col.beta.iter_mut());
            for (i, ((m, a), b)) in terms.enumerate() {
                v.push((format!("mu{}", i + 1), m));
                v.push((format!("alpha{}", i + 1), a));
                v.push((format!("beta{}", i + 1), b));
            }
            for (i, (g, tau)) in col.g.iter_mut().zip(col.tau.iter_mut()).enumerate() {
                v.push((format!("g{}", i + 1), g));
                v.push((format!("tau{}", i + 1), tau));
            }
            if let Some(fr) = col.friction.as_mut() {
                v.push(("friction_modulus".into(), &mut fr.modulus));
                v.push(("friction_yield".into(), &mut fr.yield_stress));
            }
            v
        }
    }
}

fn signal_fields(s: &mut Signal) -> Vec<(String, &mut f64)> {
    match s {
        Signal::Constant { value } => vec![("value".into(), value)],
        Signal::Triangle { low, high, period } => {
            vec![("low".into(), low), ("high".into(), high), ("period".into(), period)]
        }
        Signal::Harmonic { amplitude, frequency, phase, offset } => vec![
            ("amplitude".into(), amplitude),
            ("frequency".into(), frequency),
            ("phase".into(), phase),
            ("offset".into(), offset),
        ],
        Signal::Sweep { amplitude, f0, f1, duration, .. } => {
            vec![("amplitude".into(), amplitude), ("f0".into(), f0), ("f1".into(), f1), ("duration".into(), duration)]
        }
        Signal::Multisine { components } => {
            let mut v: Vec<(String, &mut f64)> = vec![];
            for (i, (a, f, p)) in components.iter_mut().enumerate() {
                v.push((format!("amplitude{}", i + 1), a));
                v.push((format!("frequency{}", i + 1), f));
                v.push((format!("phase{}", i + 1), p));
            }
            v
        }
        Signal::Random { rms, f_lo, f_hi, duration, .. } => {
            vec![("rms".into(), rms), ("f_lo".into(), f_lo), ("f_hi".into(), f_hi), ("duration".into(), duration)]
        }
        Signal::Iso7096 { duration, period, .. } => vec![("duration".into(), duration), ("period".into(), period)],
        Signal::Shaped { duration, .. } => vec![("duration".into(), duration)],
        Signal::Record { .. } => vec![],
    }
}

fn power_law(t: &Reader, ctx: &mut Ctx) -> Result<PowerLaw, ModelError> {
    let n = ctx.bounded(t, "n", Dim::NONE, Bound::Positive)?.unwrap_or(1.0);
    let dim = power_coefficient(n);
    let c = ctx.bounded(t, "c", dim, Bound::NonNegative)?;
    let c_ext = ctx.bounded(t, "c_ext", dim, Bound::NonNegative)?;
    let c_comp = ctx.bounded(t, "c_comp", dim, Bound::NonNegative)?;
    let (ce, cc) = match (c, c_ext, c_comp) {
        (Some(c), None, None) => (c, c),
        (None, Some(e), Some(k)) => (e, k),
        (Some(_), _, _) => return Err(t.err("c", "give either `c` or both `c_ext` and `c_comp`, not both")),
        _ => return Err(t.err_table("a power-law damper needs `c`, or `c_ext` and `c_comp`")),
    };
    let v_eps = ctx.opt_positive(t, "v_eps", Dim::VELOCITY, 1e-3)?;
    Ok(PowerLaw { c_ext: ce, c_comp: cc, n, v_eps })
}

fn parse_law(t: &Reader, ty: &str, ctx: &mut Ctx) -> Result<Law, ModelError> {
    let common = ["type", "a", "b", "aliases"];
    let finish = |t: &Reader, extra: &[&str]| -> Result<(), ModelError> {
        let mut k: Vec<&str> = common.to_vec();
        k.extend_from_slice(extra);
        t.finish(&k)
    };
    let law = match ty {
        "spring" => {
            let k = ctx.req(t, "k", stiffness())?;
            let l0 = ctx.num(t, "l0", Dim::LENGTH)?.unwrap_or(0.0);
            finish(t, &["k", "l0"])?;
            Law::Spring { k, l0 }
        }
        "damper" => {
            let c = ctx.req(t, "c", damping())?;
            finish(t, &["c"])?;
            Law::Damper { c }
        }
        "polynomial" => {
            let mut terms = vec![];
            for key in t.keys() {
                if let Some(p) = key.strip_prefix('k').and_then(|p| p.parse::<i32>().ok()) {
                    if !(0..=15).contains(&p) {
                        return Err(t.err(&key, "powers from k0 to k15 are supported"));
                    }
                    let dim = Dim::FORCE.per(Dim::LENGTH.pow(p as f64));
                    terms.push((p, ctx.req(t, &key, dim)?));
                }
            }
            if terms.is_empty() {
                return Err(t.err_table("a polynomial spring needs coefficients k1, k3, ... (N/m^p for the power p)"));
            }
            finish(t, &["k1", "k3", "k5", "..."])?;
            Law::Polynomial { terms }
        }
        "bouc_wen" => {
            let n = ctx.bounded(t, "n", Dim::NONE, Bound::AtLeast(1.0))?.unwrap_or(1.0);
            let shape = Dim::LENGTH.pow(-1.0).times(Dim::FORCE.pow(1.0 - n));
            let a = ctx.req(t, "A", stiffness())?;
            let gamma = ctx.req(t, "gamma", shape)?;
            let beta = ctx.req(t, "beta", shape)?;
            let kappa = ctx.num(t, "kappa", Dim::NONE)?.unwrap_or(1.0);
            finish(t, &["A", "gamma", "beta", "n", "kappa"])?;
            Law::BoucWen { a, gamma, beta, n, kappa }
        }
        "kernel" => {
            let mut a = vec![];
            let mut alpha = vec![];
            let mut i = 1;
            while t.has(&format!("a{i}")) || t.has(&format!("alpha{i}")) {
                a.push(ctx.req(t, &format!("a{i}"), Dim::FORCE.per(Dim::LENGTH.times(Dim::TIME)))?);
                alpha.push(ctx.positive(t, &format!("alpha{i}"), Dim::FREQUENCY)?);
                i += 1;
            }
            if a.is_empty() {
                return Err(t.err_table("a kernel needs terms a1, alpha1 (and a2, alpha2, ...)"));
            }
            let on_dynamic = match t.string("deflection")?.as_deref() {
                None | Some("dynamic") => true,
                Some("total") => false,
                Some(o) => return Err(t.err("deflection", format!("expected \"dynamic\" or \"total\", found `{o}`"))),
            };
            finish(t, &["a1", "alpha1", "a2", "alpha2", "...", "deflection"])?;
            Law::Kernel { a, alpha, on_dynamic_deflection: on_dynamic, u_ref: 0.0 }
        }
        "maxwell" => {
            let k = ctx.positive(t, "k", stiffness())?;
            let c = ctx.positive(t, "c", damping())?;
            finish(t, &["k", "c"])?;
            Law::Maxwell { k, c }
        }
        "power_damper" => {
            let p = power_law(t, ctx)?;
            finish(t, &["c", "c_ext", "c_comp", "n", "v_eps"])?;
            Law::PowerDamper(p)
        }
        "series_damper" => {
            let kb = ctx.positive(t, "kb", stiffness())?;
            let p = power_law(t, ctx)?;
            if p.c_ext <= 0.0 || p.c_comp <= 0.0 {
                return Err(t.err_table("a damper in series with a bushing needs damping coefficients > 0"));
            }
            finish(t, &["kb", "c", "c_ext", "c_comp", "n", "v_eps"])?;
            Law::SeriesDamper { kb, damper: p }
        }
        "friction" => {
            let f0 = ctx.req_bounded(t, "f0", Dim::FORCE, Bound::NonNegative)?;
            let model = match t.string("model")?.as_deref() {
                None | Some("regularized") => FrictionModel::Regularized,
                Some("stick_slip") => FrictionModel::StickSlip,
                Some(o) => {
                    return Err(t.err("model", format!("expected \"regularized\" or \"stick_slip\", found `{o}`")))
                }
            };
            let v_eps = match model {
                FrictionModel::Regularized => ctx.positive(t, "v_eps", Dim::VELOCITY)?,
                FrictionModel::StickSlip => ctx.opt_positive(t, "v_eps", Dim::VELOCITY, 1e-3)?,
            };
            finish(t, &["f0", "model", "v_eps"])?;
            Law::Friction { f0, v_eps, model }
        }
        "jenkins" => {
            let k = ctx.positive(t, "k", stiffness())?;
            let f0 = ctx.positive(t, "f0", Dim::FORCE)?;
            finish(t, &["k", "f0"])?;
            Law::Jenkins { k, f0 }
        }
        "end_stop" => {
            let u_min = ctx.req(t, "u_min", Dim::LENGTH)?;
            let u_max = ctx.req(t, "u_max", Dim::LENGTH)?;
            if u_min >= u_max {
                return Err(t.err("u_max", format!("u_max must exceed u_min ({u_min} m)")));
            }
            let k = ctx.positive(t, "k", stiffness())?;
            let c = ctx.num(t, "c", damping())?.unwrap_or(0.0);
            finish(t, &["u_min", "u_max", "k", "c"])?;
            Law::EndStop { u_min, u_max, k, c }
        }
        "contact" => {
            let gap = ctx.num(t, "gap", Dim::LENGTH)?.unwrap_or(0.0);
            let k = ctx.positive(t, "k", stiffness())?;
            let c = ctx.num(t, "c", damping())?.unwrap_or(0.0);
            finish(t, &["gap", "k", "c"])?;
            Law::Contact { gap, k, c }
        }
        "hyperfoam" => {
            let area = ctx.positive(t, "area", Dim::LENGTH.pow(2.0))?;
            let thickness = ctx.positive(t, "thickness", Dim::LENGTH)?;
            let convention = match t.string("convention")? {
                None => OgdenConvention::Abaqus,
                Some(c) => OgdenConvention::parse(&c).map_err(|m| t.err("convention", m))?,
            };
            let (mut mu, mut alpha, mut beta) = (vec![], vec![], vec![]);
            let mut i = 1;
            while t.has(&format!("mu{i}")) || t.has(&format!("alpha{i}")) {
                let a = ctx.req(t, &format!("alpha{i}"), Dim::NONE)?;
                if a == 0.0 {
                    return Err(t.err(&format!("alpha{i}"), "expected a nonzero exponent"));
                }
                let m = match convention {
                    OgdenConvention::Abaqus => ctx.positive(t, &format!("mu{i}"), Dim::PRESSURE)?,
                    OgdenConvention::Marc => {
                        let m = convention.abaqus_mu(ctx.req(t, &format!("mu{i}"), Dim::PRESSURE)?, a);
                        if m <= 0.0 {
                            return Err(t.err(
                                &format!("mu{i}"),
                                format!("in the MARC form mu{i} alpha{i} must be > 0 (gives mu = {m} Pa)"),
                            ));
                        }
                        m
                    }
                };
                mu.push(m);
                alpha.push(a);
                beta.push(ctx.bounded(t, &format!("beta{i}"), Dim::NONE, Bound::NonNegative)?.unwrap_or(0.0));
                i += 1;
            }
            if mu.is_empty() && !t.has("friction_modulus") {
                return Err(t.err_table(
                    "a hyperfoam column needs terms mu1 (Pa), alpha1 (and mu2, alpha2, ...; beta_i default 0), or a friction network",
                ));
            }
            let (mut g, mut tau) = (vec![], vec![]);
            let mut i = 1;
            while t.has(&format!("g{i}")) || t.has(&format!("tau{i}")) {
                g.push(ctx.positive(t, &format!("g{i}"), Dim::NONE)?);
                tau.push(ctx.positive(t, &format!("tau{i}"), Dim::TIME)?);
                i += 1;
            }
            if g.iter().sum::<f64>() >= 1.0 {
                return Err(t.err(
                    "g1",
                    format!("the Prony moduli g_i sum to {}; expected less than 1", g.iter().sum::<f64>()),
                ));
            }
            let friction = match (t.has("friction_modulus"), t.has("friction_yield")) {
                (false, false) => None,
                (true, true) => Some(ColumnFriction {
                    modulus: ctx.positive(t, "friction_modulus", Dim::PRESSURE)?,
                    yield_stress: ctx.positive(t, "friction_yield", Dim::PRESSURE)?,
                }),
                (true, false) => {
                    return Err(t.err("friction_modulus", "a friction network also needs friction_yield (Pa)"))
                }
                (false, true) => {
                    return Err(t.err("friction_yield", "a friction network also needs friction_modulus (Pa)"))
                }
            };
            finish(
                t,
                &[
                    "area",
                    "thickness",
                    "convention",
                    "mu1",
                    "alpha1",
                    "beta1",
                    "...",
                    "g1",
                    "tau1",
                    "...",
                    "friction_modulus",
                    "friction_yield",
                ],
            )?;
            Law::Foam(FoamColumn { area, thickness, mu, alpha, beta, g, tau, friction })
        }
        other => {
            return Err(t.err("type", format!("unknown element type `{other}` (known: {})", ELEMENT_TYPES.join(", "))))
        }
    };
    Ok(law)
}

fn quantity_dim(q: Quantity) -> Dim {
    match q {
        Quantity::Displacement => Dim::LENGTH,
        Quantity::Velocity => Dim::VELOCITY,
        Quantity::Acceleration => Dim::ACCELERATION,
        Quantity::Force => Dim::FORCE,
    }
}

/// Default high-pass of the frequency-domain integration for an excitation table.
fn default_f_lo(t: &Reader) -> Result<f64, ModelError> {
    let sweep_min = match (t.number("f0", Dim::FREQUENCY)?, t.number("f1", Dim::FREQUENCY)?) {
        (Some(a), Some(b)) => Some(0.5 * a.si.min(b.si)),
        _ => None,
    };
    Ok(sweep_min.unwrap_or(0.5))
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

#[allow(clippy::too_many_arguments)]
fn parse_excitation(
    t: &Reader,
    name: &str,
    dir: &Path,
    nodes: &[Node],
    node_index: &dyn Fn(&Reader, &str) -> Result<usize, ModelError>,
    ctx: &mut Ctx,
) -> Result<Excitation, ModelError> {
    let node = node_index(t, "node")?;
    let qs = t.req_string("quantity")?;
    let quantity = Quantity::from_name(&qs).ok_or_else(|| {
        t.err("quantity", format!("unknown quantity `{qs}` (displacement, velocity, acceleration or force)"))
    })?;
    match (&nodes[node].kind, quantity) {
        (NodeKind::Mass(_), Quantity::Force)
        | (NodeKind::Base, Quantity::Displacement | Quantity::Velocity | Quantity::Acceleration) => {}
        (NodeKind::Mass(_), _) => {
            return Err(t.err(
                "quantity",
                format!("node `{}` is a mass: it takes a force; prescribe motion on a base node", nodes[node].name),
            ))
        }
        (NodeKind::Base, _) => {
            return Err(t.err(
                "quantity",
                format!("node `{}` is a base: prescribe its displacement, velocity or acceleration", nodes[node].name),
            ))
        }
        (NodeKind::Fixed, _) => {
            return Err(t.err("node", format!("node `{}` is fixed and cannot be excited", nodes[node].name)))
        }
    }
    let qd = quantity_dim(quantity);
    let kind = t.req_string("signal")?;
    let band_v = t.numbers("band")?;
    let band = match band_v.as_deref() {
        // Sampled motion is integrated with a high-pass: by default half the lowest sweep
        // frequency, or 0.5 Hz for records (as study 3 did); see [excitations] docs.
        None => Band { f_lo: default_f_lo(t)?, f_hi: f64::INFINITY, pad: true },
        Some([lo, hi]) if *lo >= 0.0 && hi > lo => Band { f_lo: *lo, f_hi: *hi, pad: true },
        Some(_) => return Err(t.err("band", "expected [f_lo, f_hi] in Hz with 0 <= f_lo < f_hi")),
    };
    let pad = t.boolean("pad")?.unwrap_or(true);
    let band = Band { pad, ..band };
    let mut fs = ctx.num(t, "fs", Dim::FREQUENCY)?;
    let fs_given = fs.is_some();
    let common = ["node", "quantity", "signal", "band", "pad", "fs"];
    let finish = |t: &Reader, extra: &[&str]| -> Result<(), ModelError> {
        let mut k: Vec<&str> = common.to_vec();
        k.extend_from_slice(extra);
        t.finish(&k)
    };
    let source = match kind.as_str() {
        "triangle" => {
            let low = ctx.req(t, "low", qd)?;
            let high = ctx.req(t, "high", qd)?;
            if high <= low {
                return Err(t.err("high", format!("must exceed low ({low})")));
            }
            let period = ctx.positive(t, "period", Dim::TIME)?;
            if quantity != Quantity::Displacement && quantity != Quantity::Force {
                return Err(t.err("quantity", "a triangle wave is a displacement or force signal"));
            }
            finish(t, &["low", "high", "period"])?;
            ExcitationSource::Generated(Signal::Triangle { low, high, period })
        }
        "constant" => {
            let value = ctx.req(t, "value", qd)?;
            finish(t, &["value"])?;
            ExcitationSource::Generated(Signal::Constant { value })
        }
        "harmonic" => {
            let amplitude = ctx.req(t, "amplitude", qd)?;
            let frequency = ctx.positive(t, "frequency", Dim::FREQUENCY)?;
            let phase = ctx.num(t, "phase", Dim::NONE)?.unwrap_or(0.0);
            let offset = ctx.num(t, "offset", qd)?.unwrap_or(0.0);
            finish(t, &["amplitude", "frequency", "phase", "offset"])?;
            ExcitationSource::Generated(Signal::Harmonic { amplitude, frequency, phase, offset })
        }
        "sweep" => {
            let amplitude = ctx.req(t, "amplitude", qd)?;
            let f0 = ctx.positive(t, "f0", Dim::FREQUENCY)?;
            let f1 = ctx.positive(t, "f1", Dim::FREQUENCY)?;
            let duration = ctx.positive(t, "duration", Dim::TIME)?;
            let logarithmic = match t.string("spacing")?.as_deref() {
                None | Some("linear") => false,
                Some("log") | Some("logarithmic") => true,
                Some(o) => return Err(t.err("spacing", format!("expected \"linear\" or \"log\", found `{o}`"))),
            };
            finish(t, &["amplitude", "f0", "f1", "duration", "spacing"])?;
            ExcitationSource::Generated(Signal::Sweep { amplitude, f0, f1, duration, logarithmic })
        }
        "multisine" => {
            let f = t.numbers("frequencies")?.ok_or_else(|| t.err_table("a multisine needs `frequencies` (Hz)"))?;
            let a = t.numbers("amplitudes")?.ok_or_else(|| t.err_table("a multisine needs `amplitudes`"))?;
            let p = t.numbers("phases")?.unwrap_or_else(|| vec![0.0; f.len()]);
            if a.len() != f.len() || p.len() != f.len() {
                return Err(t.err("amplitudes", "frequencies, amplitudes and phases must have the same length"));
            }
            if f.iter().any(|&x| x <= 0.0) {
                return Err(t.err("frequencies", "frequencies must be > 0 Hz"));
            }
            finish(t, &["frequencies", "amplitudes", "phases"])?;
            ExcitationSource::Generated(Signal::Multisine {
                components: a.into_iter().zip(f).zip(p).map(|((a, f), p)| (a, f, p)).collect(),
            })
        }
        "random" => {
            let rms = ctx.req_bounded(t, "rms", qd, Bound::NonNegative)?;
            let f_lo = ctx.req_bounded(t, "f_lo", Dim::FREQUENCY, Bound::NonNegative)?;
            let f_hi = ctx.positive(t, "f_hi", Dim::FREQUENCY)?;
            if !(f_lo >= 0.0 && f_hi > f_lo) {
                return Err(t.err("f_hi", "the band needs 0 <= f_lo < f_hi"));
            }
            let duration = ctx.positive(t, "duration", Dim::TIME)?;
            let seed = t.integer("seed")?.unwrap_or(1);
            finish(t, &["rms", "f_lo", "f_hi", "duration", "seed"])?;
            ExcitationSource::Generated(Signal::Random { rms, f_lo, f_hi, duration, seed })
        }
        "iso7096" => {
            if quantity != Quantity::Acceleration {
                return Err(t.err("quantity", "ISO 7096 inputs are accelerations: use quantity = \"acceleration\""));
            }
            let cs = t.req_string("class")?;
            let class = Iso7096::from_name(&cs)
                .ok_or_else(|| t.err("class", format!("unknown ISO 7096 class `{cs}` (EM1 to EM9)")))?;
            let duration = ctx.opt_positive(t, "duration", Dim::TIME, 60.0)?;
            let period = ctx.opt_positive(t, "period", Dim::TIME, 20.48)?;
            if period > duration {
                return Err(t.err(
                    "period",
                    format!("the multisine period ({period} s) must not exceed the duration ({duration} s)"),
                ));
            }
            let seed = t.integer("seed")?.unwrap_or(1);
            finish(t, &["class", "duration", "period", "seed"])?;
            ExcitationSource::Generated(Signal::Iso7096 { class, duration, period, seed })
        }
        "iso8608" => {
            let cs = t.req_string("class")?;
            let class = cs
                .chars()
                .next()
                .filter(|_| cs.len() == 1)
                .ok_or_else(|| t.err("class", format!("expected a class letter A to H, found `{cs}`")))?;
            let upper = match t.string("level")?.as_deref() {
                None | Some("mean") => false,
                Some("upper") => true,
                Some(o) => {
                    return Err(t.err(
                        "level",
                        format!("expected \"mean\" (the class's geometric mean) or \"upper\", found `{o}`"),
                    ))
                }
            };
            let speed = ctx.positive(t, "speed", Dim::VELOCITY)?;
            let duration = ctx.opt_positive(t, "duration", Dim::TIME, 60.0)?;
            let f_lo = ctx.opt_positive(t, "f_lo", Dim::FREQUENCY, 0.5)?;
            let f_hi = ctx.opt_positive(t, "f_hi", Dim::FREQUENCY, 50.0)?;
            if f_hi <= f_lo {
                return Err(t.err("f_hi", "the band needs f_lo < f_hi"));
            }
            let seed = t.integer("seed")?.unwrap_or(1);
            let vehicle_file = t.string("vehicle")?;
            let v_in = t.string("vehicle_input")?.unwrap_or_else(|| "road".into());
            let v_out = t.string("vehicle_output")?.unwrap_or_else(|| "body".into());
            let order = match quantity {
                Quantity::Displacement => 0,
                Quantity::Velocity => 1,
                Quantity::Acceleration => 2,
                Quantity::Force => return Err(t.err("quantity", "a road input is a motion, not a force")),
            };
            if seatdyn_signal::standard::iso8608_gd0(class, upper).is_none() {
                return Err(t.err("class", format!("unknown ISO 8608 class `{class}` (A to H)")));
            }
            let line = t.line_of("vehicle");
            let vehicle = vehicle_file.map(|f| VehicleRef { file: dir.join(f), input: v_in, output: v_out, line });
            fs.get_or_insert((8.0 * f_hi).max(256.0));
            finish(
                t,
                &[
                    "class",
                    "level",
                    "speed",
                    "duration",
                    "f_lo",
                    "f_hi",
                    "seed",
                    "vehicle",
                    "vehicle_input",
                    "vehicle_output",
                ],
            )?;
            ExcitationSource::Road(Road { class, upper, speed, order, f_lo, f_hi, duration, seed, vehicle })
        }
        "record" => {
            let file = t.string("file")?.map(PathBuf::from);
            let column = t.string("column")?.unwrap_or_else(|| name.to_string());
            let time_column = t.string("time_column")?.unwrap_or_else(|| "t".into());
            let interpolation = match t.string("interpolation")? {
                None => Interpolation::Cubic,
                Some(s) => Interpolation::from_name(&s).ok_or_else(|| {
                    t.err("interpolation", format!("unknown interpolation `{s}` (linear, cubic, bandlimited, hold)"))
                })?,
            };
            if quantity != Quantity::Force && interpolation == Interpolation::Linear {
                return Err(t.err("interpolation", "linear interpolation cannot give consistent velocity and acceleration for base motion; use \"cubic\" (quintic Hermite) or \"bandlimited\""));
            }
            let scale = ctx.num(t, "scale", Dim::NONE)?.unwrap_or(1.0);
            let sample_rate = match t.number("sample_rate", Dim::FREQUENCY)? {
                Some(n) if n.si.is_finite() && n.si > 0.0 => Some(n.si),
                Some(n) => return Err(t.err("sample_rate", format!("{}: expected a sampling rate > 0 Hz", n.si))),
                None => None,
            };
            if sample_rate.is_some() && t.has("time_column") {
                return Err(t.err("sample_rate", "give the record's times either by `time_column` or by `sample_rate`, not both"));
            }
            finish(t, &["file", "column", "time_column", "sample_rate", "interpolation", "scale"])?;
            ExcitationSource::Record { file, column, time_column, sample_rate, interpolation, scale }
        }
        "input" => {
            finish(t, &[])?;
            ExcitationSource::Input
        }
        other => {
            return Err(t.err(
                "signal",
                format!(
                    "unknown signal `{other}` (constant, triangle, harmonic, sweep, multisine, random, iso7096, iso8608, record, input)"
                ),
            ))
        }
    };
    let fs = fs.or_else(|| default_rate(&source)).unwrap_or(1024.0);
    Ok(Excitation { name: name.to_string(), node, quantity, source, band, fs, fs_given })
}
