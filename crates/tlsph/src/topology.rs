//! The reference topology of a simulation: the bonds, their kernel data, the undirected pairs,
//! the lattice and its layers along x. Built once and never changed; every stage reads it.
//!
//! Particles are sorted by lattice layer along x (`setup`), so the particles of layer `k` are one
//! contiguous range ([`Topology::layer`]), and so are the particles whose bonds can cross the
//! lattice plane between layers `k` and `k + 1` ([`Topology::plane_stencil`]).

use crate::bonds::{BondKernels, Bonds, Pairs};
use crate::dim::{Tensor, Vector};
use crate::particles::{Lattice, Reference};
use std::ops::Range;

/// The frozen connectivity of a simulation.
#[derive(Debug, Clone)]
pub struct Topology<const D: usize> {
    bonds: Bonds,
    kernels: BondKernels<D>,
    pairs: Pairs,
    lattice: Lattice<D>,
    layer_start: Vec<usize>,
    layer_reach: usize,
    pair_block: usize,
    h: f64,
}

/// What [`Topology::new`] takes.
pub struct TopologyParts<const D: usize> {
    /// Directed reference bonds.
    pub bonds: Bonds,
    /// Kernel data of the bonds (a table by lattice offset).
    pub kernels: BondKernels<D>,
    /// Undirected pairs (empty, and `bonds.pair` too, where no material has a bond damage law).
    pub pairs: Pairs,
    /// The reference lattice.
    pub lattice: Lattice<D>,
    /// Particles of layer `k` are `layer_start[k]..layer_start[k + 1]`.
    pub layer_start: Vec<usize>,
    /// Longest bond span in layers.
    pub layer_reach: usize,
    /// Particles per block of the force stage's pair loop (`forces::pair_block`).
    pub pair_block: usize,
    /// Smoothing length `h` (m).
    pub h: f64,
}

impl<const D: usize> Topology<D> {
    /// The topology of the given parts.
    pub fn new(parts: TopologyParts<D>) -> Self {
        let TopologyParts {
            bonds,
            kernels,
            pairs,
            lattice,
            layer_start,
            layer_reach,
            pair_block,
            h,
        } = parts;
        Topology {
            bonds,
            kernels,
            pairs,
            lattice,
            layer_start,
            layer_reach,
            pair_block,
            h,
        }
    }

    /// Directed reference bonds.
    pub fn bonds(&self) -> &Bonds {
        &self.bonds
    }

    /// Kernel data of the bonds.
    pub fn kernels(&self) -> &BondKernels<D> {
        &self.kernels
    }

    /// Undirected pairs with their interaction areas (empty without a bond damage law).
    pub fn pairs(&self) -> &Pairs {
        &self.pairs
    }

    /// The reference lattice.
    pub fn lattice(&self) -> &Lattice<D> {
        &self.lattice
    }

    /// Particle spacing `dx` (m).
    pub fn spacing(&self) -> f64 {
        self.lattice.spacing
    }

    /// Smoothing length `h` (m).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Longest bond span in lattice layers.
    pub fn layer_reach(&self) -> usize {
        self.layer_reach
    }

    /// Particles per block of the force stage's pair loop (`forces::pair_block`): at least the
    /// longest index span of a bond between two real particles.
    pub fn pair_block(&self) -> usize {
        self.pair_block
    }

    /// Number of lattice layers along x.
    pub fn layers(&self) -> usize {
        self.lattice.layers
    }

    /// Number of lattice planes normal to x (one between each two layers).
    pub fn planes(&self) -> usize {
        self.lattice.layers.saturating_sub(1)
    }

    /// The real particles of layer `k` (the ghosts follow the real particles, outside the
    /// layers' ranges).
    pub fn layer(&self, k: usize) -> Range<usize> {
        self.layer_start[k]..self.layer_start[k + 1]
    }

    /// The particles of layers `a..=b`.
    pub fn layers_range(&self, a: usize, b: usize) -> Range<usize> {
        self.layer_start[a]..self.layer_start[b + 1]
    }

    /// Particles whose bonds can cross plane `k` (between layers `k` and `k + 1`).
    pub fn plane_stencil(&self, k: usize) -> Range<usize> {
        let reach = self.layer_reach.max(1);
        let lo = (k + 1).saturating_sub(reach);
        let hi = (k + reach).min(self.lattice.layers - 1);
        self.layer_start[lo]..self.layer_start[hi + 1]
    }

    /// Visits every bond `b` from `i` to `j` that crosses plane `k` from left
    /// (`layer_i <= k`) to right, optionally only bonds with an end in `body`.
    pub fn for_crossing_bonds(
        &self,
        reference: &Reference<D>,
        k: usize,
        body: Option<u16>,
        mut visit: impl FnMut(usize, usize, usize),
    ) {
        let r = reference;
        for i in self.plane_stencil(k) {
            if r.layer[i] as usize > k {
                break;
            }
            for b in self.bonds.row(i) {
                let j = self.bonds.neighbour[b] as usize;
                if (r.layer[j] as usize) > k
                    && body.is_none_or(|bd| r.body[i] == bd || r.body[j] == bd)
                {
                    visit(b, i, j);
                }
            }
        }
    }

    /// Normal traction across plane `k` from the `P K^T` values `pk`, per unit area `area`
    /// (Pa, tension positive): the x components of the pair stress forces of the bonds that
    /// cross it (optionally only those with an end in `body`),
    /// `T_k = e_x . sum_{i left, j right} (P_i K_i^T + P_j K_j^T) A0_ij / A`.
    pub fn plane_traction(
        &self,
        reference: &Reference<D>,
        k: usize,
        pk: &[Tensor<D>],
        body: Option<u16>,
        area: f64,
    ) -> f64 {
        let r = reference;
        let mut sum = 0.0;
        self.for_crossing_bonds(r, k, body, |b, i, j| {
            let g = self.kernels.bond(b, &r.x0, i, j).grad_w0;
            let f: Vector<D> = (pk[i] + pk[j]) * g * (r.volume0[i] * r.volume0[j]);
            sum += f[0];
        });
        sum / area
    }
}
