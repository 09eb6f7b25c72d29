//! The interface between a model and the integrators.

/// Which zero crossings of an event function count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From negative to positive only.
    Rising,
    /// From positive to negative only.
    Falling,
    /// Either way.
    Both,
}

impl Direction {
    /// True if going from `g0` to `g1` is a crossing this direction counts.
    pub fn crossed(self, g0: f64, g1: f64) -> bool {
        match self {
            Direction::Rising => g0 < 0.0 && g1 >= 0.0,
            Direction::Falling => g0 > 0.0 && g1 <= 0.0,
            Direction::Both => (g0 < 0.0 && g1 >= 0.0) || (g0 > 0.0 && g1 <= 0.0),
        }
    }
}

/// A first-order system `dy/dt = f(t, y)` with its exact Jacobian and optional event
/// functions `g_i(t, y)` whose zero crossings stop the integration.
pub trait OdeSystem {
    /// Number of states.
    fn dim(&self) -> usize;
    /// Writes `f(t, y)` into `dydt`.
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]);
    /// Writes `df/dy` at `(t, y)` into `jac`, row-major (`jac[i * n + j] = df_i/dy_j`).
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]);
    /// Number of event functions.
    fn n_events(&self) -> usize {
        0
    }
    /// Writes the event functions at `(t, y)` into `g` (length [`OdeSystem::n_events`]).
    fn events(&self, _t: f64, _y: &[f64], _g: &mut [f64]) {}
    /// Which crossings of event `i` count.
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Both
    }
}
