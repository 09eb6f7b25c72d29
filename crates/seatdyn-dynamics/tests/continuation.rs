//! Shooting and pseudo-arclength continuation against independent values: scipy's
//! shooting on the monodromy matrix with each bifurcation solved as an extended system
//! by fsolve (tests/fixtures/continuation_reference.py, which `.ci/run` re-runs with
//! `--check`), harmonic balance for the folds' approximate place, and brute-force
//! sweeps for the hysteresis between them.

use seatdyn_dynamics::continuation::{continue_orbit, BifurcationKind, Continuation, ContinuationSettings};
use seatdyn_dynamics::orbit::{orbit_diagram, Start};
use seatdyn_dynamics::poincare::{stroboscopic, Integration};
use seatdyn_dynamics::shooting::{shoot, ShootingSettings};
use seatdyn_dynamics::DynamicsError;
use seatdyn_solve::{OdeSystem, Switching};
use std::f64::consts::PI;

/// x'' + c x' + a x + b x^3 = g cos(w t), or with `mu` the van der Pol damping
/// -mu (1 - x^2) x' in place of c x'.
#[derive(Clone)]
struct Oscillator {
    c: f64,
    mu: f64,
    a: f64,
    b: f64,
    g: f64,
    w: f64,
}
impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        let (x, v) = (y[0], y[1]);
        d[0] = v;
        d[1] =
            -self.c * v + self.mu * (1.0 - x * x) * v - self.a * x - self.b * x.powi(3) + self.g * (self.w * t).cos();
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        let (x, v) = (y[0], y[1]);
        j.copy_from_slice(&[
            0.0,
            1.0,
            -self.a - 3.0 * self.b * x * x - 2.0 * self.mu * x * v,
            -self.c + self.mu * (1.0 - x * x),
        ]);
    }
}
impl Switching for Oscillator {}

type Built = Result<(Oscillator, Vec<f64>, f64), DynamicsError>;

fn double_well(g: f64) -> Built {
    Ok((Oscillator { c: 0.3, mu: 0.0, a: -1.0, b: 1.0, g, w: 1.2 }, vec![1.0, 0.0], 2.0 * PI / 1.2))
}
fn hardening(w: f64) -> Built {
    Ok((Oscillator { c: 0.1, mu: 0.0, a: 1.0, b: 0.05, g: 0.5, w }, vec![0.0, 0.0], 2.0 * PI / w))
}
fn van_der_pol(f: f64) -> Built {
    Ok((Oscillator { c: 0.0, mu: 0.5, a: 1.0, b: 0.0, g: f, w: 1.2 }, vec![1.0, 0.0], 2.0 * PI / 1.2))
}

fn reference() -> serde_json::Value {
    let text = include_str!("fixtures/continuation_reference.json");
    serde_json::from_str(text).unwrap()
}

/// The state at phase 0 after `periods` forcing periods from the system's start.
fn settled(built: Built, periods: usize) -> Vec<f64> {
    let (mut sys, y0, period) = built.unwrap();
    stroboscopic(&mut sys, 0.0, &y0, period, periods, 1, 0.0, &Integration::default()).unwrap().final_state
}

