//! Poincare sections: stroboscopic (the state once per forcing period, at a phase) and
//! hyperplane crossings `n . y = c` in a chosen direction, located on the dense output.

use crate::DynamicsError;
use seatdyn_solve::{integrate_switching, Dense, Method, Options, Stats, Switching};

/// Integration settings shared by the section tools.
#[derive(Debug, Clone)]
pub struct Integration {
    pub method: Method,
    pub rtol: f64,
    pub atol: f64,
}

impl Default for Integration {
    fn default() -> Self {
        Integration { method: Method::Dop853, rtol: 1e-9, atol: 1e-12 }
    }
}

/// A stroboscopic section: the sampled states, and where the run ended.
#[derive(Debug, Clone)]
pub struct Section {
    pub points: Vec<Vec<f64>>,
    /// State at the last sample (for continuation).
    pub final_state: Vec<f64>,
    pub t_end: f64,
}

/// States sampled at `t0 + (transient + j + phase) period`, `j = 0 .. points`.
#[allow(clippy::too_many_arguments)]
pub fn stroboscopic<S: Switching>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    period: f64,
    transient: usize,
    points: usize,
    phase: f64,
    int: &Integration,
) -> Result<Section, DynamicsError> {
    if period.is_nan() || period <= 0.0 {
        return Err(DynamicsError::Invalid(format!("the forcing period must be > 0 s, found {period}")));
    }
    let t_last = t0 + (transient as f64 + phase + points as f64) * period;
    if !t_last.is_finite() {
        return Err(DynamicsError::Invalid(format!(
            "the run would end at t = {t_last:e} s: {transient} + {points} periods of {period:e} s are beyond floating point"
        )));
    }
    // Only the states at the section times are needed: no dense output.
    let opts = Options {
        rtol: int.rtol,
        atol: int.atol,
        dense_output: false,
        max_steps: crate::step_budget(1.0),
        ..Options::default()
    };
    let mut stats = Stats::default();
    let (mut t, mut y, mut h) = (t0, y0.to_vec(), 0.0);
    let t_first = t0 + (transient as f64 + phase) * period;
    if t_first > t0 {
        let first = Options { max_steps: crate::step_budget(transient as f64 + phase), ..opts.clone() };
        integrate_switching(sys, int.method, &mut t, &mut y, t_first, &first, &mut h, &mut stats, |_, _| {})?;
    }
    let mut out = vec![y.clone()];
    for j in 1..points {
        let t_next = t_first + j as f64 * period;
        integrate_switching(sys, int.method, &mut t, &mut y, t_next, &opts, &mut h, &mut stats, |_, _| {})?;
        out.push(y.clone());
    }
    Ok(Section { points: out, final_state: y, t_end: t })
}

/// A hyperplane `normal . y = offset`, crossed in `direction` (+1 increasing, -1
/// decreasing, 0 both).
#[derive(Debug, Clone)]
pub struct Hyperplane {
    pub normal: Vec<f64>,
    pub offset: f64,
    pub direction: i8,
}

impl Hyperplane {
    fn g(&self, y: &[f64]) -> f64 {
        self.normal.iter().zip(y).map(|(a, b)| a * b).sum::<f64>() - self.offset
    }
    fn crossed(&self, a: f64, b: f64) -> bool {
        match self.direction {
            1 => a < 0.0 && b >= 0.0,
            -1 => a > 0.0 && b <= 0.0,
            _ => (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0),
        }
    }
}

/// Locates a crossing of `plane` inside a dense step by bisection on the interpolant.
fn locate(d: &Dense, plane: &Hyperplane, mut ta: f64, mut tb: f64, buf: &mut [f64]) -> f64 {
    d.eval(ta, buf);
    let ga = plane.g(buf);
    for _ in 0..80 {
        let tm = 0.5 * (ta + tb);
        d.eval(tm, buf);
        let gm = plane.g(buf);
        if (gm >= 0.0) == (ga >= 0.0) {
            ta = tm;
        } else {
            tb = tm;
        }
        if tb - ta <= 1e-14 * tb.abs().max(1.0) {
            break;
        }
    }
    tb
}

/// `(time, state)` at the first `points` crossings of `plane` after `t0 + transient`,
/// searching at most `t_max` seconds.
#[allow(clippy::too_many_arguments)]
pub fn hyperplane_section<S: Switching>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    plane: &Hyperplane,
    transient: f64,
    points: usize,
    t_max: f64,
    int: &Integration,
) -> Result<Vec<(f64, Vec<f64>)>, DynamicsError> {
    if plane.normal.len() != y0.len() {
        return Err(DynamicsError::Invalid(format!(
            "the normal has {} components for {} states",
            plane.normal.len(),
            y0.len()
        )));
    }
    let opts = Options { rtol: int.rtol, atol: int.atol, ..Options::default() };
    let mut stats = Stats::default();
    let (mut t, mut y, mut h) = (t0, y0.to_vec(), 0.0);
    if transient > 0.0 {
        integrate_switching(sys, int.method, &mut t, &mut y, t0 + transient, &opts, &mut h, &mut stats, |_, _| {})?;
    }
    let mut out: Vec<(f64, Vec<f64>)> = vec![];
    let mut a = vec![0.0; y.len()];
    let mut b = vec![0.0; y.len()];
    let mut buf = vec![0.0; y.len()];
    let t_end = t + t_max;
    integrate_switching(sys, int.method, &mut t, &mut y, t_end, &opts, &mut h, &mut stats, |_, d| {
        if out.len() >= points {
            return;
        }
        d.eval(d.t0(), &mut a);
        d.eval(d.t1(), &mut b);
        if plane.crossed(plane.g(&a), plane.g(&b)) {
            let tc = locate(d, plane, d.t0(), d.t1(), &mut buf);
            d.eval(tc, &mut buf);
            out.push((tc, buf.clone()));
        }
    })?;
    Ok(out)
}
