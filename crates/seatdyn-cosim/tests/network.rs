//! The network master on a three-mass chain split into three units (the dual mass
//! oscillator of the OMSimulator test suite with a third mass): reference, the monolithic chain
//! integrated at tight tolerance. The coupling error falls at order p + 1 in the
//! communication step for extrapolation degree p and the co-simulated solution
//! converges to the monolithic one (at order min(p + 1, 2): the first steps, with too
//! few samples for the full degree, limit it), under Jacobi and under Gauss-Seidel in
//! any order; bad links are refused; fixed steps land on t0 + k H.

use seatdyn_cosim::ode::{InputOde, OdeSubsystem};
use seatdyn_cosim::{run_network, CosimError, Link, Scheme, Settings, Subsystem};
use seatdyn_solve::{integrate, Method, OdeSystem, Options, Stats};

const K: [f64; 4] = [10.0, 10.0, 15.0, 20.0]; // ground-m1, m1-m2, m2-m3, m3-ground, N/m
const C: [f64; 4] = [0.2, 0.5, 0.4, 0.3]; // N s/m
const X2_0: f64 = 0.5;
const T_END: f64 = 6.0;

/// An end mass (m1 on k0/c0 or m3 on k3/c3): input the force of its coupling spring,
/// outputs x, v.
struct EndMass(usize);
impl InputOde for EndMass {
    fn dim(&self) -> usize {
        2
    }
    fn n_inputs(&self) -> usize {
        1
    }
    fn n_outputs(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], u: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -K[self.0] * y[0] - C[self.0] * y[1] + u[0];
    }
    fn outputs(&self, _t: f64, y: &[f64], _u: &[f64], out: &mut [f64]) {
        out.copy_from_slice(y);
    }
}

/// The middle mass with both coupling springs: inputs x1, v1, x3, v3; outputs the
/// forces the springs exert on m1 and on m3 in kN (direct feed-through; the links
/// convert to N with a gain of 1000).
struct Middle;
impl Middle {
    fn forces(y: &[f64], u: &[f64]) -> (f64, f64) {
        let f12 = K[1] * (y[0] - u[0]) + C[1] * (y[1] - u[1]);
        let f23 = K[2] * (y[0] - u[2]) + C[2] * (y[1] - u[3]);
        (f12, f23)
    }
}
impl InputOde for Middle {
    fn dim(&self) -> usize {
        2
    }
    fn n_inputs(&self) -> usize {
        4
    }
    fn n_outputs(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], u: &[f64], d: &mut [f64]) {
        let (f12, f23) = Middle::forces(y, u);
        d[0] = y[1];
        d[1] = -f12 - f23;
    }
    fn outputs(&self, _t: f64, y: &[f64], u: &[f64], out: &mut [f64]) {
        let (f12, f23) = Middle::forces(y, u);
        out[0] = f12 / 1000.0;
        out[1] = f23 / 1000.0;
    }
}

struct Chain;
impl OdeSystem for Chain {
    fn dim(&self) -> usize {
        6
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        let (x1, v1, x2, v2, x3, v3) = (y[0], y[1], y[2], y[3], y[4], y[5]);
        let f12 = K[1] * (x2 - x1) + C[1] * (v2 - v1);
        let f23 = K[2] * (x2 - x3) + C[2] * (v2 - v3);
        d[0] = v1;
        d[1] = -K[0] * x1 - C[0] * v1 + f12;
        d[2] = v2;
        d[3] = -f12 - f23;
        d[4] = v3;
        d[5] = -K[3] * x3 - C[3] * v3 + f23;
    }
    fn jacobian(&self, _t: f64, _y: &[f64], _j: &mut [f64]) {
        unreachable!("explicit method")
    }
}

fn tight() -> Options {
    Options { rtol: 1e-12, atol: 1e-14, ..Options::default() }
}

fn monolithic_x1() -> f64 {
    let mut y = [0.0, 0.0, X2_0, 0.0, 0.0, 0.0];
    let (mut t, mut h, mut st) = (0.0, 0.0, Stats::default());
    integrate(&Chain, Method::Dop853, &mut t, &mut y, T_END, &tight(), &mut h, &mut st, |_| {}).unwrap();
    y[0]
}

fn links() -> Vec<Link> {
    let l = |from, to| Link { from, to, gain: 1.0 };
    vec![
        l((0, 0), (1, 0)),
        l((0, 1), (1, 1)),
        l((2, 0), (1, 2)),
        l((2, 1), (1, 3)),
        l((1, 0), (0, 0)),
        l((1, 1), (2, 0)),
    ]
}

