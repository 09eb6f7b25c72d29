//! A co-simulation file (TOML): its units, their connections, the master and the
//! outputs, read and built into a [`Plan`]. Every problem is reported at its
//! file:line:field.
//!
//! ```toml
//! [cosim]
//! name = "dual-mass"
//! duration = 8.0              # s
//! step = 0.002                # communication step, s
//! scheme = "gauss-seidel"     # or "jacobi"
//! extrapolation = 2           # degree of the input polynomials: 0, 1 or 2
//! order = ["half1", "half2"]  # Gauss-Seidel order (default: the units' order here)
//! # error_target = 1e-6       # adapt the step to this coupling error (input units)
//! # min_step = 1e-4           # s, with error_target
//! # max_step = 0.01           # s, with error_target
//! # reject_above = 3.0        # a step with a coupling error above 3 x error_target is
//! #                           # taken again shorter, when every unit can roll back
//!
//! [units.half1]
//! kind = "fmu"                # an FMI 2.0 Co-Simulation FMU, from any producer
//! file = "half1.fmu"          # relative to this file
//! start = ["k=2"]             # start values, NAME=VALUE (parameters, initial states)
//! input_derivatives = 2       # orders passed with the inputs (default 1 if it interpolates)
//!
//! [units.half2]
//! kind = "model"              # a seatdyn model file
//! file = "half2.toml"
//! set = ["k2.k=10"]           # PATH=VALUE[unit], as `--set`
//!
//! # [units.cushion]
//! # kind = "fe-cushion"       # study 2's FE cushion (mesh, foam, Prony terms, preload
//! # file = "cushion.toml"     # steps of that study file) with a seated mass on its plate:
//! # seated_mass = 70.0        # kg; input `platform` (m), outputs `force` (N, the dynamic
//! #                           # force on the platform, up) and `plate` (m)
//!
//! [[connections]]
//! from = "half1.m1.v"         # unit.variable: an output (a model's timeseries channel)
//! to = "half2.m1_motion"      # unit.variable: an input (a model's `signal = "input"`)
//! # gain = 1.0                # explicit factor; by default the unit conversion
//!
//! [output]
//! channels = ["half1.m1.v"]   # default: every connection's source
//! ```
//!
//! A connection's units are compared when both ends declare one that seatdyn reads
//! (`m`, `mm/s`, `kN`, `m/s^2`, ...): a different dimension is refused, a different
//! scale converted; when either end declares none the value passes unchanged and the
//! summary says the conversion was not checked.

use super::units::{Candidate, Unit, Variable};
use crate::coupling::coupling;
use crate::failure::{bad, Failure};
use crate::stepper::Stepper;
use seatdyn_cosim::{Link, Settings};
use seatdyn_fmi::Fmu;
use seatdyn_model::doc::{Reader, Source};
use seatdyn_model::units::parse_unit;
use seatdyn_model::Model;
use std::path::{Path, PathBuf};

/// One connection as resolved.
#[derive(Debug, Clone)]
pub struct Connection {
    pub from: String,
    pub to: String,
    /// The input's unit ("" if undeclared).
    pub unit: String,
    pub gain: f64,
    /// How the gain was found: "same unit", "converted", "given", or why it was not
    /// checked.
    pub conversion: String,
}

/// One unit as declared.
#[derive(Debug, Clone)]
pub struct UnitInfo {
    pub name: String,
    pub kind: &'static str,
    pub file: PathBuf,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
}

/// A co-simulation ready to run.
pub struct Plan {
    pub name: String,
    pub description: String,
    pub duration: f64,
    pub settings: Settings,
    /// Gauss–Seidel order (indices into `units`).
    pub order: Vec<usize>,
    pub units: Vec<Unit>,
    pub info: Vec<UnitInfo>,
    pub links: Vec<Link>,
    pub connections: Vec<Connection>,
    /// Output channels: (unit, output index, label, unit of measure).
    pub channels: Vec<(usize, usize, String, String)>,
    /// The files read (the co-simulation file, models, FMUs).
    pub inputs: Vec<PathBuf>,
}

