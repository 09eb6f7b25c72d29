//! Lyapunov exponents of a flow by Benettin's method: the state and `k` tangent vectors
//! are integrated together (`dPhi/dt = J(t, y) Phi` with the system's exact Jacobian),
//! and every `renormalize` seconds the tangent vectors are re-orthonormalized by QR
//! (modified Gram-Schmidt); the exponents are the time averages of `ln |R_ii|`.
//!
//! A periodically forced system written in non-autonomous form (time in the
//! right-hand side) has no zero exponent. The exponents of its stroboscopic map are the
//! flow exponents times the forcing period ([`LyapunovResult::per_period`]).
//!
//! Non-smooth elements: between events the one-sided Jacobian of each side propagates
//! the tangent; at an event (a kink of |v| in Bouc-Wen, an end stop or contact reached,
//! the linear zone of a power-law damper) the tangent vectors take the saltation jump of
//! the crossing ([`crate::saltation`]), the identity where the right-hand side is
//! continuous and the jump a damped contact makes on impact. Laws that switch modes at
//! their events (exact stick/slip friction) are not supported: use the regularized
//! friction (`tanh(v / v_eps)`), whose Jacobian is exact and whose exponents converge as
//! `v_eps` falls.

use crate::DynamicsError;
use seatdyn_solve::{integrate_switching, Direction, Method, OdeSystem, Options, Stats, Switching};
use std::cell::RefCell;

/// Settings of a Lyapunov computation.
#[derive(Debug, Clone)]
pub struct LyapunovSettings {
    /// Number of exponents (1 for the largest, up to the state dimension).
    pub exponents: usize,
    /// Time integrated before averaging starts, s.
    pub transient: f64,
    /// Averaging time, s.
    pub duration: f64,
    /// Interval between re-orthonormalizations, s.
    pub renormalize: f64,
    /// Points of the convergence history.
    pub history_points: usize,
    pub method: Method,
    pub rtol: f64,
    pub atol: f64,
}

impl Default for LyapunovSettings {
    fn default() -> Self {
        LyapunovSettings {
            exponents: 1,
            transient: 100.0,
            duration: 1000.0,
            renormalize: 1.0,
            history_points: 100,
            method: Method::Dop853,
            rtol: 1e-9,
            atol: 1e-12,
        }
    }
}

/// Exponents (1/s, largest first) with their convergence history.
#[derive(Debug, Clone)]
pub struct LyapunovResult {
    pub exponents: Vec<f64>,
    /// `(averaging time, exponents so far)`.
    pub history: Vec<(f64, Vec<f64>)>,
    /// Final state.
    pub state: Vec<f64>,
    pub stats: Stats,
}

impl LyapunovResult {
    /// The sum of the exponents computed: the mean divergence of the flow when all of
    /// them were, else only the sum of the largest.
    pub fn sum(&self) -> f64 {
        self.exponents.iter().sum()
    }
    /// Exponents of the stroboscopic map of period `period` (per forcing period).
    pub fn per_period(&self, period: f64) -> Vec<f64> {
        self.exponents.iter().map(|l| l * period).collect()
    }
}

/// The state augmented with `k` tangent vectors, `[y, phi_1, .., phi_k]`.
pub(crate) struct Tangent<'a, S: OdeSystem> {
    pub(crate) sys: &'a S,
    pub(crate) n: usize,
    pub(crate) k: usize,
    pub(crate) jac: RefCell<Vec<f64>>,
}

impl<'a, S: OdeSystem> Tangent<'a, S> {
    /// `sys` with `k` tangent vectors.
    pub(crate) fn new(sys: &'a S, k: usize) -> Self {
        let n = sys.dim();
        Tangent { sys, n, k, jac: RefCell::new(vec![0.0; n * n]) }
    }
}

impl<S: OdeSystem> OdeSystem for Tangent<'_, S> {
    fn dim(&self) -> usize {
        self.n * (self.k + 1)
    }
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        self.sys.rhs(t, &y[..n], &mut dy[..n]);
        let mut jac = self.jac.borrow_mut();
        self.sys.jacobian(t, &y[..n], &mut jac);
        for c in 0..self.k {
            let phi = &y[n * (c + 1)..n * (c + 2)];
            for r in 0..n {
                let row = &jac[r * n..(r + 1) * n];
                dy[n * (c + 1) + r] = row.iter().zip(phi).map(|(a, b)| a * b).sum();
            }
        }
    }
    /// Block-diagonal approximation (the tangent columns' dependence on y through J is
    /// left out): enough for the implicit solver's Newton matrix.
    fn jacobian(&self, t: f64, y: &[f64], out: &mut [f64]) {
        let n = self.n;
        let m = self.dim();
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut jac = self.jac.borrow_mut();
        self.sys.jacobian(t, &y[..n], &mut jac);
        for b in 0..=self.k {
            for r in 0..n {
                for c in 0..n {
                    out[(b * n + r) * m + b * n + c] = jac[r * n + c];
                }
            }
        }
    }
    fn n_events(&self) -> usize {
        self.sys.n_events()
    }
    fn events(&self, t: f64, y: &[f64], g: &mut [f64]) {
        self.sys.events(t, &y[..self.n], g)
    }
    fn event_direction(&self, i: usize) -> Direction {
        self.sys.event_direction(i)
    }
}

