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

/// A signal entering the state-space model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateInput {
    /// Displacement of a base node, m.
    BaseDisplacement(usize),
    /// Velocity of a base node, m/s (adds the base displacement as a state).
    BaseVelocity(usize),
    /// Acceleration of a base node, m/s^2 (adds the base displacement and velocity as
    /// states).
    BaseAcceleration(usize),
    /// Force on a mass node, N (positive up).
    Force(usize),
}

/// A signal leaving the state-space model (all deviations from the linearization
/// state).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateOutput {
    /// Displacement of a node, m.
    Displacement(usize),
    /// Velocity of a node, m/s.
    Velocity(usize),
    /// Acceleration of a node, m/s^2.
    Acceleration(usize),
    /// Force of an element, N (tension positive).
    ElementForce(usize),
    /// Extension of an element `x_a - x_b`, m.
    ElementExtension(usize),
    /// One of the model's states (an element's internal state), by index.
    State(usize),
}

/// `x' = A x + B u`, `y = C x + D u`: a model linearized at one state, with named
/// states. The states are the model's (`System::state_names`), each a deviation from
/// the linearization state, followed by `NODE.x` (and `NODE.v`) of every base driven by
/// its velocity (acceleration). With a base displacement input the model's states are
/// shifted by the input's direct effect, `x = y - b_v X` (`b_v`: the damping coupling
/// to that base), which keeps the model proper; the outputs are unaffected.
#[derive(Debug, Clone)]
pub struct StateSpace {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub states: Vec<String>,
}

/// The physical variables `p = [y; X_j, V_j per base input; F_k per force input]` as
/// `p = Tz z + Tu u + Td u'` over the state-space states `z` and inputs `u`.
struct Variables {
    tz: DMatrix<f64>,
    tu: DMatrix<f64>,
    td: DMatrix<f64>,
    /// Column of `p` holding `X` and `V` of input `j` (base inputs), or `F` (forces).
    col: Vec<usize>,
}

