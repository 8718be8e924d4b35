//! The step as a model of what opens between particles sees it (`opening`): the particles'
//! state after the stress stage, the frozen topology and model, the halo, and the stress stage
//! itself, which a return map calls again for the particles around an opening that changed.

use crate::bond_state::RowView;
use crate::bonds::Bonds;
use crate::dim::{det, Tensor, Tensor3, Vector};
use crate::halo::Halo;
use crate::model::Model;
use crate::particles::Particles;
use crate::stress::{update_rows, StressInputs, StressScratch};
use crate::topology::Topology;

/// The step of `dt` from `time`, lent to the hooks of the models (`opening::OpeningModel`).
pub struct StepHost<'a, const D: usize> {
    particles: &'a mut Particles<D>,
    topology: &'a Topology<D>,
    model: &'a Model,
    halo: &'a Halo<D>,
    stress: &'a mut StressScratch<D>,
    heat: &'a mut Vec<f64>,
    dt: f64,
    time: f64,
}

impl<'a, const D: usize> StepHost<'a, D> {
    /// The step of `dt` from `time` over these components; `heat` is a buffer of one value per
    /// particle for [`StepHost::book_heat`].
    pub fn new(
        particles: &'a mut Particles<D>,
        topology: &'a Topology<D>,
        model: &'a Model,
        halo: &'a Halo<D>,
        stress: &'a mut StressScratch<D>,
        heat: &'a mut Vec<f64>,
        dt: f64,
        time: f64,
    ) -> Self {
        StepHost {
            particles,
            topology,
            model,
            halo,
            stress,
            heat,
            dt,
            time,
        }
    }

    /// Books heat into the real particles: `fill` adds the heat of each particle (J) to a
    /// buffer of zeros, and each particle's specific energy grows by its heat over its mass.
    pub fn book_heat(&mut self, fill: impl FnOnce(&Self, &mut [f64])) {
        let mut heat = std::mem::take(self.heat);
        heat.iter_mut().for_each(|q| *q = 0.0);
        fill(self, &mut heat);
        let p = &mut *self.particles;
        for (i, q) in heat.iter().enumerate().take(self.halo.real()) {
            if *q != 0.0 {
                p.thermo.state[i].energy += q / p.reference.mass[i];
            }
        }
        *self.heat = heat;
    }

    /// The step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The time at the start of the step (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The particles.
    pub fn particles(&self) -> &Particles<D> {
        self.particles
    }

    /// The particles, to write: heat into their energy, a new correction.
    pub fn particles_mut(&mut self) -> &mut Particles<D> {
        self.particles
    }

    /// The topology.
    pub fn topology(&self) -> &Topology<D> {
        self.topology
    }

    /// The model.
    pub fn model(&self) -> &Model {
        self.model
    }

    /// The halo.
    pub fn halo(&self) -> &Halo<D> {
        self.halo
    }

    /// The bonds.
    pub fn bonds(&self) -> &Bonds {
        self.topology.bonds()
    }

    /// `tr(F_dot F^-1)` of every particle over the step (1/s).
    pub fn volumetric_rate(&self) -> &[f64] {
        &self.stress.volumetric_rate
    }

    /// Pair stress force on particle `i` of its bond `k`: `(P_i K_i^T + P_j K_j^T) A0_k` (N).
    pub fn pair_force(&self, k: usize, i: usize) -> Vector<D> {
        let r = &self.particles.reference;
        let pk = &self.particles.deformation.pk;
        let j = self.topology.bonds().neighbour[k] as usize;
        let g = self.topology.kernels().bond(k, &r.x0, i, j).grad_w0;
        (pk[i] + pk[j]) * g * (r.volume0[i] * r.volume0[j])
    }

    /// The neighbour `j` of bond `k` of particle `i` and `V0_i V0_j grad_w0`: the pair force
    /// is `(P_i + P_j)` times it (`StepHost::pair_force`).
    pub fn pair_gradient(&self, k: usize, i: usize) -> (usize, Vector<D>) {
        let r = &self.particles.reference;
        let j = self.topology.bonds().neighbour[k] as usize;
        let g = self.topology.kernels().bond(k, &r.x0, i, j).grad_w0;
        (j, g * (r.volume0[i] * r.volume0[j]))
    }

