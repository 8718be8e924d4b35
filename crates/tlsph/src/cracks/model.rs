//! The faces as one of the models of what opens between particles (`opening`): the hooks the
//! step calls, and what the outputs read of the faces (their damage by particle and by lattice
//! plane, the planes they cut, the bonds they broke).

use super::Cracks;
use crate::bond_state::RowView;
use crate::dim::Vector;
use crate::error::Result;
use crate::host::StepHost;
use crate::opening::{BrokenBond, OpeningModel, Outputs};
use crate::state::StateVisitor;
use crate::topology::Topology;
use std::collections::BTreeMap;
use std::ops::Range;

impl<const D: usize> Cracks<D> {
    /// The cohesive cell faces normal to x that this rank owns, each with the lattice plane it
    /// lies on (plane `k` between layers `k` and `k + 1`; on an unturned lattice, where such
    /// faces lie on the planes); `layer` is the layer of each particle.
    fn x_faces<'a>(&'a self, layer: &'a [u32]) -> impl Iterator<Item = (usize, usize)> + 'a {
        self.owned_faces()
            .filter(|&f| {
                !self.embedded[f]
                    && !self.kind(f).cut_from_start()
                    && (self.normal(f)[0] - 1.0).abs() <= 1e-9
            })
            .map(|f| (f, layer[self.sides[f][0] as usize] as usize))
    }
}

impl<const D: usize> OpeningModel<D> for Cracks<D> {
    fn name(&self) -> &'static str {
        "cracks"
    }

    fn restressed(&self, _topology: &Topology<D>) -> Range<usize> {
        self.particle_hull()
    }

    fn begin_step(&mut self) {
        Cracks::begin_step(self);
    }

    fn view<'a>(&'a self, view: &mut RowView<'a, D>) {
        view.jumps = &self.jumps;
    }

    fn return_map(&mut self, host: &mut StepHost<'_, D>, others: &RowView<'_, D>) {
        self.resolve(host, others);
    }

    fn commit(&mut self, host: &mut StepHost<'_, D>) {
        host.book_heat(|host, heat| self.opening_work(host, heat));
    }

    fn particle_damage(&self, _state: &Outputs<'_, D>, out: &mut [f64]) {
        Cracks::particle_damage(self, out);
    }

    /// The largest damage of the cohesive cell faces normal to x on each lattice plane
    /// (collective over ranks: each rank's owned faces, the largest over the ranks).
    fn xt_damage(&self, state: &Outputs<'_, D>, out: &mut [f64]) {
        let mut d = vec![0.0; out.len()];
        for (f, k) in self.x_faces(&state.particles.reference.layer) {
            if let Some(slot) = d.get_mut(k) {
                *slot = self.damage(f).max(*slot);
            }
        }
        let d = match state.halo.domain() {
            Some(dom) => dom.fold(&d, |carry| {
                for (c, v) in carry.iter_mut().zip(&d) {
                    *c = c.max(*v);
                }
            }),
            None => d,
        };
        for (o, v) in out.iter_mut().zip(d) {
            *o = o.max(v);
        }
    }

    /// The lattice planes whose cohesive cell faces normal to x are all cut (on an unturned
    /// lattice; in 1D a face is a plane), with the time of their first cut (collective over
    /// ranks).
    fn x_cuts(&self, state: &Outputs<'_, D>) -> Vec<(f64, f64)> {
        let layer = &state.particles.reference.layer;
        // Per plane: whether every face is cut, and the first cut time.
        let mut planes: BTreeMap<usize, (bool, f64)> = Default::default();
        let mut add = |k: usize, cut: bool, t: f64| {
            let e = planes.entry(k).or_insert((true, f64::INFINITY));
            e.0 &= cut;
            e.1 = e.1.min(t);
        };
        match state.halo.domain() {
            Some(d) => {
                // Each rank's owned faces, plane by plane.
                let mut mine: BTreeMap<usize, (bool, f64)> = Default::default();
                for (f, k) in self.x_faces(layer) {
                    let e = mine.entry(k).or_insert((true, f64::INFINITY));
                    e.0 &= self.cut[f];
                    if self.cut[f] {
                        e.1 = e.1.min(self.openings.get(f).cut_time);
                    }
                }
                let words: Vec<f64> = mine
                    .into_iter()
                    .flat_map(|(k, (all, t))| [k as f64, f64::from(u8::from(all)), t])
                    .collect();
                for w in d.comm.all_gather_f64(&words).chunks_exact(3) {
                    add(w[0] as usize, w[1] != 0.0, w[2]);
                }
            }
            None => {
                for (f, k) in self.x_faces(layer) {
                    let t = if self.cut[f] {
                        self.openings.get(f).cut_time
                    } else {
                        f64::INFINITY
                    };
                    add(k, self.cut[f], t);
                }
            }
        }
        let lattice = state.topology.lattice();
        planes
            .into_iter()
            .filter(|(_, (all, _))| *all)
            .map(|(k, (_, t))| (lattice.plane_position(k), t))
            .collect()
    }

    fn broken_bonds<'a>(&'a self, _state: &Outputs<'a, D>) -> Option<BrokenBond<'a>> {
        let cut = self.damage_cut_bonds();
        Some(Box::new(move |_, _, b| cut.contains(&(b as u32))))
    }

    /// The faces' arrays and the jump slots are remapped by face key and by bond (the bond's
    /// owner and the reference position of its neighbour, `SLOT_NEIGHBOURS`); the embedded
    /// cracks are not (nor run over several ranks, `setup`).
    fn redistributable(&self) -> bool {
        !self.embedded.iter().any(|&e| e)
    }

    fn visit_state(&mut self, layout: &Outputs<'_, D>, v: &mut dyn StateVisitor) -> Result<()> {
        // Where the state sits, for a restart on another number of ranks: the faces' global
        // keys, and the reference position of the neighbour of each slot's bond (what a read
        // on the same ranks finds again, and leaves).
        let mut keys = self.key.clone();
        v.array(FACE_KEYS, &mut keys)?;
        let mut neighbours = self.slot_neighbours(layout);
        v.array(SLOT_NEIGHBOURS, &mut neighbours)?;
        let [opening, opening_old, damage_opening, traction, cut, cut_time, direction, plane_offset, crack, evaluated] =
            FACE_ARRAYS;
        // The opening state as one dense array per quantity (a face at rest is held again only
        // where a checkpoint read gives it a value off its rest).
        macro_rules! dense {
            ($name:expr, $field:ident) => {{
                let mut values = self.openings.dense(|s| s.$field);
                v.array($name, &mut values)?;
                self.openings.set_dense(&values, |s, x| s.$field = x);
            }};
        }
        dense!(opening, opening);
        dense!(opening_old, opening_old);
        dense!(damage_opening, damage_opening);
        dense!(traction, traction);
        v.array(cut, &mut self.cut)?;
        dense!(cut_time, cut_time);
        dense!(direction, direction);
        dense!(plane_offset, plane_offset);
        dense!(crack, crack);
        v.array(evaluated, &mut self.evaluated)?;
        v.array(SLOT_START, &mut self.jumps.start)?;
        v.array(SLOT_INDEX, &mut self.jumps.index)?;
        v.array(CRACK_SLOTS, &mut self.jumps.slots)
    }

    fn restored(&mut self, state: &Outputs<'_, D>) {
        self.restore_embedded(state.topology.bonds());
        self.restore_crossings(state);
    }
}

