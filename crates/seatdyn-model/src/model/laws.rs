//! The `[elements.NAME]` tables of a model file: each element type's law read with
//! its parameters (units, bounds), and the law's numbers by their field names.

use super::*;

/// Mutable numeric fields of a law, with their names in the file.
pub(super) fn law_fields(law: &mut Law) -> Vec<(String, &mut f64)> {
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

pub(super) fn power_law(t: &Reader, ctx: &mut Ctx) -> Result<PowerLaw, ModelError> {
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

pub(super) fn parse_law(t: &Reader, ty: &str, ctx: &mut Ctx) -> Result<Law, ModelError> {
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