fn of_kind(c: &Continuation, kind: BifurcationKind) -> Vec<f64> {
    let mut v: Vec<f64> = c.bifurcations.iter().filter(|b| b.kind == kind).map(|b| b.parameter).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// Shooting finds the period-1 orbit of the double-well Duffing at g = 0.25 from a
/// settled state; its multipliers' product is exp(-0.3 T) (Liouville: the trace of
/// the Jacobian is -0.3), a closed form independent of the orbit.
#[test]
fn shooting_multipliers_obey_liouville() {
    let (mut sys, _, period) = double_well(0.25).unwrap();
    let guess = settled(double_well(0.25), 50);
    let orbit = shoot(&mut sys, &guess, period, 1, &ShootingSettings::default()).unwrap();
    assert!(orbit.residual < 1e-9, "residual {}", orbit.residual);
    let (l1, l2) = (orbit.multipliers[0], orbit.multipliers[1]);
    let det = l1.re * l2.re - l1.im * l2.im;
    assert!((det - (-0.3 * period).exp()).abs() < 1e-9, "det {det} vs {}", (-0.3 * period).exp());
    assert!(orbit.stable());
}

/// The period-doubling cascade of x'' + 0.3 x' - x + x^3 = g cos(1.2 t): continuation
/// from g = 0.25 with two branch switches finds the doublings of the period-1, -2 and
/// -4 orbits within 1e-6 of scipy's extended-system values, with the multiplier at -1.
#[test]
fn duffing_period_doublings_match_scipy() {
    let r = reference();
    let want: Vec<f64> =
        r["duffing_period_doublings"].as_array().unwrap().iter().map(|d| d["gamma"].as_f64().unwrap()).collect();
    let s = ContinuationSettings { ds: 0.005, ds_max: 0.01, doublings: 2, ..Default::default() };
    let c = continue_orbit(&double_well, &settled(double_well(0.25), 300), 1, 0.25, 0.2915, &s).unwrap();
    let pd = of_kind(&c, BifurcationKind::PeriodDoubling);
    assert_eq!(pd.len(), 3, "period doublings {pd:?}");
    for (got, want) in pd.iter().zip(&want) {
        println!("period doubling at g = {got:.12}, scipy {want:.12}, difference {:.1e}", got - want);
        assert!((got - want).abs() < 1e-6, "period doubling at g = {got}, scipy {want}");
    }
    for b in c.bifurcations.iter().filter(|b| b.kind == BifurcationKind::PeriodDoubling) {
        assert!((b.multiplier.re + 1.0).abs() < 1e-6 && b.multiplier.im.abs() < 1e-9, "{:?}", b.multiplier);
    }
    // The period-k branch carries the doubling of period k.
    let ks: Vec<usize> = c.bifurcations.iter().map(|b| c.branches[b.branch].k).collect();
    assert_eq!(ks, [1, 2, 4]);
    let feigenbaum = (pd[1] - pd[0]) / (pd[2] - pd[1]);
    println!("Feigenbaum ratio of the first two intervals: {feigenbaum:.4} (limit 4.6692)");
    assert!((feigenbaum - r["feigenbaum_ratio_first_two_intervals"].as_f64().unwrap()).abs() < 1e-3);
}

/// The hardening Duffing x'' + 0.1 x' + x + 0.05 x^3 = 0.5 cos(w t) swept in w: the
/// branch passes both folds (upper, then back along the unstable middle orbit, then
/// the lower), each within 1e-6 of scipy's extended-system value and within 0.3 % of
/// harmonic balance; brute-force sweeps up and down jump at them (hysteresis).
#[test]
fn hardening_duffing_folds_and_hysteresis() {
    let r = reference();
    let folds = r["hardening_folds"].as_array().unwrap();
    let want: Vec<f64> = folds.iter().map(|d| d["omega"].as_f64().unwrap()).collect();
    let s = ContinuationSettings { ds: 0.02, ds_max: 0.1, ..Default::default() };
    let c = continue_orbit(&hardening, &settled(hardening(1.0), 200), 1, 1.0, 1.4, &s).unwrap();
    let got = of_kind(&c, BifurcationKind::Fold);
    assert_eq!(got.len(), 2, "folds {got:?}");
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        println!("fold at w = {g:.12}, scipy {w:.12}, difference {:.1e}", g - w);
        assert!((g - w).abs() < 1e-6, "fold at w = {g}, scipy {w}");
        let hb = folds[i]["harmonic_balance_omega"].as_f64().unwrap();
        assert!((g - hb).abs() < 3e-3 * hb, "fold {g} vs harmonic balance {hb}");
    }
    // Between the folds the branch has three orbits, the middle one unstable.
    let pts = &c.branches[0].points;
    let at = |w: f64| -> Vec<(f64, bool)> {
        pts.windows(2)
            .filter(|p| (p[0].parameter - w) * (p[1].parameter - w) <= 0.0)
            .map(|p| (p[0].amplitude[0], p[0].orbit.stable() && p[1].orbit.stable()))
            .collect()
    };
    let mid = at(1.22);
    assert_eq!(mid.len(), 3, "{mid:?}");
    assert!(mid[0].1 && !mid[1].1 && mid[2].1, "stability upper/middle/lower {mid:?}");
    // Brute force up and down: the up sweep stays on the large orbit until past the
    // upper fold, the down sweep on the small one until below the lower fold.
    let ws: Vec<f64> = (0..=30).map(|i| 1.10 + 0.01 * i as f64).collect();
    let sweep = orbit_diagram(&ws, hardening, Start::ForwardBackward, 150, 2, &Integration::default()).unwrap();
    let big = |x: &[f64]| x[0].hypot(x[1]) > 2.5;
    for o in &sweep {
        let (w, large) = (o.parameter, big(&o.section[0]));
        let expect = if w < want[0] {
            true
        } else if w > want[1] {
            false
        } else {
            o.forward
        };
        assert_eq!(large, expect, "w = {w} ({}): section {:?}", if o.forward { "up" } else { "down" }, o.section[0]);
    }
}

