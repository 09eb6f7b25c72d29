//! The library's continuation job on study 4's pilot model against brute force: the
//! period-1 orbit followed over beta1 in [0, 0.8] stays stable with no bifurcation, as
//! the 400-point orbit diagram finds, and at branch points the orbit's section state
//! equals the state brute-force integration settles to.

use seatdyn::jobs::continuation::{continuation, Guess, Steps};
use seatdyn::jobs::dynamics::{orbits, Forcing};
use seatdyn_model::Model;
use std::path::Path;

#[test]
fn pilot_branch_matches_brute_force() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let model = Model::load(&root.join("models/pilot-cushion-5dof.toml")).unwrap();
    let f = Forcing { rtol: 1e-9, atol: 1e-12, ..Forcing::default() };
    let r = continuation(&model, &f, "cushion.beta1", (0.0, 0.8), 1, &Guess::Settled, &Steps::default()).unwrap();
    assert!(r.result.bifurcations.is_empty());
    assert_eq!(r.result.branches.len(), 1);
    let pts = &r.result.branches[0].points;
    assert!(pts.iter().all(|p| p.orbit.stable()));
    assert_eq!(pts.last().unwrap().parameter, 0.8);
    let ix = r.states.iter().position(|s| s == "m1.x").unwrap();
    for p in [&pts[2], &pts[pts.len() / 2]] {
        let bf = orbits(&model, &f, "cushion.beta1", &[p.parameter], "m1", "fresh", 4, false).unwrap();
        let settled = bf.orbit[0].section.last().unwrap();
        let scale = p.orbit.state.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in settled.iter().zip(&p.orbit.state) {
            assert!((a - b).abs() < 1e-6 * scale, "beta1 {}: brute force {a} vs continuation {b}", p.parameter);
        }
        assert_eq!(bf.figures.regimes[0].regime, "period-1");
        println!(
            "beta1 {:.4}: m1.x at the section {:.9e} (brute force {:.9e})",
            p.parameter, p.orbit.state[ix], settled[ix]
        );
    }
}
