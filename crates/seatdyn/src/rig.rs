//! Study 2's indenter rig around the FE cushion, as co-simulation units: the cushion
//! (inputs: platform and indenter displacement, m; output: the compressive indenter
//! force, N) and the rig (input: that force; outputs: platform and indenter
//! displacement). The platform follows a prescribed track; the indenter is held at its
//! preloaded position (the study) or hangs on a spring with its own mass (a coupled
//! rig, and the case where the coupling order matters). z up throughout.

use seatdyn_cosim::ode::InputOde;
use seatdyn_cosim::Subsystem;
use seatdyn_fe::{Cushion, Indenter, StepReport};
use seatdyn_signal::excitation::Track;

/// The FE cushion as a co-simulation unit; it takes `substeps` equal FE steps per
/// communication step (asynchronous stepping), with its inputs evaluated at each.
pub struct CushionUnit {
    pub cushion: Cushion,
    pub substeps: usize,
    force: f64,
    /// The co-simulation time minus the cushion's own clock (which counts the preload).
    offset: f64,
    /// Newton statistics summed over the run.
    pub newton: StepReport,
}

impl CushionUnit {
    /// The unit starts at co-simulation time `t0`.
    pub fn new(cushion: Cushion, substeps: usize, t0: f64) -> CushionUnit {
        let force = cushion.indenter_force();
        let offset = t0 - cushion.time();
        CushionUnit { cushion, substeps: substeps.max(1), force, offset, newton: StepReport::default() }
    }
}

impl Subsystem for CushionUnit {
    fn n_inputs(&self) -> usize {
        2
    }
    fn n_outputs(&self) -> usize {
        1
    }
    fn time(&self) -> f64 {
        self.cushion.time() + self.offset
    }
    fn outputs(&self, out: &mut [f64]) {
        out[0] = self.force;
    }
    fn advance(&mut self, h: f64, inputs: &dyn Fn(f64, &mut [f64])) -> Result<(), String> {
        let t0 = self.time();
        let mut u = [0.0; 2];
        for k in 1..=self.substeps {
            inputs(t0 + h * k as f64 / self.substeps as f64, &mut u);
            let r = self
                .cushion
                .step(h / self.substeps as f64, u[0], Indenter::Position(u[1]))
                .map_err(|e| e.to_string())?;
            self.newton.iterations += r.iterations;
            self.newton.substeps += r.substeps;
            self.newton.assemblies += r.assemblies;
            self.newton.factorizations += r.factorizations;
        }
        self.force = self.cushion.indenter_force();
        Ok(())
    }
}

/// The FE cushion carrying the seated mass on its top plate (the full seat): the
/// plate has the occupant's `mass` (kg) and the constant downward `weight` (N) it was
/// preloaded with, and moves with the foam (the cushion's plate rig, stiffness 0).
/// Input: the position of the node under the cushion (m, absolute; its value at the
/// start is `origin`, or, when `None`, the value the first step starts from). Outputs: the force the cushion adds to that node beyond the
/// static weight (N, positive up: `weight − F_platform`), and the occupant's
/// displacement from the preloaded position (m). `substeps` FE steps per communication
/// step, the input evaluated at each.
pub struct SeatedCushionUnit {
    pub cushion: Cushion,
    pub substeps: usize,
    weight: f64,
    origin: Option<f64>,
    neutral: f64,
    offset: f64,
    outputs: [f64; 2],
    pub newton: StepReport,
}

impl SeatedCushionUnit {
    /// `cushion` preloaded by `weight` (its plate at rest there); the unit starts at
    /// co-simulation time `t0`.
    pub fn new(mut cushion: Cushion, mass: f64, weight: f64, origin: Option<f64>, substeps: usize, t0: f64) -> Self {
        let neutral = cushion.plate_position();
        cushion.set_rig(seatdyn_fe::PlateRig { mass, stiffness: 0.0, neutral });
        let offset = t0 - cushion.time();
        let outputs = [weight - cushion.forces().1, 0.0];
        SeatedCushionUnit {
            cushion,
            substeps: substeps.max(1),
            weight,
            origin,
            neutral,
            offset,
            outputs,
            newton: StepReport::default(),
        }
    }
}

