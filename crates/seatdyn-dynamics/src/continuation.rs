//! Continuation of periodic orbits in a parameter: pseudo-arclength continuation of
//! the shooting equations `P^k(x; p) - x = 0` in `u = (x, p)` (Keller's method: a
//! tangent predictor, then Newton on the bordered system with the arclength
//! constraint `t . (u - u_0) = ds`, so the branch passes folds), with the Floquet
//! multipliers at every point and three test functions on them:
//!
//! - fold (a multiplier at +1): `prod (lambda_i - 1)` = det(M - I);
//! - period doubling (a multiplier at -1): `prod (lambda_i + 1)` = det(M + I);
//! - Neimark-Sacker (a complex pair on the unit circle): the bialternate product
//!   `prod_{i<j} (lambda_i lambda_j - 1)`, kept only when the pair that crosses is
//!   complex (a real pair with `lambda_i lambda_j = 1` is a neutral saddle, no
//!   bifurcation).
//!
//! A sign change between two points is located by the Illinois (modified regula
//! falsi) method on the arclength, each trial point corrected onto the branch. At a
//! period doubling the doubled branch can be followed: it leaves the point along the
//! eigenvector `v` of the multiplier -1, so the first point of the period-2k branch
//! solves `P^2k(x) - x = 0` with `v . (x - x*) = ds` (the pitchfork of `P^2k`).
//!
//! `dF/dp` comes from central differences of the flow in the parameter (the system is
//! rebuilt at `p +- h`); it only enters the Newton matrix and the tangent, so the
//! branch points and bifurcation values do not depend on `h`.
//!
//! The continuation is sequential: the same inputs give the same numbers on any
//! thread count.

use crate::orbit::Setup;
use crate::shooting::{
    flow, inf_norm, orbit_amplitude, orbit_from, solve, Multiplier, PeriodicOrbit, ShootingSettings,
};
use crate::DynamicsError;
use seatdyn_solve::Switching;

/// Settings of a continuation.
#[derive(Debug, Clone)]
pub struct ContinuationSettings {
    pub shooting: ShootingSettings,
    /// First arclength step, in the units of `(x, p)` (state units and the
    /// parameter's SI unit together).
    pub ds: f64,
    pub ds_min: f64,
    pub ds_max: f64,
    /// Points per branch at most.
    pub max_points: usize,
    /// Newton iterations of a corrector before the step is halved.
    pub corrector_iterations: usize,
    /// Relative parameter step of the `dF/dp` differences: `h = step (1 + |p|)`.
    pub parameter_step: f64,
    /// Bifurcation points are located to this arclength (and so parameter) interval.
    pub locate_tol: f64,
    /// Period doublings whose doubled branch is followed (0: none; 3 follows
    /// period 1 -> 2 -> 4 -> 8).
    pub doublings: usize,
    /// Samples per forcing period of the orbit amplitude.
    pub amplitude_samples: usize,
}

impl Default for ContinuationSettings {
    fn default() -> Self {
        ContinuationSettings {
            shooting: ShootingSettings::default(),
            ds: 0.01,
            ds_min: 1e-7,
            ds_max: 0.05,
            max_points: 2000,
            corrector_iterations: 6,
            parameter_step: 1e-6,
            locate_tol: 1e-10,
            doublings: 0,
            amplitude_samples: 64,
        }
    }
}

/// A point of a branch.
#[derive(Debug, Clone)]
pub struct BranchPoint {
    pub parameter: f64,
    pub orbit: PeriodicOrbit,
    /// Half the peak-to-peak excursion of every state over the orbit.
    pub amplitude: Vec<f64>,
}

/// The three codimension-one bifurcations of periodic orbits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BifurcationKind {
    /// A multiplier at +1 (saddle-node of orbits: the branch turns back).
    Fold,
    /// A multiplier at -1 (a period-2k orbit is born).
    PeriodDoubling,
    /// A complex pair on the unit circle (a torus is born).
    NeimarkSacker,
}

impl BifurcationKind {
    pub fn label(&self) -> &'static str {
        match self {
            BifurcationKind::Fold => "fold",
            BifurcationKind::PeriodDoubling => "period-doubling",
            BifurcationKind::NeimarkSacker => "neimark-sacker",
        }
    }
    const ALL: [BifurcationKind; 3] =
        [BifurcationKind::Fold, BifurcationKind::PeriodDoubling, BifurcationKind::NeimarkSacker];
}

