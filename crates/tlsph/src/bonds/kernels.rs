//! Kernel data of the bonds from a table by lattice offset.
//!
//! Every particle of a simulation, the mirror particles of the symmetry planes included, sits
//! on one simple-cubic lattice of spacing `dx` (`particles::lattice`), so the reference
//! separation of a bond is `X_j - X_i = o dx` for an integer offset `o`, and everything the bond
//! loops need from the kernel depends on `o` only:
//!
//! ```text
//! X_ij = o dx,   grad_w0_ij = W'(R) (X_i - X_j)/R = -W'(R) X_ij / R,   W_ij = W(R),   R = |X_ij|
//! ```
//! A bond stores the one-byte id of its offset; the table holds at most 255 offsets (56 in 3D at
//! `h = 1.2 dx`, 92 at `h = 1.5 dx`). This takes the `sqrt`, the divisions and the spline
//! branches out of the `F` loop and the force loop. The table is evaluated from the exact
//! lattice offset, so it can differ from the kernel evaluated at the rounded difference of two
//! rounded positions in the last bits; every user of the simulation's bonds reads it (the
//! correction matrices, `F`, the forces, the plane tractions), so they stay consistent.
//!
//! Where the bonds are not on one lattice (more than 255 offsets, or a separation that is not a
//! lattice offset to 1e-9 dx), [`BondKernels::Computed`] evaluates the kernel per bond from the
//! reference positions, as [`grad_w0`](super::grad_w0) does. The bond loops are written once
//! over [`BondLookup`] and monomorphised for both, so neither pays for the other.

use super::Bonds;
use crate::dim::Vector;
use crate::kernel::Kernel;
use crate::particles::Lattice;

/// Kernel data of one bond `i -> j`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondKernel<const D: usize> {
    /// Reference separation `X_ij = X_j - X_i` (m).
    pub x0_ij: Vector<D>,
    /// Reference kernel gradient `grad_i W(X_i - X_j, h)` (m^-(D+1)).
    pub grad_w0: Vector<D>,
    /// Kernel value `W(R_ij, h)` (m^-D).
    pub w: f64,
}

impl<const D: usize> BondKernel<D> {
    /// Kernel data of a bond with reference separation `x0_ij = X_j - X_i`.
    pub fn of_separation(kernel: Kernel, h: f64, x0_ij: Vector<D>) -> Self {
        let d = -x0_ij;
        let r = d.norm();
        let grad_w0 = if r == 0.0 {
            Vector::<D>::zeros()
        } else {
            d * (kernel.dw_dr::<D>(r, h) / r)
        };
        Self {
            x0_ij,
            grad_w0,
            w: kernel.w::<D>(r, h),
        }
    }
}

/// Where the bond loops get the kernel data of a bond.
#[derive(Debug, Clone)]
pub enum BondKernels<const D: usize> {
    /// From a table by lattice offset.
    Lattice {
        /// Offset id of each directed bond (index into `table`).
        id: Vec<u8>,
        /// Kernel data of each offset.
        table: Vec<BondKernel<D>>,
    },
    /// Evaluated per bond from the reference positions.
    Computed {
        /// Kernel.
        kernel: Kernel,
        /// Smoothing length (m).
        h: f64,
    },
}

impl<const D: usize> Default for BondKernels<D> {
    fn default() -> Self {
        Self::Computed {
            kernel: Kernel::default(),
            h: 1.0,
        }
    }
}

/// Kernel data of bond `k` from particle `i` to particle `j`, with `x0` the reference positions.
pub trait BondLookup<const D: usize>: Sync {
    /// Kernel data of bond `k`.
    fn bond(&self, k: usize, x0: &[Vector<D>], i: usize, j: usize) -> BondKernel<D>;

    /// The reference kernel gradient of bond `k` alone (the `F` loop reads nothing else): read
    /// from the table without copying the rest of the bond's entry.
    #[inline(always)]
    fn grad_w0(&self, k: usize, x0: &[Vector<D>], i: usize, j: usize) -> Vector<D> {
        self.bond(k, x0, i, j).grad_w0
    }
}

/// [`BondLookup`] from the offset table.
pub struct TableLookup<'a, const D: usize> {
    id: &'a [u8],
    table: &'a [BondKernel<D>],
}

impl<const D: usize> BondLookup<D> for TableLookup<'_, D> {
    #[inline(always)]
    fn bond(&self, k: usize, _: &[Vector<D>], _: usize, _: usize) -> BondKernel<D> {
        self.table[self.id[k] as usize]
    }

    #[inline(always)]
    fn grad_w0(&self, k: usize, _: &[Vector<D>], _: usize, _: usize) -> Vector<D> {
        self.table[self.id[k] as usize].grad_w0
    }
}

/// [`BondLookup`] evaluated from the reference positions.
pub struct ComputedLookup {
    kernel: Kernel,
    h: f64,
}

impl<const D: usize> BondLookup<D> for ComputedLookup {
    #[inline(always)]
    fn bond(&self, _: usize, x0: &[Vector<D>], i: usize, j: usize) -> BondKernel<D> {
        BondKernel::of_separation(self.kernel, self.h, x0[j] - x0[i])
    }
}

