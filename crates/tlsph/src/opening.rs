//! One interface for what opens and closes between particles: every damage and contact model
//! of a simulation implements [`OpeningModel`], and the step calls each of its hooks once
//! (`damage::Damage` runs them over the registered models in their order):
//!
//! 1. [`OpeningModel::begin_step`], at the start of the step;
//! 2. [`OpeningModel::view`], what the stress and force rows read of it (its slots of
//!    [`RowView`]: layer offsets, cut planes, crack jumps, stencils, pair damage);
//! 3. [`OpeningModel::return_map`], after the stress stage: the model corrects its openings
//!    against the trial stress and has the stress stage update the particles around them again
//!    ([`StepHost::restress`]);
//! 4. [`OpeningModel::commit`], the work of its openings over the step booked to heat, and
//!    whatever it advances once a step is settled;
//! 5. the outputs: the damage of each particle and of each lattice plane normal to x, the
//!    planes it cut, the bonds it broke; its own state for a checkpoint.
//!
//! The models: the faces of the lattice's cells (`cracks`), the lattice planes normal to x
//! (`planes`), the seed's literal bond damage (`damage::bond`) and particle failure
//! (`damage::particle_failure`). A new model is one file that implements the trait and one line
//! where the builder registers the models (`setup`).

use crate::bond_state::RowView;
use crate::error::Result;
use crate::halo::Halo;
use crate::host::StepHost;
use crate::particles::Particles;
use crate::state::StateVisitor;
use crate::topology::Topology;
use std::any::Any;
use std::ops::Range;

/// The state a model's outputs read: the particles, the topology and the halo (whose domain
/// makes some outputs collective over ranks).
#[derive(Clone, Copy)]
pub struct Outputs<'a, const D: usize> {
    /// The particles.
    pub particles: &'a Particles<D>,
    /// The topology.
    pub topology: &'a Topology<D>,
    /// The halo.
    pub halo: &'a Halo<D>,
}

/// Whether a model broke the undirected bond `(i, j, b)` ([`OpeningModel::broken_bonds`]).
pub type BrokenBond<'a> = Box<dyn Fn(usize, usize, usize) -> bool + 'a>;

/// What every model is as an object: a copy of itself, and itself as `Any`. Given to every
/// [`OpeningModel`] that is `Clone` (a model does not write it).
pub trait ModelObject<const D: usize> {
    /// A copy of the model.
    fn boxed_clone(&self) -> Box<dyn OpeningModel<D>>;

    /// The model itself, for the outputs that read its own tables (`faces.csv`, `cracks.pvd`).
    fn as_any(&self) -> &dyn Any;

    /// The model itself, to change (tests that fail a bond by hand).
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

impl<const D: usize, T: OpeningModel<D> + Clone + 'static> ModelObject<D> for T {
    fn boxed_clone(&self) -> Box<dyn OpeningModel<D>> {
        Box::new(self.clone())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// A model of what opens and closes between particles (module docs). Every hook has a default
/// that does nothing, so that a model implements only what it has.
pub trait OpeningModel<const D: usize>: ModelObject<D> + std::fmt::Debug + Send + Sync {
    /// The model's name, the prefix of its arrays in a checkpoint.
    fn name(&self) -> &'static str;

    /// The particles whose start-of-step point state the return map needs (it may update
    /// them again from the start of the step), as the hull of their indices.
    fn restressed(&self, _topology: &Topology<D>) -> Range<usize> {
        0..0
    }

    /// The start of a step.
    fn begin_step(&mut self) {}

    /// Writes the model's slots of the view the rows read.
    fn view<'a>(&'a self, _view: &mut RowView<'a, D>) {}

    /// The return map after the stress stage; `others` is the view of the other models,
    /// which a restress of the particles combines with this model's own slots.
    fn return_map(&mut self, _host: &mut StepHost<'_, D>, _others: &RowView<'_, D>) {}

    /// The end of the step's openings: their work booked to heat, and what the model advances
    /// once the step's stress is settled.
    fn commit(&mut self, _host: &mut StepHost<'_, D>) {}

    /// The damage of every real particle in \[0, 1\] as this model sees it, into `out` (each
    /// entry the largest of its value and the model's).
    fn particle_damage(&self, _state: &Outputs<'_, D>, _out: &mut [f64]) {}

    /// The damage of lattice plane `k` normal to x in \[0, 1\] as this model sees it, for the
    /// plane table (`cracks.csv`).
    fn plane_damage(&self, _state: &Outputs<'_, D>, _k: usize) -> f64 {
        0.0
    }

    /// The opening of lattice plane `k` (m), for the plane table, where the model keeps one.
    fn plane_opening(&self, _k: usize) -> Option<f64> {
        None
    }

    /// The time lattice plane `k` was cut by this model's damage (s), if it was.
    fn plane_cut(&self, _k: usize) -> Option<f64> {
        None
    }

    /// The damage of each lattice plane normal to x for the x-t diagram, into `out` (each
    /// entry the largest of its value and the model's): by default the plane table's.
    /// Collective over ranks where a model's planes are.
    fn xt_damage(&self, state: &Outputs<'_, D>, out: &mut [f64]) {
        for (k, d) in out.iter_mut().enumerate() {
            *d = d.max(self.plane_damage(state, k));
        }
    }

    /// The planes normal to x that this model cut other than through [`OpeningModel::plane_cut`]:
    /// (reference position X (m), time of the first cut (s)). Collective over ranks where a
    /// model's planes are.
    fn x_cuts(&self, _state: &Outputs<'_, D>) -> Vec<(f64, f64)> {
        Vec::new()
    }

    /// Whether this model has fully broken the undirected bond `(i, j, b)` (`b` the directed
    /// bond `i -> j`), as a test built once for a pass over the bonds; `None` where it breaks
    /// no bond.
    fn broken_bonds<'a>(&'a self, _state: &Outputs<'a, D>) -> Option<BrokenBond<'a>> {
        None
    }

    /// Whether a restart on another number of ranks can carry the model's state (its arrays
    /// per particle, per plane or per face, which the checkpoint remaps).
    fn redistributable(&self) -> bool {
        true
    }

    /// Visits the model's evolving state (`state`), each array named `<name>.<array>`; `layout`
    /// is the rest of the simulation, for the arrays that record where the state sits.
    fn visit_state(
        &mut self,
        _layout: &Outputs<'_, D>,
        _visitor: &mut dyn StateVisitor,
    ) -> Result<()> {
        Ok(())
    }

    /// After a checkpoint was read into the state: rebuilds what follows from it (with the
    /// particles, topology and halo it was read into).
    fn restored(&mut self, _state: &Outputs<'_, D>) {}
}
