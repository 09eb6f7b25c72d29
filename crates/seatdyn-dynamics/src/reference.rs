//! Reference systems with published exponents, for checking the dynamics tools and
//! timing them.

use seatdyn_solve::{OdeSystem, Switching};

/// The Lorenz system with the classic parameters sigma = 10, rho = 28, beta = 8/3
/// (largest Lyapunov exponent about 0.906 1/s).
pub struct Lorenz;

impl OdeSystem for Lorenz {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = 10.0 * (y[1] - y[0]);
        d[1] = y[0] * (28.0 - y[2]) - y[1];
        d[2] = y[0] * y[1] - 8.0 / 3.0 * y[2];
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[-10.0, 10.0, 0.0, 28.0 - y[2], -1.0, -y[0], y[1], y[0], -8.0 / 3.0]);
    }
}

impl Switching for Lorenz {}