/// `unit.variable` split at the first dot.
fn split_ref<'a>(r: &Reader, key: &str, text: &'a str) -> Result<(&'a str, &'a str), Failure> {
    text.split_once('.')
        .filter(|(u, v)| !u.is_empty() && !v.is_empty())
        .ok_or_else(|| Failure::from(r.err(key, format!("`{text}`: expected UNIT.VARIABLE"))))
}

/// The gain from a value in `from` to one in `to`, and how it was found.
fn conversion(from: &str, to: &str) -> Result<(f64, String), String> {
    if from == to {
        return Ok((1.0, if from.is_empty() { "not checked: no unit declared".into() } else { "same unit".into() }));
    }
    if from.is_empty() || to.is_empty() {
        return Ok((1.0, "not checked: one end declares no unit".into()));
    }
    match (parse_unit(from), parse_unit(to)) {
        (Ok((fa, da)), Ok((fb, db))) => {
            if da != db {
                Err(format!("`{from}` and `{to}` are different quantities ({} and {})", da.si_name(), db.si_name()))
            } else {
                Ok((fa / fb, format!("converted from {from} to {to}")))
            }
        }
        (Err(_), _) => Ok((1.0, format!("not checked: unit `{from}` is not one seatdyn reads"))),
        (_, Err(_)) => Ok((1.0, format!("not checked: unit `{to}` is not one seatdyn reads"))),
    }
}

/// The place of offered variable `index` among those a unit uses, added if new.
fn slot(used: &mut Vec<usize>, index: usize) -> usize {
    used.iter().position(|&u| u == index).unwrap_or_else(|| {
        used.push(index);
        used.len() - 1
    })
}

fn position(vars: &[Variable], name: &str) -> Option<usize> {
    vars.iter().position(|v| v.name == name)
}

fn list(vars: &[Variable]) -> String {
    let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).take(12).collect();
    let more = if vars.len() > 12 { format!(", ... ({} in all)", vars.len()) } else { String::new() };
    if names.is_empty() {
        "none".into()
    } else {
        format!("{}{more}", names.join(", "))
    }
}

