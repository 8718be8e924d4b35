//! The constitutive point update: old state + old and new deformation gradient -> new stress.
//!
//! Objectivity by polar decomposition (docs/physics.md 2.2, the default of LAMMPS's TLSPH): the
//! deviator `s_hat` is stored in the unrotated frame, `F = R U`; the rate of deformation
//! `d = sym(F_dot F^-1)` (at mid-step) is rotated into that frame, `d_hat = R^T d R`, the strength
//! model advances `s_hat`, and the Cauchy stress is `sigma = R s_hat R^T - (p + q) I`. A rigid
//! rotation therefore carries a stress exactly (test T4).
//!
//! Energy (docs/physics.md 1.6): `rho0 e_dot = P : F_dot` integrated with the trapezoidal rule,
//! `e_{n+1} = e_n + dt/(2 rho0) (P_n + P_{n+1}) : F_dot`. Because the Mie-Gruneisen pressure is
//! linear in `e`, the implicit end-of-step term is solved in closed form. `P_n` is the stored
//! total stress of the previous step (viscous pressure included), so the energy the forces take
//! out of the motion is exactly the energy put into heat.
//!
//! Particle failure (`damage = { model = "particle_failure", spall_strength }`): once the
//! largest principal stress of the trial update exceeds `sigma_s`, the point is failed for
//! good; its stress is then `-(max(p, 0) + q) I` (no deviator, no tension: the pressure
//! cut-off of Radioss' spall option, docs/physics.md 3.1) and the energy step is taken with that
//! stress, so the work stays consistent. In 1D strain the largest principal stress in tension
//! is `sigma_xx` (it exceeds the mean stress by `2Y/3`), the same quantity the plane model's
//! traction compares with `sigma_s`.
//!
//! Artificial bulk viscosity (docs/physics.md 1.7 B, von Neumann-Richtmyer/Landshoff, LS-DYNA
//! form): `q = rho l (C_Q l (tr d)^2 - C_L c tr d)` in compression (`tr d < 0`) only, else 0.

use super::strength::Conditions;
use super::Material;
use crate::dim::{sym, Tensor3};

/// State of a material point that the update carries from step to step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointState {
    /// Deviatoric stress in the unrotated frame (Pa).
    pub deviator: Tensor3,
    /// Pressure from the equation of state, compression positive (Pa).
    pub pressure: f64,
    /// Specific internal energy (J/kg).
    pub energy: f64,
    /// Equivalent plastic strain (-).
    pub plastic_strain: f64,
    /// Failed by particle-level failure (`damage = { model = "particle_failure" }`): carries
    /// compression only.
    pub failed: bool,
}

impl Default for PointState {
    fn default() -> Self {
        PointState {
            deviator: Tensor3::zeros(),
            pressure: 0.0,
            energy: 0.0,
            plastic_strain: 0.0,
            failed: false,
        }
    }
}

/// Artificial bulk viscosity coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BulkViscosity {
    /// Quadratic coefficient `C_Q` (-).
    pub quadratic: f64,
    /// Linear coefficient `C_L` (-).
    pub linear: f64,
    /// Length scale `l` (m) (the particle spacing).
    pub length: f64,
}

/// What the point update returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointUpdate {
    /// The new carried state.
    pub state: PointState,
    /// Total Cauchy stress, rotated, viscous pressure included, tension positive (Pa).
    pub stress: Tensor3,
    /// Viscous pressure `q` (Pa).
    pub viscous_pressure: f64,
    /// Longitudinal wave speed of the new state (m/s).
    pub sound_speed: f64,
    /// Tangent `d sigma_xx / d eps_xx` of the step (bulk plus `4G/3` if the deviator stayed
    /// elastic) (Pa).
    pub tangent: f64,
}

