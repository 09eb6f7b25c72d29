//! FMI 2.0 Co-Simulation import: an FMU from any producer (Dymola, OpenModelica,
//! Simulink, Adams, pythonfmu, seatdyn itself) unpacked, described, loaded and run as
//! a unit of seatdyn's co-simulation master.
//!
//! - `archive`: the FMU unpacked into a private temporary folder;
//! - `description`: its `modelDescription.xml`;
//! - `binding`: the C functions of the FMU's binary;
//! - `instance`: [`Fmu`] (loaded) and [`Instance`] (one `fmi2Component`), every call
//!   checked, the FMU's log kept for the error;
//! - `unit`: [`FmuUnit`], a [`seatdyn_cosim::Subsystem`].

pub mod archive;
pub mod binding;
pub mod description;
pub mod instance;
pub mod unit;

pub use description::{Causality, ModelDescription, Type, Variability, Variable};
pub use instance::{FmiError, Fmu, FmuState, Instance, LogMessage, Step, Value};
pub use unit::{parse_value, FmuUnit, UnitSpec};
