//! A model advanced one communication step at a time, its inputs set from outside:
//! the engine of an FMU (`fmi2DoStep`) and of a co-simulation master. Every excitation
//! declared `signal = "input"` is a port. Over a step from `t` the input is
//! `value + slope τ + curvature τ²/2`, τ = t' - t (the rates 0 unless the importer
//! gives the first and second derivatives, as `fmi2SetRealInputDerivatives` does); a
//! base-motion input is integrated within the
//! step to the displacement and velocity the base needs, continuing from where the
//! previous step left it (an acceleration input starts the base at rest at 0).
//!
//! The run starts from the static equilibrium with every input at its value when
//! [`Stepper::new`] returns (0); the internal step is the model's adaptive one,
//! independent of the communication step. [`Stepper::snapshot`] and
//! [`Stepper::restore`] roll a step back exactly (a master's step rejection).

use crate::failure::{bad, failed, Failure};
use seatdyn_model::elements::FrictionPhase;
use seatdyn_model::model::ExcitationSource;
use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::{Model, System};
use seatdyn_signal::{Quantity, Track};
use seatdyn_solve::{integrate_switching, Method, Options, Stats};

/// The SI unit of an excitation's quantity.
pub fn quantity_unit(q: Quantity) -> &'static str {
    match q {
        Quantity::Displacement => "m",
        Quantity::Velocity => "m/s",
        Quantity::Acceleration => "m/s^2",
        Quantity::Force => "N",
    }
}

/// One input of the model: an excitation declared `signal = "input"`.
#[derive(Debug, Clone)]
pub struct Port {
    /// The excitation's name.
    pub name: String,
    /// What it sets: a base displacement (m), velocity (m/s) or acceleration (m/s^2),
    /// or a force on a mass node (N, positive up).
    pub quantity: Quantity,
    /// The base node of a motion input, or the index of a force input among the
    /// model's force excitations (another force on the same node stays).
    target: usize,
    value: f64,
    /// The first and second time derivatives of the value over the step.
    slope: f64,
    curvature: f64,
    /// A base's displacement (m) and velocity (m/s) at the start of the step.
    x: f64,
    v: f64,
    /// The track of the last step (its start, s, and coefficients): what the outputs
    /// between steps are computed with.
    last: (f64, [f64; 5]),
}

impl Port {
    /// The SI unit of the port's value.
    pub fn unit(&self) -> &'static str {
        quantity_unit(self.quantity)
    }

    /// The value set, in [`Port::unit`].
    pub fn value(&self) -> f64 {
        self.value
    }

    /// The track over a step from `t0`: the displacement of a base (a quartic in the
    /// time since `t0`) or the force.
    fn track(&self, t0: f64) -> Track {
        let (u, s, q, x, v) = (self.value, self.slope, self.curvature, self.x, self.v);
        let c = match self.quantity {
            Quantity::Acceleration => [x, v, 0.5 * u, s / 6.0, q / 24.0],
            Quantity::Velocity => [x, u, 0.5 * s, q / 6.0, 0.0],
            Quantity::Displacement | Quantity::Force => [u, s, 0.5 * q, 0.0, 0.0],
        };
        Track::Piece { t0, c }
    }

    /// Drives the port's node or force excitation in `system` with `track`.
    fn apply(&self, system: &mut System, track: Track) {
        let set = match self.quantity {
            Quantity::Force => system.set_force(self.target, track),
            _ => system.set_node_motion(self.target, track),
        };
        debug_assert!(set, "a port's node has its excitation");
    }
}

/// Everything a step changes, to roll it back.
#[derive(Debug, Clone)]
pub struct Snapshot {
    t: f64,
    y: Vec<f64>,
    h: f64,
    system: System,
    ports: Vec<Port>,
}

