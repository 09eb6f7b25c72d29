//! The FE foam cushion on the indenter rig: [`case`] runs one preload/magnitude case,
//! [`file`] reads a rig from a study file. The cushion-stiffness study and the
//! co-simulation files' `fe-cushion` units both build on it.

pub mod case;
pub mod file;

pub use case::{run_case, Case, CaseResult, Setup};
pub use file::{load_setup, read_setup};
