//! seatdyn: the library facade and the pieces of the command line that are worth
//! testing on their own (output files, reports).
//!
//! The simulation itself lives in `seatdyn-model` (model files, assembly, runs),
//! `seatdyn-solve` (integrators) and `seatdyn-signal` (excitations).

pub mod commands;
pub mod objective;
pub mod output;
pub mod report;
pub mod rig;
pub mod studies;

pub use seatdyn_model as model;
pub use seatdyn_signal as signal;
pub use seatdyn_solve as solve;
