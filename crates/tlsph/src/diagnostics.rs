//! What the diagnostics read: the energies and momentum of a simulation, and (in `gauge`) its
//! gauges, from a read-only view of its components ([`Probe`]). Sums over particles are folds in
//! global particle order (`halo::Halo::fold_owned`), so they are the same to the bit on any
//! number of threads and ranks; over several ranks they are collective.

use crate::damage::Damage;
use crate::dim::Vector;
use crate::halo::Halo;
use crate::model::Model;
use crate::opening::Outputs;
use crate::particles::Particles;
use crate::topology::Topology;

/// The components of a simulation, to read.
#[derive(Clone, Copy)]
pub struct Probe<'a, const D: usize> {
    /// The particles.
    pub particles: &'a Particles<D>,
    /// The topology.
    pub topology: &'a Topology<D>,
    /// The model.
    pub model: &'a Model,
    /// What opens between particles.
    pub damage: &'a Damage<D>,
    /// The halo.
    pub halo: &'a Halo<D>,
}

impl<'a, const D: usize> Probe<'a, D> {
    /// What the outputs of the damage models read.
    pub fn outputs(&self) -> Outputs<'a, D> {
        Outputs {
            particles: self.particles,
            topology: self.topology,
            halo: self.halo,
        }
    }

    /// Kinetic energy (J, per unit area in 1D, per unit length in 2D). Collective over ranks.
    pub fn kinetic_energy(&self) -> f64 {
        let r = &self.particles.reference;
        let m = &self.particles.motion;
        self.halo.fold_owned(&[0.0], |e, i| {
            e[0] += 0.5 * r.mass[i] * m.v[i].norm_squared()
        })[0]
    }

    /// Internal energy (elastic, plastic and viscous heat, opening work) (J). Collective over
    /// ranks.
    pub fn internal_energy(&self) -> f64 {
        let r = &self.particles.reference;
        let t = &self.particles.thermo;
        self.halo
            .fold_owned(&[0.0], |e, i| e[0] += r.mass[i] * t.state[i].energy)[0]
    }

    /// Total linear momentum. Collective over ranks.
    pub fn momentum(&self) -> Vector<D> {
        let r = &self.particles.reference;
        let m = &self.particles.motion;
        let p = self.halo.fold_owned(&[0.0; D], |p, i| {
            let mv = m.v[i] * r.mass[i];
            p.iter_mut().zip(mv.iter()).for_each(|(a, b)| *a += b);
        });
        Vector::<D>::from_fn(|k, _| p[k])
    }

    /// Undirected bonds between real particles, once each: `(i, j, b)` with `i < j` and `b` the
    /// index of the directed bond `i -> j` (mirror particles of symmetry planes left out). Over
    /// several ranks, the bonds whose lower particle this rank owns.
    pub fn undirected_bonds(&self) -> impl Iterator<Item = (usize, usize, usize)> + 'a {
        let n = self.halo.real();
        let bonds = self.topology.bonds();
        self.halo.owned().flat_map(move |i| {
            bonds
                .row(i)
                .map(move |b| (i, bonds.neighbour[b] as usize, b))
                .filter(move |&(_, j, _)| i < j && j < n)
        })
    }

    /// Undirected bonds between real particles fully broken by damage: seed-literal bond
    /// damage 1, crossing a plane or a cell face cut by damage. Collective over ranks.
    pub fn broken_bonds(&self) -> usize {
        let broken = self.damage.broken_bonds(&self.outputs());
        let mine = self
            .undirected_bonds()
            .filter(|&(i, j, b)| broken(i, j, b))
            .count();
        // Each bond is counted by the owner of its lower particle (an exact sum of integers).
        self.halo
            .domain()
            .map_or(mine, |d| d.comm.sum_u64(mine as u64) as usize)
    }
}
