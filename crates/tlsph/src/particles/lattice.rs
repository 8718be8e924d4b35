//! The simple-cubic reference lattice shared by all bodies.
//!
//! Particles sit at cell centres `X = origin + (k + 1/2) dx` (per axis). Every body's box must
//! be aligned with the lattice (its faces on lattice planes), so that bodies that touch form one
//! continuous lattice and a lattice plane normal to x can be a contact or crack plane.

use crate::dim::Vector;

/// The lattice: spacing, origin and the layers along x.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice<const D: usize> {
    /// Particle spacing `dx` (m).
    pub spacing: f64,
    /// Corner of the lattice (the smallest box corner over all bodies) (m).
    pub origin: Vector<D>,
    /// Number of layers along x.
    pub layers: usize,
}

impl<const D: usize> Lattice<D> {
    /// The x position of the lattice plane between layer `k` and layer `k + 1` (m).
    pub fn plane_position(&self, k: usize) -> f64 {
        self.origin[0] + (k + 1) as f64 * self.spacing
    }

    /// Layer index of a reference position (x only).
    pub fn layer_of(&self, x: f64) -> usize {
        (((x - self.origin[0]) / self.spacing).floor().max(0.0) as usize)
            .min(self.layers.max(1) - 1)
    }

    /// Number of lattice cells `n` on `(lo, hi)` along an axis, if `hi - lo` is a positive
    /// multiple of the spacing (relative tolerance 1e-6) and `lo` lies on a lattice plane.
    pub fn cells(&self, axis: usize, lo: f64, hi: f64) -> Option<usize> {
        let n = (hi - lo) / self.spacing;
        let shift = (lo - self.origin[axis]) / self.spacing;
        let aligned = |v: f64| (v - v.round()).abs() < 1e-6 * v.abs().max(1.0);
        if n.round() >= 1.0 && aligned(n) && aligned(shift) {
            Some(n.round() as usize)
        } else {
            None
        }
    }
}

/// Reference positions of a box `(lo, hi)` filled with the lattice, x slowest. The box must be
/// aligned (see [`Lattice::cells`]); `counts(a)` is the number of cells along axis `a`.
pub fn fill_box<const D: usize>(
    lo: &Vector<D>,
    counts: [usize; D],
    spacing: f64,
) -> Vec<Vector<D>> {
    let total: usize = counts.iter().product();
    let mut out = Vec::with_capacity(total);
    let mut idx = [0usize; D];
    for _ in 0..total {
        out.push(Vector::<D>::from_fn(|a, _| {
            lo[a] + (idx[a] as f64 + 0.5) * spacing
        }));
        // Odometer increment, last axis fastest.
        for a in (0..D).rev() {
            idx[a] += 1;
            if idx[a] < counts[a] {
                break;
            }
            idx[a] = 0;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fills_cell_centres_x_slowest() {
        let p = fill_box(&Vector::<2>::new(0.0, 0.0), [2, 3], 1.0);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], Vector::<2>::new(0.5, 0.5));
        assert_eq!(p[1], Vector::<2>::new(0.5, 1.5));
        assert_eq!(p[3], Vector::<2>::new(1.5, 0.5));
    }

    #[test]
    fn alignment_is_checked() {
        let l = Lattice::<1> {
            spacing: 1e-5,
            origin: Vector::<1>::new(-2.5e-3),
            layers: 0,
        };
        assert_eq!(l.cells(0, 0.0, 5e-3), Some(500));
        assert_eq!(l.cells(0, 0.0, 5.000_5e-3), None);
        assert_eq!(l.cells(0, 3e-6, 5e-3), None);
    }
}
