//! The `[excitations.NAME]` tables of a model file: each signal (generated, an ISO
//! 7096 class, an ISO 8608 road, a record, an input) read with its parameters, and a
//! signal's numbers by their field names.

use super::*;

pub(super) fn signal_fields(s: &mut Signal) -> Vec<(String, &mut f64)> {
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

pub(super) fn quantity_dim(q: Quantity) -> Dim {
    match q {
        Quantity::Displacement => Dim::LENGTH,
        Quantity::Velocity => Dim::VELOCITY,
        Quantity::Acceleration => Dim::ACCELERATION,
        Quantity::Force => Dim::FORCE,
    }
}

/// Default high-pass of the frequency-domain integration for an excitation table.
pub(super) fn default_f_lo(t: &Reader) -> Result<f64, ModelError> {
    let sweep_min = match (t.number("f0", Dim::FREQUENCY)?, t.number("f1", Dim::FREQUENCY)?) {
        (Some(a), Some(b)) => Some(0.5 * a.si.min(b.si)),
        _ => None,
    };
    Ok(sweep_min.unwrap_or(0.5))
}

#[allow(clippy::too_many_arguments)]
pub(super) fn parse_excitation(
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
