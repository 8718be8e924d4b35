//! Lattice planes normal to x that can open: the plane model of Cochran-Banner spall
//! (`variant = "opening"`, docs/physics.md 3.7), kept for comparison with the cell faces
//! (`cracks`) where a plane normal to x spans the column.
//!
//! Plane `k` lies between lattice layers `k` and `k + 1` and spans the whole cross-section of
//! the column. It carries an opening `delta_k >= 0` (m): a jump of the x displacement across the
//! plane that is *not* strain of the solid. Every bond that crosses the plane shares it, so the
//! opening lives on the crack geometry, not on bonds. Kinematics see the *solid* position of a
//! particle, `xi_i = x_i - o_i e_x`, with `o_i` the sum of the openings of all planes before its
//! layer; a bond's solid separation is then `xi_j - xi_i`, which subtracts exactly the openings
//! the bond crosses.
//!
//! A [`PlaneKind::Cohesive`] plane (inside a body whose material has the plane variant of
//! Cochran-Banner damage) carries tension up to `sigma_s (1 - delta/D_c)` and is cut once
//! `delta` reaches `D_c`; once cut it carries compression only and opens freely in tension.
//! [`PlaneKind::Solid`] planes never open. (Contact between bodies is on the cell faces,
//! `cracks`, on every lattice.)
//!
//! The return map of the openings and their work (`return_map`) and the outputs reach the step
//! through the interface of every model of what opens between particles (`opening`).

mod return_map;

use crate::bond_state::{CutLayers, RowView};
use crate::error::Result;
use crate::host::StepHost;
use crate::opening::{BrokenBond, OpeningModel, Outputs};
use crate::state::StateVisitor;
use crate::topology::Topology;
use std::ops::Range;

/// What a lattice plane can do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlaneKind {
    /// Never opens (outside the bodies with the plane variant of damage).
    Solid,
    /// Cochran-Banner spall plane inside a damageable body.
    Cohesive {
        /// Spall strength `sigma_s` (Pa).
        spall_strength: f64,
        /// Critical opening `D_c` (m).
        critical_opening: f64,
    },
}

/// The openable lattice planes of a simulation and their state.
#[derive(Debug, Clone, Default)]
pub struct Planes {
    /// Kind of each plane `k` (between layer `k` and `k + 1`).
    pub kind: Vec<PlaneKind>,
    /// Opening `delta_k` (m).
    pub opening: Vec<f64>,
    /// Opening at the start of the current step (m).
    pub opening_old: Vec<f64>,
    /// Normal traction across the plane at the end of the last step, tension positive (Pa).
    pub traction: Vec<f64>,
    /// Cross-section area of the plane (m^(D-1)) (1 in 1D).
    pub area: Vec<f64>,
    /// Stiffness `-dT/d delta` of each plane (Pa/m), from the elastic tangents of its stencil.
    pub stiffness: Vec<f64>,
    /// Cohesive planes that have been cut by damage (set through [`Planes::mark_cut`]).
    pub cut: Vec<bool>,
    /// Time at which each plane was cut (s), NaN while intact.
    pub cut_time: Vec<f64>,
    /// Planes that can open (kind other than Solid), in increasing order.
    pub active: Vec<usize>,
    /// For each layer (`len = planes + 1`), the layers that no cut plane separates from it.
    cuts: CutLayers,
    /// Offset `o` of every layer: the sum of the openings of the planes before it
    /// (`len = planes + 1`), as the rows read it.
    offsets: Vec<f64>,
    /// The rate of each layer's offset over the last step (m/s).
    rate_offsets: Vec<f64>,
}

impl Planes {
    /// Planes of the given kinds with zero opening.
    pub fn new(kind: Vec<PlaneKind>, area: Vec<f64>) -> Self {
        let n = kind.len();
        let active = (0..n).filter(|&k| kind[k] != PlaneKind::Solid).collect();
        let mut planes = Planes {
            kind,
            opening: vec![0.0; n],
            opening_old: vec![0.0; n],
            traction: vec![0.0; n],
            area,
            stiffness: vec![0.0; n],
            cut: vec![false; n],
            cut_time: vec![f64::NAN; n],
            active,
            cuts: CutLayers::default(),
            offsets: vec![0.0; n + 1],
            rate_offsets: vec![0.0; n + 1],
        };
        planes.find_uncut_spans();
        planes.refresh_offsets();
        planes
    }