impl Material {
    /// Advances a material point from `(old, stress_old, f_old)` to `f_new` over `dt`.
    ///
    /// `r_mid` and `r_new` are the rotations of the polar decompositions of
    /// `(f_old + f_new)/2` and `f_new`. Non-finite results are left for the caller's
    /// stability check.
    pub fn update(
        &self,
        old: &PointState,
        stress_old: &Tensor3,
        f_old: &Tensor3,
        f_new: &Tensor3,
        r_mid: &Tensor3,
        r_new: &Tensor3,
        dt: f64,
        viscosity: &BulkViscosity,
    ) -> PointUpdate {
        let rho0 = self.density;
        let j_old = f_old.determinant();
        let j_new = f_new.determinant();
        let f_dot = (f_new - f_old) / dt;
        let f_mid = (f_old + f_new) * 0.5;
        let j_mid = f_mid.determinant();
        let l_mid = f_dot * f_mid.try_inverse().unwrap_or_else(Tensor3::zeros);
        let d = sym(&l_mid);
        let d_hat = r_mid.transpose() * d * r_mid;

        let gamma = self.eos.gamma0();
        // The strength model reads the start-of-step pressure and energy at the mid-step
        // density (Steinberg-Guinan's G(p, T), Johnson-Cook's temperature).
        let at_start = Conditions {
            pressure: old.pressure,
            compression: 1.0 / j_mid,
            energy: old.energy,
            gamma0: gamma,
        };
        let dev = self
            .strength
            .update(&old.deviator, &d_hat, dt, old.plastic_strain, &at_start);
        let s_new = r_new * dev.deviator * r_new.transpose();

        let mu_new = 1.0 / j_new - 1.0;
        let mu_mid = 1.0 / j_mid - 1.0;
        let rho_mid = rho0 / j_mid;
        let c_mid = self
            .eos
            .bulk_sound_speed_sq(rho0, mu_mid, old.pressure)
            .sqrt();
        let tr_d = d.trace();
        let q = if tr_d < 0.0 {
            let l = viscosity.length;
            rho_mid * l * (viscosity.quadratic * l * tr_d * tr_d - viscosity.linear * c_mid * tr_d)
        } else {
            0.0
        };

        let work_old =
            j_old * stress_old.dot(&(f_dot * f_old.try_inverse().unwrap_or_else(Tensor3::zeros)));
        let l_new = f_dot * f_new.try_inverse().unwrap_or_else(Tensor3::zeros);
        let tr_new = l_new.trace();
        let p_cold = self.eos.cold_pressure(rho0, mu_new);
        let known = old.energy
            + dt / (2.0 * rho0) * (work_old + j_new * (s_new.dot(&l_new) - (p_cold + q) * tr_new));
        let mut energy = known / (1.0 + 0.5 * dt * j_new * gamma * tr_new);
        let mut pressure = p_cold + gamma * rho0 * energy;
        let mut stress = s_new - Tensor3::identity() * (pressure + q);
        let mut deviator = dev.deviator;
        let mut failed = old.failed;
        if let Some(spall_strength) = self.damage.as_ref().and_then(|d| d.particle_failure()) {
            failed |= stress.symmetric_eigenvalues().max() > spall_strength;
            if failed {
                // Particle failure: no deviator, no tension; compression (and the bulk
                // viscosity) still act. The energy step is redone with that stress.
                deviator = Tensor3::zeros();
                let known =
                    old.energy + dt / (2.0 * rho0) * (work_old - j_new * (p_cold + q) * tr_new);
                energy = known / (1.0 + 0.5 * dt * j_new * gamma * tr_new);
                pressure = p_cold + gamma * rho0 * energy;
                if pressure < 0.0 {
                    energy = old.energy + dt / (2.0 * rho0) * (work_old - j_new * q * tr_new);
                    pressure = p_cold + gamma * rho0 * energy;
                }
                stress = -Tensor3::identity() * (pressure.max(0.0) + q);
            }
        }
        let rho_new = rho0 / j_new;
        let c2 = self.eos.bulk_sound_speed_sq(rho0, mu_new, pressure);
        let g = self.strength.current_shear_modulus(&Conditions {
            pressure,
            compression: 1.0 / j_new,
            energy,
            gamma0: gamma,
        });
        let sound_speed = (c2 + 4.0 / 3.0 * g / rho_new).sqrt();
        let tangent = rho_new * c2 + if dev.elastic { 4.0 / 3.0 * g } else { 0.0 };
        PointUpdate {
            state: PointState {
                deviator,
                pressure,
                energy,
                plastic_strain: old.plastic_strain + dev.plastic_increment,
                failed,
            },
            stress,
            viscous_pressure: q,
            sound_speed,
            tangent,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Eos, Strength};

    fn copper() -> Material {
        Material {
            preset: None,
            density: 8930.0,
            eos: Eos::MieGruneisen {
                c0: 3940.0,
                s: 1.49,
                gamma0: 2.0,
            },
            strength: Strength::VonMises {
                shear_modulus: 47.7e9,
                yield_stress: 0.12e9,
            },
            damage: None,
        }
    }

    #[test]
    fn energy_follows_work_in_uniaxial_compression() {
        // Compress in small steps to 3.6 % strain: the energy must equal the work integral
        // of sigma_xx dF and the pressure must follow the equation of state.
        let m = copper();
        let visc = BulkViscosity {
            quadratic: 0.0,
            linear: 0.0,
            length: 1e-5,
        };
        let n = 2000;
        let mut state = PointState::default();
        let mut stress = Tensor3::zeros();
        let mut f = Tensor3::identity();
        let mut work = 0.0;
        let dt = 1e-9;
        for _ in 0..n {
            let mut f1 = f;
            f1[(0, 0)] -= 0.0362 / n as f64;
            let out = m.update(
                &state,
                &stress,
                &f,
                &f1,
                &Tensor3::identity(),
                &Tensor3::identity(),
                dt,
                &visc,
            );
            work += 0.5 * (stress[(0, 0)] + out.stress[(0, 0)]) * (f1[(0, 0)] - f[(0, 0)]);
            state = out.state;
            stress = out.stress;
            f = f1;
        }
        assert!((state.energy * 8930.0 - work).abs() < 1e-9 * work.abs());
        let mu = 1.0 / f[(0, 0)] - 1.0;
        let p = m.eos.pressure(8930.0, mu, state.energy);
        assert!((state.pressure - p).abs() < 1e-6 * p);
        // The deviator sits on the yield surface: sigma_xx = -p - 2Y/3.
        assert!((stress[(0, 0)] + p + 0.08e9).abs() < 1e3);
    }

    #[test]
    fn steinberg_guinan_deviator_follows_the_pressure_hardened_surface() {
        // Uniaxial compression to 3.6 % with Steinberg's copper: the energy still equals the
        // work, and |s_xx| = 2Y/3 with Y = Y0 [1 + beta eps_p]^n G(p, T)/G0 of the final
        // state (G up by G'p p / eta^(1/3) = 7.9 GPa at p = 5.9 GPa, down 0.6 GPa for the
        // 34 K the compression energy reads as heat), to the lag of one step.
        let mut m = copper();
        m.strength = Strength::SteinbergGuinan {
            shear_modulus: 47.7e9,
            shear_modulus_pressure_derivative: 1.35,
            shear_modulus_temperature_derivative: -1.8e7,
            yield_stress: 0.12e9,
            max_yield_stress: 0.64e9,
            hardening_coefficient: 36.0,
            hardening_exponent: 0.45,
            initial_plastic_strain: 0.0,
            room_temperature: 300.0,
            melt_temperature: 1790.0,
            melt_coefficient: 1.5,
            specific_heat: 383.0,
        };
        let visc = BulkViscosity {
            quadratic: 0.0,
            linear: 0.0,
            length: 1e-5,
        };
        let n = 2000;
        let (mut state, mut stress, mut f) =
            (PointState::default(), Tensor3::zeros(), Tensor3::identity());
        let mut work = 0.0;
        for _ in 0..n {
            let mut f1 = f;
            f1[(0, 0)] -= 0.0362 / n as f64;
            let out = m.update(
                &state,
                &stress,
                &f,
                &f1,
                &Tensor3::identity(),
                &Tensor3::identity(),
                1e-9,
                &visc,
            );
            work += 0.5 * (stress[(0, 0)] + out.stress[(0, 0)]) * (f1[(0, 0)] - f[(0, 0)]);
            state = out.state;
            stress = out.stress;
            f = f1;
        }
        assert!((state.energy * 8930.0 - work).abs() < 1e-9 * work.abs());
        let eta = 1.0 / f[(0, 0)];
        let t = 300.0 + state.energy / 383.0;
        let g = 47.7e9 + 1.35 * state.pressure / eta.cbrt() - 1.8e7 * (t - 300.0);
        let y = (0.12e9 * (1.0 + 36.0 * state.plastic_strain).powf(0.45)).min(0.64e9) * g / 47.7e9;
        let s_xx = stress[(0, 0)] + state.pressure;
        assert!((g - 54.6e9).abs() < 0.1e9, "{g}");
        assert!(
            (s_xx.abs() - 2.0 / 3.0 * y).abs() < 2e-3 * y,
            "{s_xx} vs {y}"
        );
    }
}