impl<const D: usize> Cracks<D> {
    /// The reference position of the neighbour of the bond of every slot.
    fn slot_neighbours(&self, layout: &Outputs<'_, D>) -> Vec<Vector<D>> {
        let bonds = layout.topology.bonds();
        let x0 = &layout.particles.reference.x0;
        let mut out = vec![Vector::<D>::zeros(); self.jumps.slots.len()];
        for (i, &s) in self.jumps.start.iter().enumerate() {
            if s == u32::MAX {
                continue;
            }
            for (n, k) in bonds.row(i).enumerate() {
                let slot = self.jumps.index[s as usize + n];
                if slot != u32::MAX {
                    out[slot as usize] = x0[bonds.neighbour[k] as usize];
                }
            }
        }
        out
    }
}

/// The checkpoint's arrays of the faces, one entry per face, in the order of the faces' keys.
pub const FACE_ARRAYS: [&str; 10] = [
    "cracks.opening",
    "cracks.opening_old",
    "cracks.damage_opening",
    "cracks.traction",
    "cracks.cut",
    "cracks.cut_time",
    "cracks.direction",
    "cracks.plane_offset",
    "cracks.crack",
    "cracks.evaluated",
];

/// The checkpoint's array of the faces' global keys (`global lower particle x D + axis`).
pub const FACE_KEYS: &str = "cracks.keys";

/// The checkpoint's array of where each particle's slot indices begin (`u32::MAX` without).
pub const SLOT_START: &str = "cracks.slot_start";

/// The checkpoint's array of the slot of each bond of the rows with slots (`u32::MAX` for a
/// bond without).
pub const SLOT_INDEX: &str = "cracks.slot_index";

/// The checkpoint's array of the crack slots: a row is added where a crack starts to open, so
/// their number depends on the run so far (a checkpoint's reader takes its length from the
/// file).
pub const CRACK_SLOTS: &str = "cracks.slots";

/// The checkpoint's array of the reference position of the neighbour of each slot's bond, by
/// which a restart on other ranks finds a bond's slot (a particle's neighbours have distinct
/// reference positions, the same in every layout).
pub const SLOT_NEIGHBOURS: &str = "cracks.slot_neighbours";
