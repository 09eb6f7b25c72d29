//! Co-simulation files (`seatdyn cosim FILE`): seatdyn models and FMI 2.0 FMUs from any
//! producer joined by connections and advanced by one master
//! ([`seatdyn_cosim::run_network`]).
//!
//! - [`file`]: the file format, read and built into a [`Plan`];
//! - [`units`]: the unit kinds (a model stepped through [`crate::stepper`], an FMU
//!   through `seatdyn-fmi`);
//! - [`run`](mod@run): the run, with the coupling error of every connection.

pub mod file;
pub mod run;
pub mod units;

pub use file::{load, Connection, Plan, UnitInfo};
pub use run::{run, CosimRun, CouplingStats};