    /// Cuts plane `k` (a cohesive plane whose opening reached `D_c`) at `time` (s).
    pub fn mark_cut(&mut self, k: usize, time: f64) {
        self.cut[k] = true;
        self.cut_time[k] = time;
        self.find_uncut_spans();
    }

    /// Finds the runs of layers between the cut planes (after the cuts were set, or
    /// restored).
    pub(crate) fn find_uncut_spans(&mut self) {
        self.cuts = CutLayers::new(self.kind.len(), |l| self.is_cut(l));
    }

    /// Which layers a cut plane separates.
    pub fn cuts(&self) -> &CutLayers {
        &self.cuts
    }

    /// The offset `o` of every layer from the current openings (after they changed).
    fn refresh_offsets(&mut self) {
        let mut out = std::mem::take(&mut self.offsets);
        self.sums_before_layers(|k| self.opening[k], &mut out);
        self.offsets = out;
    }

    /// For every layer, the sum of `value(k)` over the planes `k` before it
    /// (`len = planes + 1`). Only the openable planes (`active`, ascending) ever open, so
    /// `value` is read for them alone and the sums are constant between two of them: filled,
    /// not summed layer by layer (the same numbers for any `value` that is 0 on a solid plane,
    /// since adding 0 changes no sum).
    pub fn sums_before_layers(&self, value: impl Fn(usize) -> f64, out: &mut Vec<f64>) {
        out.clear();
        out.resize(self.opening.len() + 1, 0.0);
        let mut sum = 0.0;
        let mut from = 0;
        for &k in &self.active {
            out[from..=k].fill(sum);
            sum += value(k);
            from = k + 1;
        }
        out[from..].fill(sum);
    }

    /// Whether the plane is cut (carries no tension): a spall plane whose opening has reached
    /// `D_c`.
    pub fn is_cut(&self, k: usize) -> bool {
        self.cut[k]
    }

    /// Tension the plane can carry at its current opening (Pa): 0 once cut, infinite for a
    /// solid plane.
    pub fn tension_limit(&self, k: usize) -> f64 {
        match self.kind[k] {
            PlaneKind::Solid => f64::INFINITY,
            PlaneKind::Cohesive {
                spall_strength,
                critical_opening,
            } => {
                if self.cut[k] || critical_opening <= 0.0 && self.opening[k] > 0.0 {
                    0.0
                } else if critical_opening <= 0.0 {
                    spall_strength
                } else {
                    spall_strength * (1.0 - self.opening[k] / critical_opening).max(0.0)
                }
            }
        }
    }

    /// Damage of a plane in [0, 1]: `delta / D_c`, 1 once cut (0 for solid planes).
    pub fn damage(&self, k: usize) -> f64 {
        match self.kind[k] {
            PlaneKind::Cohesive {
                critical_opening, ..
            } => {
                if self.cut[k] {
                    1.0
                } else if critical_opening > 0.0 {
                    (self.opening[k] / critical_opening).min(1.0)
                } else {
                    0.0
                }
            }
            _ => 0.0,
        }
    }
}

