//! Periodic orbits of periodically forced systems by shooting: a period-k orbit is a
//! fixed point of the k-th stroboscopic map `P^k(x) = phi(k T; 0, x)` (the state after
//! `k` forcing periods from phase 0), found by Newton's method on `P^k(x) - x` with the
//! monodromy matrix `M = dP^k/dx` from the exact tangent dynamics (`dPhi/dt = J Phi`,
//! `Phi(0) = I`, integrated with the state). The eigenvalues of `M` are the orbit's
//! Floquet multipliers: it is stable when all lie inside the unit circle.
//!
//! Events (contact, end stops, the linear zone of a power-law damper) are crossed with
//! their saltation matrices ([`crate::saltation`]), so the monodromy matrix stays exact
//! through impacts and lift-off; laws that switch modes at their events (exact
//! stick/slip) are not supported, as for the Lyapunov exponents.

use crate::lyapunov::Tangent;
use crate::poincare::Integration;
use crate::DynamicsError;
use nalgebra::DMatrix;
use seatdyn_solve::{integrate_switching, Options, Stats, Switching};

/// A Floquet multiplier, a complex number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Multiplier {
    pub re: f64,
    pub im: f64,
}

impl Multiplier {
    /// `|lambda|`.
    pub fn modulus(&self) -> f64 {
        self.re.hypot(self.im)
    }
    /// `arg(lambda)` in (-pi, pi], rad.
    pub fn angle(&self) -> f64 {
        self.im.atan2(self.re)
    }
}

/// The eigenvalues of the `n x n` row-major matrix `m`, largest modulus first (a
/// complex pair with the positive imaginary part first).
pub fn multipliers(m: &[f64], n: usize) -> Vec<Multiplier> {
    let mut out: Vec<Multiplier> = DMatrix::from_row_slice(n, n, m)
        .complex_eigenvalues()
        .iter()
        .map(|c| Multiplier { re: c.re, im: c.im })
        .collect();
    out.sort_by(|a, b| b.modulus().total_cmp(&a.modulus()).then(b.im.total_cmp(&a.im)));
    out
}

/// The flow over `k` forcing periods from phase 0: the state after each period, and
/// the monodromy matrix (row-major, `M[r n + c] = d x_r(k T) / d x_c(0)`) when asked.
#[derive(Debug, Clone)]
pub struct Flow {
    /// `x(T), x(2T), .., x(kT)`.
    pub sections: Vec<Vec<f64>>,
    pub monodromy: Option<Vec<f64>>,
}

impl Flow {
    /// The state after the last period.
    pub fn end(&self) -> &[f64] {
        self.sections.last().expect("at least one period")
    }
}

fn options(int: &Integration, periods: usize) -> Options {
    Options {
        rtol: int.rtol,
        atol: int.atol,
        dense_output: false,
        max_steps: crate::step_budget(periods as f64),
        ..Options::default()
    }
}

/// Integrates `sys` from `(0, x0)` over `k` periods of `period` s, with the monodromy
/// matrix when `with_monodromy`.
pub fn flow<S: Switching>(
    sys: &mut S,
    x0: &[f64],
    period: f64,
    k: usize,
    with_monodromy: bool,
    int: &Integration,
) -> Result<Flow, DynamicsError> {
    let n = sys.dim();
    if x0.len() != n || k == 0 || !(period.is_finite() && period > 0.0) {
        return Err(DynamicsError::Invalid(format!(
            "shooting needs {n} start values, k >= 1 and a finite forcing period > 0 (found {} values, k = {k}, period {period} s)",
            x0.len()
        )));
    }
    let opts = options(int, 1);
    let mut stats = Stats::default();
    let (mut t, mut h) = (0.0, 0.0);
    let mut sections = Vec::with_capacity(k);
    if with_monodromy {
        let mut z = vec![0.0; n * (n + 1)];
        z[..n].copy_from_slice(x0);
        for c in 0..n {
            z[n * (c + 1) + c] = 1.0;
        }
        let sys_ref: &S = sys;
        let mut tan = Tangent::new(sys_ref, n);
        for j in 1..=k {
            let t_end = j as f64 * period;
            integrate_switching(&mut tan, int.method, &mut t, &mut z, t_end, &opts, &mut h, &mut stats, |_, _| {})?;
            sections.push(z[..n].to_vec());
        }
        // Column c of Phi is tangent vector c: M[r][c] = z[n (c + 1) + r].
        let mut m = vec![0.0; n * n];
        for r in 0..n {
            for c in 0..n {
                m[r * n + c] = z[n * (c + 1) + r];
            }
        }
        check_finite(&sections, &m)?;
        Ok(Flow { sections, monodromy: Some(m) })
    } else {
        let mut y = x0.to_vec();
        for j in 1..=k {
            let t_end = j as f64 * period;
            integrate_switching(sys, int.method, &mut t, &mut y, t_end, &opts, &mut h, &mut stats, |_, _| {})?;
            sections.push(y.clone());
        }
        check_finite(&sections, &[])?;
        Ok(Flow { sections, monodromy: None })
    }
}

