//! The ghosts of the halo: mirror particles across symmetry planes and translated images across
//! periodic boundaries, so that a particle next to a lateral face sees a complete kernel
//! (docs/physics.md 1.10).
//!
//! **Periodic axes.** Along a periodic axis `a` every body spans the same range, of length `L`
//! (the period), and the images of a particle are its translates `X + k L e_a`, `k != 0`,
//! within the kernel support of the real particles: ghosts with `M = I` and `c = k L e_a`.
//! They are exact wherever the period maps the lattice onto itself (checked at set-up), and
//! they combine with mirror images along the other axes as the reflections do.
//!
//! A symmetry plane is a lateral face of the column (normal to y or z) on a mid-plane of the
//! lattice, halfway between two lattice planes of particles. Its mirror images of the real
//! particles within the kernel support `2h` are stored in the same particle arrays *after* the
//! real ones (indices `real..real + ghosts`). Across two planes normal to one axis the images
//! repeat (reflect, reflect again), and at an edge or a corner the reflections of the axes
//! combine, so every ghost is
//!
//! ```text
//! X_g = M X_s + c,    M = diag(+-1) (one sign per axis, + along x),   c a constant shift
//! ```
//! of its source `s`. Because the lattice is mirror-symmetric about the plane, the ghost's own
//! kernel sums are the reflected ones of its source: `K_g = M K_s M`, and for a field that is
//! mirror-symmetric (what a symmetry plane means) `x_g = M x_s + c`, `v_g = M v_s`,
//! `F_g = M F_s M`, `P_g K_g^T = M (P_s K_s^T) M`, `sigma_g = M sigma_s M`, scalars copied.
//!
//! Ghosts own no bond row (their CSR rows are empty): they are never integrated and never
//! updated by the stress stage; the halo (`halo::Halo`) refreshes them from their sources after the
//! drift (positions and velocities) and after every stress update (everything the force loop
//! and the plane return map read). Bonds from real particles to ghosts sit in the rows of the
//! real particles, so the hot loops see a complete kernel without knowing about ghosts. Ghosts
//! share their source's lattice layer (the reflection leaves x alone), body and material; they
//! do not count in energies, momenta, gauges, plane areas, outputs or the stability check.
//!
//! This is also the halo layout a domain decomposition needs: a ghost is a copy of a particle
//! that another row loop owns.

use crate::dim::{Tensor, Tensor3, Vector};
use crate::material::PointState;

/// A symmetry plane `X[axis] = position` (axis 1 = y or 2 = z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymmetryPlane {
    /// Axis of the plane's normal (1 or 2).
    pub axis: usize,
    /// Position of the plane along its axis (m).
    pub position: f64,
}

/// A periodic axis: every body spans `[lo, lo + length)` along `axis` (1 = y or 2 = z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Period {
    /// The axis (1 or 2).
    pub axis: usize,
    /// The period (m).
    pub length: f64,
}

/// The ghosts of a simulation, mirror and periodic images: ghost `g` sits at particle index
/// `real + g`.
#[derive(Debug, Clone, Default)]
pub struct Ghosts<const D: usize> {
    /// Index of the real particle that each ghost mirrors.
    pub source: Vec<u32>,
    /// Diagonal of the reflection `M` of each ghost (+1 or -1 per axis).
    pub sign: Vec<Vector<D>>,
    /// Shift `c` of each ghost: `X_g = M X_s + c` (m).
    pub shift: Vec<Vector<D>>,
}

impl<const D: usize> Ghosts<D> {
    /// Number of ghosts.
    pub fn len(&self) -> usize {
        self.source.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.source.is_empty()
    }

