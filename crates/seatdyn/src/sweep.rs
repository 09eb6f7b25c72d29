//! Parameter sweeps: design points (full factorial, Latin hypercube), each point's
//! random seed, and one point's task evaluated to a row of named figures. The Python
//! module's `seatdyn.sweep` distributes points over threads or a Dask cluster and
//! calls [`evaluate`] for each; the figures depend only on the model, the point, its
//! index and the sweep seed, never on where or in which order the point ran.
//!
//! Parameter values are given as `Model::set` takes them: in the unit the model file
//! used for that field, else SI.

use crate::failure::{bad, Failure};
use crate::jobs::dynamics::{self, Forcing};
use crate::jobs::inspect::static_state;
use crate::output::channel_stats;
use nalgebra::Complex;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use seatdyn_model::model::ExcitationSource;
use seatdyn_model::simulate::RunOptions;
use seatdyn_model::Model;
use seatdyn_signal::comfort::figures;
use seatdyn_signal::weighting::Weighting;
use seatdyn_signal::Signal;

/// One design point: parameter paths and values, in the order given.
pub type Point = Vec<(String, f64)>;

/// The largest design a helper builds (a guard against a typo such as 1e9 points).
pub const MAX_POINTS: usize = 10_000_000;

/// Every combination of the factors' levels (full factorial), the last factor
/// varying fastest.
pub fn full_factorial(factors: &[(String, Vec<f64>)]) -> Result<Vec<Point>, Failure> {
    let mut total = 1usize;
    for (path, levels) in factors {
        if levels.is_empty() {
            return Err(bad(format!("factor `{path}`: no levels")));
        }
        if let Some(v) = levels.iter().find(|v| !v.is_finite()) {
            return Err(bad(format!("factor `{path}`: level {v} is not a finite number")));
        }
        total = total.checked_mul(levels.len()).filter(|&n| n <= MAX_POINTS).ok_or_else(|| {
            bad(format!("the grid has more than {MAX_POINTS} points: use Latin hypercube samples instead"))
        })?;
    }
    let mut points = Vec::with_capacity(total);
    for k in 0..total {
        let mut rest = k;
        let mut p: Point = vec![(String::new(), 0.0); factors.len()];
        for (j, (path, levels)) in factors.iter().enumerate().rev() {
            p[j] = (path.clone(), levels[rest % levels.len()]);
            rest /= levels.len();
        }
        points.push(p);
    }
    Ok(points)
}

/// `n` Latin hypercube samples of the box `bounds` (path, low, high): each range is
/// cut into `n` equal strata, every stratum holds exactly one sample per parameter,
/// and the strata are paired at random; the position within a stratum is uniform.
/// The same seed gives the same samples.
pub fn latin_hypercube(bounds: &[(String, f64, f64)], n: usize, seed: u64) -> Result<Vec<Point>, Failure> {
    if n == 0 || n > MAX_POINTS {
        return Err(bad(format!("the number of samples must be in 1..={MAX_POINTS}, found {n}")));
    }
    for (path, lo, hi) in bounds {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(bad(format!("bounds of `{path}`: expected finite low <= high, found ({lo}, {hi})")));
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut points: Vec<Point> = (0..n).map(|_| Vec::with_capacity(bounds.len())).collect();
    for (path, lo, hi) in bounds {
        let mut strata: Vec<usize> = (0..n).collect();
        // Fisher-Yates shuffle.
        for i in (1..n).rev() {
            strata.swap(i, rng.random_range(0..=i));
        }
        for (p, s) in points.iter_mut().zip(strata) {
            let u: f64 = rng.random();
            p.push((path.clone(), lo + (hi - lo) * (s as f64 + u) / n as f64));
        }
    }
    Ok(points)
}

/// The random seed of point `index` of a sweep seeded with `seed`: a ChaCha8 stream
/// keyed by both, so neighbouring indices give unrelated seeds.
pub fn point_seed(seed: u64, index: u64) -> u64 {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&index.to_le_bytes());
    ChaCha8Rng::from_seed(key).next_u64()
}