impl Linear<'_> {
    /// The state-space model of `inputs` to `outputs`. Errors name an output that
    /// would depend on the derivative of an input (an acceleration, or a damper force,
    /// under a base displacement input: drive that base by velocity or acceleration),
    /// an input that is not a base or mass node of the right kind, or a base given twice.
    pub fn state_space(&self, inputs: &[StateInput], outputs: &[StateOutput]) -> Result<StateSpace, String> {
        let n = self.a.nrows();
        let names = self.sys.node_names();
        for (j, inp) in inputs.iter().enumerate() {
            let (node, force) = Self::driven(inp);
            if force && self.sys.mass_state(node).is_none() {
                return Err(format!("input `{}.f`: a force input needs a mass node", names[node]));
            }
            if !force && !self.sys.is_base(node) {
                return Err(format!("input `{}`: not a base node (a base is driven by its motion)", names[node]));
            }
            if inputs[..j].iter().any(|i| Self::driven(i) == (node, force)) {
                return Err(format!("input `{}` given twice", names[node]));
            }
        }
        // Added states: a base's displacement (velocity and acceleration inputs) and
        // velocity (acceleration inputs).
        let mut states = self.sys.state_names();
        let mut added = vec![None; inputs.len()];
        for (j, inp) in inputs.iter().enumerate() {
            match *inp {
                StateInput::BaseVelocity(k) => {
                    added[j] = Some(states.len());
                    states.push(format!("{}.x", names[k]));
                }
                StateInput::BaseAcceleration(k) => {
                    added[j] = Some(states.len());
                    states.push(format!("{}.x", names[k]));
                    states.push(format!("{}.v", names[k]));
                }
                _ => {}
            }
        }
        let nz = states.len();
        let m = inputs.len();
        // (b_x, b_v) of each base input, from the exact Jacobian.
        let columns: Vec<Option<(Vec<f64>, Vec<f64>)>> =
            inputs.iter().map(|i| Self::base_of(i).map(|k| self.sys.base_input_columns(self.t, &self.y, k))).collect();
        let vars = self.variables(inputs, &added, &columns, nz);
        // x' = G p for the model's states, G = [A | b_x b_v per base | e_v / m per force].
        let np = vars.tz.nrows();
        let mut g = DMatrix::zeros(n, np);
        g.view_mut((0, 0), (n, n)).copy_from(&self.a);
        for (j, inp) in inputs.iter().enumerate() {
            match *inp {
                StateInput::Force(k) => {
                    let (ix, mass) = self.sys.mass_state(k).expect("checked");
                    g[(ix + 1, vars.col[j])] = 1.0 / mass;
                }
                StateInput::BaseDisplacement(_) | StateInput::BaseVelocity(_) | StateInput::BaseAcceleration(_) => {
                    let (bx, bv) = columns[j].as_ref().expect("a base input");
                    for i in 0..n {
                        g[(i, vars.col[j])] = bx[i];
                        g[(i, vars.col[j] + 1)] = bv[i];
                    }
                }
            }
        }
        let mut a = DMatrix::zeros(nz, nz);
        let mut b = DMatrix::zeros(nz, m);
        a.view_mut((0, 0), (n, nz)).copy_from(&(&g * &vars.tz));
        b.view_mut((0, 0), (n, m)).copy_from(&(&g * &vars.tu));
        // The shift x = y - b_v X cancels the input derivative exactly: G Td - Bv = 0.
        for (j, inp) in inputs.iter().enumerate() {
            match *inp {
                StateInput::BaseVelocity(_) => b[(added[j].expect("added"), j)] = 1.0,
                StateInput::BaseAcceleration(_) => {
                    let w = added[j].expect("added");
                    a[(w, w + 1)] = 1.0;
                    b[(w + 1, j)] = 1.0;
                }
                _ => {}
            }
        }
        let mut c = DMatrix::zeros(outputs.len(), nz);
        let mut d = DMatrix::zeros(outputs.len(), m);
        for (r, out) in outputs.iter().enumerate() {
            // A base's acceleration is the input itself when the base is driven by it.
            if let StateOutput::Acceleration(k) = *out {
                if self.sys.is_base(k) {
                    match inputs.iter().position(|i| *i == StateInput::BaseAcceleration(k)) {
                        Some(j) => d[(r, j)] = 1.0,
                        None if inputs.iter().any(|i| Self::base_of(i) == Some(k)) => {
                            return Err(format!(
                                "output `{}.a`: the acceleration of a base driven by its displacement or velocity is the input's derivative; drive it by acceleration (`{}.a`)",
                                names[k], names[k]
                            ))
                        }
                        None => {}
                    }
                    continue;
                }
            }
            let row = self.output_row(out, inputs, &vars, &g);
            let rd = &row * &vars.td;
            if rd.iter().any(|v| v.abs() > 1e-12 * row.iter().fold(1.0f64, |s, v| s.max(v.abs()))) {
                return Err(format!(
                    "output `{}` depends on the derivative of a base displacement input (a damper to that base): drive the base by velocity or acceleration instead",
                    self.output_name(out)
                ));
            }
            c.row_mut(r).copy_from(&(&row * &vars.tz));
            d.row_mut(r).copy_from(&(&row * &vars.tu));
        }
        Ok(StateSpace { a, b, c, d, states })
    }

    /// The node an input drives, and whether it is a force.
    fn driven(i: &StateInput) -> (usize, bool) {
        match *i {
            StateInput::BaseDisplacement(k) | StateInput::BaseVelocity(k) | StateInput::BaseAcceleration(k) => {
                (k, false)
            }
            StateInput::Force(k) => (k, true),
        }
    }

    fn base_of(i: &StateInput) -> Option<usize> {
        match *i {
            StateInput::BaseDisplacement(k) | StateInput::BaseVelocity(k) | StateInput::BaseAcceleration(k) => Some(k),
            StateInput::Force(_) => None,
        }
    }

    /// The name of an output, for messages.
    fn output_name(&self, out: &StateOutput) -> String {
        let names = self.sys.node_names();
        let el = |i: usize| self.sys.element_name(i).to_string();
        match *out {
            StateOutput::Displacement(k) => format!("{}.x", names[k]),
            StateOutput::Velocity(k) => format!("{}.v", names[k]),
            StateOutput::Acceleration(k) => format!("{}.a", names[k]),
            StateOutput::ElementForce(i) => format!("{}.f", el(i)),
            StateOutput::ElementExtension(i) => format!("{}.u", el(i)),
            StateOutput::State(i) => self.sys.state_names()[i].clone(),
        }
    }

    fn variables(
        &self,
        inputs: &[StateInput],
        added: &[Option<usize>],
        columns: &[Option<(Vec<f64>, Vec<f64>)>],
        nz: usize,
    ) -> Variables {
        let n = self.a.nrows();
        let mut col = vec![];
        let mut np = n;
        for inp in inputs {
            col.push(np);
            np += if matches!(inp, StateInput::Force(_)) { 1 } else { 2 };
        }
        let m = inputs.len();
        let (mut tz, mut tu, mut td) = (DMatrix::zeros(np, nz), DMatrix::zeros(np, m), DMatrix::zeros(np, m));
        for i in 0..n {
            tz[(i, i)] = 1.0;
        }
        for (j, inp) in inputs.iter().enumerate() {
            let c = col[j];
            match *inp {
                StateInput::Force(_) => tu[(c, j)] = 1.0,
                StateInput::BaseDisplacement(_) => {
                    // X = u, V = u', and y = x + b_v u.
                    tu[(c, j)] = 1.0;
                    td[(c + 1, j)] = 1.0;
                    let (_, bv) = columns[j].as_ref().expect("a base input");
                    for i in 0..n {
                        tu[(i, j)] += bv[i];
                    }
                }
                StateInput::BaseVelocity(_) => {
                    tz[(c, added[j].expect("added"))] = 1.0;
                    tu[(c + 1, j)] = 1.0;
                }
                StateInput::BaseAcceleration(_) => {
                    let w = added[j].expect("added");
                    tz[(c, w)] = 1.0;
                    tz[(c + 1, w + 1)] = 1.0;
                }
            }
        }
        Variables { tz, tu, td, col }
    }

    /// An output as a row over the physical variables `p`.
    fn output_row(&self, out: &StateOutput, inputs: &[StateInput], vars: &Variables, g: &DMatrix<f64>) -> DMatrix<f64> {
        let np = vars.tz.nrows();
        let mut row = DMatrix::zeros(1, np);
        // Column of p for a node's displacement (offset 0) or velocity (offset 1); None
        // for a fixed node or a base held still.
        let node_col = |k: usize, offset: usize| -> Option<usize> {
            if let Some((ix, _)) = self.sys.mass_state(k) {
                return Some(ix + offset);
            }
            inputs.iter().position(|i| Self::base_of(i) == Some(k)).map(|j| vars.col[j] + offset)
        };
        let add = |row: &mut DMatrix<f64>, c: Option<usize>, w: f64| {
            if let Some(c) = c {
                row[(0, c)] += w;
            }
        };
        match *out {
            StateOutput::Displacement(k) => add(&mut row, node_col(k, 0), 1.0),
            StateOutput::Velocity(k) => add(&mut row, node_col(k, 1), 1.0),
            StateOutput::Acceleration(k) => {
                if let Some((ix, _)) = self.sys.mass_state(k) {
                    row.copy_from(&g.row(ix + 1));
                }
            }
            StateOutput::ElementExtension(i) | StateOutput::ElementForce(i) => {
                let (a, b, z0, nz) = self.sys.element_layout(i);
                let (fu, fv, fz) = if matches!(out, StateOutput::ElementForce(_)) {
                    let lj = self.sys.element_jacobian(self.t, &self.y, i);
                    (lj.f_u, lj.f_v, lj.f_z.clone())
                } else {
                    (1.0, 0.0, vec![0.0; nz])
                };
                add(&mut row, node_col(a, 0), fu);
                add(&mut row, node_col(b, 0), -fu);
                if fv != 0.0 {
                    add(&mut row, node_col(a, 1), fv);
                    add(&mut row, node_col(b, 1), -fv);
                }
                for k in 0..nz {
                    row[(0, z0 + k)] += fz[k];
                }
            }
            StateOutput::State(i) => row[(0, i)] = 1.0,
        }
        row
    }
}