fn check_finite(sections: &[Vec<f64>], m: &[f64]) -> Result<(), DynamicsError> {
    if sections.iter().flatten().chain(m).all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(DynamicsError::Invalid("the flow left floating point (a diverging response)".into()))
    }
}

/// Newton settings of the shooting and continuation solvers.
#[derive(Debug, Clone)]
pub struct ShootingSettings {
    /// Converged when `|P^k(x) - x|_inf <= tol (|x|_inf + 1e3 atol)`.
    pub tol: f64,
    pub max_iterations: usize,
    pub int: Integration,
}

impl Default for ShootingSettings {
    fn default() -> Self {
        ShootingSettings {
            tol: 1e-9,
            max_iterations: 20,
            int: Integration { method: seatdyn_solve::Method::Dop853, rtol: 1e-11, atol: 1e-13 },
        }
    }
}

impl ShootingSettings {
    /// The residual below which `x` is a fixed point.
    pub(crate) fn threshold(&self, x: &[f64]) -> f64 {
        self.tol * (inf_norm(x) + 1e3 * self.int.atol)
    }
}

pub(crate) fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// A periodic orbit of a forced system.
#[derive(Debug, Clone)]
pub struct PeriodicOrbit {
    /// The state at phase 0 of the forcing (a fixed point of `P^k`).
    pub state: Vec<f64>,
    /// Forcing periods per orbit period (k of period-k).
    pub k: usize,
    /// Forcing period, s.
    pub forcing_period: f64,
    /// The states at phase 0 over one orbit period: `x, P(x), .., P^(k-1)(x)`.
    pub sections: Vec<Vec<f64>>,
    /// Monodromy matrix of `P^k` (row-major).
    pub monodromy: Vec<f64>,
    /// Floquet multipliers, largest modulus first.
    pub multipliers: Vec<Multiplier>,
    /// `|P^k(x) - x|_inf` at `state`.
    pub residual: f64,
    pub iterations: usize,
}

/// How close to the unit circle a complex multiplier pair counts as neutral.
pub const NEUTRAL: f64 = 1e-6;

impl PeriodicOrbit {
    /// All multipliers inside the unit circle.
    pub fn stable(&self) -> bool {
        self.multipliers.first().is_some_and(|m| m.modulus() < 1.0)
    }
    /// A complex multiplier pair on the unit circle to within [`NEUTRAL`]: a mode
    /// without damping (an occupant on an undamped cushion), neither decaying nor
    /// growing. Continuation skips the Neimark-Sacker test while such a pair stays there,
    /// its sign being rounding noise.
    pub fn neutral(&self) -> bool {
        self.multipliers.iter().any(|m| m.im.abs() > 1e-9 * m.modulus() && (m.modulus() - 1.0).abs() < NEUTRAL)
    }
}

/// Solves the `n x n` system `a x = b` (row-major `a`), `None` when singular.
pub(crate) fn solve(a: &[f64], b: &[f64]) -> Option<Vec<f64>> {
    let n = b.len();
    let lu = DMatrix::from_row_slice(n, n, a).lu();
    lu.solve(&nalgebra::DVector::from_column_slice(b))
        .map(|x| x.iter().copied().collect::<Vec<f64>>())
        .filter(|x| x.iter().all(|v| v.is_finite()))
}