    /// Nominal stress `P` of particle `i` (ghosts included).
    pub fn nominal_stress(&self, i: usize) -> &Tensor<D> {
        &self.particles.deformation.pk[i]
    }

    /// `V0_i V0_j K_i^T grad_w0` of bond `k` of particle `i`.
    pub fn bond_area(&self, k: usize, i: usize) -> Vector<D> {
        let r = &self.particles.reference;
        let j = self.topology.bonds().neighbour[k] as usize;
        let g = self.topology.kernels().bond(k, &r.x0, i, j).grad_w0;
        r.correction[i].transpose() * g * (r.volume0[i] * r.volume0[j])
    }

    /// Reference volume of particle `i`.
    pub fn volume0(&self, i: usize) -> f64 {
        self.particles.reference.volume0[i]
    }

    /// Uniaxial stiffness of particle `i` against an opening (Pa): its tangent, and at least
    /// its elastic longitudinal modulus.
    ///
    /// An opening unloads its stencil elastically: a plastic tangent (the bulk modulus alone)
    /// would underestimate the face's stiffness, and the Newton step of a face would overshoot
    /// and set coupled faces oscillating. A particle under compression adds the stiffness of
    /// its bulk viscosity within the step: a face that closes onto a fragment meets several
    /// times the elastic stiffness, and a Newton step from the elastic one alone overshoots by
    /// that factor and diverges.
    pub fn tangent(&self, i: usize) -> f64 {
        let p = &self.particles;
        let elastic = p.thermo.tangent[i].max(self.model.modulus()[i]);
        let q = p.thermo.viscous_pressure[i];
        if !(q > 0.0) {
            return elastic;
        }
        let r = &p.reference;
        let density = r.mass[i] / (r.volume0[i] * det(&p.deformation.f[i]));
        elastic
            + self
                .model
                .viscosity()
                .stiffness(density, p.thermo.sound_speed[i], q, self.dt)
    }

    /// Ambient shear modulus of particle `i`'s material (Pa; zero in a fluid).
    pub fn shear_modulus(&self, i: usize) -> f64 {
        let m = self.particles.reference.material[i] as usize;
        self.model.materials()[m].strength.shear_modulus()
    }

    /// Cauchy stress of particle `i` (ghosts included).
    pub fn stress(&self, i: usize) -> Tensor3 {
        self.particles.thermo.stress[i]
    }

    /// Redoes the stress update of the real particles `particles` (ascending, owned by this
    /// rank, within the saved range) from the start of the step with the bonds' state `view`,
    /// and refreshes the ghosts of their range.
    pub fn restress(&mut self, view: &RowView<'_, D>, particles: &[u32]) {
        let p = &mut *self.particles;
        let inp = StressInputs::new(
            &p.reference,
            &p.motion,
            self.topology,
            self.model,
            *view,
            &self.stress.f_old,
            self.dt,
        );
        let owned = self.halo.owned();
        update_rows(
            &inp,
            &mut p.deformation,
            &mut p.thermo,
            &mut self.stress.volumetric_rate,
            &self.stress.start,
            owned,
            Some(particles),
        );
        let sources = match (particles.first(), particles.last()) {
            (Some(&a), Some(&b)) => a as usize..b as usize + 1,
            _ => 0..0,
        };
        self.halo.refresh_trial(
            &mut p.deformation,
            &mut p.thermo,
            &mut self.stress.volumetric_rate,
            &sources,
        );
    }

    /// Over several ranks, the halo's state of the stress stage from its owners after a
    /// restress, and the ghosts of all real particles from their sources (collective; nothing
    /// in one process).
    pub fn exchange_restressed(&mut self) {
        if self.halo.domain().is_none() {
            return;
        }
        let p = &mut *self.particles;
        self.halo
            .exchange_trial(p, &mut self.stress.volumetric_rate);
        self.halo.refresh_trial(
            &mut p.deformation,
            &mut p.thermo,
            &mut self.stress.volumetric_rate,
            &(0..self.halo.real()),
        );
    }
}
