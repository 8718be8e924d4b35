//! Reference-configuration bonds, found once, never changed.
//!
//! [`Bonds`] is a CSR list of *directed* bonds: the neighbours of particle `i` are
//! `neighbour[offsets(i)..offsets(i + 1)]`, sorted by index, and `pair(k)` is the undirected
//! pair of bond `k` (where pairs are kept). Both `i -> j` and `j -> i` exist, so a row loop
//! over particles can write only its own particle: no atomics. [`Pairs`] holds the per-pair
//! state (the interaction area; the bond damage keeps its own per pair, `damage::bond`), so the
//! two directions share it by construction.
//!
//! The kernel gradient `grad_w0` of a bond is not stored: on the lattice it is read from a
//! table by the bond's lattice offset (one byte per bond, [`BondKernels`]), elsewhere it is
//! evaluated from the frozen reference positions ([`grad_w0`]). The pair index of a bond and
//! the [`Pairs`] exist only where a material has a bond damage law ([`build`]; else
//! [`build_csr`]). That keeps a bond at 5 bytes (9, and 12 of its pair, with bond damage),
//! which is what the memory target of the 3D benchmark allows (see ARCHITECTURE.md).

mod cell_list;
mod kernels;

pub use cell_list::{neighbour_counts, neighbour_csr};
pub use kernels::{BondKernel, BondKernels, BondLookup, ComputedLookup, Lookup, TableLookup};

use crate::dim::Vector;
use crate::kernel::Kernel;

/// Directed bonds in CSR form.
#[derive(Debug, Clone, Default)]
pub struct Bonds {
    /// Row offsets, `len = particles + 1`.
    pub offsets: Vec<u32>,
    /// Neighbour index of each directed bond.
    pub neighbour: Vec<u32>,
    /// Undirected pair of each directed bond; empty where the pairs are not kept
    /// ([`build_csr`]).
    pub pair: Vec<u32>,
}

/// Undirected particle pairs with their per-pair state.
#[derive(Debug, Clone, Default)]
pub struct Pairs {
    /// First particle (`i < j`).
    pub i: Vec<u32>,
    /// Second particle.
    pub j: Vec<u32>,
    /// Magnitude of the reference interaction area `|A0_ij| = V0_i V0_j |W'(R_ij)|`
    /// (m^(D-1)) (docs/physics.md 3.2).
    pub area: Vec<f64>,
}

impl Bonds {
    /// Number of directed bonds.
    pub fn len(&self) -> usize {
        self.neighbour.len()
    }

    /// Whether there are no bonds.
    pub fn is_empty(&self) -> bool {
        self.neighbour.is_empty()
    }

    /// Range of bond indices of particle `i`.
    #[inline]
    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }
}

/// Reference kernel gradient `grad_i W(X_i - X_j, h) = W'(R) (X_i - X_j)/R` (points from `i`
/// towards `j`, since `W' < 0`) and the distance `R`.
#[inline]
pub fn grad_w0<const D: usize>(
    kernel: Kernel,
    h: f64,
    x0_i: &Vector<D>,
    x0_j: &Vector<D>,
) -> Vector<D> {
    let d = x0_i - x0_j;
    let r = d.norm();
    if r == 0.0 {
        return Vector::<D>::zeros();
    }
    d * (kernel.dw_dr::<D>(r, h) / r)
}

/// Builds CSR bonds and pairs for reference positions `x0` within the kernel support `2h`.
/// `connected(i, j)` says whether two particles may interact at all (e.g. bodies that do not
/// touch never do).
pub fn build<const D: usize>(
    x0: &[Vector<D>],
    volume0: &[f64],
    kernel: Kernel,
    h: f64,
    connected: impl Fn(usize, usize) -> bool + Sync,
) -> (Bonds, Pairs) {
    pair_bonds(build_csr(x0, h, connected), x0, volume0, kernel, h)
}

/// The CSR bonds alone (`pair` empty, no [`Pairs`]): what every model but the seed's bond
/// damage needs (4 bytes per bond and 12 of the pair less).
pub fn build_csr<const D: usize>(
    x0: &[Vector<D>],
    h: f64,
    connected: impl Fn(usize, usize) -> bool + Sync,
) -> Bonds {
    let (offsets, neighbour) = neighbour_csr(x0, Kernel::SUPPORT * h, &connected);
    Bonds {
        offsets,
        neighbour,
        pair: Vec::new(),
    }
}

/// Numbers the undirected pairs of `bonds` and fills `Bonds::pair`.
fn pair_bonds<const D: usize>(
    bonds: Bonds,
    x0: &[Vector<D>],
    volume0: &[f64],
    kernel: Kernel,
    h: f64,
) -> (Bonds, Pairs) {
    let Bonds {
        offsets, neighbour, ..
    } = bonds;
    let n = x0.len();
    let pairs_total = (0..n)
        .map(|i| {
            neighbour[offsets[i] as usize..offsets[i + 1] as usize]
                .iter()
                .filter(|&&j| (j as usize) > i)
                .count()
        })
        .sum();
    // Pairs are numbered in the order of their i < j bond; the reverse bond finds its pair by
    // binary search in the (sorted) row of j.
    let mut pairs = Pairs {
        i: Vec::with_capacity(pairs_total),
        j: Vec::with_capacity(pairs_total),
        area: Vec::with_capacity(pairs_total),
    };
    let mut pair = vec![u32::MAX; neighbour.len()];
    for i in 0..n {
        for k in offsets[i] as usize..offsets[i + 1] as usize {
            let j = neighbour[k] as usize;
            if i < j {
                let p = pairs.i.len() as u32;
                pair[k] = p;
                pairs.i.push(i as u32);
                pairs.j.push(j as u32);
                let r = (x0[i] - x0[j]).norm();
                pairs
                    .area
                    .push(volume0[i] * volume0[j] * kernel.dw_dr::<D>(r, h).abs());
            }
        }
    }
    for i in 0..n {
        for k in offsets[i] as usize..offsets[i + 1] as usize {
            let j = neighbour[k] as usize;
            if i > j {
                let row = &neighbour[offsets[j] as usize..offsets[j + 1] as usize];
                if let Ok(pos) = row.binary_search(&(i as u32)) {
                    pair[k] = pair[offsets[j] as usize + pos];
                }
            }
        }
    }
    (
        Bonds {
            offsets,
            neighbour,
            pair,
        },
        pairs,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::fill_box;

    #[test]
    fn bonds_are_symmetric_and_pairs_shared() {
        let x0 = fill_box(&Vector::<2>::zeros(), [6, 5], 1.0);
        let v = vec![1.0; x0.len()];
        let (bonds, pairs) = build(&x0, &v, Kernel::CubicSpline, 1.2, |_, _| true);
        assert_eq!(bonds.len(), 2 * pairs.i.len());
        for i in 0..x0.len() {
            for k in bonds.row(i) {
                let j = bonds.neighbour[k] as usize;
                let p = bonds.pair[k] as usize;
                assert!(p < pairs.i.len());
                let (a, b) = (pairs.i[p] as usize, pairs.j[p] as usize);
                assert!((a, b) == (i.min(j), i.max(j)));
                assert!((x0[i] - x0[j]).norm() < 2.4);
            }
        }
        // An interior particle of a square lattice with h = 1.2 dx has the 20 neighbours
        // within 2.4 dx (distances 1, sqrt2, 2, sqrt5).
        let interior = 2 * 5 + 2;
        assert_eq!(bonds.row(interior).len(), 20);
    }
}
