//! Materials: reference density + equation of state + strength, as pure point functions.
//!
//! `library` holds published parameter sets (`preset = "copper_ofhc"`), with their sources.
//!
//! A [`Material`] is what the case file's `[material.NAME]` table describes. The stress update
//! ([`Material::update`]) is a pure function of the old point state and the old and new
//! deformation gradients, in 3 x 3, so it is written once for 1D, 2D and 3D.

pub mod damage;
mod eos;
pub mod library;
mod strength;
mod update;

pub use damage::{BondLaw, CochranBannerVariant, DamageModel, NeighbourCriterion};
pub use eos::Eos;
pub use library::Preset;
pub use strength::{Conditions, DeviatorUpdate, Strength};
pub use update::{BulkViscosity, PointState, PointUpdate, StepKinematics};

use serde::{Deserialize, Serialize};

/// A material: reference density, equation of state and strength model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// The library material the values came from (`preset = "copper_ofhc"`), if any: the
    /// case's own keys replace its values ([`library`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<Preset>,
    /// Reference density `rho0` (kg/m^3).
    pub density: f64,
    /// Equation of state.
    pub eos: Eos,
    /// Deviatoric strength model.
    pub strength: Strength,
    /// Damage model; none = never damaged.
    #[serde(default)]
    pub damage: Option<DamageModel>,
}

impl Material {
    /// Ambient longitudinal (uniaxial-strain) wave speed `sqrt((K + 4G/3)/rho0)` (m/s).
    pub fn longitudinal_speed0(&self) -> f64 {
        let k = self.density * self.eos.c0().powi(2);
        ((k + 4.0 / 3.0 * self.strength.shear_modulus()) / self.density).sqrt()
    }

    /// Ambient longitudinal impedance `rho0 c_L0` (kg/(m^2 s)).
    pub fn impedance0(&self) -> f64 {
        self.density * self.longitudinal_speed0()
    }

    /// Checks every parameter; returns the dotted key (relative to the material table) and the
    /// reason of the first bad one.
    pub fn validate(&self) -> Result<(), (String, String)> {
        if !(self.density > 0.0 && self.density.is_finite()) {
            return Err((
                "density".into(),
                format!("must be a positive density in kg/m^3, got {}", self.density),
            ));
        }
        self.eos
            .validate()
            .map_err(|(k, r)| (format!("eos.{k}"), r))?;
        self.strength
            .validate()
            .map_err(|(k, r)| (format!("strength.{k}"), r))?;
        if let Some(d) = &self.damage {
            d.validate().map_err(|(k, r)| (format!("damage.{k}"), r))?;
        }
        Ok(())
    }
}
