//! Uniform-grid (cell list) neighbour search, used once at set-up.
//!
//! Cells have the search radius as edge, so the neighbours of a particle lie in its own cell
//! and the `3^D - 1` cells around it. A hand-written cell list beat kd-tree crates for this
//! one-time search (ARCHITECTURE.md, "Choices and their reasons").

use crate::dim::Vector;
use rayon::prelude::*;

/// A uniform grid of cells with the search radius as edge, the particles sorted into it.
struct Grid<const D: usize> {
    lo: Vector<D>,
    radius: f64,
    dims: [usize; D],
    /// Particles of cell `c` are `sorted[start[c]..start[c + 1]]`.
    start: Vec<usize>,
    sorted: Vec<usize>,
}

impl<const D: usize> Grid<D> {
    fn new(x0: &[Vector<D>], radius: f64) -> Self {
        let mut lo = x0[0];
        let mut hi = x0[0];
        for p in x0 {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let dims: [usize; D] =
            std::array::from_fn(|a| (((hi[a] - lo[a]) / radius).floor() as usize) + 1);
        let mut grid = Grid {
            lo,
            radius,
            dims,
            start: Vec::new(),
            sorted: Vec::new(),
        };
        let total: usize = dims.iter().product();
        // Counting sort of particles into cells.
        let mut start = vec![0usize; total + 1];
        let cells: Vec<usize> = x0.iter().map(|p| grid.linear(&grid.cell_of(p))).collect();
        for &c in &cells {
            start[c + 1] += 1;
        }
        for c in 0..total {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut sorted = vec![0usize; x0.len()];
        for (i, &c) in cells.iter().enumerate() {
            sorted[fill[c]] = i;
            fill[c] += 1;
        }
        grid.start = start;
        grid.sorted = sorted;
        grid
    }

    fn cell_of(&self, p: &Vector<D>) -> [usize; D] {
        std::array::from_fn(|a| {
            (((p[a] - self.lo[a]) / self.radius).floor() as usize).min(self.dims[a] - 1)
        })
    }

    fn linear(&self, c: &[usize; D]) -> usize {
        let mut idx = 0;
        for a in 0..D {
            idx = idx * self.dims[a] + c[a];
        }
        idx
    }

    /// Calls `visit(j)` for every neighbour `j` of `i` that `connected` allows, in cell order.
    fn for_neighbours(
        &self,
        x0: &[Vector<D>],
        i: usize,
        connected: &impl Fn(usize, usize) -> bool,
        visit: &mut dyn FnMut(u32),
    ) {
        let r2 = self.radius * self.radius * (1.0 - 1e-12);
        let c = self.cell_of(&x0[i]);
        let mut offset = [0usize; D];
        for _ in 0..3usize.pow(D as u32) {
            let mut cell = [0usize; D];
            let mut inside = true;
            for a in 0..D {
                let v = c[a] as isize + offset[a] as isize - 1;
                if v < 0 || v >= self.dims[a] as isize {
                    inside = false;
                }
                cell[a] = v.max(0) as usize;
            }
            if inside {
                let l = self.linear(&cell);
                for &j in &self.sorted[self.start[l]..self.start[l + 1]] {
                    if j != i && (x0[i] - x0[j]).norm_squared() < r2 && connected(i, j) {
                        visit(j as u32);
                    }
                }
            }
            for a in 0..D {
                offset[a] += 1;
                if offset[a] < 3 {
                    break;
                }
                offset[a] = 0;
            }
        }
    }
}

/// How many neighbours within `radius` that `connected` allows each particle has: the row
/// lengths of [`neighbour_csr`], without the rows.
pub fn neighbour_counts<const D: usize>(
    x0: &[Vector<D>],
    radius: f64,
    connected: &(impl Fn(usize, usize) -> bool + Sync),
) -> Vec<u32> {
    if x0.is_empty() {
        return Vec::new();
    }
    let grid = Grid::new(x0, radius);
    (0..x0.len())
        .into_par_iter()
        .map(|i| {
            let mut count = 0u32;
            grid.for_neighbours(x0, i, connected, &mut |_| count += 1);
            count
        })
        .collect()
}

/// The neighbours of every particle in CSR form `(offsets, neighbour)`: the sorted indices of
/// the other particles within `radius` that `connected` allows are
/// `neighbour[offsets[i]..offsets[i + 1]]`. Built by a count pass and a fill pass over the
/// cell list, so the arrays are allocated once, at their exact size, with no list per particle.
pub fn neighbour_csr<const D: usize>(
    x0: &[Vector<D>],
    radius: f64,
    connected: &(impl Fn(usize, usize) -> bool + Sync),
) -> (Vec<u32>, Vec<u32>) {
    let n = x0.len();
    if n == 0 {
        return (vec![0], Vec::new());
    }
    let grid = Grid::new(x0, radius);
    let for_neighbours =
        |i: usize, visit: &mut dyn FnMut(u32)| grid.for_neighbours(x0, i, connected, visit);
    let counts: Vec<u32> = (0..n)
        .into_par_iter()
        .map(|i| {
            let mut count = 0u32;
            for_neighbours(i, &mut |_| count += 1);
            count
        })
        .collect();
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0u32);
    let mut total = 0u32;
    for &c in &counts {
        total += c;
        offsets.push(total);
    }
    drop(counts);
    let mut neighbour = vec![0u32; total as usize];
    let mut rows: Vec<&mut [u32]> = Vec::with_capacity(n);
    let mut rest = neighbour.as_mut_slice();
    for i in 0..n {
        let (row, tail) = rest.split_at_mut((offsets[i + 1] - offsets[i]) as usize);
        rows.push(row);
        rest = tail;
    }
    rows.into_par_iter().enumerate().for_each(|(i, row)| {
        let mut k = 0;
        for_neighbours(i, &mut |j| {
            row[k] = j;
            k += 1;
        });
        row.sort_unstable();
    });
    (offsets, neighbour)
}
