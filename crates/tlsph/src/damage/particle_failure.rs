//! Particle failure (`model = "particle_failure"`), the classical particle-level baseline the
//! seed compares against: a particle whose largest principal stress exceeds `sigma_s` fails and
//! carries no tension (and no shear) from then on, only compression. The point update applies it
//! (`material::update`, the flag of the point state); as a model of what opens between
//! particles it has no state of its own and only reports the damage: 1 for a failed particle,
//! and for a lattice plane the larger failed fraction of the two layers beside it.

use crate::opening::{OpeningModel, Outputs};

/// The outputs of particle failure.
#[derive(Debug, Clone, Copy, Default)]
pub struct ParticleFailure;

impl<const D: usize> OpeningModel<D> for ParticleFailure {
    fn name(&self) -> &'static str {
        "particle_failure"
    }

    fn particle_damage(&self, state: &Outputs<'_, D>, out: &mut [f64]) {
        let s = &state.particles.thermo.state;
        for (d, st) in out.iter_mut().zip(s) {
            if st.failed {
                *d = 1.0;
            }
        }
    }

    fn plane_damage(&self, state: &Outputs<'_, D>, k: usize) -> f64 {
        let s = &state.particles.thermo.state;
        let failed = |l: usize| {
            let range = state.topology.layer(l);
            let n = range.len().max(1) as f64;
            range.filter(|&i| s[i].failed).count() as f64 / n
        };
        failed(k).max(failed(k + 1))
    }
}
