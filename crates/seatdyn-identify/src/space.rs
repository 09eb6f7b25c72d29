//! Bounded parameter spaces. Optimizers work in the unit cube; each parameter maps its
//! unit coordinate to `[lo, hi]` linearly, or logarithmically when `log` is set (for
//! stiffnesses and dampings spanning decades).

use crate::IdentifyError;
use serde::{Deserialize, Serialize};

/// One parameter to identify.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// Dotted path in the model (`cushion.k3`).
    pub path: String,
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

/// The parameters of an identification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Space {
    pub params: Vec<Parameter>,
}

impl Space {
    /// Checks the bounds (finite, lo < hi, and lo > 0 for log scaling).
    pub fn new(params: Vec<Parameter>) -> Result<Space, IdentifyError> {
        if params.is_empty() {
            return Err(IdentifyError::Invalid("no parameters to identify".into()));
        }
        for p in &params {
            if !(p.lo.is_finite() && p.hi.is_finite()) || p.lo >= p.hi {
                return Err(IdentifyError::Invalid(format!(
                    "parameter `{}`: bounds need lo < hi, found [{}, {}]",
                    p.path, p.lo, p.hi
                )));
            }
            if p.log && p.lo <= 0.0 {
                return Err(IdentifyError::Invalid(format!(
                    "parameter `{}`: log scaling needs lo > 0, found {}",
                    p.path, p.lo
                )));
            }
        }
        Ok(Space { params })
    }

    pub fn dim(&self) -> usize {
        self.params.len()
    }

    /// Physical values of a point of the unit cube.
    pub fn from_unit(&self, u: &[f64]) -> Vec<f64> {
        self.params
            .iter()
            .zip(u)
            .map(
                |(p, &s)| {
                    if p.log {
                        (p.lo.ln() + s * (p.hi.ln() - p.lo.ln())).exp()
                    } else {
                        p.lo + s * (p.hi - p.lo)
                    }
                },
            )
            .collect()
    }

    /// Unit-cube coordinates of physical values.
    pub fn to_unit(&self, x: &[f64]) -> Vec<f64> {
        self.params
            .iter()
            .zip(x)
            .map(
                |(p, &v)| {
                    if p.log {
                        (v.ln() - p.lo.ln()) / (p.hi.ln() - p.lo.ln())
                    } else {
                        (v - p.lo) / (p.hi - p.lo)
                    }
                },
            )
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the maps are inverse of each other and hit the bounds at 0 and 1.
    #[test]
    fn unit_maps_round_trip() {
        let s = Space::new(vec![
            Parameter { path: "a".into(), lo: -2.0, hi: 3.0, log: false },
            Parameter { path: "b".into(), lo: 10.0, hi: 1e5, log: true },
        ])
        .unwrap();
        let x = s.from_unit(&[0.25, 0.5]);
        assert!((x[0] + 0.75).abs() < 1e-15 && (x[1] - 1000.0).abs() < 1e-9);
        let u = s.to_unit(&x);
        assert!((u[0] - 0.25).abs() < 1e-15 && (u[1] - 0.5).abs() < 1e-15);
        assert!(Space::new(vec![Parameter { path: "c".into(), lo: 1.0, hi: 1.0, log: false }]).is_err());
        assert!(Space::new(vec![Parameter { path: "d".into(), lo: 0.0, hi: 1.0, log: true }]).is_err());
    }
}