impl Subsystem for SeatedCushionUnit {
    fn n_inputs(&self) -> usize {
        1
    }
    fn n_outputs(&self) -> usize {
        2
    }
    fn time(&self) -> f64 {
        self.cushion.time() + self.offset
    }
    fn outputs(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.outputs);
    }
    fn advance(&mut self, h: f64, inputs: &dyn Fn(f64, &mut [f64])) -> Result<(), String> {
        let t0 = self.time();
        let mut u = [0.0];
        let origin = *self.origin.get_or_insert_with(|| {
            inputs(t0, &mut u);
            u[0]
        });
        for k in 1..=self.substeps {
            inputs(t0 + h * k as f64 / self.substeps as f64, &mut u);
            let r = self
                .cushion
                .step(h / self.substeps as f64, u[0] - origin, Indenter::Force(self.weight))
                .map_err(|e| e.to_string())?;
            self.newton.iterations += r.iterations;
            self.newton.substeps += r.substeps;
            self.newton.assemblies += r.assemblies;
            self.newton.factorizations += r.factorizations;
        }
        self.outputs = [self.weight - self.cushion.forces().1, self.cushion.plate_position() - self.neutral];
        Ok(())
    }
}

/// The platform displacement a shaker plays, m: the drive track (zero-mean, as a
/// shaker runs about the centre position where the preload was set) faded in over
/// `ramp` s by a raised cosine, so the platform starts at rest at 0 and the cushion's
/// mean compression stays the preload's. With `ramp = 0` the track as it is.
#[derive(Debug, Clone)]
pub struct Platform {
    pub track: Track,
    pub ramp: f64,
}

impl Platform {
    pub fn new(track: Track, ramp: f64) -> Platform {
        Platform { track, ramp }
    }

    /// Displacement at `t`, m.
    pub fn displacement(&self, t: f64) -> f64 {
        let x = self.track.eval(t).x;
        if t >= self.ramp {
            x
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * t.max(0.0) / self.ramp).cos()) * x
        }
    }
}

/// The rig with the indenter held at `position` (m): outputs the platform displacement
/// and the fixed indenter position whatever the force.
pub struct HeldRig {
    pub platform: Platform,
    pub position: f64,
    t: f64,
}

impl HeldRig {
    pub fn new(platform: Platform, position: f64, t0: f64) -> HeldRig {
        HeldRig { platform, position, t: t0 }
    }
}

impl Subsystem for HeldRig {
    fn n_inputs(&self) -> usize {
        1
    }
    fn n_outputs(&self) -> usize {
        2
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn outputs(&self, out: &mut [f64]) {
        out[0] = self.platform.displacement(self.t);
        out[1] = self.position;
    }
    fn advance(&mut self, h: f64, _inputs: &dyn Fn(f64, &mut [f64])) -> Result<(), String> {
        self.t += h;
        Ok(())
    }
}

/// The indenter of mass `mass` (kg) on a spring `stiffness` (N/m, neutral at the
/// preloaded position `neutral`, m) under the constant downward `preload` (N) and the
/// cushion force: `m w'' = −k (w − w_n) − P + F`. States `(w, w')`. The platform
/// output is the [`Platform`] displacement.
pub struct SprungIndenter {
    pub platform: Platform,
    pub mass: f64,
    pub stiffness: f64,
    pub neutral: f64,
    pub preload: f64,
}

impl InputOde for SprungIndenter {
    fn dim(&self) -> usize {
        2
    }
    fn n_inputs(&self) -> usize {
        1
    }
    fn n_outputs(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], u: &[f64], dydt: &mut [f64]) {
        dydt[0] = y[1];
        dydt[1] = (-self.stiffness * (y[0] - self.neutral) - self.preload + u[0]) / self.mass;
    }
    fn outputs(&self, t: f64, y: &[f64], _u: &[f64], out: &mut [f64]) {
        out[0] = self.platform.displacement(t);
        out[1] = y[0];
    }
}
