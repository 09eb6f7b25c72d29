//! Linear analysis of a model about a state (normally its static equilibrium): the
//! state-space matrices from the exact Jacobian, frequency responses (transmissibility,
//! apparent mass, driving-point impedance, dynamic stiffness) and the linear modes.
//!
//! Inputs are a harmonic displacement of one base node (other bases held still) or a
//! harmonic force on one mass node. For a base input the state responds as
//! `(i w I - A) Y = (b_x + i w b_v) X`; for a force, `(i w I - A) Y = e_v F / m`.
//! Element forces are linearized as `f_u u + f_v v + f_z z` (tension positive); the
//! driving-point force at a base is the force the base exerts on the structure.
//! Stick/slip friction elements that are stuck are left out of the linear model.

use crate::system::System;
use nalgebra::{Complex, DMatrix, DVector};
use seatdyn_solve::OdeSystem;

type C64 = Complex<f64>;

/// Where the harmonic excitation enters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// Unit displacement of this base node.
    Base(usize),
    /// Unit force on this mass node.
    Force(usize),
}

/// What is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Response {
    /// Displacement of a node.
    Node(usize),
    /// Force of an element (tension positive).
    Element(usize),
    /// Force the excited node receives from its driver: for a base input the force the
    /// base exerts on the structure, for a force input the applied force.
    DrivingForce,
}

/// The ratio computed per frequency.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Response displacement over the displacement of `reference` (default: the input
    /// node): equal to the ratio of accelerations.
    Transmissibility { reference: Option<usize> },
    /// Force over the acceleration of the input node, kg.
    ApparentMass,
    /// Force over the velocity of the input node, N s/m.
    Impedance,
    /// Force over the displacement of the input node, N/m.
    DynamicStiffness,
}

/// A model linearized at one state.
pub struct Linear<'a> {
    sys: &'a System,
    t: f64,
    y: Vec<f64>,
    a: DMatrix<f64>,
}

/// One linear mode.
#[derive(Debug, Clone)]
pub struct Mode {
    /// Eigenvalue, 1/s.
    pub eigenvalue: C64,
    /// Undamped natural frequency |lambda| / 2 pi, Hz (0 for a zero eigenvalue).
    pub natural_frequency: f64,
    /// Damped frequency Im(lambda) / 2 pi, Hz.
    pub damped_frequency: f64,
    /// Damping ratio -Re(lambda) / |lambda| (1 for a real eigenvalue).
    pub damping_ratio: f64,
    /// Displacement of each mass node (node index, complex amplitude), normalized so the
    /// largest has modulus 1 and phase 0.
    pub shape: Vec<(usize, C64)>,
}

