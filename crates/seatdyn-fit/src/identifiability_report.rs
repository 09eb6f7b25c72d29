//! The identifiability report of `seatdyn identify` as text and JSON: condition
//! number, standard errors and 95 % intervals, strong correlations, redundant
//! parameters, and whether the point is the least-squares optimum the intervals assume.

use seatdyn_identify::identifiability::Identifiability;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// The identifiability report as text: condition number, standard errors and 95 %
/// intervals, strong correlations, redundant parameters.
pub(crate) fn identifiability_text(paths: &[String], r: &Identifiability) -> String {
    let n = paths.len();
    let mut t = format!(
        "Identifiability (linearized at the optimum; {} residuals - {n} parameters = {} degrees of freedom):\n  condition number of the relative sensitivities {:.3e} (singular values {})\n",
        r.dof + n,
        r.dof,
        r.condition,
        r.singular_values.iter().map(|v| format!("{v:.3e}")).collect::<Vec<_>>().join(", ")
    );
    let _ = writeln!(
        t,
        "  directions below {:.1e} of the largest singular value count as undetermined (twice the central-difference Jacobian's estimated accuracy, at least 1e-6)",
        r.threshold
    );
    for (j, p) in paths.iter().enumerate() {
        let rel = r.std_errors[j] / r.values[j].abs().max(1e-300);
        let _ = writeln!(
            t,
            "  {p} = {:.6e} +- {:.3e} (standard error, {:.2} %), 95 % interval [{:.6e}, {:.6e}]",
            r.values[j],
            r.std_errors[j],
            100.0 * rel,
            r.ci95[j].0,
            r.ci95[j].1
        );
    }
    for a in 0..n {
        for b in a + 1..n {
            let c = r.correlations[a * n + b];
            if c.abs() > 0.9 {
                let _ = writeln!(t, "  strongly correlated: {} and {} ({c:+.3})", paths[a], paths[b]);
            }
        }
    }
    if let Some((j, z)) = r.off_optimum() {
        let _ = writeln!(
            t,
            "  NOT AT THE LEAST-SQUARES OPTIMUM: a Gauss-Newton step moves {} by {z:+.1} standard errors, and the intervals assume that optimum: polish the fit (polish_method = \"lm\"), unless its objective is deliberately another (mae, or r.m.s. summed over several records)",
            paths[j]
        );
    }
    if r.redundant.is_empty() {
        t.push_str("  no redundant parameter\n");
    } else {
        let names: Vec<&str> = r.redundant.iter().map(|&j| paths[j].as_str()).collect();
        let _ =
            writeln!(t, "  REDUNDANT (the data determine only a combination of them; fix one): {}", names.join(", "));
    }
    t
}

/// What the local identifiability analysis at the optimum found (the `identifiability`
/// object of `result.json`). Values are in the parameters' SI units; a figure that is
/// not finite (a redundant parameter's error) is `null`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdentifiabilityFigures {
    /// Largest over smallest singular value of the scaled Jacobian.
    pub condition_number: Option<f64>,
    pub singular_values: Vec<f64>,
    /// The residual standard deviation and its degrees of freedom.
    pub residual_std: f64,
    pub degrees_of_freedom: usize,
    /// Per parameter: standard error and approximate 95 % interval.
    pub std_errors: Vec<Option<f64>>,
    pub ci95: Vec<[Option<f64>; 2]>,
    /// Correlation matrix, one row per parameter.
    pub correlations: Vec<Vec<Option<f64>>>,
    /// The parameters the data determine only in combination, and the singular-value
    /// ratio that decided.
    pub redundant: Vec<String>,
    pub undetermined_threshold: f64,
    /// The Gauss-Newton step to the linearised optimum, in the parameters' units and in
    /// standard errors, and whether the step is within them (the fit is at its optimum).
    pub gauss_newton_step: Vec<Option<f64>>,
    pub step_in_std_errors: Vec<f64>,
    pub at_optimum: bool,
}

/// `Some(v)` when `v` is finite.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

pub(crate) fn identifiability_figures(paths: &[String], r: &Identifiability) -> IdentifiabilityFigures {
    let n = paths.len();
    IdentifiabilityFigures {
        condition_number: finite(r.condition),
        singular_values: r.singular_values.clone(),
        residual_std: r.residual_std,
        degrees_of_freedom: r.dof,
        std_errors: r.std_errors.iter().map(|v| finite(*v)).collect(),
        ci95: r.ci95.iter().map(|(a, b)| [finite(*a), finite(*b)]).collect(),
        correlations: (0..n).map(|a| (0..n).map(|b| finite(r.correlations[a * n + b])).collect()).collect(),
        redundant: r.redundant.iter().map(|&j| paths[j].clone()).collect(),
        undetermined_threshold: r.threshold,
        gauss_newton_step: r.gauss_newton_step.iter().map(|v| finite(*v)).collect(),
        step_in_std_errors: r.step_in_std_errors(),
        at_optimum: r.off_optimum().is_none(),
    }
}
