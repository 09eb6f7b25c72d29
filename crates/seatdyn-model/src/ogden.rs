//! The two ways Ogden foam coefficients are published. seatdyn's hyperfoam (the FE
//! material and the `hyperfoam` column element) takes Abaqus' form,
//! `W = Σ 2 μ_i / α_i² (λ1^α_i + λ2^α_i + λ3^α_i − 3 + (J^(−α_i β_i) − 1) / β_i)`,
//! whose initial shear modulus is `Σ μ_i`. MARC (and study 2's source, eq. 1) writes
//! `Σ μ_i / α_i (...)`: the same energy with `μ_MARC = 2 μ / α`. A file names its
//! form with `convention = "abaqus"` (the default) or `"marc"`.

/// A published form of the Ogden coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OgdenConvention {
    Abaqus,
    Marc,
}

impl OgdenConvention {
    /// The form named `name` ("abaqus" or "marc").
    pub fn parse(name: &str) -> Result<OgdenConvention, String> {
        match name {
            "abaqus" => Ok(OgdenConvention::Abaqus),
            "marc" => Ok(OgdenConvention::Marc),
            other => Err(format!("convention `{other}`: expected \"abaqus\" (mu as Abaqus gives it) or \"marc\" (mu_MARC = 2 mu / alpha)")),
        }
    }

    /// The Abaqus-form modulus (Pa) of a term written in this form.
    pub fn abaqus_mu(self, mu: f64, alpha: f64) -> f64 {
        match self {
            OgdenConvention::Abaqus => mu,
            OgdenConvention::Marc => 0.5 * mu * alpha,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::OgdenConvention;

    /// The uniaxial small-strain check: both forms give the same initial shear modulus
    /// Σ μ_i (Abaqus) = Σ μ_MARC,i α_i / 2.
    #[test]
    fn a_marc_term_becomes_the_abaqus_term_of_the_same_energy() {
        let marc = OgdenConvention::parse("marc").unwrap();
        assert_eq!(marc.abaqus_mu(3500.0, 4.0), 7000.0);
        assert_eq!(marc.abaqus_mu(-1500.0, -2.0), 1500.0);
        assert_eq!(OgdenConvention::parse("abaqus").unwrap().abaqus_mu(7000.0, 4.0), 7000.0);
        assert!(OgdenConvention::parse("Marc").unwrap_err().contains("expected"));
    }
}