/// Gives every random excitation of the model (random, ISO 7096, road profile) its own
/// seed drawn from `seed`, in file order. Returns how many were reseeded.
pub fn reseed(model: &mut Model, seed: u64) -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut count = 0;
    for x in &mut model.excitations {
        if let ExcitationSource::Generated(
            Signal::Random { seed: s, .. } | Signal::Iso7096 { seed: s, .. } | Signal::Shaped { seed: s, .. },
        ) = &mut x.source
        {
            *s = rng.next_u64();
            count += 1;
        }
    }
    count
}

/// What is computed at each point.
#[derive(Debug, Clone)]
pub enum Task {
    /// A dynamic run: r.m.s., peak and crest factor of each channel (all when
    /// `channels` is empty) and, for acceleration channels (`.a`), the ISO 2631-1
    /// figures with `weighting`: a_w and MTVV (m/s^2), VDV (m/s^1.75), MSDV (m/s^1.5).
    Simulate { options: RunOptions, channels: Vec<String>, weighting: Weighting },
    /// The exact frequency response at `frequencies` (Hz), with its largest magnitude
    /// over them and where it is.
    Frf { input: String, output: Option<String>, kind: String, reference: Option<String>, frequencies: Vec<f64> },
    /// The static equilibrium: node positions (m), element forces (N) and extensions (m).
    Equilibrium,
    /// Lyapunov exponents (1/s).
    Lyapunov { forcing: Forcing, exponents: Option<usize>, periods: usize },
    /// The stroboscopic section's regime, period, amplitude and dominant frequency.
    Poincare { forcing: Forcing, channel: String, points: usize, phase: f64, lyapunov: bool },
}

/// One figure of a row.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Number(f64),
    Complex(Complex<f64>),
    Text(String),
    /// Not defined at this point (the period of a chaotic orbit).
    Missing,
}

/// The model of point `index`: a copy of `model` with the sweep's random seeds drawn
/// and the point's parameters set (so a parameter can still override a seed-derived
/// value). Returns it with the point's seed.
pub fn point_model(model: &Model, point: &Point, index: u64, seed: u64) -> Result<(Model, u64), Failure> {
    let mut m = model.clone();
    let s = point_seed(seed, index);
    reseed(&mut m, s);
    for (path, v) in point {
        m.set(path, *v, None)?;
    }
    Ok((m, s))
}

