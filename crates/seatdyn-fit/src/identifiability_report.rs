//! The identifiability report of `seatdyn identify` as text and JSON: condition
//! number, standard errors and 95 % intervals, strong correlations, redundant
//! parameters, and whether the point is the least-squares optimum the intervals assume.

use seatdyn_identify::identifiability::Identifiability;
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

pub(crate) fn identifiability_json(paths: &[String], r: &Identifiability) -> serde_json::Value {
    let n = paths.len();
    let finite = |v: f64| if v.is_finite() { serde_json::json!(v) } else { serde_json::Value::Null };
    serde_json::json!({
        "condition_number": finite(r.condition),
        "singular_values": r.singular_values,
        "residual_std": r.residual_std,
        "degrees_of_freedom": r.dof,
        "std_errors": r.std_errors.iter().map(|v| finite(*v)).collect::<Vec<_>>(),
        "ci95": r.ci95.iter().map(|(a, b)| serde_json::json!([finite(*a), finite(*b)])).collect::<Vec<_>>(),
        "correlations": (0..n).map(|a| (0..n).map(|b| finite(r.correlations[a * n + b])).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "redundant": r.redundant.iter().map(|&j| paths[j].clone()).collect::<Vec<_>>(),
        "undetermined_threshold": r.threshold,
        "gauss_newton_step": r.gauss_newton_step.iter().map(|v| finite(*v)).collect::<Vec<_>>(),
        "step_in_std_errors": r.step_in_std_errors(),
        "at_optimum": r.off_optimum().is_none(),
    })
}