/// A model being stepped.
pub struct Stepper {
    system: System,
    y: Vec<f64>,
    t: f64,
    /// The integrator's next internal step, s (0: its own first guess).
    h: f64,
    method: Method,
    options: Options,
    pub stats: Stats,
    ports: Vec<Port>,
    names: Vec<String>,
    units: Vec<&'static str>,
    scratch: (Vec<f64>, Vec<f64>),
}

impl Stepper {
    /// Assembles `model` at its static equilibrium at t = 0 with every input 0.
    pub fn new(model: &Model) -> Result<Stepper, Failure> {
        let prep = prepare(model, &RunOptions { duration: Some(1.0), ..RunOptions::default() })?;
        let mut forces = 0..;
        let ports = model
            .excitations
            .iter()
            .map(|x| (x, if x.quantity == Quantity::Force { forces.next() } else { None }))
            .filter(|(x, _)| matches!(x.source, ExcitationSource::Input))
            .map(|(x, force)| Port {
                name: x.name.clone(),
                quantity: x.quantity,
                target: force.unwrap_or(x.node),
                value: 0.0,
                slope: 0.0,
                curvature: 0.0,
                x: 0.0,
                v: 0.0,
                last: (0.0, [0.0; 5]),
            })
            .collect();
        let system = prep.system;
        Ok(Stepper {
            names: system.channel_names(),
            units: system.channel_units(),
            y: prep.start,
            t: 0.0,
            h: 0.0,
            method: prep.method,
            options: prep.options,
            stats: Stats::default(),
            ports,
            system,
            scratch: (vec![], vec![]),
        })
    }

    /// The inputs, in the model file's order.
    pub fn ports(&self) -> &[Port] {
        &self.ports
    }

    /// The output channels (as `timeseries.csv` names them) and their units.
    pub fn channels(&self) -> (&[String], &[&'static str]) {
        (&self.names, &self.units)
    }

    /// The current time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Sets input `port` (an index into [`Stepper::ports`]) for the next step: its
    /// value and its first and second time derivatives, as many as given (at most 2;
    /// the others 0: with none the value is held over the step).
    pub fn set_input(&mut self, port: usize, value: f64, rates: &[f64]) -> Result<(), Failure> {
        let n = self.ports.len();
        let p = self.ports.get_mut(port).ok_or_else(|| bad(format!("input {port}: the model has {n} inputs")))?;
        if rates.len() > 2 {
            return Err(bad(format!("input `{}`: {} derivatives; at most 2 are used", p.name, rates.len())));
        }
        if !value.is_finite() || rates.iter().any(|r| !r.is_finite()) {
            return Err(bad(format!("input `{}`: {value} (derivatives {rates:?}) is not a finite value", p.name)));
        }
        p.value = value;
        p.slope = rates.first().copied().unwrap_or(0.0);
        p.curvature = rates.get(1).copied().unwrap_or(0.0);
        Ok(())
    }

    /// Advances by `h` s with the inputs as set.
    pub fn step(&mut self, h: f64) -> Result<(), Failure> {
        // A step too small to move t (below its floating-point resolution) is refused too.
        let advances = h.is_finite() && h > 0.0 && self.t + h > self.t;
        if !advances {
            return Err(bad(format!("a communication step of {h} s at t = {} s: expected a step > 0 s", self.t)));
        }
        for p in &mut self.ports {
            let track = p.track(self.t);
            if let Track::Piece { t0, c } = track {
                p.last = (t0, c);
            }
            p.apply(&mut self.system, track);
        }
        let t_end = self.t + h;
        let mut t = self.t;
        integrate_switching(
            &mut self.system,
            self.method,
            &mut t,
            &mut self.y,
            t_end,
            &self.options,
            &mut self.h,
            &mut self.stats,
            |_, _| {},
        )
        .map_err(|e| failed(format!("the step from t = {} s to {t_end} s failed: {e}", self.t)))?;
        // The bases continue from where the step left them.
        for p in &mut self.ports {
            let k = p.track(self.t).eval(t_end);
            (p.x, p.v) = (k.x, k.v);
        }
        self.t = t_end;
        if let Some(i) = self.y.iter().position(|v| !v.is_finite()) {
            return Err(failed(format!("the state diverged by t = {t_end} s (state {i} is {})", self.y[i])));
        }
        Ok(())
    }

    /// The output channels at the current time, in [`Stepper::channels`] order.
    pub fn outputs(&mut self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.names.len());
        let (s1, s2) = &mut self.scratch;
        self.system.channels(self.t, &self.y, s1, s2, &mut out);
        out
    }