/// Evaluates `task` at point `index` of a sweep seeded with `seed`: the figures, named.
pub fn evaluate(
    model: &Model,
    point: &Point,
    index: u64,
    seed: u64,
    task: &Task,
) -> Result<Vec<(String, Value)>, Failure> {
    let (m, _) = point_model(model, point, index, seed)?;
    let mut row = vec![];
    let mut num = |name: String, v: f64| row.push((name, Value::Number(v)));
    match task {
        Task::Simulate { options, channels, weighting } => {
            let run = crate::run::simulate(&m, options, &mut |_, _| {})?;
            let out = &run.output;
            let chosen: Vec<&String> =
                if channels.is_empty() { out.names.iter().collect() } else { channels.iter().collect() };
            for ch in chosen {
                let x = out.channel(ch).ok_or_else(|| {
                    bad(format!("channel `{ch}`: not an output of the model (channels: {})", out.names.join(", ")))
                })?;
                let (rms, peak, crest) = channel_stats(&x);
                num(format!("{ch}.rms"), rms);
                num(format!("{ch}.peak"), peak);
                num(format!("{ch}.crest_factor"), crest);
                if ch.ends_with(".a") {
                    let g = figures(&weighting.apply_fft(&x, out.fs), out.fs, 1.0);
                    num(format!("{ch}.a_w"), g.aw);
                    num(format!("{ch}.vdv"), g.vdv);
                    num(format!("{ch}.msdv"), g.msdv);
                    num(format!("{ch}.mtvv"), g.mtvv_linear);
                }
            }
            num("steps".into(), out.stats.steps_accepted as f64);
        }
        Task::Frf { input, output, kind, reference, frequencies } => {
            let h = crate::linear::frequency_response(
                &m,
                input,
                output.as_deref(),
                kind,
                reference.as_deref(),
                frequencies,
            )?;
            let (k, top) = h
                .iter()
                .enumerate()
                .fold((0, -1.0), |(k, t), (i, c)| if c.norm() > t { (i, c.norm()) } else { (k, t) });
            num("peak_frequency".into(), frequencies[k]);
            num("peak_magnitude".into(), top);
            for (f, c) in frequencies.iter().zip(&h) {
                row.push((format!("H({f} Hz)"), Value::Complex(*c)));
            }
        }
        Task::Equilibrium => {
            let st = static_state(&m)?;
            for (n, x, _) in &st.positions {
                num(format!("{n}.x"), *x);
            }
            for (n, f, u) in &st.elements {
                num(format!("{n}.f"), *f);
                num(format!("{n}.u"), *u);
            }
        }
        Task::Lyapunov { forcing, exponents, periods } => {
            let r = dynamics::exponents(&m, forcing, *exponents, *periods)?;
            for (i, l) in r.result.exponents.iter().enumerate() {
                num(format!("lambda{}", i + 1), *l);
            }
        }
        Task::Poincare { forcing, channel, points, phase, lyapunov } => {
            let s = dynamics::section(&m, forcing, channel, *points, *phase, *lyapunov)?;
            let d = &s.diagnosis;
            row.push(("regime".into(), Value::Text(d.regime.label())));
            row.push((
                "period_k".into(),
                match d.regime {
                    seatdyn_dynamics::classify::Regime::Periodic(k) => Value::Number(k as f64),
                    _ => Value::Missing,
                },
            ));
            let amplitude = d.x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            row.push((format!("{channel}.amplitude"), Value::Number(amplitude)));
            row.push(("dominant_frequency".into(), d.peaks.first().map_or(Value::Missing, |p| Value::Number(p.0))));
            if let Some(l) = d.exponent {
                row.push(("largest_exponent".into(), Value::Number(l)));
            }
        }
    }
    Ok(row)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the definition of a full factorial design (every combination once,
    /// the last factor fastest, as `itertools.product` orders them).
    #[test]
    fn full_factorial_lists_every_combination_once() {
        let f = vec![("a".to_string(), vec![1.0, 2.0]), ("b".to_string(), vec![10.0, 20.0, 30.0])];
        let p = full_factorial(&f).unwrap();
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], vec![("a".to_string(), 1.0), ("b".to_string(), 10.0)]);
        assert_eq!(p[1], vec![("a".to_string(), 1.0), ("b".to_string(), 20.0)]);
        assert_eq!(p[5], vec![("a".to_string(), 2.0), ("b".to_string(), 30.0)]);
        assert!(full_factorial(&[("a".into(), vec![])]).is_err());
        assert!(full_factorial(&[("a".into(), vec![f64::NAN])]).is_err());
        let huge: Vec<(String, Vec<f64>)> = (0..30).map(|i| (format!("p{i}"), vec![0.0; 10])).collect();
        assert!(full_factorial(&huge).is_err());
    }

    /// Reference: McKay, Beckman and Conover (1979): each of the n strata of every
    /// parameter holds exactly one sample.
    #[test]
    fn latin_hypercube_fills_every_stratum_once() {
        let b = vec![("k".to_string(), 10.0, 20.0), ("c".to_string(), -1.0, 1.0)];
        let n = 50;
        let p = latin_hypercube(&b, n, 7).unwrap();
        for (j, (_, lo, hi)) in b.iter().enumerate() {
            let mut hit = vec![0; n];
            for q in &p {
                let v = q[j].1;
                assert!(v >= *lo && v <= *hi);
                hit[(((v - lo) / (hi - lo)) * n as f64).floor().min(n as f64 - 1.0) as usize] += 1;
            }
            assert!(hit.iter().all(|&h| h == 1), "{hit:?}");
        }
        assert_eq!(p, latin_hypercube(&b, n, 7).unwrap());
        assert_ne!(p, latin_hypercube(&b, n, 8).unwrap());
        assert!(latin_hypercube(&[("k".into(), 2.0, 1.0)], 3, 0).is_err());
    }

    const SPRING: &str = "[model]\nname = \"spring\"\n[nodes.ground]\nkind = \"base\"\n[nodes.mass]\nmass = 2.0\n\
        [elements.spring]\ntype = \"spring\"\na = \"mass\"\nb = \"ground\"\nk = 1000.0\n\
        [elements.damper]\ntype = \"damper\"\na = \"mass\"\nb = \"ground\"\nc = 20.0\n\
        [excitations.floor]\nnode = \"ground\"\nquantity = \"acceleration\"\nsignal = \"random\"\n\
        rms = 1.0\nf_lo = 0.5\nf_hi = 20.0\nduration = 4.0\nseed = 1\n[output]\nfs = 128.0\n";

    fn spring() -> Model {
        Model::parse("spring.toml", SPRING, std::path::Path::new(".")).unwrap()
    }

    /// Reference: the static deflection of a mass on a linear spring, m g / k, and the
    /// spring force m g (compression negative); the point's stiffness is the one used.
    #[test]
    fn equilibrium_task_matches_the_static_deflection() {
        let p: Point = vec![("spring.k".into(), 4000.0)];
        let row = evaluate(&spring(), &p, 0, 0, &Task::Equilibrium).unwrap();
        let get = |n: &str| match row.iter().find(|(k, _)| k == n).map(|r| &r.1) {
            Some(Value::Number(v)) => *v,
            o => panic!("{n}: {o:?}"),
        };
        let g = 9.81; // the model files' default gravity, m/s^2
        assert!((get("spring.u") + 2.0 * g / 4000.0).abs() < 1e-12);
        assert!((get("spring.f") + 2.0 * g).abs() < 1e-9);
    }

    /// The point's seed reaches the random excitation: the same index gives the same
    /// figures, another index other figures, and the base input's r.m.s. is the
    /// excitation's 1 m/s^2 whatever the seed (the generator scales to the r.m.s. exactly).
    #[test]
    fn simulate_task_uses_the_point_seed() {
        let task = Task::Simulate {
            options: RunOptions::default(),
            channels: vec!["ground.a".into(), "mass.a".into()],
            weighting: Weighting::Wk,
        };
        let m = spring();
        let a = evaluate(&m, &vec![], 3, 9, &task).unwrap();
        assert_eq!(a, evaluate(&m, &vec![], 3, 9, &task).unwrap());
        let b = evaluate(&m, &vec![], 4, 9, &task).unwrap();
        assert_ne!(a, b);
        for r in [&a, &b] {
            match &r[0] {
                (n, Value::Number(v)) if n == "ground.a.rms" => assert!((v - 1.0).abs() < 0.02, "{v}"),
                o => panic!("{o:?}"),
            }
        }
        let direct = {
            let (pm, _) = point_model(&m, &vec![], 3, 9).unwrap();
            let run = crate::run::simulate(&pm, &RunOptions::default(), &mut |_, _| {}).unwrap();
            channel_stats(&run.output.channel("mass.a").unwrap()).0
        };
        assert!(a.contains(&("mass.a.rms".to_string(), Value::Number(direct))));
    }

    #[test]
    fn point_seeds_differ_between_points_and_sweeps() {
        let s: Vec<u64> = (0..1000).map(|i| point_seed(1, i)).collect();
        let mut u = s.clone();
        u.sort();
        u.dedup();
        assert_eq!(u.len(), s.len());
        assert_ne!(point_seed(1, 0), point_seed(2, 0));
        assert_eq!(point_seed(3, 5), point_seed(3, 5));
    }
}
