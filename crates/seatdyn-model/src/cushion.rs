//! Cushion characterization from force-deflection records: loading and unloading
//! branches, the central line of a hysteresis loop and the static deflection at a
//! preload, polynomial and hyperfoam fits of the elastic curve, dynamic-loop figures
//! (secant stiffness, storage and loss stiffness, loss factor, energy per cycle,
//! equivalent viscous damping) and the ISO 2439 / ISO 3386-1 figures.
//!
//! Sign convention of this module: deflection (m) and force (N) are positive in
//! compression, as a test machine reports them.

use nalgebra::{DMatrix, DVector};

/// A monotone piece of a record between two turning points of the deflection.
#[derive(Debug, Clone)]
pub struct Branch {
    /// Deflection, m, in record order.
    pub x: Vec<f64>,
    /// Force, N.
    pub f: Vec<f64>,
    /// True if the deflection increases along the branch.
    pub loading: bool,
}

impl Branch {
    /// Force at deflection `xq` by linear interpolation (None outside the branch).
    pub fn force_at(&self, xq: f64) -> Option<f64> {
        let n = self.x.len();
        for i in 0..n.saturating_sub(1) {
            let (a, b) = (self.x[i], self.x[i + 1]);
            if (a <= xq && xq <= b) || (b <= xq && xq <= a) {
                let s = if b != a { (xq - a) / (b - a) } else { 0.0 };
                return Some(self.f[i] + s * (self.f[i + 1] - self.f[i]));
            }
        }
        None
    }
    /// Area under the branch, integral of F dx taken along increasing x, J.
    pub fn work(&self) -> f64 {
        let mut w = 0.0;
        for i in 0..self.x.len().saturating_sub(1) {
            w += 0.5 * (self.f[i] + self.f[i + 1]) * (self.x[i + 1] - self.x[i]);
        }
        w.abs()
    }
}

/// Splits a record into monotone branches at the turning points of the deflection,
/// ignoring reversals smaller than `min_travel` (m; noise).
pub fn branches(x: &[f64], f: &[f64], min_travel: f64) -> Vec<Branch> {
    let n = x.len();
    if n < 2 {
        return vec![];
    }
    // Turning points: extrema of x that the record leaves by more than min_travel.
    let mut turns = vec![0usize];
    let mut dir = 0i8;
    let mut ext = 0usize;
    for i in 1..n {
        let d = x[i] - x[ext];
        match dir {
            0 => {
                if d.abs() > min_travel {
                    dir = if d > 0.0 { 1 } else { -1 };
                    ext = i;
                }
            }
            1 => {
                if x[i] >= x[ext] {
                    ext = i;
                } else if x[ext] - x[i] > min_travel {
                    turns.push(ext);
                    dir = -1;
                    ext = i;
                }
            }
            _ => {
                if x[i] <= x[ext] {
                    ext = i;
                } else if x[i] - x[ext] > min_travel {
                    turns.push(ext);
                    dir = 1;
                    ext = i;
                }
            }
        }
    }
    turns.push(n - 1);
    turns.dedup();
    turns
        .windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            Branch { x: x[a..=b].to_vec(), f: f[a..=b].to_vec(), loading: x[b] > x[a] }
        })
        .collect()
}

/// The central line of a loop: the mean of the loading and unloading forces at equal
/// deflection, on a common grid over the deflection range both branches cover.
#[derive(Debug, Clone)]
pub struct CentralLine {
    pub x: Vec<f64>,
    pub f: Vec<f64>,
    pub loading: Vec<f64>,
    pub unloading: Vec<f64>,
}

impl CentralLine {
    /// The deflection at which the central line carries `force` (first crossing).
    pub fn deflection_at(&self, force: f64) -> Option<f64> {
        for i in 0..self.x.len().saturating_sub(1) {
            let (a, b) = (self.f[i] - force, self.f[i + 1] - force);
            if a == 0.0 {
                return Some(self.x[i]);
            }
            if a * b < 0.0 || b == 0.0 {
                return Some(self.x[i] + (self.x[i + 1] - self.x[i]) * a / (a - b));
            }
        }
        None
    }
}

