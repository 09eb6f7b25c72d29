//! Any number of units joined by links (one unit's output to another's input, with a
//! gain for the unit conversion), advanced by one master: Jacobi (all at once, every
//! input extrapolated) or Gauss–Seidel in a given order (an input whose source has
//! already advanced over the step is interpolated through its new value, the others
//! are extrapolated).
//!
//! The coupling error of a link is measured where its input was extrapolated: the
//! source output predicted for the end of the step minus the one the source then
//! computed, times the gain (in the input's unit).

use crate::{CosimError, History, Scheme, Settings, Subsystem};

/// Every unit's saved state and the master's histories at the start of a step.
type Rollback = (Vec<Box<dyn std::any::Any>>, Vec<History>);

/// One connection: output `from.1` of unit `from.0` drives input `to.1` of unit
/// `to.0`, multiplied by `gain` (the unit conversion, 1 if none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    pub from: (usize, usize),
    pub to: (usize, usize),
    pub gain: f64,
}

/// One communication step of the network.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkRecord {
    /// Time at the end of the step, s.
    pub t: f64,
    pub step: f64,
    /// Every unit's outputs at `t`.
    pub outputs: Vec<Vec<f64>>,
    /// Every unit's outputs as extrapolated to `t` before the step.
    pub predicted: Vec<Vec<f64>>,
    /// Per link: the coupling error of this step where the input was extrapolated
    /// (`None` where it was interpolated, the source having advanced first).
    pub errors: Vec<Option<f64>>,
}

impl NetworkRecord {
    /// The largest coupling error of the step over the links.
    pub fn max_error(&self) -> f64 {
        self.errors.iter().flatten().fold(0.0, |a, &e| a.max(e))
    }
}

/// The values and first and second derivatives at `t` of inputs that are given as a
/// polynomial of degree <= 2 over `[t, t + h]`, exact from its values at `t`,
/// `t + h/2` and `t + h` (what a unit that takes input derivatives, such as an FMU
/// with `canInterpolateInputs`, is passed).
pub fn input_rates(inputs: &dyn Fn(f64, &mut [f64]), t: f64, h: f64, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut u0, mut um, mut u1) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    inputs(t, &mut u0);
    inputs(t + 0.5 * h, &mut um);
    inputs(t + h, &mut u1);
    let d1 = (0..n).map(|i| (-3.0 * u0[i] + 4.0 * um[i] - u1[i]) / h).collect();
    let d2 = (0..n).map(|i| 4.0 * (u0[i] - 2.0 * um[i] + u1[i]) / (h * h)).collect();
    (u0, d1, d2)
}

/// Checks the links against the units: every link's ends exist, no input is driven
/// twice. Returns, per unit, the link driving each of its inputs (`None`: undriven,
/// held at 0).
fn drivers(units: &[&mut dyn Subsystem], links: &[Link]) -> Result<Vec<Vec<Option<usize>>>, CosimError> {
    let mut by_input: Vec<Vec<Option<usize>>> = units.iter().map(|u| vec![None; u.n_inputs()]).collect();
    for (k, l) in links.iter().enumerate() {
        let bad = |why: String| CosimError::Link { link: k, message: why };
        let (fu, fo) = l.from;
        let (tu, ti) = l.to;
        if fu >= units.len() || tu >= units.len() {
            return Err(bad(format!("unit {} of {}", fu.max(tu), units.len())));
        }
        if fo >= units[fu].n_outputs() {
            return Err(bad(format!("output {fo} of unit {fu}, which has {}", units[fu].n_outputs())));
        }
        let slot = by_input[tu]
            .get_mut(ti)
            .ok_or_else(|| bad(format!("input {ti} of unit {tu}, which has {}", units[tu].n_inputs())))?;
        if let Some(other) = slot.replace(k) {
            return Err(bad(format!("input {ti} of unit {tu} is driven by link {other} already")));
        }
        if !l.gain.is_finite() {
            return Err(bad(format!("gain {}", l.gain)));
        }
    }
    Ok(by_input)
}