/// The two [`BondLookup`]s, for [`BondKernels::lookup`].
pub enum Lookup<'a, const D: usize> {
    /// From the table.
    Table(TableLookup<'a, D>),
    /// Evaluated.
    Computed(ComputedLookup),
}

impl<const D: usize> BondKernels<D> {
    /// The table of the offsets of `bonds` if every bond is an offset of the `lattice` (to 1e-9
    /// of its spacing) and there are at most 255 of them, else [`BondKernels::Computed`].
    pub fn new(
        x0: &[Vector<D>],
        bonds: &Bonds,
        lattice: &Lattice<D>,
        kernel: Kernel,
        h: f64,
    ) -> Self {
        let spacing = lattice.spacing;
        let computed = Self::Computed { kernel, h };
        // Offsets within the support, one more for round-off: a dense index of (2 reach + 1)^D.
        let reach = (Kernel::SUPPORT * h / spacing).ceil() as i64 + 1;
        let side = 2 * reach + 1;
        let mut slot = vec![u8::MAX; side.pow(D as u32) as usize];
        let mut table = Vec::new();
        let mut id = Vec::with_capacity(bonds.len());
        let rows = bonds.offsets.len().saturating_sub(1);
        for i in 0..rows {
            for k in bonds.row(i) {
                let j = bonds.neighbour[k] as usize;
                let Some(o) = lattice.offset_of(&(x0[j] - x0[i])) else {
                    return computed;
                };
                if o.iter().any(|c| c.abs() > reach) {
                    return computed;
                }
                let index = o.iter().fold(0, |acc, &c| acc * side + c + reach) as usize;
                if slot[index] == u8::MAX {
                    if table.len() == usize::from(u8::MAX) {
                        return computed;
                    }
                    slot[index] = table.len() as u8;
                    let x0_ij = lattice.separation(&o);
                    table.push(BondKernel::of_separation(kernel, h, x0_ij));
                }
                id.push(slot[index]);
            }
        }
        Self::Lattice { id, table }
    }

    /// The lookup for the bond loops.
    pub fn lookup(&self) -> Lookup<'_, D> {
        match self {
            Self::Lattice { id, table } => Lookup::Table(TableLookup { id, table }),
            Self::Computed { kernel, h } => Lookup::Computed(ComputedLookup {
                kernel: *kernel,
                h: *h,
            }),
        }
    }

    /// Kernel data of bond `k` from `i` to `j` (outside the hot loops).
    pub fn bond(&self, k: usize, x0: &[Vector<D>], i: usize, j: usize) -> BondKernel<D> {
        match self.lookup() {
            Lookup::Table(l) => l.bond(k, x0, i, j),
            Lookup::Computed(l) => l.bond(k, x0, i, j),
        }
    }

    /// Bytes per directed bond of the table ids.
    pub fn bytes_per_bond(&self) -> usize {
        match self {
            Self::Lattice { .. } => 1,
            Self::Computed { .. } => 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::Tensor;
    use crate::particles::fill_box;

    fn lattice<const D: usize>(spacing: f64) -> Lattice<D> {
        Lattice {
            spacing,
            origin: Vector::<D>::zeros(),
            layers: 0,
            rotation: Tensor::<D>::identity(),
        }
    }

    #[test]
    fn table_matches_the_kernel_on_a_lattice() {
        let dx = 2.0e-5;
        let h = 1.2 * dx;
        let x0 = fill_box(&Vector::<3>::new(-1.0e-4, 0.0, 0.0), [8, 5, 5], dx);
        let v = vec![dx * dx * dx; x0.len()];
        let (bonds, _) = super::super::build(&x0, &v, Kernel::CubicSpline, h, |_, _| true);
        let kernels = BondKernels::new(&x0, &bonds, &lattice(dx), Kernel::CubicSpline, h);
        let BondKernels::Lattice { table, .. } = &kernels else {
            panic!("a lattice must give a table");
        };
        assert_eq!(table.len(), 56);
        for i in 0..x0.len() {
            for k in bonds.row(i) {
                let j = bonds.neighbour[k] as usize;
                let t = kernels.bond(k, &x0, i, j);
                let c = BondKernel::of_separation(Kernel::CubicSpline, h, x0[j] - x0[i]);
                assert!((t.x0_ij - c.x0_ij).norm() <= 1e-15 * dx);
                assert!((t.grad_w0 - c.grad_w0).norm() <= 1e-12 * c.grad_w0.norm());
                assert!((t.w - c.w).abs() <= 1e-12 * c.w);
            }
        }
    }

    #[test]
    fn off_lattice_bonds_are_computed() {
        let dx = 1.0;
        let mut x0 = fill_box(&Vector::<2>::zeros(), [4, 4], dx);
        x0[5][0] += 0.1;
        let v = vec![1.0; x0.len()];
        let (bonds, _) = super::super::build(&x0, &v, Kernel::CubicSpline, 1.2, |_, _| true);
        let kernels = BondKernels::new(&x0, &bonds, &lattice(dx), Kernel::CubicSpline, 1.2);
        assert!(matches!(kernels, BondKernels::Computed { .. }));
    }
}