/// The forced van der Pol oscillator x'' - 0.5 (1 - x^2) x' + x = F cos(1.2 t): as
/// the forcing falls, the entrained orbit loses stability where its complex multiplier
/// pair crosses the unit circle (a Neimark-Sacker point: below it the self-excited
/// oscillation at the natural frequency beats with the forcing, a torus). The point
/// and the pair's angle agree with scipy's extended system within 1e-6, and the pair's
/// modulus is 1.
#[test]
fn van_der_pol_neimark_sacker() {
    let r = &reference()["vdp_neimark_sacker"];
    let s = ContinuationSettings { ds: 0.02, ds_max: 0.05, ..Default::default() };
    let c = continue_orbit(&van_der_pol, &settled(van_der_pol(1.0), 300), 1, 1.0, 0.6, &s).unwrap();
    let ns: Vec<_> = c.bifurcations.iter().filter(|b| b.kind == BifurcationKind::NeimarkSacker).collect();
    assert_eq!(ns.len(), 1, "{:?}", c.bifurcations.iter().map(|b| (b.kind, b.parameter)).collect::<Vec<_>>());
    let b = ns[0];
    assert!((b.parameter - r["F"].as_f64().unwrap()).abs() < 1e-6, "F {}", b.parameter);
    assert!((b.multiplier.modulus() - 1.0).abs() < 1e-8, "{:?}", b.multiplier);
    assert!((b.multiplier.angle() - r["angle_rad"].as_f64().unwrap()).abs() < 1e-6, "{:?}", b.multiplier);
    println!("Neimark-Sacker at F = {:.9}, pair angle {:.6} rad", b.parameter, b.multiplier.angle());
}

/// Brute force near a threshold found by continuation: within 1e-4 of the first two
/// period doublings of the double-well Duffing, the section after the default 300
/// transient periods (100 sampled, tolerance 1e-6 of the response as the commands
/// use) is labelled "unconverged" or with the period the continuation gives there,
/// never with a wrong period or "quasi-periodic". Well away from them the label is
/// firm and right.
#[test]
fn brute_force_near_a_doubling_is_unconverged_not_wrong() {
    use seatdyn_dynamics::classify::{classify, Regime};
    let r = reference();
    let pds = r["duffing_period_doublings"].as_array().unwrap();
    let int = Integration::default();
    for (i, pd) in pds.iter().take(2).enumerate() {
        let g_star = pd["gamma"].as_f64().unwrap();
        let (below, above) = (1usize << i, 2usize << i);
        for d in [-1e-4, -3e-5, -1e-5, 1e-5, 3e-5, 1e-4, -3e-3, 1.5e-3] {
            let g = g_star + d;
            let (mut sys, y0, period) = double_well(g).unwrap();
            let sec = stroboscopic(&mut sys, 0.0, &y0, period, 300, 100, 0.0, &int).unwrap();
            let x: Vec<f64> = sec.points.iter().map(|p| p[0]).collect();
            let amp = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let regime = classify(&x, 16, 1e-6 * amp, None, 0.0);
            let right = if d < 0.0 { below } else { above };
            println!("g* {g_star:.9} {d:+e}: {}", regime.label());
            if d.abs() <= 1e-4 {
                assert!(
                    matches!(regime, Regime::Unconverged(_)) || regime == Regime::Periodic(right),
                    "g* {g_star} {d:+e}: {regime:?} (period {right} there)"
                );
            } else {
                assert_eq!(regime, Regime::Periodic(right), "g* {g_star} {d:+e}");
            }
        }
    }
}