/// The central line of `load` and `unload` on `points` deflections.
pub fn central_line(load: &Branch, unload: &Branch, points: usize) -> Option<CentralLine> {
    let range = |b: &Branch| b.x.iter().fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
    let (l0, l1) = range(load);
    let (u0, u1) = range(unload);
    let (lo, hi) = (l0.max(u0), l1.min(u1));
    if hi <= lo || points < 2 {
        return None;
    }
    let mut cl = CentralLine { x: vec![], f: vec![], loading: vec![], unloading: vec![] };
    for i in 0..points {
        let x = lo + (hi - lo) * i as f64 / (points - 1) as f64;
        let (a, b) = (load.force_at(x)?, unload.force_at(x)?);
        cl.x.push(x);
        cl.loading.push(a);
        cl.unloading.push(b);
        cl.f.push(0.5 * (a + b));
    }
    Some(cl)
}

/// A polynomial `F = sum c_p x^p` over chosen powers.
#[derive(Debug, Clone)]
pub struct PolyFit {
    pub powers: Vec<i32>,
    /// Coefficients, N/m^p.
    pub coefficients: Vec<f64>,
    /// Root-mean-square residual, N.
    pub rms_residual: f64,
    /// Whether monotonicity was imposed (and so holds on the data range).
    pub monotonic: bool,
}

impl PolyFit {
    pub fn eval(&self, x: f64) -> f64 {
        self.powers.iter().zip(&self.coefficients).map(|(&p, c)| c * x.powi(p)).sum()
    }
    fn slope(&self, x: f64) -> f64 {
        self.powers
            .iter()
            .zip(&self.coefficients)
            .map(|(&p, c)| if p == 0 { 0.0 } else { c * p as f64 * x.powi(p - 1) })
            .sum()
    }
}