/// At every event the tangent vectors take the saltation jump of the crossing
/// ([`crate::saltation`]: the identity where the field is continuous).
impl<S: OdeSystem> Switching for Tangent<'_, S> {
    fn on_event(&mut self, index: usize, t: f64, y: &mut [f64]) {
        crate::saltation::apply(self.sys, index, t, y, self.n, self.k);
    }
}

/// Orthonormalizes the `k` columns of length `n` in `v` in place; returns the norms
/// (the diagonal of R).
pub fn gram_schmidt(v: &mut [f64], n: usize, k: usize) -> Vec<f64> {
    let mut r = vec![0.0; k];
    for c in 0..k {
        for p in 0..c {
            let dot: f64 = (0..n).map(|i| v[c * n + i] * v[p * n + i]).sum();
            for i in 0..n {
                v[c * n + i] -= dot * v[p * n + i];
            }
        }
        let norm = (0..n).map(|i| v[c * n + i].powi(2)).sum::<f64>().sqrt();
        r[c] = norm;
        if norm > 0.0 {
            for i in 0..n {
                v[c * n + i] /= norm;
            }
        }
    }
    r
}

/// The Lyapunov exponents of `sys` from `(t0, y0)`. `sys` must not switch modes at its
/// events (see the module notes); its events only restart the integration.
pub fn spectrum<S: Switching>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    s: &LyapunovSettings,
) -> Result<LyapunovResult, DynamicsError> {
    let n = sys.dim();
    let k = s.exponents;
    if k == 0 || k > n {
        return Err(DynamicsError::Invalid(format!(
            "exponents must be between 1 and the state dimension {n}, found {k}"
        )));
    }
    if !(s.renormalize > 0.0 && s.duration >= s.renormalize) || s.transient < 0.0 {
        return Err(DynamicsError::Invalid("need transient >= 0 and duration >= renormalize > 0".into()));
    }
    if !(t0 + s.transient + s.duration).is_finite() {
        return Err(DynamicsError::Invalid(format!(
            "the run would end at t = {:e} s: a transient of {:e} s and an average over {:e} s are beyond floating point",
            t0 + s.transient + s.duration,
            s.transient,
            s.duration
        )));
    }
    let opts = Options {
        rtol: s.rtol,
        atol: s.atol,
        dense_output: false,
        max_steps: crate::step_budget(1.0),
        ..Options::default()
    };
    let transient_opts = Options { max_steps: crate::step_budget(s.transient / s.renormalize), ..opts.clone() };
    let mut stats = Stats::default();
    // Transient on the state alone.
    let mut y = y0.to_vec();
    let mut t = t0;
    let mut h = 0.0;
    if s.transient > 0.0 {
        integrate_switching(
            sys,
            s.method,
            &mut t,
            &mut y,
            t0 + s.transient,
            &transient_opts,
            &mut h,
            &mut stats,
            |_, _| {},
        )?;
    }
    // Augmented state with identity tangent vectors.
    let mut z = vec![0.0; n * (k + 1)];
    z[..n].copy_from_slice(&y);
    for c in 0..k {
        z[n * (c + 1) + c] = 1.0;
    }
    let sys_ref: &S = sys;
    let mut tan = Tangent::new(sys_ref, k);
    let steps = (s.duration / s.renormalize).round() as usize;
    let every = (steps / s.history_points.max(1)).max(1);
    let mut sums = vec![0.0; k];
    let mut history = vec![];
    let start = t;
    let mut h = 0.0;
    for step in 1..=steps {
        let t_next = start + step as f64 * s.renormalize;
        integrate_switching(&mut tan, s.method, &mut t, &mut z, t_next, &opts, &mut h, &mut stats, |_, _| {})?;
        let r = gram_schmidt(&mut z[n..], n, k);
        for c in 0..k {
            if r[c] <= 0.0 || !r[c].is_finite() {
                return Err(DynamicsError::Invalid(format!("tangent vector {c} collapsed at t = {t}")));
            }
            sums[c] += r[c].ln();
        }
        if step % every == 0 || step == steps {
            let elapsed = t - start;
            history.push((elapsed, sums.iter().map(|v| v / elapsed).collect()));
        }
    }
    let elapsed = t - start;
    Ok(LyapunovResult { exponents: sums.iter().map(|v| v / elapsed).collect(), history, state: z[..n].to_vec(), stats })
}