/// Without Lyapunov exponents the 0-1 test labels the non-periodic sections: the
/// double-well Duffing at g = 0.5 (1000 points) is chaotic, a quasi-periodic section
/// (two incommensurate frequencies) is quasi-periodic, and 50 non-periodic points are
/// "unconverged" (too few for the test).
#[test]
fn classifier_uses_the_zero_one_test() {
    use seatdyn_dynamics::classify::{classify, Regime, Unsettled};
    let (mut sys, y0, period) = double_well(0.5).unwrap();
    let sec = stroboscopic(&mut sys, 0.0, &y0, period, 100, 1000, 0.0, &Integration::default()).unwrap();
    let x: Vec<f64> = sec.points.iter().map(|p| p[0]).collect();
    assert_eq!(classify(&x, 16, 1e-6, None, 0.0), Regime::Chaotic);
    let golden = (5f64.sqrt() - 1.0) / 2.0;
    let q: Vec<f64> =
        (0..1000).map(|j| (2.0 * PI * golden * j as f64).cos() + 0.5 * (2.0 * PI * 0.1 * j as f64).sin()).collect();
    assert_eq!(classify(&q, 16, 1e-6, None, 0.0), Regime::QuasiPeriodic);
    assert_eq!(classify(&x[..50], 16, 1e-6, None, 0.0), Regime::Unconverged(Unsettled::TooFewPoints(50)));
}

/// A period-2 section whose points scatter by 1e-6 (integration error) with the
/// tolerance at 1e-8: with a clearly negative exponent (a stable orbit, contracting
/// every period) it is "unconverged" near period 2, not quasi-periodic; an exponent
/// near zero, as a torus has, still gives quasi-periodic.
#[test]
fn a_scattered_stable_orbit_is_not_quasi_periodic() {
    use seatdyn_dynamics::classify::{classify, Regime, Unsettled};
    let noise = |j: usize| 1e-6 * ((j * 7919 % 1000) as f64 / 500.0 - 1.0);
    let x: Vec<f64> = (0..100).map(|j| if j % 2 == 0 { 0.3 } else { -0.2 } + noise(j)).collect();
    assert_eq!(classify(&x, 16, 1e-8, Some(-5.0), 0.01), Regime::Unconverged(Unsettled::Scattered(2)));
    assert_eq!(classify(&x, 16, 1e-8, Some(-0.05), 0.01), Regime::QuasiPeriodic);
    assert_eq!(classify(&x, 16, 1e-5, Some(-5.0), 0.01), Regime::Periodic(2));
}

/// The continuation (with its parallel parameter differences) gives identical numbers
/// on 1 and 2 threads.
#[test]
fn continuation_is_thread_count_independent() {
    let guess = settled(double_well(0.25), 300);
    let s = ContinuationSettings { ds: 0.005, ds_max: 0.01, doublings: 1, ..Default::default() };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| continue_orbit(&double_well, &guess, 1, 0.25, 0.29, &s).unwrap())
    };
    let (a, b) = (run(1), run(2));
    let points = |c: &Continuation| -> Vec<(f64, Vec<f64>)> {
        c.branches.iter().flat_map(|br| br.points.iter().map(|p| (p.parameter, p.orbit.state.clone()))).collect()
    };
    assert_eq!(points(&a), points(&b));
    let bif = |c: &Continuation| -> Vec<f64> { c.bifurcations.iter().map(|x| x.parameter).collect() };
    assert_eq!(bif(&a), bif(&b));
    assert_eq!(a.branches.len(), 2);
}
