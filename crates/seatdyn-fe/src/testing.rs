//! Meshes and materials shared by the tests and benchmarks (not part of the API).

use crate::mesh::{block, Mesh};

/// A 4 × 3 × 2 cm block with interior and face nodes moved off the grid (a
/// deterministic pattern), so no element is a right-angled Kuhn tet.
pub fn distorted_block() -> Mesh {
    let mut mesh = block(0.04, 0.03, 0.02, 0.01).unwrap();
    let top: std::collections::BTreeSet<usize> = mesh.node_sets["top"].iter().copied().collect();
    let bottom: std::collections::BTreeSet<usize> = mesh.node_sets["bottom"].iter().copied().collect();
    for (n, x) in mesh.nodes.iter_mut().enumerate() {
        let w = |k: f64| 0.0015 * ((n as f64 + 1.0) * k).sin();
        let on_side = x[0] == 0.0 || x[1] == 0.0 || (x[0] - 0.04).abs() < 1e-12 || (x[1] - 0.03).abs() < 1e-12;
        if !on_side {
            x[0] += w(1.3);
            x[1] += w(2.1);
        }
        if !top.contains(&n) && !bottom.contains(&n) {
            x[2] += w(0.9);
        }
    }
    mesh.validate().unwrap();
    mesh
}

/// A seat foam (hyperfoam mu = 7 / 1.5 kPa, alpha = 4 / -2, beta = 0; Prony g = 0.25 /
/// 0.15, tau = 0.02 / 0.2 s; the study 2 file's until it gained friction networks and a
/// gentler hyperfoam), shared by tests and benchmarks.
pub fn study_foam() -> (crate::Hyperfoam, crate::Prony) {
    use crate::{Hyperfoam, OgdenTerm, Prony, PronyTerm};
    let foam = Hyperfoam::new(vec![
        OgdenTerm { mu: 7.0e3, alpha: 4.0, beta: 0.0 },
        OgdenTerm { mu: 1.5e3, alpha: -2.0, beta: 0.0 },
    ])
    .expect("valid foam");
    let prony =
        Prony::new(vec![PronyTerm { g: 0.25, tau: 0.02 }, PronyTerm { g: 0.15, tau: 0.2 }]).expect("valid series");
    (foam, prony)
}

/// The play operator, the closed form of an elastic-perfectly-plastic (Jenkins)
/// element of stiffness `k` and slip force `f_y` driven along the path `x` from rest
/// with no slip: its force at each point of the path.
pub fn play(k: f64, f_y: f64, x: &[f64]) -> Vec<f64> {
    let mut p = 0.0f64;
    x.iter()
        .map(|&xi| {
            p = p.max(xi - f_y / k).min(xi + f_y / k);
            k * (xi - p)
        })
        .collect()
}
