//! Saltation matrices: the jump of the tangent dynamics where a trajectory crosses an
//! event surface `h(t, y) = 0` on which the vector field is discontinuous, as a contact
//! with damping is on impact (the damper force `c v` appears at once). Between events the
//! tangent vectors follow `dPhi/dt = J Phi` with the Jacobian of the side they are on; at
//! a transversal crossing from the field `f-` to `f+` they jump by
//!
//! `S = I + (f+ - f-) n^T / (n . f- + dh/dt)`,  `n = dh/dy`
//!
//! (Aizerman and Gantmakher; Leine and Nijmeijer, *Dynamics and Bifurcations of
//! Non-smooth Mechanical Systems*, 2004, eq. 3.24 for a surface without state reset).
//! A continuous field gives `S = I`, so applying it at every event is exact for kinks too.
//!
//! The system gives its fields only through `rhs`, which picks a side by the sign of the
//! event function, so `f-` and `f+` are evaluated a small distance `d` either side of the
//! crossing point projected on the surface (`|d| = 1e-9 (1 + |y|)`); `n` and `dh/dt` come
//! from central differences of the event function (exact for the linear event functions
//! of contacts and end stops). Grazing or sliding crossings (the field tangent to the
//! surface, or pointing into it from both sides) have no saltation matrix and are left
//! unchanged.

use seatdyn_solve::OdeSystem;

/// Relative size of the offset from the crossing point at which the two fields are read.
const SIDE_OFFSET: f64 = 1e-9;
/// Relative step of the central differences of the event function.
const EVENT_STEP: f64 = 1e-7;

/// Applies the saltation matrix of `sys`'s event `index` at `(t, y[..n])` to the `k`
/// tangent vectors stored after the state in `y` (`y[n (c + 1)..n (c + 2)]` is vector c).
pub fn apply<S: OdeSystem + ?Sized>(sys: &S, index: usize, t: f64, y: &mut [f64], n: usize, k: usize) {
    let mut g = vec![0.0; sys.n_events()];
    let mut h = |t: f64, x: &[f64]| {
        sys.events(t, x, &mut g);
        g[index]
    };
    let x: Vec<f64> = y[..n].to_vec();
    let mut grad = vec![0.0; n];
    let mut xs = x.clone();
    for i in 0..n {
        let d = EVENT_STEP * (1.0 + x[i].abs());
        xs[i] = x[i] + d;
        let hp = h(t, &xs);
        xs[i] = x[i] - d;
        let hm = h(t, &xs);
        xs[i] = x[i];
        grad[i] = (hp - hm) / (2.0 * d);
    }
    let dt = EVENT_STEP * (1.0 + t.abs());
    let h_t = (h(t + dt, &x) - h(t - dt, &x)) / (2.0 * dt);
    let g2: f64 = grad.iter().map(|v| v * v).sum();
    if !(g2.is_finite() && g2 > 0.0) {
        return;
    }
    // The crossing point on the surface, and points a distance |d| either side of it.
    let h0 = h(t, &x);
    let scale = SIDE_OFFSET * (1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs())));
    let along = |s: f64| -> Vec<f64> {
        x.iter().zip(&grad).map(|(xi, gi)| xi + (s * scale * g2.sqrt() - h0) * gi / g2).collect()
    };
    let field = |p: &[f64]| {
        let mut f = vec![0.0; n];
        sys.rhs(t, p, &mut f);
        f
    };
    let (f_neg, f_pos) = (field(&along(-1.0)), field(&along(1.0)));
    let rate = |f: &[f64]| grad.iter().zip(f).map(|(a, b)| a * b).sum::<f64>() + h_t;
    let (r_neg, r_pos) = (rate(&f_neg), rate(&f_pos));
    let (before, after, denom) = if r_neg > 0.0 && r_pos > 0.0 {
        (&f_neg, &f_pos, r_neg)
    } else if r_neg < 0.0 && r_pos < 0.0 {
        (&f_pos, &f_neg, r_pos)
    } else {
        return;
    };
    let jump: Vec<f64> = after.iter().zip(before).map(|(a, b)| a - b).collect();
    if !jump.iter().all(|v| v.is_finite()) || !denom.is_finite() {
        return;
    }
    for c in 0..k {
        let phi = &mut y[n * (c + 1)..n * (c + 2)];
        let s = grad.iter().zip(phi.iter()).map(|(a, b)| a * b).sum::<f64>() / denom;
        for (p, j) in phi.iter_mut().zip(&jump) {
            *p += j * s;
        }
    }
}
