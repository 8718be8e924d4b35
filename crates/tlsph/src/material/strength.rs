//! Deviatoric strength models, written in the unrotated (corotational) frame, 3 x 3.
//!
//! All models integrate the hypo-elastic trial deviator `s* = s_n + 2 G dt dev(d)` and, where a
//! yield stress exists, map it back radially onto the von Mises surface (physics.md 2.2, S4):
//!
//! ```text
//! sigma_eq* = sqrt(3/2 s*:s*);  if sigma_eq* > Y:  s = (Y/sigma_eq*) s*,  d eps_p = (sigma_eq* - Y)/(3G)
//! ```
//! Johnson-Cook (Johnson & Cook 1983): `Y = (A + B eps_p^n)(1 + C ln(eps_dot*))(1 - T*^m)` with
//! `eps_dot* = max(eps_dot_eq / eps_dot_0, 1)` and `T* = (T - T_room)/(T_melt - T_room)`, the
//! temperature taken as `T_room + e / c_p`.

use crate::dim::{dev, Tensor3};
use serde::{Deserialize, Serialize};

/// A strength model, selected by `strength = { model = "...", ... }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Strength {
    /// No deviatoric stress (a fluid-like solid).
    Hydrodynamic,
    /// Linear (hypo-)elastic deviator, no yield.
    Elastic {
        /// Shear modulus `G` (Pa).
        shear_modulus: f64,
    },
    /// Elastic-perfectly-plastic von Mises (J2) with radial return.
    VonMises {
        /// Shear modulus `G` (Pa).
        shear_modulus: f64,
        /// Yield stress `Y` (Pa).
        yield_stress: f64,
    },
    /// Johnson-Cook rate- and temperature-dependent hardening with radial return.
    JohnsonCook {
        /// Shear modulus `G` (Pa).
        shear_modulus: f64,
        /// Initial yield stress `A` (Pa).
        a: f64,
        /// Hardening modulus `B` (Pa).
        b: f64,
        /// Hardening exponent `n` (-).
        n: f64,
        /// Strain-rate coefficient `C` (-).
        c: f64,
        /// Thermal-softening exponent `m` (-).
        m: f64,
        /// Reference strain rate (1/s).
        reference_strain_rate: f64,
        /// Room temperature (K).
        room_temperature: f64,
        /// Melt temperature (K).
        melt_temperature: f64,
        /// Specific heat `c_p` (J/(kg K)).
        specific_heat: f64,
    },
}

/// Result of a deviatoric update.
#[derive(Debug, Clone, Copy)]
pub struct DeviatorUpdate {
    /// New deviator in the unrotated frame (Pa).
    pub deviator: Tensor3,
    /// Increment of the equivalent plastic strain (-).
    pub plastic_increment: f64,
    /// Whether the step stayed elastic (for the consistent tangent).
    pub elastic: bool,
}

impl Strength {
    /// Shear modulus (Pa) (0 for hydrodynamic).
    pub fn shear_modulus(&self) -> f64 {
        match *self {
            Strength::Hydrodynamic => 0.0,
            Strength::Elastic { shear_modulus }
            | Strength::VonMises { shear_modulus, .. }
            | Strength::JohnsonCook { shear_modulus, .. } => shear_modulus,
        }
    }

    /// Current yield stress (Pa), `f64::INFINITY` for elastic and 0 for hydrodynamic.
    pub fn yield_stress(&self, plastic_strain: f64, strain_rate: f64, energy: f64) -> f64 {
        match *self {
            Strength::Hydrodynamic => 0.0,
            Strength::Elastic { .. } => f64::INFINITY,
            Strength::VonMises { yield_stress, .. } => yield_stress,
            Strength::JohnsonCook {
                a,
                b,
                n,
                c,
                m,
                reference_strain_rate,
                room_temperature,
                melt_temperature,
                specific_heat,
                ..
            } => {
                let hardening = a + b * plastic_strain.max(0.0).powf(n);
                let rate = 1.0 + c * (strain_rate / reference_strain_rate).max(1.0).ln();
                let t = room_temperature + energy.max(0.0) / specific_heat;
                let t_star = ((t - room_temperature) / (melt_temperature - room_temperature))
                    .clamp(0.0, 1.0);
                hardening * rate * (1.0 - t_star.powf(m)).max(0.0)
            }
        }
    }

