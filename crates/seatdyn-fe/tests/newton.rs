//! Newton's method with the consistent tangent converges quadratically.

use seatdyn_fe::testing::distorted_block;
use seatdyn_fe::{Analysis, Cushion, Hyperfoam, Indenter, OgdenTerm, Prony, Support};

#[test]
fn newton_converges_quadratically_on_a_distorted_mesh() {
    let mesh = distorted_block();
    let foam = Hyperfoam::new(vec![
        OgdenTerm { mu: 1.6e4, alpha: 8.0, beta: 0.0 },
        OgdenTerm { mu: 2.0e3, alpha: -2.5, beta: 0.0 },
    ])
    .unwrap();
    let mut c = Cushion::new(&mesh, foam, Prony::default(), Support::Glued, Analysis::QuasiStatic).unwrap();
    c.options.rtol = 1e-14;
    c.options.reuse_tangent = false;
    // About 15 % compression in one load step.
    let report = c.step(1.0, 0.0, Indenter::Force(15.0)).unwrap();
    assert_eq!(report.substeps, 1, "{report:?}");
    let r = &report.residuals;
    let reference = 15.0;
    // Orders p = ln(r_{k+1}/r_k) / ln(r_k/r_{k-1}) over the iterations in the
    // asymptotic range (between 1e-1 and 1e-12 of the load).
    let mut orders = Vec::new();
    for k in 1..r.len() - 1 {
        if r[k] < 1e-1 * reference && r[k + 1] > 1e-12 * reference {
            orders.push((r[k + 1] / r[k]).ln() / (r[k] / r[k - 1]).ln());
        }
    }
    assert!(!orders.is_empty(), "residuals {r:?}");
    assert!(orders.iter().all(|&p| p > 1.8), "orders {orders:?}, residuals {r:?}");
    let compression = -c.plate_position() / 0.02;
    assert!(compression > 0.05 && compression < 0.4, "{compression}");
}
