//! What opens between particles: the damage and contact models of a simulation behind their
//! one interface (`opening::OpeningModel`), registered by the builder (`setup`) in the order the
//! step runs their hooks:
//!
//! 1. the lattice planes normal to x (`planes`): the plane variant of Cochran-Banner spall
//!    (`variant = "opening"`), kept for comparison;
//! 2. the faces of the lattice's cells (`cracks`): Cochran-Banner openings in any direction
//!    (`variant = "facets"`, the default) and the contact between bodies, on any lattice;
//! 3. the seed's literal bond damage ([`bond`], `variant = "seed_literal"`);
//! 4. particle failure ([`particle_failure`]).
//!
//! [`Damage`] owns them, runs each hook of the step once over all of them, composes the view the
//! stress and force rows read ([`Damage::view`]), and answers the outputs (damage per particle
//! and per plane, the planes cut, the bonds broken) from all of them.

pub mod bond;
pub mod particle_failure;

use crate::bond_state::{CutLayers, Jumps, RowView};
use crate::cracks::Cracks;
use crate::error::Result;
use crate::host::StepHost;
use crate::opening::{BrokenBond, OpeningModel, Outputs};
use crate::planes::Planes;
use crate::state::StateVisitor;
use crate::topology::Topology;
use std::ops::Range;

/// The models of what opens between particles, and the view of the bonds' state where no model
/// writes it.
#[derive(Debug)]
pub struct Damage<const D: usize> {
    models: Vec<Box<dyn OpeningModel<D>>>,
    /// Zero layer offsets and their rates (`len = layers`), for a run without openable planes.
    zeros: Vec<f64>,
    cuts: CutLayers,
    jumps: Jumps<D>,
}

impl<const D: usize> Clone for Damage<D> {
    fn clone(&self) -> Self {
        Damage {
            models: self.models.iter().map(|m| m.boxed_clone()).collect(),
            zeros: self.zeros.clone(),
            cuts: self.cuts.clone(),
            jumps: self.jumps.clone(),
        }
    }
}

impl<const D: usize> Damage<D> {
    /// The `models`, in the order their hooks run, on a lattice of `layers` layers.
    pub fn new(models: Vec<Box<dyn OpeningModel<D>>>, layers: usize) -> Self {
        Damage {
            models,
            zeros: vec![0.0; layers],
            cuts: CutLayers::default(),
            jumps: Jumps::default(),
        }
    }

    /// The registered models.
    pub fn models(&self) -> impl Iterator<Item = &dyn OpeningModel<D>> {
        self.models.iter().map(|m| m.as_ref())
    }