/// Reads the co-simulation file at `path` and builds its units.
pub fn load(path: &Path) -> Result<Plan, Failure> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("{file}: cannot read it: {e}")))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let src = Source::parse(&file, &text)?;
    let root = src.root();
    let co = root.table("cosim")?.ok_or_else(|| Failure::from(root.err_table("no [cosim] table")))?;
    let name = co.string("name")?.unwrap_or_else(|| {
        path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "cosim".into())
    });
    let description = co.string("description")?.unwrap_or_default();
    let positive = |key: &str| -> Result<Option<f64>, Failure> {
        match co.number(key, seatdyn_model::units::Dim::TIME)? {
            None => Ok(None),
            Some(n) if n.si > 0.0 => Ok(Some(n.si)),
            Some(n) => Err(co.err(key, format!("{} s: expected a time > 0 s", n.si)).into()),
        }
    };
    let duration = positive("duration")?.ok_or_else(|| Failure::from(co.err("duration", "missing `duration` (s)")))?;
    let step = positive("step")?.ok_or_else(|| Failure::from(co.err("step", "missing `step` (s)")))?;
    if step > duration {
        return Err(co.err("step", format!("{step} s is longer than the duration {duration} s")).into());
    }
    if duration / step > 1e8 {
        return Err(co.err("step", format!("{} communication steps: more than 1e8", duration / step)).into());
    }
    let (scheme, extrapolation) = coupling(&co, 1)?;
    let mut settings = Settings::fixed(scheme, extrapolation, step);
    if let Some(target) = co.number("error_target", seatdyn_model::units::Dim::NONE)? {
        if target.si <= 0.0 {
            return Err(co.err("error_target", "expected a coupling error > 0").into());
        }
        settings.error_target = Some(target.si);
        settings.min_step = positive("min_step")?.unwrap_or(step / 100.0);
        settings.max_step = positive("max_step")?.unwrap_or(step * 100.0).min(duration);
        if settings.min_step > settings.max_step {
            return Err(co.err("min_step", "min_step exceeds max_step").into());
        }
        let reject = co.number("reject_above", seatdyn_model::units::Dim::NONE)?.map_or(3.0, |n| n.si);
        if reject < 1.0 {
            return Err(co.err("reject_above", format!("{reject}: expected a factor >= 1 of error_target")).into());
        }
        settings.reject_above = Some(reject);
    }
    let order_names = co.strings("order")?;
    co.finish(&[
        "name",
        "description",
        "duration",
        "step",
        "scheme",
        "extrapolation",
        "order",
        "error_target",
        "min_step",
        "max_step",
        "reject_above",
    ])?;

    // Units: read each and learn what it offers.
    let units_table = root.table("units")?.ok_or_else(|| Failure::from(root.err_table("no [units] table")))?;
    let mut inputs_read = vec![path.to_path_buf()];
    struct Pending {
        name: String,
        kind: &'static str,
        file: PathBuf,
        candidate: Candidate,
        start: Vec<(String, String)>,
        derivatives: Option<usize>,
        offered_in: Vec<Variable>,
        offered_out: Vec<Variable>,
        used_in: Vec<usize>,
        used_out: Vec<usize>,
    }
    let mut pending: Vec<Pending> = Vec::new();
    for key in units_table.keys() {
        let u = units_table.table(&key)?.ok_or_else(|| Failure::from(units_table.err(&key, "expected a table")))?;
        if key.contains('.') || key.is_empty() {
            return Err(units_table.err(&key, format!("unit name `{key}`: a name without dots")).into());
        }
        let kind = u.req_string("kind")?;
        let rel = u.req_string("file")?;
        let file = dir.join(&rel);
        inputs_read.push(file.clone());
        let (kind, candidate, start, derivatives) = match kind.as_str() {
            "model" => {
                let mut model =
                    Model::load(&file).map_err(|e| Failure::from(u.err("file", format!("{rel}: {}", e))))?;
                let set = u.strings("set")?.unwrap_or_default();
                crate::inputs::apply_set(&mut model, &set).map_err(|f| Failure::from(u.err("set", f.message)))?;
                let stepper =
                    Stepper::new(&model).map_err(|f| Failure::from(u.err("file", format!("{rel}: {}", f.message))))?;
                u.finish(&["kind", "file", "set"])?;
                ("model", Candidate::Model(Box::new(stepper)), vec![], None)
            }
            "fmu" => {
                let fmu = Fmu::load(&file).map_err(|e| Failure::from(u.err("file", e.to_string())))?;
                let mut start = Vec::new();
                for s in u.strings("start")?.unwrap_or_default() {
                    let (n, v) = s
                        .split_once('=')
                        .ok_or_else(|| Failure::from(u.err("start", format!("`{s}`: expected NAME=VALUE"))))?;
                    let var = fmu.variable(n.trim()).map_err(|e| Failure::from(u.err("start", e.to_string())))?;
                    seatdyn_fmi::parse_value(var, v).map_err(|m| Failure::from(u.err("start", m)))?;
                    start.push((n.trim().to_string(), v.trim().to_string()));
                }
                let derivatives = match u.integer("input_derivatives")? {
                    None => None,
                    Some(d) if d <= 2 => Some(d as usize),
                    Some(d) => return Err(u.err("input_derivatives", format!("{d}: expected 0, 1 or 2")).into()),
                };
                u.finish(&["kind", "file", "start", "input_derivatives"])?;
                ("fmu", Candidate::Fmu(fmu), start, derivatives)
            }
            "fe-cushion" => {
                let setup = crate::fe_rig::load_setup(&file)
                    .map_err(|f| Failure::from(u.err("file", format!("{rel}: {}", f.message))))?;
                let mass = u.req_number("seated_mass", seatdyn_model::units::Dim::MASS)?.si;
                if mass <= 0.0 {
                    return Err(u.err("seated_mass", "expected a mass > 0 kg").into());
                }
                let g = u.number("gravity", seatdyn_model::units::Dim::ACCELERATION)?.map_or(9.81, |n| n.si);
                if g <= 0.0 {
                    return Err(u.err("gravity", "expected an acceleration > 0 m/s^2").into());
                }
                u.finish(&["kind", "file", "seated_mass", "gravity"])?;
                (
                    "fe-cushion",
                    Candidate::SeatedCushion { setup: Box::new(setup), mass, weight: mass * g },
                    vec![],
                    None,
                )
            }
            other => {
                return Err(u.err("kind", format!("unit kind `{other}`: expected model, fmu or fe-cushion")).into())
            }
        };
        pending.push(Pending {
            name: key.clone(),
            kind,
            file,
            offered_in: candidate.inputs(),
            offered_out: candidate.outputs(),
            candidate,
            start,
            derivatives,
            used_in: vec![],
            used_out: vec![],
        });
    }
    if pending.is_empty() {
        return Err(units_table.err_table("no units").into());
    }
    let unit_names: Vec<String> = pending.iter().map(|p| p.name.clone()).collect();
    let unit_index = |r: &Reader, key: &str, name: &str| -> Result<usize, Failure> {
        unit_names
            .iter()
            .position(|p| p == name)
            .ok_or_else(|| Failure::from(r.err(key, format!("no unit `{name}` (units: {})", unit_names.join(", ")))))
    };

    // Connections: output -> input, with the unit conversion.
    let mut links = Vec::new();
    let mut connections = Vec::new();
    let mut driven: Vec<(usize, usize, usize)> = Vec::new();
    for (k, c) in root.tables("connections")?.iter().enumerate() {
        let from = c.req_string("from")?;
        let to = c.req_string("to")?;
        let (fu, fv) = split_ref(c, "from", &from)?;
        let (tu, tv) = split_ref(c, "to", &to)?;
        let (fi, ti) = (unit_index(c, "from", fu)?, unit_index(c, "to", tu)?);
        let fo =
            position(&pending[fi].offered_out, fv).ok_or_else(|| {
                Failure::from(c.err(
                    "from",
                    format!("unit `{fu}` has no output `{fv}` (outputs: {})", list(&pending[fi].offered_out)),
                ))
            })?;
        let tin = position(&pending[ti].offered_in, tv).ok_or_else(|| {
            Failure::from(
                c.err("to", format!("unit `{tu}` has no input `{tv}` (inputs: {})", list(&pending[ti].offered_in))),
            )
        })?;
        if let Some((_, _, other)) = driven.iter().find(|(u, i, _)| *u == ti && *i == tin) {
            return Err(c.err("to", format!("`{to}` is driven by connection {other} already")).into());
        }
        driven.push((ti, tin, k));
        let (from_unit, to_unit) = (pending[fi].offered_out[fo].unit.clone(), pending[ti].offered_in[tin].unit.clone());
        let (gain, how) = match c.number("gain", seatdyn_model::units::Dim::NONE)? {
            Some(g) => (g.si, "given".to_string()),
            None => conversion(&from_unit, &to_unit)
                .map_err(|m| Failure::from(c.err("to", format!("`{from}` to `{to}`: {m}"))))?,
        };
        c.finish(&["from", "to", "gain"])?;
        // Indices into the connected unit's own input and output lists.
        let out_slot = slot(&mut pending[fi].used_out, fo);
        pending[ti].used_in.push(tin);
        let in_slot = pending[ti].used_in.len() - 1;
        links.push(Link { from: (fi, out_slot), to: (ti, in_slot), gain });
        connections.push(Connection { from: from.clone(), to: to.clone(), unit: to_unit, gain, conversion: how });
    }

    // Outputs: named channels, else every connection's source.
    let mut channels = Vec::new();
    if let Some(o) = root.table("output")? {
        for ch in o.strings("channels")?.unwrap_or_default() {
            let (un, vn) = split_ref(&o, "channels", &ch)?;
            let ui = unit_index(&o, "channels", un)?;
            let oi = position(&pending[ui].offered_out, vn).ok_or_else(|| {
                Failure::from(o.err(
                    "channels",
                    format!("unit `{un}` has no output `{vn}` (outputs: {})", list(&pending[ui].offered_out)),
                ))
            })?;
            let slot = slot(&mut pending[ui].used_out, oi);
            channels.push((ui, slot, ch.clone(), pending[ui].offered_out[oi].unit.clone()));
        }
        o.finish(&["channels"])?;
    }
    if channels.is_empty() {
        for l in &links {
            let p = &pending[l.from.0];
            let var = &p.offered_out[p.used_out[l.from.1]];
            let label = format!("{}.{}", p.name, var.name);
            if !channels.iter().any(|c: &(usize, usize, String, String)| c.2 == label) {
                channels.push((l.from.0, l.from.1, label, var.unit.clone()));
            }
        }
    }
    if channels.is_empty() {
        return Err(root.err_table("nothing to output: no connections and no [output] channels").into());
    }
    // Every step keeps each channel and each connection's error as a number (8 bytes)
    // and, for the result files, as CSV text (about 24 bytes).
    let steps = (duration / settings.min_step.min(step)).ceil();
    let bytes = steps * (channels.len() + links.len()) as f64 * 32.0;
    seatdyn_signal::limits::check_memory(bytes, &format!("{steps:.3e} communication steps (lengthen the step)"))
        .map_err(|m| Failure::from(co.err("step", m)))?;
    let order = match order_names {
        None => (0..pending.len()).collect(),
        Some(names) => {
            let idx = names.iter().map(|n| unit_index(&co, "order", n)).collect::<Result<Vec<_>, _>>()?;
            let mut sorted = idx.clone();
            sorted.sort_unstable();
            if sorted != (0..pending.len()).collect::<Vec<_>>() {
                return Err(co.err("order", "expected every unit once").into());
            }
            idx
        }
    };
    root.finish(&["cosim", "units", "connections", "output"])?;

    let mut units = Vec::new();
    let mut info = Vec::new();
    for p in pending {
        info.push(UnitInfo {
            name: p.name.clone(),
            kind: p.kind,
            file: p.file.clone(),
            inputs: p.used_in.iter().map(|&i| p.offered_in[i].name.clone()).collect(),
            outputs: p.used_out.iter().map(|&o| p.offered_out[o].name.clone()).collect(),
        });
        let unit = Unit::connect(p.candidate, &p.name, &p.used_in, &p.used_out, &p.start, p.derivatives)
            .map_err(|m| bad(format!("{file}: unit `{}`: {m}", p.name)))?;
        units.push(unit);
    }
    Ok(Plan {
        name,
        description,
        duration,
        settings,
        order,
        units,
        info,
        links,
        connections,
        channels,
        inputs: inputs_read,
    })
}

#[cfg(test)]
mod tests {
    use super::conversion;

    #[test]
    fn units_convert_by_their_si_factors_and_other_quantities_are_refused() {
        assert_eq!(conversion("kN", "N").unwrap().0, 1000.0);
        assert!((conversion("mm/s", "m/s").unwrap().0 - 1e-3).abs() < 1e-18);
        assert_eq!(conversion("m/s^2", "m/s^2").unwrap(), (1.0, "same unit".into()));
        assert!(conversion("N", "m").unwrap_err().contains("different quantities"));
        // FMI's "m/s2" (BouncingBall) is not a unit seatdyn reads: passed unchanged, said so.
        let (g, how) = conversion("m/s2", "m/s^2").unwrap();
        assert!(g == 1.0 && how.starts_with("not checked"), "{how}");
        assert!(conversion("", "N").unwrap().1.starts_with("not checked"));
    }
}