    /// What a step changes, to [`Stepper::restore`] later.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot { t: self.t, y: self.y.clone(), h: self.h, system: self.system.clone(), ports: self.ports.clone() }
    }

    /// Everything a step changes, as numbers (an FMU's serialized state): time, the
    /// integrator's next step, the state vector, every port's value, rates, base
    /// motion and last track, and the friction phases. Read back by
    /// [`Stepper::restore_values`] on a stepper of the same model.
    pub fn values(&self) -> Vec<f64> {
        let mut v = vec![self.t, self.h, self.y.len() as f64];
        v.extend_from_slice(&self.y);
        v.push(self.ports.len() as f64);
        for p in &self.ports {
            v.extend_from_slice(&[p.value, p.slope, p.curvature, p.x, p.v, p.last.0]);
            v.extend_from_slice(&p.last.1);
        }
        let phases = self.system.phases();
        v.push(phases.len() as f64);
        v.extend(phases.iter().map(|ph| match ph {
            FrictionPhase::Stick => 0.0,
            FrictionPhase::Slip(s) => f64::from(*s),
        }));
        v
    }

    /// Returns to the [`Stepper::values`] of a stepper of the same model.
    pub fn restore_values(&mut self, v: &[f64]) -> Result<(), Failure> {
        let wrong = || bad("a saved state of another model, or damaged");
        let mut it = v.iter().copied();
        let mut next = || it.next().filter(|x| x.is_finite()).ok_or_else(wrong);
        let (t, h, ny) = (next()?, next()?, next()?);
        if ny != self.y.len() as f64 || t < 0.0 || h < 0.0 {
            return Err(wrong());
        }
        let y: Vec<f64> = (0..self.y.len()).map(|_| next()).collect::<Result<_, _>>()?;
        if next()? != self.ports.len() as f64 {
            return Err(wrong());
        }
        let mut ports = self.ports.clone();
        for p in &mut ports {
            let mut f = [0.0; 11];
            for x in &mut f {
                *x = next()?;
            }
            (p.value, p.slope, p.curvature, p.x, p.v) = (f[0], f[1], f[2], f[3], f[4]);
            p.last = (f[5], [f[6], f[7], f[8], f[9], f[10]]);
        }
        let n = next()?;
        if n != self.system.phases().len() as f64 {
            return Err(wrong());
        }
        let mut phases = Vec::new();
        for _ in 0..self.system.phases().len() {
            phases.push(match next()? {
                0.0 => FrictionPhase::Stick,
                s if s == 1.0 || s == -1.0 => FrictionPhase::Slip(s as i8),
                _ => return Err(wrong()),
            });
        }
        if it.next().is_some() {
            return Err(wrong());
        }
        self.system.set_phases(&phases);
        for p in &ports {
            p.apply(&mut self.system, Track::Piece { t0: p.last.0, c: p.last.1 });
        }
        (self.t, self.h, self.y, self.ports) = (t, h, y, ports);
        Ok(())
    }

    /// Returns to a [`Stepper::snapshot`] of this stepper.
    pub fn restore(&mut self, s: &Snapshot) -> Result<(), Failure> {
        if s.y.len() != self.y.len() || s.ports.len() != self.ports.len() {
            return Err(bad("a snapshot of another model"));
        }
        (self.t, self.h) = (s.t, s.h);
        self.y.clone_from(&s.y);
        self.system = s.system.clone();
        self.ports.clone_from(&s.ports);
        Ok(())
    }
}
