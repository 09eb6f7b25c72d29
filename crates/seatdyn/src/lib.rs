//! seatdyn: the library behind the `seatdyn` command line (crate `seatdyn-cli`), the
//! Python module (crate `seatdyn-py`) and the FMU (crate `seatdyn-fmu`). Everything a
//! user can compute lives here or in the crates below it; the front ends only parse,
//! convert and print. Identification from records is built on it in `seatdyn-fit`,
//! the seed studies in `seatdyn-studies`. Its
//! modules form layers, bottom up (ARCHITECTURE.md; `tests/layers.rs` checks them):
//!
//! - foundation: [`failure`], [`findings`], [`defaults`], [`progress`], [`output`] (result files),
//!   [`inputs`] (input files and parameter changes);
//! - result files: [`report`] (plots and HTML pages), [`result_set`] and
//!   [`provenance`] (a result folder published as one set, and what produced it);
//! - runs: [`linear`] (the model linearized at its static equilibrium), [`comfort`]
//!   (ISO 2631-1 figures), [`run`] (a dynamic run with its summary figures),
//!   [`stepper`];
//! - analyses: [`rig`] and [`fe_rig`] (the FE cushion on the indenter rig),
//!   [`coupling`], [`cosim`] (co-simulation files), [`fmu`] (FMU export);
//! - commands: [`jobs`] (each command as a library function that writes its result
//!   folder and returns the text the command prints), [`sweep`] (design points).
//!
//! The simulation itself lives in `seatdyn-model` (model files, assembly, runs),
//! `seatdyn-solve` (integrators) and `seatdyn-signal` (excitations, spectra, comfort),
//! re-exported here as [`model`], [`solve`] and [`signal`].

pub mod comfort;
pub mod cosim;
pub mod coupling;
pub mod defaults;
pub mod failure;
pub mod fe_rig;
pub mod findings;
pub mod fmu;
pub mod inputs;
pub mod jobs;
pub mod linear;
pub mod output;
pub mod progress;
pub mod provenance;
pub mod report;
pub mod result_set;
pub mod rig;
pub mod run;
mod staging;
pub mod stepper;
pub mod sweep;

pub use failure::{bad, bad_argument, failed, Failure};
pub use seatdyn_dynamics as dynamics;
pub use seatdyn_identify as identify;
pub use seatdyn_model as model;
pub use seatdyn_signal as signal;
pub use seatdyn_solve as solve;