impl<'a> Linear<'a> {
    /// Linearizes `sys` at `(t, y)`.
    pub fn new(sys: &'a System, t: f64, y: &[f64]) -> Linear<'a> {
        let n = sys.dim();
        let mut jac = vec![0.0; n * n];
        sys.jacobian(t, y, &mut jac);
        Linear { sys, t, y: y.to_vec(), a: DMatrix::from_row_slice(n, n, &jac) }
    }

    /// The state matrix `A = d rhs / d y`.
    pub fn state_matrix(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// Complex state response at angular frequency `w` to a unit input.
    fn state_response(&self, input: Input, w: f64) -> Option<DVector<C64>> {
        let n = self.a.nrows();
        let iw = C64::new(0.0, w);
        let mut m = self.a.map(|v| C64::new(-v, 0.0));
        for i in 0..n {
            m[(i, i)] += iw;
        }
        let rhs = match input {
            Input::Base(node) => {
                let (bx, bv) = self.sys.base_input_columns(self.t, &self.y, node);
                DVector::from_iterator(n, bx.iter().zip(&bv).map(|(x, v)| C64::new(*x, 0.0) + iw * *v))
            }
            Input::Force(node) => {
                let (ix, mass) = self.sys.mass_state(node)?;
                let mut r = DVector::from_element(n, C64::new(0.0, 0.0));
                r[ix + 1] = C64::new(1.0 / mass, 0.0);
                r
            }
        };
        m.lu().solve(&rhs)
    }

    /// Complex displacement of `node` in a state response.
    fn node_x(&self, y: &DVector<C64>, input: Input, node: usize) -> C64 {
        match self.sys.mass_state(node) {
            Some((ix, _)) => y[ix],
            None => {
                if input == Input::Base(node) {
                    C64::new(1.0, 0.0)
                } else {
                    C64::new(0.0, 0.0)
                }
            }
        }
    }

    fn element_force(&self, y: &DVector<C64>, input: Input, w: f64, i: usize) -> C64 {
        let (a, b, z0, nz) = self.sys.element_layout(i);
        let lj = self.sys.element_jacobian(self.t, &self.y, i);
        let u = self.node_x(y, input, a) - self.node_x(y, input, b);
        let mut f = u * (C64::new(lj.f_u, 0.0) + C64::new(0.0, w) * lj.f_v);
        for k in 0..nz {
            f += y[z0 + k] * lj.f_z[k];
        }
        f
    }

    fn driving_force(&self, y: &DVector<C64>, input: Input, w: f64) -> C64 {
        match input {
            Input::Force(_) => C64::new(1.0, 0.0),
            Input::Base(node) => {
                let mut f = C64::new(0.0, 0.0);
                for i in 0..self.sys.n_elements() {
                    let (a, b, _, _) = self.sys.element_layout(i);
                    if a == node {
                        f += self.element_force(y, input, w, i);
                    } else if b == node {
                        f -= self.element_force(y, input, w, i);
                    }
                }
                f
            }
        }
    }

    /// The frequency response at each frequency of `freqs` (Hz). `None` where the
    /// system is singular at that frequency.
    pub fn frequency_response(&self, input: Input, response: Response, kind: Kind, freqs: &[f64]) -> Vec<Option<C64>> {
        let in_node = match input {
            Input::Base(n) | Input::Force(n) => n,
        };
        freqs
            .iter()
            .map(|&f| {
                let w = 2.0 * std::f64::consts::PI * f;
                let y = self.state_response(input, w)?;
                let value = match response {
                    Response::Node(n) => self.node_x(&y, input, n),
                    Response::Element(i) => self.element_force(&y, input, w, i),
                    Response::DrivingForce => self.driving_force(&y, input, w),
                };
                let x_in = self.node_x(&y, input, in_node);
                let iw = C64::new(0.0, w);
                Some(match kind {
                    Kind::Transmissibility { reference } => {
                        value / self.node_x(&y, input, reference.unwrap_or(in_node))
                    }
                    Kind::ApparentMass => value / (iw * iw * x_in),
                    Kind::Impedance => value / (iw * x_in),
                    Kind::DynamicStiffness => value / x_in,
                })
            })
            .collect()
    }

    /// The linear modes, oscillatory pairs once (positive imaginary part), sorted by
    /// natural frequency.
    pub fn modes(&self) -> Vec<Mode> {
        let n = self.a.nrows();
        let eig = self.a.clone().complex_eigenvalues();
        let mut modes = vec![];
        for lam in eig.iter() {
            if lam.im < 0.0 {
                continue;
            }
            let wn = lam.norm();
            // Mode shape by one inverse iteration with a slightly shifted eigenvalue.
            let shift = *lam + C64::new(wn.max(1.0) * 1e-9, 0.0);
            let mut m = self.a.map(|v| C64::new(v, 0.0));
            for i in 0..n {
                m[(i, i)] -= shift;
            }
            let start = DVector::from_element(n, C64::new(1.0, 0.0));
            let v = m.lu().solve(&start).unwrap_or(start);
            let mut shape: Vec<(usize, C64)> = (0..self.sys.node_names().len())
                .filter_map(|node| self.sys.mass_state(node).map(|(ix, _)| (node, v[ix])))
                .collect();
            let big = shape.iter().map(|(_, c)| *c).max_by(|a, b| a.norm().total_cmp(&b.norm()));
            if let Some(big) = big.filter(|b| b.norm() > 0.0) {
                for (_, c) in shape.iter_mut() {
                    *c /= big;
                }
            }
            let two_pi = 2.0 * std::f64::consts::PI;
            modes.push(Mode {
                eigenvalue: *lam,
                natural_frequency: wn / two_pi,
                damped_frequency: lam.im / two_pi,
                damping_ratio: if wn > 0.0 { -lam.re / wn } else { 0.0 },
                shape,
            });
        }
        modes.sort_by(|a, b| a.natural_frequency.total_cmp(&b.natural_frequency));
        modes
    }
}