/// Least-squares polynomial fit with the given powers (leave out 0 for a curve through
/// the origin). With `monotonic`, the slope is constrained non-negative at 64 points
/// of the data range (active-set quadratic programming).
pub fn fit_polynomial(x: &[f64], f: &[f64], powers: &[i32], monotonic: bool) -> Result<PolyFit, String> {
    let m = powers.len();
    if m == 0 || x.len() < m {
        return Err(format!("a fit with {m} powers needs at least {m} points"));
    }
    if powers.iter().any(|p| *p < 0) {
        return Err("powers must be >= 0".into());
    }
    // Scale columns by (x_max)^p for conditioning.
    let xmax = x.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
    let scale: Vec<f64> = powers.iter().map(|&p| xmax.powi(p)).collect();
    let a = DMatrix::from_fn(x.len(), m, |i, j| x[i].powi(powers[j]) / scale[j]);
    let b = DVector::from_column_slice(f);
    let ata = a.transpose() * &a;
    let atb = a.transpose() * &b;
    let (lo, hi) = x.iter().fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
    // Slope constraints g_k . c >= 0.
    let grid: Vec<f64> = (0..64).map(|k| lo + (hi - lo) * k as f64 / 63.0).collect();
    let g = DMatrix::from_fn(grid.len(), m, |k, j| {
        let p = powers[j];
        if p == 0 {
            0.0
        } else {
            p as f64 * grid[k].powi(p - 1) / scale[j]
        }
    });
    let mut active: Vec<usize> = vec![];
    let mut c = ata.clone().lu().solve(&atb).ok_or("singular fit: the powers are not independent on these data")?;
    if monotonic {
        for _ in 0..200 {
            let slopes = &g * &c;
            let worst =
                (0..grid.len()).filter(|k| !active.contains(k)).min_by(|&i, &j| slopes[i].total_cmp(&slopes[j]));
            // Solve the equality-constrained problem on the active set.
            let solve = |active: &[usize]| -> Option<(DVector<f64>, DVector<f64>)> {
                let na = active.len();
                let mut k = DMatrix::zeros(m + na, m + na);
                k.view_mut((0, 0), (m, m)).copy_from(&ata);
                for (r, &ai) in active.iter().enumerate() {
                    for j in 0..m {
                        k[(m + r, j)] = g[(ai, j)];
                        k[(j, m + r)] = g[(ai, j)];
                    }
                }
                let mut rhs = DVector::zeros(m + na);
                rhs.rows_mut(0, m).copy_from(&atb);
                let sol = k.lu().solve(&rhs)?;
                Some((sol.rows(0, m).into_owned(), sol.rows(m, na).into_owned()))
            };
            match worst {
                Some(k) if slopes[k] < -1e-12 * slopes.amax().max(1e-300) => {
                    active.push(k);
                    let (cn, lam) = solve(&active).ok_or("monotonic fit: constraints are inconsistent")?;
                    c = cn;
                    // Drop constraints whose multiplier says they push the wrong way.
                    let drop: Vec<usize> = (0..active.len()).filter(|&r| lam[r] > 0.0).map(|r| active[r]).collect();
                    if !drop.is_empty() && drop.len() < active.len() {
                        active.retain(|a| !drop.contains(a));
                        c = solve(&active).ok_or("monotonic fit failed")?.0;
                    }
                }
                _ => break,
            }
        }
    }
    let coefficients: Vec<f64> = c.iter().zip(&scale).map(|(v, s)| v / s).collect();
    let fit = PolyFit { powers: powers.to_vec(), coefficients, rms_residual: 0.0, monotonic };
    let rms = (x.iter().zip(f).map(|(xi, fi)| (fit.eval(*xi) - fi).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
    if monotonic && grid.iter().any(|&xg| fit.slope(xg) < -1e-9 * fit.slope(hi).abs().max(1.0)) {
        return Err("monotonic fit: the constraint could not be met with these powers".into());
    }
    Ok(PolyFit { rms_residual: rms, ..fit })
}

/// Nominal uniaxial stress of an Ogden-Storakers hyperfoam with beta = 0 (Storakers 1986; Abaqus's `hyperfoam`):
/// `T(lambda) = (1/lambda) sum (2 mu_i / alpha_i)(lambda^alpha_i - 1)`, Pa.
pub fn hyperfoam_stress(mu: &[f64], alpha: &[f64], lambda: f64) -> f64 {
    mu.iter().zip(alpha).map(|(m, a)| 2.0 * m / a * (lambda.powf(*a) - 1.0)).sum::<f64>() / lambda
}

/// A fitted hyperfoam.
#[derive(Debug, Clone)]
pub struct HyperfoamFit {
    /// Pa.
    pub mu: Vec<f64>,
    pub alpha: Vec<f64>,
    /// Pa.
    pub rms_residual: f64,
}

/// For fixed exponents, the moduli solve a linear least-squares problem; returns them
/// and the residual sum of squares.
fn moduli_for(alpha: &[f64], lambda: &[f64], stress: &[f64]) -> Option<(Vec<f64>, f64)> {
    let n = alpha.len();
    if alpha.iter().any(|a| a.abs() < 1e-6) {
        return None;
    }
    let a = DMatrix::from_fn(lambda.len(), n, |i, j| 2.0 / alpha[j] * (lambda[i].powf(alpha[j]) - 1.0) / lambda[i]);
    let b = DVector::from_column_slice(stress);
    let mu = (a.transpose() * &a).lu().solve(&(a.transpose() * &b))?;
    let r = &a * &mu - b;
    Some((mu.iter().cloned().collect(), r.norm_squared()))
}

/// Nelder-Mead minimization of `f` from `x0` with initial steps `step`.
fn nelder_mead(f: &dyn Fn(&[f64]) -> f64, x0: &[f64], step: f64, iterations: usize) -> (Vec<f64>, f64) {
    let n = x0.len();
    let mut simplex: Vec<Vec<f64>> = vec![x0.to_vec()];
    for i in 0..n {
        let mut p = x0.to_vec();
        p[i] += step * x0[i].abs().max(1.0);
        simplex.push(p);
    }
    let mut vals: Vec<f64> = simplex.iter().map(|p| f(p)).collect();
    for _ in 0..iterations {
        let mut idx: Vec<usize> = (0..=n).collect();
        idx.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
        simplex = idx.iter().map(|&i| simplex[i].clone()).collect();
        vals = idx.iter().map(|&i| vals[i]).collect();
        if (vals[n] - vals[0]).abs() <= 1e-15 * vals[0].abs().max(1e-300) {
            break;
        }
        let centroid: Vec<f64> = (0..n).map(|j| simplex[..n].iter().map(|p| p[j]).sum::<f64>() / n as f64).collect();
        let towards =
            |t: f64| -> Vec<f64> { (0..n).map(|j| centroid[j] + t * (simplex[n][j] - centroid[j])).collect() };
        let xr = towards(-1.0);
        let fr = f(&xr);
        if fr < vals[0] {
            let xe = towards(-2.0);
            let fe = f(&xe);
            if fe < fr {
                simplex[n] = xe;
                vals[n] = fe;
            } else {
                simplex[n] = xr;
                vals[n] = fr;
            }
        } else if fr < vals[n - 1] {
            simplex[n] = xr;
            vals[n] = fr;
        } else {
            let xc = towards(0.5);
            let fc = f(&xc);
            if fc < vals[n] {
                simplex[n] = xc;
                vals[n] = fc;
            } else {
                for i in 1..=n {
                    simplex[i] = (0..n).map(|j| simplex[0][j] + 0.5 * (simplex[i][j] - simplex[0][j])).collect();
                    vals[i] = f(&simplex[i]);
                }
            }
        }
    }
    let best = (0..=n).min_by(|&a, &b| vals[a].total_cmp(&vals[b])).unwrap_or(0);
    (simplex[best].clone(), vals[best])
}

/// Fits an `n`-term hyperfoam (beta = 0) to uniaxial nominal stress (Pa) against stretch
/// `lambda = 1 - deflection / thickness`: the moduli by linear least squares for given
/// exponents (variable projection), the exponents by Nelder-Mead from a grid of starts.
pub fn fit_hyperfoam(lambda: &[f64], stress: &[f64], n: usize) -> Result<HyperfoamFit, String> {
    if n == 0 || n > 3 {
        return Err("hyperfoam fits take 1 to 3 terms".into());
    }
    if lambda.len() < 2 * n + 1 {
        return Err(format!("a {n}-term hyperfoam fit needs at least {} points", 2 * n + 1));
    }
    if lambda.iter().any(|l| *l <= 0.0) {
        return Err("stretches must be > 0 (deflection below the thickness)".into());
    }
    let cost = |a: &[f64]| moduli_for(a, lambda, stress).map_or(f64::INFINITY, |(_, r)| r);
    let starts: Vec<Vec<f64>> = match n {
        1 => vec![vec![2.0], vec![5.0], vec![10.0], vec![-2.0]],
        2 => [2.0, 5.0, 10.0, 20.0]
            .iter()
            .flat_map(|&a| [-2.0, -5.0, 1.0, -10.0].iter().map(move |&b| vec![a, b]))
            .collect(),
        _ => vec![vec![10.0, 2.0, -2.0], vec![20.0, 5.0, -5.0], vec![5.0, 1.0, -1.0]],
    };
    let mut best: Option<(Vec<f64>, f64)> = None;
    for s in starts {
        let (mut x, mut v) = nelder_mead(&cost, &s, 0.3, 4000);
        // Restart once from the result to polish.
        let (x2, v2) = nelder_mead(&cost, &x, 0.05, 4000);
        if v2 < v {
            x = x2;
            v = v2;
        }
        if best.as_ref().is_none_or(|b| v < b.1) {
            best = Some((x, v));
        }
    }
    let (alpha, _) = best.ok_or("hyperfoam fit failed")?;
    let (mu, rss) = moduli_for(&alpha, lambda, stress).ok_or("hyperfoam fit: singular exponents")?;
    Ok(HyperfoamFit { mu, alpha, rms_residual: (rss / lambda.len() as f64).sqrt() })
}

/// Figures of a steady dynamic loop (a sinusoidal test at `frequency` Hz).
#[derive(Debug, Clone)]
pub struct DynamicLoop {
    /// Peak-to-peak force over peak-to-peak deflection, N/m.
    pub secant_stiffness: f64,
    /// In-phase (storage) and quadrature (loss) parts of the complex stiffness at the
    /// fundamental, N/m.
    pub storage_stiffness: f64,
    pub loss_stiffness: f64,
    /// loss / storage.
    pub loss_factor: f64,
    /// Loop area per cycle, J (mean over the whole cycles analysed).
    pub energy_per_cycle: f64,
    /// Viscous damping dissipating the same energy, `E / (pi w X^2)`, N s/m.
    pub equivalent_damping: f64,
    /// Deflection amplitude of the fundamental, m; mean deflection, m; mean force, N.
    pub amplitude: f64,
    pub mean_deflection: f64,
    pub mean_force: f64,
}

/// Analyses whole cycles of `x`, `f` sampled at `fs` Hz under a sinusoid at
/// `frequency` Hz (the record is cut to a whole number of periods from its end).
pub fn dynamic_loop(x: &[f64], f: &[f64], fs: f64, frequency: f64) -> Result<DynamicLoop, String> {
    let per = fs / frequency;
    let cycles = (x.len() as f64 / per).floor() as usize;
    if cycles < 1 {
        return Err(format!("the record holds less than one cycle at {frequency} Hz"));
    }
    let n = (cycles as f64 * per).round() as usize;
    let (x, f) = (&x[x.len() - n..], &f[f.len() - n..]);
    let w = 2.0 * std::f64::consts::PI * frequency;
    let fourier = |s: &[f64]| -> (f64, f64, f64) {
        let (mut re, mut im, mut mean) = (0.0, 0.0, 0.0);
        for (k, v) in s.iter().enumerate() {
            let ph = w * k as f64 / fs;
            re += v * ph.cos();
            im -= v * ph.sin();
            mean += v;
        }
        (2.0 * re / n as f64, 2.0 * im / n as f64, mean / n as f64)
    };
    let (xr, xi, xm) = fourier(x);
    let (fr, fi, fm) = fourier(f);
    // k* = F1 / X1.
    let d = xr * xr + xi * xi;
    let (kr, ki) = ((fr * xr + fi * xi) / d, (fi * xr - fr * xi) / d);
    let mut energy = 0.0;
    for k in 0..n {
        let j = (k + 1) % n;
        energy += 0.5 * (f[k] + f[j]) * (x[j] - x[k]);
    }
    let energy = energy.abs() / cycles as f64;
    let (xmin, xmax) = x.iter().fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    let (fmin, fmax) = f.iter().fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    let amp = d.sqrt();
    Ok(DynamicLoop {
        secant_stiffness: (fmax - fmin) / (xmax - xmin),
        storage_stiffness: kr,
        loss_stiffness: ki,
        loss_factor: ki / kr,
        energy_per_cycle: energy,
        equivalent_damping: energy / (std::f64::consts::PI * w * amp * amp),
        amplitude: amp,
        mean_deflection: xm,
        mean_force: fm,
    })
}

/// ISO 2439 indentation figures from the last loading and unloading branches of a test
/// piece of `thickness` m: forces at 25, 40 and 65 % indentation (N, on the loading
/// branch) and the hysteresis loss (per cent of the loading work). Conditions stated by
/// the caller: the record must hold the standard's preflexing cycles and holds; this
/// reads the curves as recorded.
pub fn iso2439(load: &Branch, unload: &Branch, thickness: f64) -> (Option<[f64; 3]>, f64) {
    let at = |p: f64| load.force_at(p * thickness);
    let forces = match (at(0.25), at(0.40), at(0.65)) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let (wl, wu) = (load.work(), unload.work());
    (forces, 100.0 * (wl - wu) / wl)
}

/// ISO 3386-1 compression stress value at 40 % (Pa): loading force at 40 % of the
/// thickness over the loaded area.
pub fn iso3386_cv40(load: &Branch, thickness: f64, area: f64) -> Option<f64> {
    load.force_at(0.40 * thickness).map(|f| f / area)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: a Kelvin-Voigt element F = k x + c dx/dt under x = X sin(w t) has loss
    /// factor c w / k, storage stiffness k, loop area pi c w X^2.
    #[test]
    fn kelvin_voigt_loss_factor() {
        let (k, c, amp, freq, fs) = (40000.0, 300.0, 0.004, 5.0, 5000.0);
        let w = 2.0 * std::f64::consts::PI * freq;
        let t: Vec<f64> = (0..(fs as usize * 2)).map(|i| i as f64 / fs).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.02 + amp * (w * t).sin()).collect();
        let f: Vec<f64> = t.iter().map(|t| 600.0 + k * amp * (w * t).sin() + c * amp * w * (w * t).cos()).collect();
        let d = dynamic_loop(&x, &f, fs, freq).unwrap();
        assert!((d.loss_factor - c * w / k).abs() < 1e-6 * (c * w / k), "{}", d.loss_factor);
        assert!((d.storage_stiffness - k).abs() < 1e-6 * k);
        assert!((d.energy_per_cycle - std::f64::consts::PI * c * w * amp * amp).abs() < 1e-4 * d.energy_per_cycle);
        assert!((d.equivalent_damping - c).abs() < 1e-4 * c);
    }

    /// Reference: synthetic uniaxial data from a known 2-term hyperfoam (beta = 0) is
    /// fitted back within 1 %.
    #[test]
    fn hyperfoam_fit_recovers_parameters() {
        let (mu, alpha) = ([12000.0, 3000.0], [8.0, -3.0]);
        let lambda: Vec<f64> = (0..60).map(|i| 1.0 - 0.65 * i as f64 / 59.0).collect();
        let stress: Vec<f64> = lambda.iter().map(|l| hyperfoam_stress(&mu, &alpha, *l)).collect();
        let fit = fit_hyperfoam(&lambda[1..], &stress[1..], 2).unwrap();
        let mut pairs: Vec<(f64, f64)> = fit.mu.iter().cloned().zip(fit.alpha.iter().cloned()).collect();
        pairs.sort_by(|a, b| b.1.total_cmp(&a.1));
        assert!((pairs[0].1 - 8.0).abs() < 0.08 && (pairs[1].1 + 3.0).abs() < 0.03, "{pairs:?}");
        assert!((pairs[0].0 - 12000.0).abs() < 120.0 && (pairs[1].0 - 3000.0).abs() < 30.0, "{pairs:?}");
    }

    /// Monotonic constraint: a polynomial with a dip is kept non-decreasing.
    #[test]
    fn monotonic_fit_holds_its_constraint() {
        let x: Vec<f64> = (0..50).map(|i| i as f64 / 49.0 * 0.04).collect();
        let f: Vec<f64> = x.iter().map(|x| 20000.0 * x - 4.0e7 * x * x * x + 2.2e10 * x.powi(5)).collect();
        // Unconstrained, the fit reproduces the dip (its slope goes negative near 23 mm).
        let free = fit_polynomial(&x, &f, &[1, 3, 5], false).unwrap();
        assert!(free.slope(0.0233) < 0.0);
        let fit = fit_polynomial(&x, &f, &[1, 3, 5], true).unwrap();
        for i in 0..64 {
            let xi = 0.04 * i as f64 / 63.0;
            assert!(fit.slope(xi) >= -1e-6 * fit.slope(0.04).abs(), "slope at {xi}");
        }
    }
}