/// Builds a [`PeriodicOrbit`] from a converged state and its flow.
pub(crate) fn orbit_from(x: Vec<f64>, f: Flow, period: f64, k: usize, iterations: usize) -> PeriodicOrbit {
    let n = x.len();
    let residual = f.end().iter().zip(&x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let m = f.monodromy.expect("monodromy");
    let mut sections = f.sections;
    sections.pop();
    sections.insert(0, x.clone());
    PeriodicOrbit {
        multipliers: multipliers(&m, n),
        state: x,
        k,
        forcing_period: period,
        sections,
        monodromy: m,
        residual,
        iterations,
    }
}

/// The period-`k` orbit of `sys` (forcing period `period` s) nearest `guess`, by
/// Newton's method with step halving on the residual.
pub fn shoot<S: Switching>(
    sys: &mut S,
    guess: &[f64],
    period: f64,
    k: usize,
    s: &ShootingSettings,
) -> Result<PeriodicOrbit, DynamicsError> {
    let n = sys.dim();
    let mut x = guess.to_vec();
    let mut f = flow(sys, &x, period, k, true, &s.int)?;
    let residual = |f: &Flow, x: &[f64]| -> Vec<f64> { f.end().iter().zip(x).map(|(a, b)| a - b).collect() };
    let mut r = residual(&f, &x);
    let first = inf_norm(&r);
    for it in 0..=s.max_iterations {
        // Newton from a guess near the orbit halves the residual within a few
        // iterations; one that has not after 8 is not converging.
        if it == 8 && inf_norm(&r) > 0.5 * first {
            break;
        }
        if inf_norm(&r) <= s.threshold(&x) {
            return Ok(orbit_from(x, f, period, k, it));
        }
        if it == s.max_iterations {
            break;
        }
        let mut a = f.monodromy.clone().expect("monodromy");
        for i in 0..n {
            a[i * n + i] -= 1.0;
        }
        let neg: Vec<f64> = r.iter().map(|v| -v).collect();
        let dx = solve(&a, &neg).ok_or_else(|| {
            DynamicsError::Invalid(format!(
                "shooting: the monodromy matrix has a multiplier at +1 at iteration {it} (a fold: continue in a parameter instead)"
            ))
        })?;
        // Halve the step until the residual falls (at most 4 times: a guess that needs
        // more is too far from the orbit, and each trial is a whole flow).
        let mut lambda = 1.0;
        loop {
            let trial: Vec<f64> = x.iter().zip(&dx).map(|(a, b)| a + lambda * b).collect();
            let ft = flow(sys, &trial, period, k, true, &s.int);
            if let Ok(ft) = ft {
                let rt = residual(&ft, &trial);
                if inf_norm(&rt) < inf_norm(&r) || lambda < 0.1 {
                    (x, f, r) = (trial, ft, rt);
                    break;
                }
            } else if lambda < 0.1 {
                return Err(ft.unwrap_err());
            }
            lambda *= 0.5;
        }
    }
    Err(DynamicsError::Invalid(format!(
        "shooting did not converge within {} Newton iterations (residual {:.3e}, needed {:.3e}): give a guess closer to the orbit, or settle it by integration first (more transient periods)",
        s.max_iterations,
        inf_norm(&r),
        s.threshold(&x)
    )))
}

/// Half the peak-to-peak excursion of every state over the orbit from `x` (`k`
/// forcing periods), sampled `per_period` times a period on the dense output.
pub fn orbit_amplitude<S: Switching>(
    sys: &mut S,
    x: &[f64],
    period: f64,
    k: usize,
    per_period: usize,
    int: &Integration,
) -> Result<Vec<f64>, DynamicsError> {
    let n = x.len();
    let opts = Options { dense_output: true, ..options(int, k) };
    let (mut t, mut y, mut h, mut stats) = (0.0, x.to_vec(), 0.0, Stats::default());
    let (mut lo, mut hi) = (x.to_vec(), x.to_vec());
    let dt = period / per_period.max(1) as f64;
    let total = k * per_period.max(1);
    let mut j = 1usize;
    let mut buf = vec![0.0; n];
    integrate_switching(sys, int.method, &mut t, &mut y, k as f64 * period, &opts, &mut h, &mut stats, |_, d| {
        while j <= total && j as f64 * dt <= d.t1() {
            d.eval((j as f64 * dt).max(d.t0()), &mut buf);
            for i in 0..n {
                lo[i] = lo[i].min(buf[i]);
                hi[i] = hi[i].max(buf[i]);
            }
            j += 1;
        }
    })?;
    Ok(lo.iter().zip(&hi).map(|(a, b)| 0.5 * (b - a)).collect())
}
