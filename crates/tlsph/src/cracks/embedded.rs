//! The comparison design of docs/cracks.md: an embedded crack per particle ("cracking
//! particles", Rabczuk & Belytschko, IJNME 61 (2004) 2316), on the same return map as the faces.

use super::{Cracks, Crossing};
use crate::bonds::Bonds;
use crate::dim::Vector;

impl<const D: usize> Cracks<D> {
    /// Starts the embedded crack `f` of a particle (the comparison design of docs/cracks.md,
    /// after Rabczuk & Belytschko, IJNME 61 (2004) 2316, "cracking particles"): a disc through
    /// the particle's reference position with the normal `n` and the area `dx^(D-1)` (a segment
    /// of length dx in 2D, a disc of radius dx/sqrt(pi) in 3D), with the particle at the middle
    /// of the jump. A bond whose reference segment passes through the disc (or through one of
    /// its ghost images) carries the whole jump, a bond that ends at the particle half of it.
    pub(super) fn embed(&mut self, f: usize, n: Vector<D>, bonds: &Bonds) {
        let i = self.sides[f][0] as usize;
        let (x0, ghost_source, ghost_sign) = &self.geometry;
        let real = x0.len() - ghost_source.len();
        let source = |p: usize| {
            if p < real {
                p
            } else {
                ghost_source[p - real] as usize
            }
        };
        let dx = self.spacing;
        let radius = if D == 3 {
            dx / std::f64::consts::PI.sqrt()
        } else {
            0.5 * dx
        };
        let tol = 1e-9 * dx;
        // The disc and its images: centre and normal.
        let mut centres = vec![(x0[i], n, Vector::<D>::repeat(1.0))];
        for (g, &s) in ghost_source.iter().enumerate() {
            if s as usize == i {
                let m = ghost_sign[g];
                centres.push((x0[real + g], n.component_mul(&m), m));
            }
        }
        // Owners: the particle and the sources of its neighbours.
        let mut owners: Vec<usize> = bonds
            .row(i)
            .map(|k| source(bonds.neighbour[k] as usize))
            .collect();
        owners.push(i);
        owners.sort_unstable();
        owners.dedup();
        let mut found = Vec::new();
        for &a in &owners {
            if self.jumps.start.get(a).is_none_or(|&s| s == u32::MAX) {
                continue;
            }
            let row = bonds.row(a);
            for k in row {
                let b = bonds.neighbour[k] as usize;
                for (c, nc, m) in &centres {
                    let sa = nc.dot(&(x0[a] - c));
                    let sb = nc.dot(&(x0[b] - c));
                    let coef = if (x0[a] - c).norm() < tol {
                        if sb.abs() > tol {
                            0.5 * sb.signum()
                        } else {
                            0.0
                        }
                    } else if (x0[b] - c).norm() < tol {
                        if sa.abs() > tol {
                            -0.5 * sa.signum()
                        } else {
                            0.0
                        }
                    } else if sa * sb < 0.0 && sa.abs() > tol && sb.abs() > tol {
                        let hit = x0[a] + (x0[b] - x0[a]) * (sa / (sa - sb)) - c;
                        let lateral = hit - nc * nc.dot(&hit);
                        if lateral.norm() <= radius {
                            sb.signum()
                        } else {
                            0.0
                        }
                    } else {
                        0.0
                    };
                    if coef != 0.0 {
                        found.push(Crossing::new(
                            k - bonds.offsets[a] as usize,
                            a as u32,
                            self.weights.id(coef),
                            m,
                        ));
                    }
                }
            }
        }
        let begin = self.crossings.len() as u32;
        self.crossings.extend(found);
        self.range[f] = (begin, self.crossings.len() as u32);
    }

    /// After a restart: the crossings of the embedded cracks that had started, rebuilt from
    /// their directions (the faces' crossings are frozen and rebuilt with the case); cracks
    /// that have their crossings are left alone.
    pub(crate) fn restore_embedded(&mut self, bonds: &Bonds) {
        for f in 0..self.len() {
            let (a, b) = self.range[f];
            if self.embedded[f] && a == b && self.openings.get(f).direction != Vector::<D>::zeros()
            {
                let n = self.openings.get(f).direction;
                self.embed(f, n, bonds);
            }
        }
    }
}