    /// The model of type `M`, if it is registered (`cracks::Cracks`, `planes::Planes`,
    /// [`bond::BondDamage`], [`particle_failure::ParticleFailure`]).
    pub fn model<M: 'static>(&self) -> Option<&M> {
        self.models.iter().find_map(|m| m.as_any().downcast_ref())
    }

    /// The model of type `M`, to change, if it is registered.
    pub fn model_mut<M: 'static>(&mut self) -> Option<&mut M> {
        self.models
            .iter_mut()
            .find_map(|m| m.as_any_mut().downcast_mut())
    }

    /// The faces of the lattice's cells, if they are registered (`cracks`).
    pub fn faces(&self) -> Option<&Cracks<D>> {
        self.model()
    }

    /// The lattice planes normal to x, if they are registered (`planes`).
    pub fn planes(&self) -> Option<&Planes> {
        self.model()
    }

    /// The view of the bonds' state with none of the models' slots: no offsets, nothing cut,
    /// no jumps, full stencils, no pair damage.
    fn empty_view(&self) -> RowView<'_, D> {
        RowView {
            offsets: &self.zeros,
            rate_offsets: &self.zeros,
            cuts: &self.cuts,
            jumps: &self.jumps,
            stencil: &[],
            pair_damage: &[],
        }
    }

    /// What the stress and force rows read: every model's slots.
    pub fn view(&self) -> RowView<'_, D> {
        let mut view = self.empty_view();
        for m in &self.models {
            m.view(&mut view);
        }
        view
    }

    /// The particles whose start-of-step state the return maps need: the hull of every
    /// model's.
    pub fn restressed(&self, topology: &Topology<D>) -> Range<usize> {
        let (lo, hi) = self.models.iter().fold((usize::MAX, 0), |(lo, hi), m| {
            let r = m.restressed(topology);
            if r.is_empty() {
                (lo, hi)
            } else {
                (lo.min(r.start), hi.max(r.end))
            }
        });
        if lo < hi {
            lo..hi
        } else {
            0..0
        }
    }

    /// The start of a step.
    pub fn begin_step(&mut self) {
        for m in &mut self.models {
            m.begin_step();
        }
    }

    /// The return maps of the models after the stress stage, in their order; each restresses
    /// with the view of the others and its own slots.
    pub fn return_map(&mut self, host: &mut StepHost<'_, D>) {
        let Damage {
            models,
            zeros,
            cuts,
            jumps,
        } = self;
        for n in 0..models.len() {
            let (before, rest) = models.split_at_mut(n);
            let Some((model, after)) = rest.split_first_mut() else {
                continue;
            };
            let mut others = RowView {
                offsets: zeros,
                rate_offsets: zeros,
                cuts,
                jumps,
                stencil: &[],
                pair_damage: &[],
            };
            for m in before.iter().chain(after.iter()) {
                m.view(&mut others);
            }
            model.return_map(host, &others);
        }
    }

    /// The end of the step's openings: each model's commit, in their order.
    pub fn commit(&mut self, host: &mut StepHost<'_, D>) {
        for m in &mut self.models {
            m.commit(host);
        }
    }

    /// Damage of every real particle in \[0, 1\]: the largest of the models' (`len` the
    /// number of real particles).
    pub fn particle_damage(&self, state: &Outputs<'_, D>) -> Vec<f64> {
        let mut out = vec![0.0; state.halo.real()];
        for m in &self.models {
            m.particle_damage(state, &mut out);
        }
        out
    }

    /// Damage of lattice plane `k` in \[0, 1\] for the plane table: the largest of the models'
    /// (the faces report theirs by face).
    pub fn plane_damage(&self, state: &Outputs<'_, D>, k: usize) -> f64 {
        self.models
            .iter()
            .fold(0.0, |d, m| d.max(m.plane_damage(state, k)))
    }

    /// Opening of lattice plane `k` (m; 0 without the plane model).
    pub fn plane_opening(&self, k: usize) -> f64 {
        self.models
            .iter()
            .find_map(|m| m.plane_opening(k))
            .unwrap_or(0.0)
    }

    /// The damage of every lattice plane normal to x for the x-t diagram (collective over
    /// ranks).
    pub fn xt_damage(&self, state: &Outputs<'_, D>) -> Vec<f64> {
        let mut out = vec![0.0; state.topology.planes()];
        for m in &self.models {
            m.xt_damage(state, &mut out);
        }
        out
    }

    /// The time lattice plane `k` was cut by damage (s), if it was: by the first model that
    /// cut it.
    pub fn plane_cut(&self, k: usize) -> Option<f64> {
        self.models.iter().find_map(|m| m.plane_cut(k))
    }

    /// Planes cut by damage ([`Damage::plane_cut`]): (plane index, reference position X (m),
    /// time of the cut (s)).
    pub fn cut_planes(&self, topology: &Topology<D>) -> Vec<(usize, f64, f64)> {
        (0..topology.planes())
            .filter_map(|k| {
                self.plane_cut(k)
                    .map(|t| (k, topology.lattice().plane_position(k), t))
            })
            .collect()
    }

    /// The planes normal to x cut by damage, whichever model cut them: one entry per plane,
    /// (reference position X (m), time of its first cut (s)), in the order of X. Collective over
    /// ranks where there are cell faces.
    pub fn cut_x_planes(&self, state: &Outputs<'_, D>) -> Vec<(f64, f64)> {
        let mut cuts: Vec<(f64, f64)> = self
            .cut_planes(state.topology)
            .iter()
            .map(|c| (c.1, c.2))
            .collect();
        for m in &self.models {
            cuts.extend(m.x_cuts(state));
        }
        cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
        cuts
    }

    /// Whether some model has fully broken the undirected bond `(i, j, b)` (`b` the directed
    /// bond `i -> j`), as a test built once for a pass over the bonds.
    pub fn broken_bonds<'a>(
        &'a self,
        state: &Outputs<'a, D>,
    ) -> impl Fn(usize, usize, usize) -> bool + 'a {
        let tests: Vec<BrokenBond<'a>> = self
            .models
            .iter()
            .filter_map(|m| m.broken_bonds(state))
            .collect();
        move |i, j, b| tests.iter().any(|t| t(i, j, b))
    }

    /// Whether a restart on another number of ranks can carry every model's state.
    pub fn redistributable(&self) -> bool {
        self.models.iter().all(|m| m.redistributable())
    }

    /// Visits the evolving state of every model, in their order (`layout`: the rest of the
    /// simulation).
    pub fn visit_state(&mut self, layout: &Outputs<'_, D>, v: &mut dyn StateVisitor) -> Result<()> {
        for m in &mut self.models {
            m.visit_state(layout, v)?;
        }
        Ok(())
    }

    /// After a checkpoint was read: each model rebuilds what follows from its state.
    pub fn restored(&mut self, state: &Outputs<'_, D>) {
        for m in &mut self.models {
            m.restored(state);
        }
    }
}
