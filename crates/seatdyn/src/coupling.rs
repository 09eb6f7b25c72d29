//! How an input file's `[cosim]` table sets the coupling of co-simulated units: the
//! scheme and the degree of the input extrapolation (a co-simulation file, the FE
//! cushion rig's study file, the full-seat study).

use crate::failure::Failure;
use seatdyn_cosim::Scheme;
use seatdyn_model::doc::Reader;

/// A `[cosim]` table's coupling: `scheme` (`gauss-seidel`, the default, or `jacobi`)
/// and `extrapolation`, the degree of the input polynomials (0, 1 or 2; `default` when
/// absent), each refused at its line otherwise.
pub fn coupling(co: &Reader, default: usize) -> Result<(Scheme, usize), Failure> {
    let name = co.string("scheme")?.unwrap_or_else(|| Scheme::GaussSeidel.name().to_string());
    let scheme =
        Scheme::parse(&name).ok_or_else(|| co.err("scheme", format!("`{name}`: expected gauss-seidel or jacobi")))?;
    let extrapolation = match co.integer("extrapolation")? {
        None => default,
        Some(d) if d <= 2 => d as usize,
        Some(d) => return Err(co.err("extrapolation", format!("{d}: expected 0, 1 or 2")).into()),
    };
    Ok((scheme, extrapolation))
}