    /// Advances the unrotated deviator `s` over `dt` with the unrotated rate of deformation
    /// `d_hat`, then returns it radially to the yield surface.
    pub fn update(
        &self,
        s: &Tensor3,
        d_hat: &Tensor3,
        dt: f64,
        plastic_strain: f64,
        energy: f64,
    ) -> DeviatorUpdate {
        let g = self.shear_modulus();
        if g == 0.0 {
            return DeviatorUpdate {
                deviator: Tensor3::zeros(),
                plastic_increment: 0.0,
                elastic: true,
            };
        }
        let d_dev = dev(d_hat);
        let trial = s + d_dev * (2.0 * g * dt);
        let strain_rate = (2.0 / 3.0 * d_dev.norm_squared()).sqrt();
        let y = self.yield_stress(plastic_strain, strain_rate, energy);
        let eq = (1.5 * trial.norm_squared()).sqrt();
        if eq > y {
            DeviatorUpdate {
                deviator: trial * (y / eq),
                plastic_increment: (eq - y) / (3.0 * g),
                elastic: false,
            }
        } else {
            DeviatorUpdate {
                deviator: trial,
                plastic_increment: 0.0,
                elastic: true,
            }
        }
    }

    /// Checks the parameters; returns the name and reason of the first bad one.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let positive = |name: &'static str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err((name, format!("must be positive and finite, got {v}")))
            }
        };
        match *self {
            Strength::Hydrodynamic => Ok(()),
            Strength::Elastic { shear_modulus } => positive("shear_modulus", shear_modulus),
            Strength::VonMises {
                shear_modulus,
                yield_stress,
            } => {
                positive("shear_modulus", shear_modulus)?;
                positive("yield_stress", yield_stress)
            }
            Strength::JohnsonCook {
                shear_modulus,
                a,
                b,
                n,
                c,
                m,
                reference_strain_rate,
                room_temperature,
                melt_temperature,
                specific_heat,
            } => {
                positive("shear_modulus", shear_modulus)?;
                positive("a", a)?;
                if !(b >= 0.0) {
                    return Err(("b", format!("must be >= 0, got {b}")));
                }
                positive("n", n)?;
                if !(c >= 0.0) {
                    return Err(("c", format!("must be >= 0, got {c}")));
                }
                positive("m", m)?;
                positive("reference_strain_rate", reference_strain_rate)?;
                positive("room_temperature", room_temperature)?;
                positive("specific_heat", specific_heat)?;
                if !(melt_temperature > room_temperature) {
                    return Err((
                        "melt_temperature",
                        format!("must exceed room_temperature, got {melt_temperature}"),
                    ));
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radial_return_lands_on_the_yield_surface() {
        let vm = Strength::VonMises {
            shear_modulus: 47.7e9,
            yield_stress: 0.12e9,
        };
        // A 1 % uniaxial compression in one step: far beyond yield.
        let d = Tensor3::from_diagonal(&nalgebra::Vector3::new(-1.0e7, 0.0, 0.0));
        let out = vm.update(&Tensor3::zeros(), &d, 1e-9, 0.0, 0.0);
        let eq = (1.5 * out.deviator.norm_squared()).sqrt();
        assert!((eq - 0.12e9).abs() < 1e-3);
        // Uniaxial strain: s_yy = s_zz = -s_xx/2 and |s_xx| = 2Y/3.
        assert!((out.deviator[(0, 0)].abs() - 0.08e9).abs() < 1e-2);
        assert!((out.deviator[(1, 1)] + 0.5 * out.deviator[(0, 0)]).abs() < 1e-3);
        // Uniaxial strain increment de: the trial equivalent stress is 2 G de.
        let trial_eq = 2.0 * 47.7e9 * 1e-2;
        assert!((out.plastic_increment - (trial_eq - 0.12e9) / (3.0 * 47.7e9)).abs() < 1e-12);
    }

    #[test]
    fn johnson_cook_reduces_to_a_at_rest() {
        let jc = Strength::JohnsonCook {
            shear_modulus: 46e9,
            a: 90e6,
            b: 292e6,
            n: 0.31,
            c: 0.025,
            m: 1.09,
            reference_strain_rate: 1.0,
            room_temperature: 294.0,
            melt_temperature: 1356.0,
            specific_heat: 383.0,
        };
        assert!((jc.yield_stress(0.0, 0.0, 0.0) - 90e6).abs() < 1e-6);
        let hot = jc.yield_stress(0.0, 0.0, 383.0 * (1356.0 - 294.0));
        assert!(hot.abs() < 1e-6);
    }
}
