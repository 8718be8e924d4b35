//! The work mismatch at bonded material interfaces, booked into heat.
//!
//! At a bonded interface the stress stage maps the bonds into another material onto the
//! particle's own (`stress`, the mapped neighbour), while the pair forces act through all bonds
//! (ARCHITECTURE.md, "Mapped neighbours at bonded material interfaces"). The rate of the mapped
//! `F` that the energy equation sees and the all-bond `F` the pair forces are conjugate to
//! differ slightly; the difference of their work over a step,
//!
//! ```text
//! dW_i = V0_i (P_n + P_(n+1))/2 : (dF_all - dF_own)
//! ```
//! is booked into the particle's internal energy, so that total energy stays conserved.

use crate::bond_state::{RowJumps, RowView};
use crate::dim::{det, project, Tensor, Tensor3, Vector};
use crate::error::Result;
use crate::particles::{Particles, Thermo};
use crate::state::StateVisitor;
use crate::stress::solid_position;
use crate::topology::Topology;

/// The particles with bonds into another material and what their work booking carries.
#[derive(Debug, Clone, Default)]
pub struct InterfaceWork<const D: usize> {
    particles: Vec<usize>,
    /// Their all-bond deformation gradient at the end of the last step.
    f_all: Vec<Tensor<D>>,
    /// Their stress at the start of the step.
    stress_old: Vec<Tensor3>,
}

impl<const D: usize> InterfaceWork<D> {
    /// The booking of the interface particles `particles` (this rank's own).
    pub fn new(particles: Vec<usize>) -> Self {
        InterfaceWork {
            f_all: vec![Tensor::<D>::identity(); particles.len()],
            stress_old: vec![Tensor3::zeros(); particles.len()],
            particles,
        }
    }

    /// The interface particles.
    pub fn particles(&self) -> &[usize] {
        &self.particles
    }

    /// Keeps the start-of-step stress of the interface particles.
    pub fn begin(&mut self, t: &Thermo) {
        for (old, &i) in self.stress_old.iter_mut().zip(&self.particles) {
            *old = t.stress[i];
        }
    }

    /// All-bond deformation gradient of particle `i` from solid positions (the bonds across a
    /// bonded interface not mapped).
    fn all_bond_gradient(
        p: &Particles<D>,
        topology: &Topology<D>,
        view: &RowView<'_, D>,
        i: usize,
    ) -> Tensor<D> {
        let r = &p.reference;
        let (bonds, kernels) = (topology.bonds(), topology.kernels());
        let xi = |j| solid_position(&p.motion.x, &r.layer, view.offsets, j);
        let xi_i = xi(i);
        let mut sum = Tensor::<D>::zeros();
        let row = bonds.row(i);
        let slots = view.jumps.row(i, row.len());
        for (n, k) in row.enumerate() {
            let j = bonds.neighbour[k] as usize;
            let g = kernels.bond(k, &r.x0, i, j).grad_w0;
            let jump = slots
                .and_then(|s| s.slot(n).map(|s| s.jump))
                .unwrap_or_else(Vector::<D>::zeros);
            sum += (xi(j) - xi_i - jump) * g.transpose() * r.volume0[j];
        }
        sum * r.correction[i]
    }

    /// Books the step's work mismatch of every interface particle into its internal energy
    /// (module docs), from the start-of-step `F` `f_old`, the step's new state and the bonds'
    /// state `view`.
    pub fn book(
        &mut self,
        p: &mut Particles<D>,
        topology: &Topology<D>,
        view: &RowView<'_, D>,
        f_old: &[Tensor<D>],
    ) {
        for idx in 0..self.particles.len() {
            let i = self.particles[idx];
            let f_all = Self::all_bond_gradient(p, topology, view, i);
            let f_old = f_old[i];
            let f_new = p.deformation.f[i];
            let p_of = |stress: &Tensor3, f: &Tensor<D>| {
                project::<D>(stress)
                    * f.try_inverse()
                        .map(|m| m.transpose())
                        .unwrap_or_else(Tensor::<D>::zeros)
                    * det(f)
            };
            let p_mid =
                (p_of(&self.stress_old[idx], &f_old) + p_of(&p.thermo.stress[i], &f_new)) * 0.5;
            let mismatch = (f_all - self.f_all[idx]) - (f_new - f_old);
            let work = p.reference.volume0[i] * p_mid.dot(&mismatch);
            let m = p.reference.mass[i];
            p.thermo.state[i].energy += work / m;
            self.f_all[idx] = f_all;
        }
    }

    /// Visits the evolving state (`state`): the all-bond `F` of the interface particles.
    pub fn visit_state(&mut self, v: &mut dyn StateVisitor) -> Result<()> {
        v.array("interface_f", &mut self.f_all)
    }
}
