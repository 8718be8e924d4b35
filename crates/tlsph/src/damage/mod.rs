//! Damage models, selected per material by `damage = { model = "...", ... }`.
//!
//! * [`DamageModel::CochranBanner`] (physics.md 3.1, 3.7): Cochran & Banner (J. Appl. Phys. 48
//!   (1977) 2729) spall with a linear loss of strength, `sigma_lim = sigma_s (1 - D/D_c)`, where
//!   the damage `D` is the accumulated void opening per unit area (a length). In the default
//!   variant the opening lives on the lattice planes between particles (`planes`): a plane
//!   opens when the traction across it exceeds `sigma_lim`, the opening is kept out of the solid
//!   strain, and the plane is cut (carries compression only) at `D = D_c`. The interaction-area
//!   factor of the seed, `(1 - D/D_c)`, thus bounds the tension carried across the plane.

use serde::{Deserialize, Serialize};

/// A damage model of a material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum DamageModel {
    /// Cochran-Banner spall on the lattice planes (physics.md 3.7).
    CochranBanner {
        /// Spall strength `sigma_s` (Pa): the tension at which a plane starts to open.
        spall_strength: f64,
        /// Critical opening `D_c` (m): the opening at which a plane is cut.
        critical_opening: f64,
    },
}

impl DamageModel {
    /// Checks the parameters; returns the name and reason of the first bad one.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        match *self {
            DamageModel::CochranBanner {
                spall_strength,
                critical_opening,
            } => {
                if !(spall_strength > 0.0 && spall_strength.is_finite()) {
                    return Err((
                        "spall_strength",
                        format!("must be a positive stress in Pa, got {spall_strength}"),
                    ));
                }
                if !(critical_opening >= 0.0 && critical_opening.is_finite()) {
                    return Err((
                        "critical_opening",
                        format!(
                            "must be a length >= 0 in m (0 = instant cut), got {critical_opening}"
                        ),
                    ));
                }
                Ok(())
            }
        }
    }
}