/// A located bifurcation point.
#[derive(Debug, Clone)]
pub struct Bifurcation {
    pub kind: BifurcationKind,
    pub parameter: f64,
    /// Index of the branch it lies on.
    pub branch: usize,
    /// It lies between this point of the branch and the next.
    pub after: usize,
    pub orbit: PeriodicOrbit,
    /// The critical multiplier (the one nearest +1, -1, or the unit circle's complex
    /// pair, upper half).
    pub multiplier: Multiplier,
}

/// Why a branch ended.
#[derive(Debug, Clone, PartialEq)]
pub enum BranchEnd {
    /// It reached the end of the parameter interval.
    Boundary,
    /// `max_points` points.
    MaxPoints,
    /// The corrector failed down to `ds_min` (the message says where and why).
    Failed(String),
}

/// A branch of period-k orbits.
#[derive(Debug, Clone)]
pub struct Branch {
    pub k: usize,
    pub points: Vec<BranchPoint>,
    /// The bifurcation it was switched from (index into `Continuation::bifurcations`).
    pub from: Option<usize>,
    pub end: BranchEnd,
}

/// Branches and bifurcations, in the order they were found.
#[derive(Debug, Clone)]
pub struct Continuation {
    pub branches: Vec<Branch>,
    pub bifurcations: Vec<Bifurcation>,
    /// Shooting evaluations (flows with monodromy) spent.
    pub evaluations: usize,
}

/// A corrected point: `u = (x, p)`, its orbit and `dF/dp`.
#[derive(Clone)]
struct Solved {
    x: Vec<f64>,
    p: f64,
    orbit: PeriodicOrbit,
    fp: Vec<f64>,
}

impl Solved {
    fn u(&self) -> Vec<f64> {
        let mut u = self.x.clone();
        u.push(self.p);
        u
    }
}

/// The problem: a system family, the period multiple and the settings.
struct Problem<'a, B> {
    build: &'a B,
    s: &'a ContinuationSettings,
    evaluations: usize,
}

