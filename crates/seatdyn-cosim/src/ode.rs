//! A [`Subsystem`] made of an ODE with inputs, advanced by seatdyn's integrators
//! (adaptive steps inside every communication step, with dense output).

use crate::Subsystem;
use seatdyn_solve::{integrate, Method, OdeSystem, Options, Stats};
use std::cell::RefCell;

/// `dy/dt = f(t, y, u)` with outputs `g(t, y, u)`.
pub trait InputOde {
    fn dim(&self) -> usize;
    fn n_inputs(&self) -> usize;
    fn n_outputs(&self) -> usize;
    fn rhs(&self, t: f64, y: &[f64], u: &[f64], dydt: &mut [f64]);
    fn outputs(&self, t: f64, y: &[f64], u: &[f64], out: &mut [f64]);
}

/// An [`InputOde`] with its state, integrator and settings.
pub struct OdeSubsystem<M: InputOde> {
    pub model: M,
    pub method: Method,
    pub options: Options,
    t: f64,
    y: Vec<f64>,
    /// Inputs at the end of the last step (for direct feed-through outputs).
    u: Vec<f64>,
    h: f64,
    pub stats: Stats,
}

impl<M: InputOde> OdeSubsystem<M> {
    /// Starts at `(t0, y0)` with inputs `u0` until the first step.
    pub fn new(model: M, t0: f64, y0: Vec<f64>, u0: Vec<f64>, method: Method, options: Options) -> OdeSubsystem<M> {
        OdeSubsystem { model, method, options, t: t0, y: y0, u: u0, h: 0.0, stats: Stats::default() }
    }

    pub fn state(&self) -> &[f64] {
        &self.y
    }
}

struct WithInput<'a, M: InputOde> {
    model: &'a M,
    inputs: &'a dyn Fn(f64, &mut [f64]),
    u: RefCell<Vec<f64>>,
}

impl<M: InputOde> OdeSystem for WithInput<'_, M> {
    fn dim(&self) -> usize {
        self.model.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let mut u = self.u.borrow_mut();
        (self.inputs)(t, &mut u);
        self.model.rhs(t, y, &u, dydt);
    }
    /// Forward differences (only the implicit method asks for it).
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) {
        let n = y.len();
        let mut f0 = vec![0.0; n];
        let mut f1 = vec![0.0; n];
        self.rhs(t, y, &mut f0);
        let mut yp = y.to_vec();
        for j in 0..n {
            let h = 1e-7 * y[j].abs().max(1e-5);
            yp[j] = y[j] + h;
            self.rhs(t, &yp, &mut f1);
            yp[j] = y[j];
            for i in 0..n {
                jac[i * n + j] = (f1[i] - f0[i]) / h;
            }
        }
    }
}

impl<M: InputOde> Subsystem for OdeSubsystem<M> {
    fn n_inputs(&self) -> usize {
        self.model.n_inputs()
    }
    fn n_outputs(&self) -> usize {
        self.model.n_outputs()
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn outputs(&self, out: &mut [f64]) {
        self.model.outputs(self.t, &self.y, &self.u, out);
    }
    fn advance(&mut self, h: f64, inputs: &dyn Fn(f64, &mut [f64])) -> Result<(), String> {
        let sys = WithInput { model: &self.model, inputs, u: RefCell::new(vec![0.0; self.model.n_inputs()]) };
        let t_end = self.t + h;
        let mut t = self.t;
        integrate(&sys, self.method, &mut t, &mut self.y, t_end, &self.options, &mut self.h, &mut self.stats, |_| {})
            .map_err(|e| e.to_string())?;
        self.t = t_end;
        inputs(t_end, &mut self.u);
        Ok(())
    }
    fn save(&mut self) -> Option<Box<dyn std::any::Any>> {
        Some(Box::new((self.t, self.y.clone(), self.u.clone(), self.h)))
    }
    fn restore(&mut self, saved: &dyn std::any::Any) -> Result<(), String> {
        let (t, y, u, h) = saved.downcast_ref::<(f64, Vec<f64>, Vec<f64>, f64)>().ok_or("a state of another unit")?;
        (self.t, self.h) = (*t, *h);
        self.y.clone_from(y);
        self.u.clone_from(u);
        Ok(())
    }
}
