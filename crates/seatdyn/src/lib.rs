//! seatdyn: the library behind the `seatdyn` command line (crate `seatdyn-cli`) and
//! the Python module (crate `seatdyn-py`). Everything a user can compute lives here;
//! the two front ends only parse, convert and print.
//!
//! - [`run`]: a dynamic run with its summary figures (what `seatdyn simulate` writes);
//! - [`linear`]: the model linearized at its static equilibrium (state space,
//!   frequency responses, modes);
//! - [`jobs`]: each command as a library function that writes its result folder and
//!   returns the text the command prints;
//! - [`studies`]: the seed studies end to end ([`bundle`]: their files, built in);
//! - [`sweep`]: design points and one sweep point evaluated (for `seatdyn.sweep`);
//! - [`objective`], [`rig`]: identification objectives and co-simulation units;
//! - [`output`], [`report`]: result files, plots and HTML pages;
//! - [`result_set`], [`provenance`]: a result folder published as one set, and what
//!   produced it.
//!
//! The simulation itself lives in `seatdyn-model` (model files, assembly, runs),
//! `seatdyn-solve` (integrators) and `seatdyn-signal` (excitations, spectra, comfort),
//! re-exported here as [`model`], [`solve`] and [`signal`].

pub mod bundle;
pub mod cosim;
pub mod failure;
pub mod fmu;
pub mod jobs;
pub mod linear;
pub mod objective;
pub mod output;
pub mod progress;
pub mod provenance;
pub mod report;
pub mod result_set;
pub mod rig;
pub mod run;
pub mod stepper;
pub mod studies;
pub mod sweep;

pub use failure::{bad, failed, Failure};
pub use seatdyn_dynamics as dynamics;
pub use seatdyn_identify as identify;
pub use seatdyn_model as model;
pub use seatdyn_signal as signal;
pub use seatdyn_solve as solve;