impl<S, B> Problem<'_, B>
where
    S: Switching + Send,
    B: Fn(f64) -> Result<Setup<S>, DynamicsError> + Sync,
{
    /// The orbit's flow with monodromy at `(x, p)`, and `dF/dp` when `with_fp` (its
    /// two flows run beside the tangent flow: the same numbers on any thread count).
    fn evaluate(
        &mut self,
        x: &[f64],
        p: f64,
        k: usize,
        with_fp: bool,
    ) -> Result<(crate::shooting::Flow, f64, Option<Vec<f64>>), DynamicsError> {
        let int = &self.s.shooting.int;
        let build = self.build;
        let h = self.s.parameter_step * (1.0 + p.abs());
        let tangent = || -> Result<(crate::shooting::Flow, f64), DynamicsError> {
            let (mut sys, _, period) = build(p)?;
            Ok((flow(&mut sys, x, period, k, true, int)?, period))
        };
        let end_at = |q: f64| -> Result<Vec<f64>, DynamicsError> {
            let (mut sys, _, period) = build(q)?;
            Ok(flow(&mut sys, x, period, k, false, int)?.end().to_vec())
        };
        let difference = || -> Result<Vec<f64>, DynamicsError> {
            let (plus, minus) = (end_at(p + h)?, end_at(p - h)?);
            Ok(plus.iter().zip(&minus).map(|(a, b)| (a - b) / (2.0 * h)).collect())
        };
        self.evaluations += 1;
        if with_fp {
            let (t, d) = rayon::join(tangent, difference);
            let (f, period) = t?;
            Ok((f, period, Some(d?)))
        } else {
            let (f, period) = tangent()?;
            Ok((f, period, None))
        }
    }

    /// Newton on `[P^k(x; p) - x; t . (u - u_ref) - sigma] = 0` from `u_pred`.
    fn correct(
        &mut self,
        u_pred: &[f64],
        u_ref: &[f64],
        t: &[f64],
        sigma: f64,
        k: usize,
    ) -> Result<(Solved, usize), DynamicsError> {
        let m = u_pred.len();
        let n = m - 1;
        let mut u = u_pred.to_vec();
        // dF/dp from the first iterate only (a chord in the parameter's column: it
        // moves little over a corrector, and the converged point does not depend on it).
        let mut fp: Option<Vec<f64>> = None;
        let mut last_update = f64::INFINITY;
        for it in 0..=self.s.corrector_iterations {
            let (f, period, new_fp) = self.evaluate(&u[..n], u[n], k, fp.is_none())?;
            let fp = fp.get_or_insert_with(|| new_fp.expect("computed on the first iterate")).clone();
            let r: Vec<f64> = f.end().iter().zip(&u[..n]).map(|(a, b)| a - b).collect();
            let arc: f64 = t.iter().zip(u.iter().zip(u_ref)).map(|(ti, (a, b))| ti * (a - b)).sum::<f64>() - sigma;
            if inf_norm(&r) <= self.s.shooting.threshold(&u[..n]) && arc.abs() <= 1e-9 * (sigma.abs() + 1e-12) + 1e-13 {
                let x = u[..n].to_vec();
                let orbit = orbit_from(x.clone(), f, period, k, it);
                return Ok((Solved { x, p: u[n], orbit, fp }, it));
            }
            if it == self.s.corrector_iterations {
                break;
            }
            let a = bordered(f.monodromy.as_deref().expect("monodromy"), &fp, t);
            let mut rhs: Vec<f64> = r.iter().map(|v| -v).collect();
            rhs.push(-arc);
            let du = solve(&a, &rhs)
                .ok_or_else(|| DynamicsError::Invalid(format!("singular bordered system at p = {}", u[n])))?;
            // A corrector whose updates grow is diverging: give up at once (the step is
            // retaken shorter).
            let size = inf_norm(&du);
            if it > 0 && size > last_update {
                break;
            }
            last_update = size;
            for (ui, d) in u.iter_mut().zip(&du) {
                *ui += d;
            }
        }
        Err(DynamicsError::Invalid(format!(
            "the corrector did not converge in {} iterations near p = {}",
            self.s.corrector_iterations, u[n]
        )))
    }

    /// The unit tangent at `pt`, oriented along `t_prev`.
    fn tangent(&self, pt: &Solved, t_prev: &[f64]) -> Result<Vec<f64>, DynamicsError> {
        let a = bordered(&pt.orbit.monodromy, &pt.fp, t_prev);
        let mut rhs = vec![0.0; t_prev.len()];
        rhs[t_prev.len() - 1] = 1.0;
        let t = solve(&a, &rhs)
            .ok_or_else(|| DynamicsError::Invalid(format!("singular tangent system at p = {}", pt.p)))?;
        let norm = t.iter().map(|v| v * v).sum::<f64>().sqrt();
        Ok(t.iter().map(|v| v / norm).collect())
    }

    fn point(&self, pt: &Solved) -> Result<BranchPoint, DynamicsError> {
        let (mut sys, _, period) = (self.build)(pt.p)?;
        let amplitude =
            orbit_amplitude(&mut sys, &pt.x, period, pt.orbit.k, self.s.amplitude_samples, &self.s.shooting.int)?;
        Ok(BranchPoint { parameter: pt.p, orbit: pt.orbit.clone(), amplitude })
    }
}

/// `[[M - I, fp], [t^T]]`, row-major, `(n + 1)^2`.
fn bordered(m: &[f64], fp: &[f64], t: &[f64]) -> Vec<f64> {
    let n = fp.len();
    let w = n + 1;
    let mut a = vec![0.0; w * w];
    for r in 0..n {
        for c in 0..n {
            a[r * w + c] = m[r * n + c] - if r == c { 1.0 } else { 0.0 };
        }
        a[r * w + n] = fp[r];
    }
    a[n * w..].copy_from_slice(t);
    a
}