impl<const D: usize> OpeningModel<D> for Planes {
    fn name(&self) -> &'static str {
        "planes"
    }

    fn restressed(&self, topology: &Topology<D>) -> Range<usize> {
        let (lo, hi) = self.active.iter().fold((usize::MAX, 0), |(lo, hi), &k| {
            let r = topology.plane_stencil(k);
            (lo.min(r.start), hi.max(r.end))
        });
        if lo < hi {
            lo..hi
        } else {
            0..0
        }
    }

    fn begin_step(&mut self) {
        self.opening_old.clone_from(&self.opening);
    }

    fn view<'a>(&'a self, view: &mut RowView<'a, D>) {
        view.offsets = &self.offsets;
        view.rate_offsets = &self.rate_offsets;
        view.cuts = &self.cuts;
    }

    fn return_map(&mut self, host: &mut StepHost<'_, D>, others: &RowView<'_, D>) {
        self.resolve(host, others);
    }

    fn commit(&mut self, host: &mut StepHost<'_, D>) {
        self.add_opening_work(host);
        let dt = host.dt();
        let mut rates = std::mem::take(&mut self.rate_offsets);
        self.sums_before_layers(|k| (self.opening[k] - self.opening_old[k]) / dt, &mut rates);
        self.rate_offsets = rates;
    }

    fn particle_damage(&self, state: &Outputs<'_, D>, out: &mut [f64]) {
        let planes = self.kind.len();
        let layer = &state.particles.reference.layer;
        for (i, d) in out.iter_mut().enumerate() {
            let l = layer[i] as usize;
            let before = if l > 0 { self.damage(l - 1) } else { 0.0 };
            let after = if l < planes { self.damage(l) } else { 0.0 };
            *d = d.max(before).max(after);
        }
    }

    fn plane_damage(&self, _state: &Outputs<'_, D>, k: usize) -> f64 {
        self.damage(k)
    }

    fn plane_opening(&self, k: usize) -> Option<f64> {
        Some(self.opening[k])
    }

    fn plane_cut(&self, k: usize) -> Option<f64> {
        self.cut[k].then(|| self.cut_time[k])
    }

    fn broken_bonds<'a>(&'a self, state: &Outputs<'a, D>) -> Option<BrokenBond<'a>> {
        let layer = &state.particles.reference.layer;
        Some(Box::new(move |i, j, _| {
            let (lo, hi) = (
                layer[i].min(layer[j]) as usize,
                layer[i].max(layer[j]) as usize,
            );
            (lo..hi).any(|k| self.cut[k])
        }))
    }

    fn visit_state(&mut self, _layout: &Outputs<'_, D>, v: &mut dyn StateVisitor) -> Result<()> {
        v.array("planes.opening", &mut self.opening)?;
        v.array("planes.opening_old", &mut self.opening_old)?;
        v.array("planes.traction", &mut self.traction)?;
        v.array("planes.stiffness", &mut self.stiffness)?;
        v.array("planes.cut", &mut self.cut)?;
        v.array("planes.cut_time", &mut self.cut_time)
    }

    fn restored(&mut self, _state: &Outputs<'_, D>) {
        self.find_uncut_spans();
        self.refresh_offsets();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether a bond crosses a cut plane, against a search of the planes between its layers,
    /// for layers inside and beyond the planes (a layer beyond them lies across from every
    /// layer inside), before and after a cut, and without planes.
    #[test]
    fn a_bond_crosses_exactly_where_a_cut_plane_lies_between() {
        let cohesive = PlaneKind::Cohesive {
            spall_strength: 1e9,
            critical_opening: 1e-6,
        };
        let kinds = vec![
            PlaneKind::Solid,
            cohesive,
            cohesive,
            PlaneKind::Solid,
            cohesive,
            PlaneKind::Solid,
        ];
        let mut planes = Planes::new(kinds.clone(), vec![1.0; kinds.len()]);
        planes.mark_cut(1, 0.0);
        let check = |planes: &Planes| {
            let layers = if planes.kind.is_empty() {
                0
            } else {
                planes.kind.len() as u32 + 1
            };
            let searched = |a: u32, b: u32| {
                if layers == 0 {
                    return false;
                }
                if (a < layers) != (b < layers) {
                    return true;
                }
                (a.min(b)..a.max(b)).any(|k| k < layers - 1 && planes.is_cut(k as usize))
            };
            for a in (0..10).chain([u32::MAX]) {
                for b in (0..10).chain([u32::MAX - 1, u32::MAX]) {
                    assert_eq!(
                        planes.cuts().crosses_cut(a, b),
                        searched(a, b),
                        "{a} -> {b}"
                    );
                }
            }
        };
        check(&planes);
        let cuts = planes.cuts();
        assert!(cuts.crosses_cut(1, 2) && cuts.crosses_cut(2, 1) && !cuts.crosses_cut(2, 5));
        planes.mark_cut(4, 1e-6);
        assert!(planes.cuts().crosses_cut(2, 5));
        check(&planes);
        check(&Planes::default());
    }
}
