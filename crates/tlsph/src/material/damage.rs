//! Damage models of a material, selected per material by `damage = { model = "...", ... }`.
//!
//! * [`DamageModel::CochranBanner`] (docs/physics.md 3.1): Cochran & Banner (J. Appl. Phys. 48
//!   (1977) 2729) spall with a linear loss of strength, `sigma_lim = sigma_s (1 - D/D_c)`,
//!   where the damage `D` is the accumulated void opening per unit area (a length). Two
//!   variants:
//!   - [`CochranBannerVariant::Facets`] (the default, docs/physics.md 3.8): the opening lives on
//!     the faces of the lattice's cells (`cracks`), with a jump along the crack's own normal, so
//!     that a crack can run in any direction through a lattice turned any way; in 1D the faces
//!     are the lattice planes.
//!   - [`CochranBannerVariant::Opening`] (docs/physics.md 3.7, kept for comparison): the opening
//!     lives on the lattice planes normal to x across the whole column (`planes`): a plane opens
//!     when the traction across it exceeds `sigma_lim`, the opening is kept out of the solid
//!     strain, and the plane is cut (carries compression only) at `D = D_c`. The
//!     interaction-area factor of the seed, `(1 - D/D_c)`, thus bounds the tension carried
//!     across the plane. It represents only a 1D-strain column: an unturned lattice in bodies
//!     bounded laterally.
//!   - [`CochranBannerVariant::SeedLiteral`] (docs/physics.md 3.2-3.5, the seed's method as
//!     written): damage `D_ij` on every bond, `(1 - D_ij/D_c)` multiplying the pair force, with
//!     the seed's 1D neighbour criteria ([`NeighbourCriterion`]); see `damage::bond`. It does not
//!     reproduce the reference (docs/physics.md 3.6) and is kept for comparison.
//! * [`DamageModel::ParticleFailure`]: the classical particle-level baseline the seed compares
//!   against: a particle whose largest principal stress exceeds `sigma_s` fails and carries no
//!   tension (and no shear) from then on, only compression (see `material::update`).

use serde::{Deserialize, Serialize};

/// Which form of the Cochran-Banner model a material uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CochranBannerVariant {
    /// Openings on lattice planes, kept out of the solid strain (docs/physics.md 3.7).
    Opening,
    /// The seed's bond damage, applied literally (docs/physics.md 3.2-3.5).
    SeedLiteral,
    /// Openings on the faces of the lattice's cells, in any direction (docs/physics.md 3.8; see
    /// `cracks`). The default.
    #[default]
    Facets,
    /// An embedded crack per particle ("cracking particles"), the comparison design of
    /// docs/cracks.md (`cracks::Cracks::embed`).
    Embedded,
}

/// The seed's 1D rules coupling the first- and second-neighbour bonds of a particle in one
/// direction (docs/physics.md 3.3). They fire only on bonds that failed by their own damage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NeighbourCriterion {
    /// Every bond fails by its own damage only.
    #[default]
    None,
    /// Rule 1: a failed first-neighbour bond of `i` in a direction fails the second-neighbour
    /// bond of `i` in that direction.
    FirstFailsSecond,
    /// Rule 2: a failed second-neighbour bond of `i` in a direction fails the first-neighbour
    /// bond of `i` in that direction.
    SecondFailsFirst,
    /// Rules 1 and 2.
    Either,
}

impl NeighbourCriterion {
    /// Whether rule 1 (first fails second) is on.
    pub fn first_fails_second(self) -> bool {
        matches!(self, Self::FirstFailsSecond | Self::Either)
    }

    /// Whether rule 2 (second fails first) is on.
    pub fn second_fails_first(self) -> bool {
        matches!(self, Self::SecondFailsFirst | Self::Either)
    }
}

/// A damage model of a material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "DamageCase", into = "DamageCase")]
pub enum DamageModel {
    /// Cochran-Banner spall (docs/physics.md 3.1), on lattice planes (default) or on bonds.
    CochranBanner {
        /// Spall strength `sigma_s` (Pa): the tension at which damage starts.
        spall_strength: f64,
        /// Critical opening `D_c` (m): the damage at which a plane or bond is cut.
        critical_opening: f64,
        /// `opening` (default) or `seed_literal`.
        variant: Option<CochranBannerVariant>,
        /// The seed's 1D neighbour criterion (`seed_literal` only; default `none`).
        neighbour_criterion: Option<NeighbourCriterion>,
    },
    /// Particle-level failure: tension above `spall_strength` fails the particle.
    ParticleFailure {
        /// Spall strength `sigma_s` (Pa): the largest principal stress at which a particle
        /// fails.
        spall_strength: f64,
    },
}

/// Name of a damage model in the case file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DamageModelName {
    /// [`DamageModel::CochranBanner`].
    CochranBanner,
    /// [`DamageModel::ParticleFailure`].
    ParticleFailure,
}

/// The `damage = { ... }` table as written: a plain table, so that a bad value is reported
/// with its own dotted key (`material.NAME.damage.variant`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamageCase {
    /// `cochran_banner` or `particle_failure`.
    pub model: DamageModelName,
    /// Spall strength (Pa).
    pub spall_strength: f64,
    /// Critical opening (m), Cochran-Banner only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub critical_opening: Option<f64>,
    /// Cochran-Banner variant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<CochranBannerVariant>,
    /// Neighbour criterion of the seed's variant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neighbour_criterion: Option<NeighbourCriterion>,
}

impl TryFrom<DamageCase> for DamageModel {
    type Error = String;