fn cmul(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

/// The test function of `kind` on the multipliers.
fn test_function(kind: BifurcationKind, l: &[Multiplier]) -> f64 {
    let mut prod = (1.0, 0.0);
    match kind {
        BifurcationKind::Fold | BifurcationKind::PeriodDoubling => {
            let shift = if kind == BifurcationKind::Fold { -1.0 } else { 1.0 };
            for m in l {
                prod = cmul(prod, (m.re + shift, m.im));
            }
        }
        BifurcationKind::NeimarkSacker => {
            for i in 0..l.len() {
                for j in i + 1..l.len() {
                    let p = cmul((l[i].re, l[i].im), (l[j].re, l[j].im));
                    prod = cmul(prod, (p.0 - 1.0, p.1));
                }
            }
        }
    }
    prod.0
}

/// The critical multiplier of `kind`, and for a Neimark-Sacker point whether the
/// crossing pair is complex.
fn critical(kind: BifurcationKind, l: &[Multiplier]) -> (Multiplier, bool) {
    let by = |f: &dyn Fn(&Multiplier) -> f64| *l.iter().min_by(|a, b| f(a).total_cmp(&f(b))).expect("multipliers");
    match kind {
        BifurcationKind::Fold => (by(&|m| (m.re - 1.0).hypot(m.im)), true),
        BifurcationKind::PeriodDoubling => (by(&|m| (m.re + 1.0).hypot(m.im)), true),
        BifurcationKind::NeimarkSacker => {
            let complex: Vec<Multiplier> =
                l.iter().filter(|m| m.im > 1e-9 * m.modulus().max(1e-300)).copied().collect();
            match complex.iter().min_by(|a, b| (a.modulus() - 1.0).abs().total_cmp(&(b.modulus() - 1.0).abs())) {
                Some(m) if (m.modulus() - 1.0).abs() < 1e-3 => (*m, true),
                _ => (by(&|m| (m.modulus() - 1.0).abs()), false),
            }
        }
    }
}

/// A branch to follow: its first point and the direction to leave it in.
struct Start {
    k: usize,
    first: Solved,
    direction: Vec<f64>,
    from: Option<usize>,
    /// Period doublings already followed to reach this branch.
    depth: usize,
}

/// Continues the period-`k` orbit through `guess` (a state at phase 0 near the orbit,
/// at parameter `from`) over the parameter interval from `from` to `to`; `build(p)`
/// returns the system at `p` (its start state is not used) and its forcing period.
pub fn continue_orbit<S, B>(
    build: &B,
    guess: &[f64],
    k: usize,
    from: f64,
    to: f64,
    s: &ContinuationSettings,
) -> Result<Continuation, DynamicsError>
where
    S: Switching + Send,
    B: Fn(f64) -> Result<Setup<S>, DynamicsError> + Sync,
{
    if !(from.is_finite() && to.is_finite() && from != to) {
        return Err(DynamicsError::Invalid(format!(
            "the parameter interval must be finite and not empty: {from} to {to}"
        )));
    }
    if !(s.ds > 0.0 && s.ds_min > 0.0 && s.ds_min <= s.ds && s.ds <= s.ds_max && s.ds_max.is_finite()) {
        return Err(DynamicsError::Invalid(format!(
            "need 0 < ds_min <= ds <= ds_max < inf, found {}, {}, {}",
            s.ds_min, s.ds, s.ds_max
        )));
    }
    let mut prob = Problem { build, s, evaluations: 0 };
    let (mut sys, _, period) = build(from)?;
    let first = crate::shooting::shoot(&mut sys, guess, period, k, &s.shooting)?;
    prob.evaluations += first.iterations + 1;
    // The first point corrected in x at fixed p (the constraint row e_p).
    let n = guess.len();
    let mut e_p = vec![0.0; n + 1];
    e_p[n] = 1.0;
    let mut u0 = first.state.clone();
    u0.push(from);
    let (first, _) = prob.correct(&u0, &u0, &e_p, 0.0, k)?;
    let mut direction = vec![0.0; n + 1];
    direction[n] = (to - from).signum();
    let (lo, hi) = (from.min(to), from.max(to));
    let mut out = Continuation { branches: vec![], bifurcations: vec![], evaluations: 0 };
    let mut queue = std::collections::VecDeque::from([Start { k, first, direction, from: None, depth: 0 }]);
    while let Some(start) = queue.pop_front() {
        let index = out.branches.len();
        let (branch, found) = follow(&mut prob, start, index, (lo, hi), &mut out.bifurcations)?;
        out.branches.push(branch);
        queue.extend(found);
    }
    out.evaluations = prob.evaluations;
    Ok(out)
}

/// Follows one branch; returns it and the doubled branches to follow next.
fn follow<S, B>(
    prob: &mut Problem<'_, B>,
    start: Start,
    index: usize,
    (lo, hi): (f64, f64),
    bifurcations: &mut Vec<Bifurcation>,
) -> Result<(Branch, Vec<Start>), DynamicsError>
where
    S: Switching + Send,
    B: Fn(f64) -> Result<Setup<S>, DynamicsError> + Sync,
{
    let s = prob.s;
    let k = start.k;
    let n = start.first.x.len();
    let mut cur = start.first;
    let mut t = prob.tangent(&cur, &start.direction)?;
    let mut points = vec![prob.point(&cur)?];
    let mut next = vec![];
    let mut ds = s.ds;
    let end = loop {
        if points.len() >= s.max_points {
            break BranchEnd::MaxPoints;
        }
        let u = cur.u();
        let pred: Vec<f64> = u.iter().zip(&t).map(|(a, b)| a + ds * b).collect();
        let leaving = pred[n] < lo || pred[n] > hi;
        let bound = if pred[n] > hi { hi } else { lo };
        let attempt = if leaving {
            // The last point lands on the interval's end: x from the predictor
            // scaled back, p fixed there.
            let frac = (bound - u[n]) / (pred[n] - u[n]);
            let mut last: Vec<f64> = u.iter().zip(&t).map(|(a, b)| a + frac * ds * b).collect();
            last[n] = bound;
            let mut e_p = vec![0.0; n + 1];
            e_p[n] = 1.0;
            prob.correct(&last, &last, &e_p, 0.0, k)
        } else {
            prob.correct(&pred, &u, &t, ds, k)
        };
        let (new, iterations) = match attempt {
            Ok(r) => r,
            Err(e) => {
                ds *= 0.5;
                if ds < s.ds_min {
                    break BranchEnd::Failed(format!("at p = {}: {e}", cur.p));
                }
                continue;
            }
        };
        let t_new = prob.tangent(&new, &t)?;
        // A sharp turn of the tangent means the step jumped; so does a step over which
        // the orbit's state moves by more than a quarter of its size or the largest
        // multiplier's modulus by more than 0.1 (the state may be small beside the
        // parameter in the arclength, as across a resonance): retake it shorter.
        let turn: f64 = t.iter().zip(&t_new).map(|(a, b)| a * b).sum();
        let moved = new.x.iter().zip(&cur.x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let size = inf_norm(&cur.x).max(inf_norm(&new.x));
        let rho = |p: &Solved| p.orbit.multipliers[0].modulus();
        let jumped = turn < 0.9 || moved > 0.25 * size || (rho(&new) - rho(&cur)).abs() > 0.1;
        if jumped && ds > 4.0 * s.ds_min && !leaving {
            ds *= 0.5;
            continue;
        }
        for kind in BifurcationKind::ALL {
            if kind == BifurcationKind::NeimarkSacker && cur.orbit.neutral() && new.orbit.neutral() {
                continue;
            }
            let (a, b) = (test_function(kind, &cur.orbit.multipliers), test_function(kind, &new.orbit.multipliers));
            if a.signum() != b.signum() && a != 0.0 {
                let sigma_b: f64 = t.iter().zip(new.u().iter().zip(&u)).map(|(ti, (x, y))| ti * (x - y)).sum();
                let found = locate(prob, kind, &cur, &t, a, sigma_b, b, k)?;
                let (multiplier, genuine) = critical(kind, &found.orbit.multipliers);
                if !genuine {
                    continue;
                }
                bifurcations.push(Bifurcation {
                    kind,
                    parameter: found.p,
                    branch: index,
                    after: points.len() - 1,
                    orbit: found.orbit.clone(),
                    multiplier,
                });
                if kind == BifurcationKind::PeriodDoubling && start.depth < s.doublings {
                    if let Some(st) = switch_branch(prob, &found, bifurcations.len() - 1, start.depth + 1) {
                        next.push(st);
                    }
                }
            }
        }
        ds = match iterations {
            0..=2 => (ds * 1.5).min(s.ds_max),
            3..=4 => ds,
            _ => (ds * 0.6).max(s.ds_min),
        };
        cur = new;
        t = t_new;
        points.push(prob.point(&cur)?);
        if leaving {
            break BranchEnd::Boundary;
        }
    };
    Ok((Branch { k, points, from: start.from, end }, next))
}

/// The zero of the test function of `kind` between `a` (sigma 0, value `fa`) and the
/// point at arclength `sigma_b` along `t` (value `fb`), by the Illinois method.
#[allow(clippy::too_many_arguments)]
fn locate<S, B>(
    prob: &mut Problem<'_, B>,
    kind: BifurcationKind,
    a: &Solved,
    t: &[f64],
    fa: f64,
    sigma_b: f64,
    fb: f64,
    k: usize,
) -> Result<Solved, DynamicsError>
where
    S: Switching + Send,
    B: Fn(f64) -> Result<Setup<S>, DynamicsError> + Sync,
{
    let u = a.u();
    let (mut s0, mut f0, mut s1, mut f1) = (0.0, fa, sigma_b, fb);
    let mut best: Option<Solved> = None;
    let mut side = 0i8;
    for _ in 0..100 {
        let sm = (s0 * f1 - s1 * f0) / (f1 - f0);
        let sm = if sm.is_finite() && sm > s0.min(s1) && sm < s0.max(s1) { sm } else { 0.5 * (s0 + s1) };
        let pred: Vec<f64> = u.iter().zip(t).map(|(x, d)| x + sm * d).collect();
        let (pt, _) = prob.correct(&pred, &u, t, sm, k)?;
        let fm = test_function(kind, &pt.orbit.multipliers);
        let done = (s1 - s0).abs() <= prob.s.locate_tol || fm == 0.0;
        if fm.signum() == f0.signum() {
            (s0, f0) = (sm, fm);
            if side == -1 {
                f1 *= 0.5;
            }
            side = -1;
        } else {
            (s1, f1) = (sm, fm);
            if side == 1 {
                f0 *= 0.5;
            }
            side = 1;
        }
        let width = (s1 - s0).abs();
        best = Some(pt);
        if done || width <= prob.s.locate_tol {
            return Ok(best.expect("a point"));
        }
    }
    Ok(best.expect("a point"))
}

/// The first point of the period-2k branch born at the period doubling `pd`, or
/// `None` when the corrector falls back onto the period-k orbit or fails.
fn switch_branch<S, B>(prob: &mut Problem<'_, B>, pd: &Solved, from: usize, depth: usize) -> Option<Start>
where
    S: Switching + Send,
    B: Fn(f64) -> Result<Setup<S>, DynamicsError> + Sync,
{
    let n = pd.x.len();
    let k = pd.orbit.k;
    let v = null_vector_plus_identity(&pd.orbit.monodromy, n)?;
    let mut t = v.clone();
    t.push(0.0);
    let u_star = pd.u();
    let eps = prob.s.ds;
    let pred: Vec<f64> = u_star.iter().zip(&t).map(|(a, b)| a + eps * b).collect();
    let (first, _) = prob.correct(&pred, &u_star, &t, eps, 2 * k).ok()?;
    // A genuine period-2k orbit: P^k(x) differs from x.
    let half = &first.orbit.sections[k];
    let gap = half.iter().zip(&first.x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    if gap <= 100.0 * prob.s.shooting.threshold(&first.x) {
        return None;
    }
    let direction: Vec<f64> = first.u().iter().zip(&u_star).map(|(a, b)| a - b).collect();
    Some(Start { k: 2 * k, first, direction, from: Some(from), depth })
}

/// The unit null vector of `M + I` (the eigenvector of the multiplier -1): the right
/// singular vector of the smallest singular value.
fn null_vector_plus_identity(m: &[f64], n: usize) -> Option<Vec<f64>> {
    let mut a = nalgebra::DMatrix::from_row_slice(n, n, m);
    for i in 0..n {
        a[(i, i)] += 1.0;
    }
    let svd = a.svd(false, true);
    let vt = svd.v_t?;
    let (i, _) = svd.singular_values.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1))?;
    Some(vt.row(i).iter().copied().collect())
}
