//! Dormand–Prince 5(4) with the 4th-order continuous extension of Hairer, Nørsett and
//! Wanner (Solving ODEs I, II.6), the method of MATLAB `ode45` and scipy `RK45`.

use crate::stepper::{error_norm, Attempt, StepState, Stepper};
use crate::{OdeSystem, Options, Stats};

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// 5th-order weights minus 4th-order weights (the local error estimate).
const E: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];
/// Coefficients of the continuous extension.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

pub(crate) struct Dopri5 {
    s: StepState,
    /// Stages k1..k7, `k[s * n + i]`; k7 = f(t + h, y_new) (first same as last).
    k: Vec<f64>,
    tmp: Vec<f64>,
    h: f64,
    /// Dense coefficients r1..r5 of the last accepted step.
    r: Vec<f64>,
}

impl Dopri5 {
    pub(crate) fn new(n: usize) -> Self {
        Dopri5 { s: StepState::new(n), k: vec![0.0; 7 * n], tmp: vec![0.0; n], h: 0.0, r: vec![0.0; 5 * n] }
    }
}

impl Stepper for Dopri5 {
    fn error_exponent(&self) -> f64 {
        0.2
    }
    fn state(&self) -> &StepState {
        &self.s
    }
    fn f_trial(&self) -> &[f64] {
        &self.k[6 * self.s.n..7 * self.s.n]
    }
    fn start<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, y: &[f64], stats: &mut Stats) {
        self.s.start(sys, t, y, stats);
    }
    fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        h: f64,
        opts: &Options,
        stats: &mut Stats,
    ) -> Attempt {
        let n = self.s.n;
        self.k[..n].copy_from_slice(&self.s.f);
        for s in 1..7 {
            for i in 0..n {
                let mut acc = 0.0;
                for (j, a) in A[s].iter().enumerate().take(s) {
                    acc += a * self.k[j * n + i];
                }
                self.tmp[i] = self.s.y[i] + h * acc;
            }
            let (_, rest) = self.k.split_at_mut(s * n);
            sys.rhs(t + C[s] * h, &self.tmp, &mut rest[..n]);
        }
        stats.rhs_evals += 6;
        // The 7th stage was evaluated at y_new (row 7 of A holds the 5th-order weights).
        self.s.y_new.copy_from_slice(&self.tmp);
        for i in 0..n {
            let mut e = 0.0;
            for (s, es) in E.iter().enumerate() {
                e += es * self.k[s * n + i];
            }
            self.tmp[i] = h * e;
        }
        self.h = h;
        Attempt::Error(error_norm(&self.tmp, &self.s.y, &self.s.y_new, opts))
    }
    fn accept<S: OdeSystem + ?Sized>(&mut self, _sys: &S, _stats: &mut Stats) {
        let n = self.s.n;
        self.s.commit(&self.k[6 * n..7 * n]);
    }
    fn prepare_dense<S: OdeSystem + ?Sized>(&mut self, _sys: &S, _stats: &mut Stats) {
        let n = self.s.n;
        let h = self.h;
        for i in 0..n {
            let dy = self.s.y[i] - self.s.y_old[i];
            let bspl = h * self.k[i] - dy;
            self.r[i] = self.s.y_old[i];
            self.r[n + i] = dy;
            self.r[2 * n + i] = bspl;
            self.r[3 * n + i] = dy - h * self.k[6 * n + i] - bspl;
            let mut acc = 0.0;
            for (s, d) in D.iter().enumerate() {
                acc += d * self.k[s * n + i];
            }
            self.r[4 * n + i] = h * acc;
        }
    }
    fn dense(&self, theta: f64, out: &mut [f64]) {
        let n = self.s.n;
        let t1 = 1.0 - theta;
        for i in 0..n {
            out[i] = self.r[i]
                + theta
                    * (self.r[n + i] + t1 * (self.r[2 * n + i] + theta * (self.r[3 * n + i] + t1 * self.r[4 * n + i])));
        }
    }
}