    fn try_from(c: DamageCase) -> Result<Self, String> {
        match c.model {
            DamageModelName::CochranBanner => Ok(DamageModel::CochranBanner {
                spall_strength: c.spall_strength,
                critical_opening: c.critical_opening.ok_or(
                    "missing field `critical_opening` (the opening D_c in m at which the \
                     material is cut)",
                )?,
                variant: c.variant,
                neighbour_criterion: c.neighbour_criterion,
            }),
            DamageModelName::ParticleFailure => {
                for (key, given) in [
                    ("critical_opening", c.critical_opening.is_some()),
                    ("variant", c.variant.is_some()),
                    ("neighbour_criterion", c.neighbour_criterion.is_some()),
                ] {
                    if given {
                        return Err(format!(
                            "`{key}` does not apply to model = \"particle_failure\" (only \
                             `spall_strength`)"
                        ));
                    }
                }
                Ok(DamageModel::ParticleFailure {
                    spall_strength: c.spall_strength,
                })
            }
        }
    }
}

impl From<DamageModel> for DamageCase {
    fn from(m: DamageModel) -> Self {
        match m {
            DamageModel::CochranBanner {
                spall_strength,
                critical_opening,
                variant,
                neighbour_criterion,
            } => DamageCase {
                model: DamageModelName::CochranBanner,
                spall_strength,
                critical_opening: Some(critical_opening),
                variant,
                neighbour_criterion,
            },
            DamageModel::ParticleFailure { spall_strength } => DamageCase {
                model: DamageModelName::ParticleFailure,
                spall_strength,
                critical_opening: None,
                variant: None,
                neighbour_criterion: None,
            },
        }
    }
}

/// Cochran-Banner parameters of a material with the seed's bond damage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondLaw {
    /// Spall strength `sigma_s` (Pa).
    pub spall_strength: f64,
    /// Critical damage `D_c` (m).
    pub critical_opening: f64,
    /// Neighbour criterion.
    pub criterion: NeighbourCriterion,
}

fn check_strength(spall_strength: f64) -> Result<(), (&'static str, String)> {
    if spall_strength > 0.0 && spall_strength.is_finite() {
        Ok(())
    } else {
        Err((
            "spall_strength",
            format!("must be a positive stress in Pa, got {spall_strength}"),
        ))
    }
}

impl DamageModel {
    /// Spall strength `sigma_s` (Pa).
    pub fn spall_strength(&self) -> f64 {
        match *self {
            DamageModel::CochranBanner { spall_strength, .. }
            | DamageModel::ParticleFailure { spall_strength } => spall_strength,
        }
    }

    /// `(sigma_s, D_c)` when this is the plane variant (`opening`) of Cochran-Banner.
    pub fn plane_law(&self) -> Option<(f64, f64)> {
        match *self {
            DamageModel::CochranBanner {
                spall_strength,
                critical_opening,
                variant: Some(CochranBannerVariant::Opening),
                ..
            } => Some((spall_strength, critical_opening)),
            _ => None,
        }
    }

    /// `(sigma_s, D_c)` when this is the facet variant of Cochran-Banner (the default) (`cracks`).
    pub fn facet_law(&self) -> Option<(f64, f64)> {
        match *self {
            DamageModel::CochranBanner {
                spall_strength,
                critical_opening,
                variant: None | Some(CochranBannerVariant::Facets),
                ..
            } => Some((spall_strength, critical_opening)),
            _ => None,
        }
    }

    /// `(sigma_s, D_c)` when this is the embedded-crack variant (`cracks`).
    pub fn embedded_law(&self) -> Option<(f64, f64)> {
        match *self {
            DamageModel::CochranBanner {
                spall_strength,
                critical_opening,
                variant: Some(CochranBannerVariant::Embedded),
                ..
            } => Some((spall_strength, critical_opening)),
            _ => None,
        }
    }

    /// The bond law when this is the seed's literal variant.
    pub fn bond_law(&self) -> Option<BondLaw> {
        match *self {
            DamageModel::CochranBanner {
                spall_strength,
                critical_opening,
                variant: Some(CochranBannerVariant::SeedLiteral),
                neighbour_criterion,
            } => Some(BondLaw {
                spall_strength,
                critical_opening,
                criterion: neighbour_criterion.unwrap_or_default(),
            }),
            _ => None,
        }
    }

    /// Spall strength when this is particle failure.
    pub fn particle_failure(&self) -> Option<f64> {
        match *self {
            DamageModel::ParticleFailure { spall_strength } => Some(spall_strength),
            _ => None,
        }
    }

    /// Checks the parameters; returns the name and reason of the first bad one.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        match *self {
            DamageModel::CochranBanner {
                spall_strength,
                critical_opening,
                variant,
                neighbour_criterion,
            } => {
                check_strength(spall_strength)?;
                if !(critical_opening >= 0.0 && critical_opening.is_finite()) {
                    return Err((
                        "critical_opening",
                        format!(
                            "must be a length >= 0 in m (0 = instant cut), got {critical_opening}"
                        ),
                    ));
                }
                if neighbour_criterion.is_some()
                    && variant != Some(CochranBannerVariant::SeedLiteral)
                {
                    return Err((
                        "neighbour_criterion",
                        "applies only to variant = \"seed_literal\" (the default variant \
                         keeps whole planes and has no bond criteria)"
                            .into(),
                    ));
                }
                Ok(())
            }
            DamageModel::ParticleFailure { spall_strength } => check_strength(spall_strength),
        }
    }
}
