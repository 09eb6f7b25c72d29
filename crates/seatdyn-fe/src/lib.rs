//! The finite-element foam cushion of seatdyn (study 2): linear tetrahedral meshes
//! (generated blocks and seat cushions, Gmsh import), the Ogden–Storåkers hyperfoam
//! with Prony viscoelasticity, and a total-Lagrangian Newton solver between two rigid
//! plates that the co-simulation master drives.
//!
//! This crate knows nothing of lumped models, co-simulation or files other than meshes.

// Element kernels index nodes and components in step.
#![allow(clippy::needless_range_loop)]

pub mod cushion;
pub mod element;
pub mod friction;
pub mod gmsh;
pub mod material;
pub mod mesh;
pub mod sparse;
#[doc(hidden)]
pub mod testing;
pub mod viscous;

pub use cushion::{Analysis, Cushion, FeError, Indenter, NewtonOptions, PlateRig, StepReport, Support, Timing};
pub use friction::{Friction, FrictionError, FrictionTerm};
pub use material::{Hyperfoam, MaterialError, OgdenTerm};
pub use mesh::{Mesh, MeshError, Quality};
pub use viscous::{Prony, PronyError, PronyTerm};