/// Runs the network from the units' common current time to `t_end`; `order` is the
/// Gauss–Seidel order (every unit once; ignored by Jacobi). `on_step` sees every
/// accepted communication step. Returns the number of rejected steps.
pub fn run_network(
    units: &mut [&mut dyn Subsystem],
    links: &[Link],
    order: &[usize],
    settings: &Settings,
    t_end: f64,
    mut on_step: impl FnMut(&NetworkRecord),
) -> Result<u64, CosimError> {
    if settings.extrapolation > 2 {
        return Err(CosimError::Degree(settings.extrapolation));
    }
    if !(settings.step.is_finite() && settings.step > 0.0) {
        return Err(CosimError::Step(settings.step));
    }
    let n = units.len();
    let mut sorted = order.to_vec();
    sorted.sort_unstable();
    if sorted != (0..n).collect::<Vec<_>>() {
        return Err(CosimError::Order(order.to_vec()));
    }
    let driver = drivers(units, links)?;
    let degree = settings.extrapolation;
    let t0 = units.first().map_or(0.0, |u| u.time());
    let mut hist: Vec<History> = vec![History::default(); n];
    for (j, u) in units.iter().enumerate() {
        let mut y = vec![0.0; u.n_outputs()];
        u.outputs(&mut y);
        if settings.start_at_rest {
            for k in (1..=2).rev() {
                hist[j].push(t0 - k as f64 * settings.step, y.clone());
            }
        }
        hist[j].push(t0, y);
    }
    let mut h = settings.step;
    let mut t = t0;
    let mut steps: u64 = 0;
    let mut rejected: u64 = 0;
    let fixed = settings.error_target.is_none();
    while t < t_end - 1e-12 * t_end.abs().max(1.0) {
        if seatdyn_solve::cancel::requested() {
            return Err(CosimError::Cancelled { t });
        }
        // A fixed step lands on t0 + k H, so that rounding does not accumulate.
        let t_next = if fixed { (t0 + (steps + 1) as f64 * h).min(t_end) } else { (t + h).min(t_end) };
        let step = t_next - t;
        // Before a step that may be rejected: every unit's state and the histories.
        let rejectable = settings.error_target.is_some() && settings.reject_above.is_some() && step > settings.min_step;
        let saved: Option<Rollback> = if rejectable {
            units.iter_mut().map(|u| u.save()).collect::<Option<Vec<_>>>().map(|s| (s, hist.clone()))
        } else {
            None
        };
        let predicted: Vec<Vec<f64>> = hist
            .iter()
            .zip(units.iter())
            .map(|(hs, u)| {
                let mut p = vec![0.0; u.n_outputs()];
                hs.eval(degree, t_next, &mut p);
                p
            })
            .collect();
        // Which sources have advanced this step (their history holds t_next).
        let mut advanced = vec![false; n];
        let mut new_samples: Vec<Option<Vec<f64>>> = vec![None; n];
        let sequence: Vec<usize> = match settings.scheme {
            Scheme::GaussSeidel => order.to_vec(),
            Scheme::Jacobi => (0..n).collect(),
        };
        for &j in &sequence {
            let drive = &driver[j];
            let hist_ref = &hist;
            let advanced_ref = &advanced;
            let inputs = |s: f64, u: &mut [f64]| {
                let mut y = Vec::new();
                for (i, slot) in drive.iter().enumerate() {
                    u[i] = match slot {
                        None => 0.0,
                        Some(k) => {
                            let l = &links[*k];
                            let src = l.from.0;
                            let d = if advanced_ref[src] { degree.max(1) } else { degree };
                            y.resize(hist_ref[src].width(), 0.0);
                            hist_ref[src].eval(d, s, &mut y);
                            l.gain * y[l.from.1]
                        }
                    };
                }
            };
            units[j].advance(step, &inputs).map_err(|message| CosimError::Subsystem { side: j + 1, t, message })?;
            let mut y = vec![0.0; units[j].n_outputs()];
            units[j].outputs(&mut y);
            if settings.scheme == Scheme::GaussSeidel {
                hist[j].push(t_next, y);
                advanced[j] = true;
            } else {
                new_samples[j] = Some(y);
            }
        }
        for (j, s) in new_samples.into_iter().enumerate() {
            if let Some(y) = s {
                hist[j].push(t_next, y);
            }
        }
        // A link's input was extrapolated unless its source advanced before its
        // consumer (Gauss–Seidel).
        let position = |j: usize| sequence.iter().position(|&x| x == j).unwrap_or(0);
        let outputs: Vec<Vec<f64>> = hist.iter().map(|hs| hs.newest().to_vec()).collect();
        let errors = links
            .iter()
            .map(|l| {
                let interpolated = settings.scheme == Scheme::GaussSeidel && position(l.from.0) < position(l.to.0);
                (!interpolated).then(|| (l.gain * (predicted[l.from.0][l.from.1] - outputs[l.from.0][l.from.1])).abs())
            })
            .collect();
        let record = NetworkRecord { t: t_next, step, outputs, predicted, errors };
        if let (Some(target), Some(limit), Some((states, old))) = (settings.error_target, settings.reject_above, saved)
        {
            let error = record.max_error();
            if error > limit * target {
                // Rejected: every unit back to the start of the step, the step shorter.
                for (j, (u, s)) in units.iter_mut().zip(&states).enumerate() {
                    u.restore(s.as_ref()).map_err(|message| CosimError::Subsystem { side: j + 1, t, message })?;
                }
                hist = old;
                let ratio = (target / error).powf(1.0 / (degree as f64 + 1.0));
                h = (step * ratio.clamp(0.2, 0.9)).max(settings.min_step);
                rejected += 1;
                continue;
            }
        }
        on_step(&record);
        t = t_next;
        steps += 1;
        if let Some(target) = settings.error_target {
            // The coupling error of degree-p extrapolation scales as H^(p+1).
            let error = record.max_error();
            let ratio = if error > 0.0 { (target / error).powf(1.0 / (degree as f64 + 1.0)) } else { 2.0 };
            h = (step * ratio.clamp(0.5, 2.0)).clamp(settings.min_step, settings.max_step);
        }
    }
    Ok(rejected)
}
