//! Dynamic (inertial) analysis: a foam column glued between a vibrating base and a
//! fixed top is, with beta = 0, exactly a one-dimensional viscoelastic rod. Its
//! steady-state transmitted force per base displacement is the closed form
//! `F/z = E* A k / sin(k h)`, `k = w sqrt(rho / E*)`, `E* = E0 G*(w)`.

use nalgebra::Complex;
use seatdyn_fe::mesh::block;
use seatdyn_fe::{Analysis, Cushion, Indenter, Support};

#[test]
fn column_transmits_force_as_a_viscoelastic_rod() {
    let (a, h, rho) = (0.02 * 0.02, 0.16, 50.0);
    let (foam, prony) = seatdyn_fe::testing::study_foam();
    let mesh = block(0.02, 0.02, h, 0.01).unwrap();
    let mut c =
        Cushion::new(&mesh, foam.clone(), prony.clone(), Support::Glued, Analysis::Dynamic { density: rho }).unwrap();
    c.options.rtol = 1e-10;
    let (f, z0) = (30.0, 1e-6);
    let w = 2.0 * std::f64::consts::PI * f;
    let dt = 1.0 / (f * 100.0);
    let (n_total, n_fit) = (4500, 1500); // 1.5 s; fit the last 0.5 s (transient decayed)
    let (mut ss, mut sc, mut cc, mut fs, mut fc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 1..=n_total {
        let t = k as f64 * dt;
        c.step(dt, z0 * (w * t).sin(), Indenter::Position(0.0)).unwrap();
        if k > n_total - n_fit {
            // Least squares F = p sin(wt) + q cos(wt) over whole periods.
            let force = c.indenter_force();
            let (s, co) = (w * t).sin_cos();
            ss += s * s;
            cc += co * co;
            sc += s * co;
            fs += force * s;
            fc += force * co;
        }
    }
    let det = ss * cc - sc * sc;
    let p = (fs * cc - fc * sc) / det;
    let q = (fc * ss - fs * sc) / det;
    let g_inf = prony.long_term();
    let g_star = prony.terms().iter().fold(Complex::new(g_inf, 0.0), |acc, t| {
        let iwt = Complex::new(0.0, w * t.tau);
        acc + t.g * iwt / (1.0 + iwt)
    });
    let e_star = foam.initial_modulus() * g_star;
    let k = w * (rho / e_star).sqrt();
    let exact = e_star * a * k / (k * h).sin();
    // Base z0 sin(wt) is the phasor z0 (-i) e^{iwt}; force p sin + q cos is (q - i p) e^{iwt}.
    let ratio = Complex::new(q, -p) / Complex::new(0.0, -z0);
    let dev = (ratio - exact).norm() / exact.norm();
    eprintln!("dev {dev:e}");
    assert!(dev < 5e-3, "F/z = {ratio} vs closed form {exact} (deviation {dev:e})");
    // Inertia matters here: the quasi-static stiffness E* A / h differs by far more.
    let quasi = e_star * a / h;
    assert!((quasi - exact).norm() / exact.norm() > 0.2);
}
