//! Seat–cushion–occupant models for seatdyn: the TOML model format, the element
//! catalogue of the four seed studies with exact Jacobians, assembly into an ODE system, and the
//! static equilibrium every dynamic run starts from.
//!
//! This crate knows nothing of plots, reports or the command line.

// Numerical kernels index several arrays in step; index loops read best there.
#![allow(clippy::needless_range_loop)]

pub mod cushion;
pub mod doc;
pub mod elements;
pub mod equilibrium;
pub mod error;
pub mod linear;
pub mod mat;
pub mod model;
pub mod ogden;
pub mod records;
pub mod road;
pub mod simulate;
pub mod sine;
pub mod system;
pub mod uff;
pub mod units;
pub mod vehicle;

pub use error::ModelError;
pub use model::Model;
pub use system::System;