/// (max coupling error over the links for t >= 1 s, |x1 - x1_monolithic| at T_END).
fn errors(scheme: Scheme, order: &[usize], degree: usize, step: f64) -> (f64, f64) {
    let (f12, f23) = Middle::forces(&[X2_0, 0.0], &[0.0; 4]);
    let mut m1 = OdeSubsystem::new(EndMass(0), 0.0, vec![0.0, 0.0], vec![f12], Method::Dop853, tight());
    let mut m2 = OdeSubsystem::new(Middle, 0.0, vec![X2_0, 0.0], vec![0.0; 4], Method::Dop853, tight());
    let mut m3 = OdeSubsystem::new(EndMass(3), 0.0, vec![0.0, 0.0], vec![f23], Method::Dop853, tight());
    let mut links = links();
    links[4].gain = 1000.0;
    links[5].gain = 1000.0;
    let mut units: [&mut dyn Subsystem; 3] = [&mut m1, &mut m2, &mut m3];
    let (mut last_t, mut coupling) = (0.0, 0.0f64);
    run_network(&mut units, &links, order, &Settings::fixed(scheme, degree, step), T_END, |r| {
        last_t = r.t;
        if r.t >= 1.0 {
            coupling = coupling.max(r.max_error());
        }
    })
    .unwrap();
    assert_eq!(last_t, T_END);
    (coupling, (m1.state()[0] - monolithic_x1()).abs())
}

#[test]
fn a_three_unit_chain_converges_with_the_order_of_its_extrapolation() {
    for (scheme, order) in
        [(Scheme::Jacobi, [0, 1, 2]), (Scheme::GaussSeidel, [0, 1, 2]), (Scheme::GaussSeidel, [1, 2, 0])]
    {
        for degree in 0..=2 {
            let ((c1, g1), (c2, g2)) = (errors(scheme, &order, degree, 0.004), errors(scheme, &order, degree, 0.002));
            let expect = degree as f64 + 1.0;
            let slope = (c1 / c2).log2();
            assert!((slope - expect).abs() < 0.25, "{scheme:?} {order:?} degree {degree}: coupling {c1:e} -> {c2:e}");
            let global = (g1 / g2).log2();
            assert!(
                (global - expect.min(2.0)).abs() < 0.3 && g2 < 1e-2,
                "{scheme:?} {order:?} degree {degree}: global {g1:e} -> {g2:e} (slope {global:.3})"
            );
        }
    }
}

#[test]
fn bad_links_and_orders_are_refused() {
    let new = || OdeSubsystem::new(EndMass(0), 0.0, vec![0.0, 0.0], vec![0.0], Method::Dop853, tight());
    let (mut a, mut b) = (new(), new());
    let settings = Settings::fixed(Scheme::Jacobi, 1, 0.01);
    let cases: [(Vec<Link>, Vec<usize>, &str); 5] = [
        (
            vec![Link { from: (0, 0), to: (1, 0), gain: 1.0 }, Link { from: (0, 1), to: (1, 0), gain: 1.0 }],
            vec![0, 1],
            "driven by link 0",
        ),
        (vec![Link { from: (0, 2), to: (1, 0), gain: 1.0 }], vec![0, 1], "output 2 of unit 0"),
        (vec![Link { from: (0, 0), to: (1, 1), gain: 1.0 }], vec![0, 1], "input 1 of unit 1"),
        (vec![Link { from: (0, 0), to: (1, 0), gain: f64::NAN }], vec![0, 1], "gain NaN"),
        (vec![], vec![0, 0], "every unit once"),
    ];
    for (links, order, expect) in cases {
        let mut units: [&mut dyn Subsystem; 2] = [&mut a, &mut b];
        let e = run_network(&mut units, &links, &order, &settings, 1.0, |_| {}).unwrap_err();
        assert!(e.to_string().contains(expect), "{e}");
        assert!(matches!(e, CosimError::Link { .. } | CosimError::Order(_)));
    }
}

#[test]
fn fixed_steps_land_on_multiples_of_the_step() {
    // 10 001 steps of 1e-4 s: summed, t would drift from k H by rounding (and a last
    // step of a few ulps would be left); the master lands every step on k H exactly.
    let h = 1e-4;
    let mut a = OdeSubsystem::new(EndMass(0), 0.0, vec![0.1, 0.0], vec![0.0], Method::Dop853, tight());
    let mut units: [&mut dyn Subsystem; 1] = [&mut a];
    let mut k = 0u32;
    run_network(&mut units, &[], &[0], &Settings::fixed(Scheme::Jacobi, 0, h), 1.0001, |r| {
        k += 1;
        assert_eq!(r.t, (k as f64 * h).min(1.0001), "step {k}");
        assert!(r.step > 0.5 * h, "step {k} of {} s", r.step);
    })
    .unwrap();
    assert_eq!(k, 10_001);
}