    /// Images of the real reference positions `x0` across the symmetry `planes` and the
    /// `periods` that lie within `radius` of the bounding box of the real particles, in the
    /// order of their sources.
    pub fn find(
        x0: &[Vector<D>],
        planes: &[SymmetryPlane],
        periods: &[Period],
        radius: f64,
        tol: f64,
    ) -> Self {
        let mut ghosts = Ghosts::default();
        if planes.is_empty() && periods.is_empty() || x0.is_empty() {
            return ghosts;
        }
        let mut lo = x0[0];
        let mut hi = x0[0];
        for p in x0 {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        // Per particle and axis: the images (value, sign, shift) of its coordinate.
        let images_1d = |a: usize, y: f64| -> Vec<(f64, f64, f64)> {
            let mine: Vec<f64> = planes
                .iter()
                .filter(|p| p.axis == a)
                .map(|p| p.position)
                .collect();
            let translations: Vec<f64> = periods
                .iter()
                .filter(|p| p.axis == a)
                .flat_map(|p| [p.length, -p.length])
                .collect();
            let mut out = vec![(y, 1.0, 0.0)];
            let mut next = 0;
            while next < out.len() {
                let (v, s, c) = out[next];
                next += 1;
                let reflected = mine.iter().map(|&p| (2.0 * p - v, -s, 2.0 * p - c));
                let translated = translations.iter().map(|&t| (v + t, s, c + t));
                for image in reflected.chain(translated).collect::<Vec<_>>() {
                    let inside = image.0 > lo[a] - radius && image.0 < hi[a] + radius;
                    if inside && out.iter().all(|o| (o.0 - image.0).abs() > tol) {
                        out.push(image);
                    }
                }
            }
            out
        };
        let r2 = radius * radius;
        for (src, x) in x0.iter().enumerate() {
            let per_axis: Vec<Vec<(f64, f64, f64)>> = (0..D).map(|a| images_1d(a, x[a])).collect();
            let total: usize = per_axis.iter().map(Vec::len).product();
            // Odometer over the combinations; combination 0 is the particle itself.
            for combo in 1..total {
                let mut rest = combo;
                let mut sign = Vector::<D>::repeat(1.0);
                let mut shift = Vector::<D>::zeros();
                let mut gap2 = 0.0;
                for a in 0..D {
                    let (v, s, c) = per_axis[a][rest % per_axis[a].len()];
                    rest /= per_axis[a].len();
                    sign[a] = s;
                    shift[a] = c;
                    let outside = (lo[a] - v).max(v - hi[a]).max(0.0);
                    gap2 += outside * outside;
                }
                if gap2 < r2 {
                    ghosts.source.push(src as u32);
                    ghosts.sign.push(sign);
                    ghosts.shift.push(shift);
                }
            }
        }
        ghosts
    }

    /// `M v` of ghost `g`.
    #[inline]
    pub fn vector(&self, g: usize, v: &Vector<D>) -> Vector<D> {
        v.component_mul(&self.sign[g])
    }

    /// `M X + c` of ghost `g`.
    #[inline]
    pub fn point(&self, g: usize, x: &Vector<D>) -> Vector<D> {
        self.vector(g, x) + self.shift[g]
    }

    /// `M T M` of ghost `g`.
    #[inline]
    pub fn tensor(&self, g: usize, t: &Tensor<D>) -> Tensor<D> {
        let s = &self.sign[g];
        Tensor::<D>::from_fn(|r, c| t[(r, c)] * s[r] * s[c])
    }

    /// `M T M` of ghost `g` for a 3 x 3 tensor (+1 on the axes beyond `D`).
    #[inline]
    pub fn tensor3(&self, g: usize, t: &Tensor3) -> Tensor3 {
        let s = |k: usize| if k < D { self.sign[g][k] } else { 1.0 };
        Tensor3::from_fn(|r, c| t[(r, c)] * s(r) * s(c))
    }

    /// The mirrored point state of ghost `g`.
    pub fn state(&self, g: usize, u: &PointState) -> PointState {
        let mut out = *u;
        out.deviator = self.tensor3(g, &u.deviator);
        out
    }

    /// Ghosts whose source lies in `sources` (a contiguous range, since ghosts are stored in
    /// the order of their sources).
    pub fn of_sources(&self, sources: &std::ops::Range<usize>) -> std::ops::Range<usize> {
        let a = self
            .source
            .partition_point(|&s| (s as usize) < sources.start);
        let b = self.source.partition_point(|&s| (s as usize) < sources.end);
        a..b
    }
}
