//! One opening per band, in any dimension: which of the faces that reach the Cochran-Banner
//! criterion in a step may start to open.
//!
//! Two faces whose crossing bonds share particles, one behind the other along the crack's
//! normal, are crossed by nearly the same bonds, so the kinematics cannot tell their openings
//! apart: left free, a crack's opening spreads over two or three stacked faces, each of them has
//! to reach `D_c` by itself, and the crack is that much tougher than the law (docs/cracks.md).
//!
//! An open face `g` (centre `c_g`, opening along `n_g`) stands for its crack plane
//! `(x - c_g) . n_g = o_g`, which passes `o_g` from the face's centre along `n_g`: the faces of
//! that crack are the faces whose two sites the plane separates (on a turned lattice the faces
//! of one staircase, x- and y-faces at several depths). A face `f` between the sites
//! `x_p = c_f - N_f dx/2` and `x_q = c_f + N_f dx/2` is blocked by an open or cut cohesive face
//! `g` within its band whose plane does not separate them:
//! ```text
//! |d . n_g| <= W,  |d - (d . n_g) n_g| <= W  and  (s - N_f . n_g dx/2)(s + N_f . n_g dx/2) > 0,
//! s = d . n_g - o_g
//! ```
//! with `d = c_f - c_g` (periodic axes wrapped) and `W = (2 r - 1 + 1/2) dx` for bonds that
//! reach `r` lattice steps (the faces whose crossing bonds share a particle); a site on the
//! plane (within `1e-3 dx^2` of the product) counts as on either side. Of the crack of the
//! nearest face within the band (by centre distance; of several at that distance, the lowest
//! index) only that nearest face counts (every face at that distance); every face of another
//! crack counts.
//!
//! A face that starts to open joins the crack of that nearest face, and its plane passes
//! through the point of the nearest face's plane next to its centre, `o_f = -s (n_g . n_f)`,
//! with its own direction; with no open or cut face within its band it starts a crack of its
//! own (named by its key), its plane through its centre (`o_f = 0`). So a crack is a chain of
//! planes, each through the last: its staircase follows the crack's line, not the lattice's,
//! and it turns as the principal direction at its tip turns. The first face to open decides the
//! staircase its neighbours may open on: the faces of a staircase are picked together, not line
//! by line, and a second crack is at least the band's width away.
//!
//! Why (docs/cracks.md, "The band at a crack tip"): a running crack opens its faces one at a
//! time, each along the principal direction at the tip when it starts, and these turn by 5-25
//! degrees from face to face. With every face's plane counted, each through its own centre (the
//! rule before), the tip could open only faces on all of the planes behind it at once, and the
//! Kalthoff-Winkler crack stopped after 2-4 faces; with the nearest face's plane through its
//! own centre, the tip forgets where the crack's line lies and runs on a lattice line; with the
//! nearest face's plane for every crack, a second spall plane grows beside the first.
//!
//! **The comb's share.** Within a spall zone the band leaves a comb of open faces `W + dx/2`
//! apart, and each of them carries the opening of the lattice faces around it that the band keeps
//! shut. [`Band::shares`] gives the number of lattice faces `m_f` a face stands for, from the
//! faces beside it in its comb and how fast they opened in the last step (`Cracks::share_combs`
//! and docs/cracks.md, "The comb's share").
//!
//! Of the faces that reach the criterion in the same step, those of the most strained crack
//! plane go first: each candidate is ranked by the mean excess `T_g - sigma_lim,g` of the
//! candidates its own plane separates within `W` of it, then by its own excess, then by its
//! index, so that the choice depends on no order. In 1D every plane separates one face, and
//! the rule is the band of a lattice line: a face opens only where no cohesive face within
//! `2 r - 1` lattice steps of it is open or cut.

use crate::dim::Vector;
use rayon::prelude::*;
use std::collections::HashMap;

/// The geometry of the band rule: the faces' centres and the periodic axes.
#[derive(Debug, Clone, Default)]
pub(super) struct Band<const D: usize> {
    /// Reference centre of each face (m).
    centre: Vec<Vector<D>>,
    /// The periodic axes and their periods (m).
    periods: Vec<(usize, f64)>,
    /// `W` (m).
    width: f64,
    /// The spacing `dx` (m).
    spacing: f64,
    /// The smallest and largest centre along each periodic axis (m).
    bounds: Vec<(f64, f64)>,
    /// The bonds' reach `r` in lattice steps.
    reach: i64,
}

/// The crack plane of an open face `g`, `(x - c_g) . n_g = offset`, and the crack it belongs
/// to: the key of the face that started it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct CrackPlane {
    /// `o_g` (m).
    pub offset: f64,
    /// The key of the crack's first face.
    pub crack: u64,
}

/// A face that reaches the criterion in a step: its excess `T_f - sigma_lim` (Pa) and index.
#[derive(Debug, Clone, Copy)]
pub(super) struct Candidate {
    pub excess: f64,
    pub face: u32,
}

/// Faces binned by their centres, in cells of `1.5 W` (so that the cells around a point hold
/// every face within the band's reach of it).
struct Grid<const D: usize> {
    cell: f64,
    bins: HashMap<[i64; D], Vec<u32>>,
}

impl<const D: usize> Grid<D> {
    fn new(cell: f64) -> Self {
        Grid {
            cell,
            bins: HashMap::new(),
        }
    }

    fn key(&self, x: &Vector<D>) -> [i64; D] {
        std::array::from_fn(|a| (x[a] / self.cell).floor() as i64)
    }

    fn insert(&mut self, x: &Vector<D>, f: u32) {
        let key = self.key(x);
        self.bins.entry(key).or_default().push(f);
    }
}

impl<const D: usize> Band<D> {
    /// The band of faces with centres `centre`, on a lattice of spacing `dx` whose bonds reach
    /// `reach` lattice steps, with the periodic axes `periods` (axis, period).
    pub fn new(centre: Vec<Vector<D>>, periods: Vec<(usize, f64)>, dx: f64, reach: i64) -> Self {
        let bounds = bounds(&centre, &periods);
        Band {
            centre,
            periods,
            width: width(reach, dx),
            spacing: dx,
            bounds,
            reach,
        }
    }

    /// The bonds' reach `r` in lattice steps.
    pub fn reach(&self) -> i64 {
        self.reach
    }

    /// Takes the bonds' reach `r` (the largest of every rank's, over several ranks).
    pub fn set_reach(&mut self, reach: i64) {
        self.reach = reach;
        self.width = width(reach, self.spacing);
    }

    /// Reference centre of face `f` (m).
    pub fn centre(&self, f: usize) -> Vector<D> {
        self.centre[f]
    }

    /// The same band over other faces, with centres `centre` (the faces of a step that the
    /// choice of its candidates reads, `Cracks::choose`).
    pub fn with_centres(&self, centre: Vec<Vector<D>>) -> Self {
        Band {
            bounds: bounds(&centre, &self.periods),
            centre,
            periods: self.periods.clone(),
            width: self.width,
            spacing: self.spacing,
            reach: self.reach,
        }
    }

    /// `c_f - c_g`, the periodic axes wrapped.
    fn offset(&self, f: usize, g: usize) -> Vector<D> {
        let mut d = self.centre[f] - self.centre[g];
        for &(a, l) in &self.periods {
            d[a] -= l * (d[a] / l).round();
        }
        d
    }

    /// Whether face `f` (normal `n_f`) lies within the band of the crack plane of face `g`
    /// along `n`, `o` from `g`'s centre, and whether that plane separates `f`'s two sites; and
    /// `s`, how far `f`'s centre lies from the plane along `n` (m).
    fn relation(
        &self,
        f: usize,
        n_f: &Vector<D>,
        g: usize,
        n: &Vector<D>,
        o: f64,
    ) -> (bool, bool, f64) {
        let d = self.offset(f, g);
        let along = d.dot(n);
        let s = along - o;
        let within = along.abs() <= self.width && (d - n * along).norm() <= self.width;
        let half = n_f.dot(n) * 0.5 * self.spacing;
        let separated = (s - half) * (s + half) <= 1e-3 * self.spacing * self.spacing;
        (within, separated, s)
    }

    /// Whether the open or cut faces of `taken` (and the candidates taken before) block face
    /// `f` (`None`), or else the crack plane `f` takes if it starts to open: see the module
    /// docs. `plane` holds every face's crack plane (a candidate's: offset 0 and its own key,
    /// the crack it starts where no face lies within its band), `direction` its `n_g`,
    /// `normal` its `N_g`.
    fn judge(
        &self,
        taken: &Grid<D>,
        f: u32,
        direction: &[Vector<D>],
        normal: &[Vector<D>],
        plane: &[CrackPlane],
        near: &mut Vec<u32>,
    ) -> Option<CrackPlane> {
        self.near(taken, f as usize, near);
        near.sort_unstable();
        let f_ = f as usize;
        let tie = 1e-6 * self.spacing;
        // The faces within the band: their distance, whether each separates `f`, and the
        // offset of `f`'s plane through the point of theirs next to its centre.
        let within: Vec<(u32, f64, bool, f64)> = near
            .iter()
            .filter(|&&g| g != f)
            .filter_map(|&g| {
                let g_ = g as usize;
                let n = &direction[g_];
                let (within, separated, s) =
                    self.relation(f_, &normal[f_], g_, n, plane[g_].offset);
                let r = self.offset(f_, g_).norm();
                within.then_some((g, r, separated, -s * n.dot(&direction[f_])))
            })
            .collect();
        let Some(closest) = within.iter().map(|e| e.1).min_by(f64::total_cmp) else {
            return Some(plane[f_]);
        };
        // The first of the nearest faces (the lowest index) gives `f` its crack and its plane.
        let &(first, _, _, offset) = within
            .iter()
            .find(|e| e.1 <= closest + tie)
            .expect("a nearest face");
        let crack = plane[first as usize].crack;
        // Of that crack only the nearest faces' planes count; of any other, every face's.
        let blocked = within.iter().any(|&(g, r, separated, _)| {
            !separated && (r <= closest + tie || plane[g as usize].crack != crack)
        });
        (!blocked).then_some(CrackPlane { offset, crack })
    }

    /// The faces of `grid` near face `f` (with their periodic images), in `out`, each once and
    /// in no order (every use below is either independent of the order or sorts what it
    /// keeps).
    fn near(&self, grid: &Grid<D>, f: usize, out: &mut Vec<u32>) {
        out.clear();
        let images = 3usize.pow(self.periods.len() as u32);
        // The bins looked up around a point lie within two cells of it: an image farther than
        // that from every centre along a periodic axis finds none.
        let reach = 2.0 * grid.cell;
        let mut keys: Vec<[i64; D]> = Vec::with_capacity(images * 3usize.pow(D as u32));
        for image in 0..images {
            let mut x = self.centre[f];
            let mut code = image;
            let mut outside = false;
            for (&(a, l), &(lo, hi)) in self.periods.iter().zip(&self.bounds) {
                x[a] += l * ((code % 3) as f64 - 1.0);
                code /= 3;
                outside |= x[a] < lo - reach || x[a] > hi + reach;
            }
            if outside {
                continue;
            }
            let key = grid.key(&x);
            for cell in 0..3usize.pow(D as u32) {
                let mut k = key;
                let mut c = cell;
                for ka in k.iter_mut() {
                    *ka += (c % 3) as i64 - 1;
                    c /= 3;
                }
                keys.push(k);
            }
        }
        // Two images of a narrow periodic column look up the same bins: each bin once, so that
        // each face is found once.
        keys.sort_unstable();
        keys.dedup();
        for k in &keys {
            if let Some(list) = grid.bins.get(k) {
                out.extend_from_slice(list);
            }
        }
    }

    /// The number of lattice faces `m_f` that each face of `faces` stands for, from the opening
    /// of every face in the last step `increment` (m) and the opening directions `direction`.
    ///
    /// On each side of `f` along `n_f`, the comb neighbour is the nearest face `g` that opened
    /// in the last step with `dx < |s| <= W + dx`, `s = (c_g - c_f) . n_f`, and within `W`
    /// of `f` across `n_f` (periodic axes wrapped). The `(|s|/dx - 1)` lattice faces between
    /// them are kept shut by the band and shared by the two, half each, and they open as fast
    /// as the slower of the two does:
    /// ```text
    /// m_f = 1 + sum_sides w_s (|s_s|/dx - 1)/2,   w_s = min(1, increment_g / increment_f)
    /// ```
    /// A side without a comb neighbour (the comb's edge) is taken to be like the other side, so
    /// that the share measures how far the opening has localised and not where the face lies in
    /// its comb; a face without comb neighbours stands for itself alone (`m_f = 1`), as does a
    /// face whose neighbours have stopped.
    pub fn shares(&self, faces: &[u32], increment: &[f64], direction: &[Vector<D>]) -> Vec<f64> {
        let reach = self.width + self.spacing;
        let mut grid = Grid::new(1.5 * reach);
        for (g, &d) in increment.iter().enumerate() {
            if d > 0.0 {
                grid.insert(&self.centre[g], g as u32);
            }
        }
        faces
            .par_iter()
            .map_init(Vec::new, |near, &f| {
                let f_ = f as usize;
                let n = direction[f_];
                self.near(&grid, f_, near);
                // Of each side: the distance to its comb neighbour and that neighbour (the
                // nearest, the lower index of two at the same distance).
                let mut closest: [Option<(f64, usize)>; 2] = [None, None];
                for &g in near.iter().filter(|&&g| g != f) {
                    let d = self.offset(g as usize, f_);
                    let s = d.dot(&n);
                    let across = (d - n * s).norm();
                    // Within dx along `n_f`: a face of `f`'s own staircase (the faces a plane
                    // separates lie within dx/2 of it), not a comb neighbour.
                    if s.abs() <= self.spacing || s.abs() > reach || across > self.width {
                        continue;
                    }
                    let side = &mut closest[usize::from(s > 0.0)];
                    let g = g as usize;
                    if side.is_none_or(|(t, h)| s.abs() < t || (s.abs() == t && g < h)) {
                        *side = Some((s.abs(), g));
                    }
                }
                let own = increment[f_];
                let terms: Vec<f64> = closest
                    .iter()
                    .flatten()
                    .map(|&(s, g)| {
                        let w = if own > 0.0 {
                            (increment[g] / own).min(1.0)
                        } else {
                            1.0
                        };
                        w * (0.5 * (s / self.spacing - 1.0)).max(0.0)
                    })
                    .collect();
                let sides: f64 = terms.iter().sum();
                1.0 + if terms.len() == 1 { 2.0 * sides } else { sides }
            })
            .collect()
    }

    /// The candidates that may start to open, ascending, each with its crack plane: ranked as
    /// in the module docs and taken in that order unless an open or cut face of `open`, or a
    /// candidate taken before, blocks them. `direction` holds every face's opening direction
    /// (set for the candidates), `normal` every face's normal `N_f`, `plane` every face's crack
    /// plane (a candidate's: offset 0 and its own key).
    pub fn select(
        &self,
        candidates: &[Candidate],
        open: &[u32],
        direction: &[Vector<D>],
        normal: &[Vector<D>],
        plane: &[CrackPlane],
    ) -> Vec<(u32, CrackPlane)> {
        let mut near = Vec::new();
        let mut pending = Grid::new(1.5 * self.width);
        let mut excess: HashMap<u32, f64> = HashMap::with_capacity(candidates.len());
        for c in candidates {
            pending.insert(&self.centre[c.face as usize], c.face);
            excess.insert(c.face, c.excess);
        }
        let mut taken = Grid::new(1.5 * self.width);
        for &g in open {
            taken.insert(&self.centre[g as usize], g);
        }
        // A candidate that an open or cut face blocks is refused whatever its rank (and the
        // refused ones take nothing from the others): only the others are ranked, though every
        // candidate counts in their ranks.
        let free: Vec<&Candidate> = candidates
            .par_iter()
            .map_init(Vec::new, |near, c| {
                self.judge(&taken, c.face, direction, normal, plane, near)
                    .map(|_| c)
            })
            .flatten()
            .collect();
        let mut ranked: Vec<(f64, f64, u32)> = free
            .par_iter()
            .map_init(Vec::new, |near, c| {
                let f = c.face as usize;
                self.near(&pending, f, near);
                // The candidates its plane (through its own centre) separates, summed in
                // ascending order.
                near.retain(|&g| {
                    let g_ = g as usize;
                    let (within, separated, _) =
                        self.relation(g_, &normal[g_], f, &direction[f], 0.0);
                    within && separated
                });
                near.sort_unstable();
                let sum = near.iter().fold(0.0, |sum, g| sum + excess[g]);
                (sum / near.len() as f64, c.excess, c.face)
            })
            .collect();
        ranked.sort_by(|a, b| {
            b.0.total_cmp(&a.0)
                .then(b.1.total_cmp(&a.1))
                .then(a.2.cmp(&b.2))
        });
        let mut plane = plane.to_vec();
        let mut accepted = Vec::new();
        for &(_, _, f) in &ranked {
            let Some(p) = self.judge(&taken, f, direction, normal, &plane, &mut near) else {
                continue;
            };
            plane[f as usize] = p;
            taken.insert(&self.centre[f as usize], f);
            accepted.push((f, p));
        }
        accepted.sort_unstable_by_key(|e| e.0);
        accepted
    }
}

/// `W = (2 r - 1 + 1/2) dx` of bonds that reach `r` lattice steps (m).
fn width(reach: i64, dx: f64) -> f64 {
    ((2 * reach - 1).max(0) as f64 + 0.5) * dx
}

/// The smallest and largest of `centre` along each periodic axis of `periods`.
fn bounds<const D: usize>(centre: &[Vector<D>], periods: &[(usize, f64)]) -> Vec<(f64, f64)> {
    periods
        .iter()
        .map(|&(a, _)| {
            centre
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
                    (lo.min(c[a]), hi.max(c[a]))
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const DX: f64 = 1.0;

    fn candidates(faces: impl Iterator<Item = usize>) -> Vec<Candidate> {
        faces
            .map(|f| Candidate {
                excess: 1.0,
                face: f as u32,
            })
            .collect()
    }

    /// The periodic images skipped by `near` (beyond two cells of every centre) find no face:
    /// it finds what a look-up of every image finds, on a strip periodic along y whose period
    /// (30 dx) is three times the cells' reach (2 x 1.5 W = 10.5 dx), so that the faces in the
    /// middle skip both images.
    #[test]
    fn near_finds_the_faces_of_every_periodic_image() {
        let (nx, ny) = (4, 30);
        let centre: Vec<Vector<2>> = (0..nx * ny)
            .map(|k| Vector::<2>::new((k / ny) as f64 * DX, (k % ny) as f64 * DX + 0.5))
            .collect();
        let band = Band::new(centre.clone(), vec![(1, ny as f64 * DX)], DX, 2);
        let mut grid = Grid::new(1.5 * band.width);
        for (f, c) in centre.iter().enumerate() {
            grid.insert(c, f as u32);
        }
        let mut out = Vec::new();
        for f in 0..centre.len() {
            band.near(&grid, f, &mut out);
            let found = out.len();
            out.sort_unstable();
            out.dedup();
            assert_eq!(out.len(), found, "face {f}: found twice");
            let mut every = Vec::new();
            for shift in [-1.0, 0.0, 1.0] {
                let mut x = centre[f];
                x[1] += shift * ny as f64 * DX;
                let key = grid.key(&x);
                for (dx, dy) in (0..9).map(|c| (c % 3 - 1, c / 3 - 1)) {
                    if let Some(list) = grid.bins.get(&[key[0] + dx, key[1] + dy]) {
                        every.extend_from_slice(list);
                    }
                }
            }
            every.sort_unstable();
            every.dedup();
            assert_eq!(out, every, "face {f}");
        }
    }

    /// In 1D the rule is the band of the lattice line: no face opens within `2 r - 1` lattice
    /// steps of an open one, nor of one taken before it in the same step.
    #[test]
    fn in_1d_a_face_opens_only_outside_the_band_of_the_open_ones() {
        let centre: Vec<Vector<1>> = (0..11).map(|k| Vector::<1>::new(k as f64 * DX)).collect();
        let normal = vec![Vector::<1>::new(1.0); 11];
        let band = Band::new(centre, vec![], DX, 2);
        let all = candidates((0..11).filter(|&k| k != 5));
        let plane: Vec<CrackPlane> = (0..11)
            .map(|k| CrackPlane {
                offset: 0.0,
                crack: k,
            })
            .collect();
        let accepted: Vec<u32> = band
            .select(&all, &[5], &normal, &normal, &plane)
            .into_iter()
            .map(|e| e.0)
            .collect();
        assert_eq!(accepted, vec![0, 9]);
    }

    /// In 1D a comb face 4 lattice steps from its neighbours stands for the 4 lattice faces of
    /// its stretch of the comb while they open alike, at the comb's edge too; for fewer as its
    /// neighbours slow down; for itself alone without growing neighbours.
    #[test]
    fn a_comb_face_stands_for_the_faces_its_band_keeps_shut() {
        let centre: Vec<Vector<1>> = (0..21).map(|k| Vector::<1>::new(k as f64 * DX)).collect();
        let direction = vec![Vector::<1>::new(1.0); 21];
        let band = Band::new(centre, vec![], DX, 2);
        let mut increment = vec![0.0; 21];
        for f in [4, 8, 12] {
            increment[f] = 1.0;
        }
        let m = band.shares(&[4, 8, 12, 18], &increment, &direction);
        assert_eq!(m, vec![4.0, 4.0, 4.0, 1.0]);
        // The face at 12 slows to a quarter of the rate of the face at 8.
        increment[12] = 0.25;
        let m = band.shares(&[8, 12], &increment, &direction);
        assert_eq!(m, vec![1.0 + 1.5 + 0.25 * 1.5, 4.0]);
        // Its neighbours stopped: the face at 8 stands for itself.
        increment[4] = 0.0;
        increment[12] = 0.0;
        assert_eq!(band.shares(&[8], &increment, &direction), vec![1.0]);
    }

    /// On a lattice turned by atan(1/2) the crack plane of an open y-face admits exactly the
    /// faces whose two sites it separates: the x- and y-faces of its staircase at their several
    /// depths, and no face of the neighbouring staircases, which share x-faces with it.
    #[test]
    fn on_a_turned_lattice_the_open_face_admits_its_own_staircase() {
        let angle = 0.5f64.atan();
        let (c, s) = (angle.cos(), angle.sin());
        let turn = |u: f64, v: f64| Vector::<2>::new(c * u - s * v, s * u + c * v) * DX;
        let (mut centre, mut normal, mut sites) = (Vec::new(), Vec::new(), Vec::new());
        for i in -8..8 {
            for j in -8..8 {
                let (i, j) = (i as f64, j as f64);
                centre.push(turn(i + 0.5, j));
                normal.push(turn(1.0, 0.0));
                sites.push((turn(i, j), turn(i + 1.0, j)));
                centre.push(turn(i, j + 0.5));
                normal.push(turn(0.0, 1.0));
                sites.push((turn(i, j), turn(i, j + 1.0)));
            }
        }
        let g = centre
            .iter()
            .enumerate()
            .filter(|&(f, _)| f % 2 == 1)
            .min_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
            .map(|(f, _)| f)
            .unwrap();
        let direction = vec![Vector::<2>::new(1.0, 0.0); centre.len()];
        let plane = centre[g].x;
        let band = Band::new(centre.clone(), vec![], DX, 2);
        let near: Vec<usize> = (0..centre.len())
            .filter(|&f| f != g && (centre[f] - centre[g]).norm() <= 2.0 * DX)
            .collect();
        // One candidate at a time against the open face alone.
        let (mut admitted, mut refused) = (0, 0);
        for &f in &near {
            let (p, q) = sites[f];
            let separated = (p.x - plane) * (q.x - plane) <= 1e-9;
            let accepted = band.select(
                &candidates([f].into_iter()),
                &[g as u32],
                &direction,
                &normal,
                &vec![CrackPlane::default(); centre.len()],
            );
            assert_eq!(
                !accepted.is_empty(),
                separated,
                "face {f} at {:?}",
                centre[f]
            );
            if separated {
                admitted += 1;
            } else {
                refused += 1;
            }
        }
        assert!(
            admitted >= 4 && refused >= 8,
            "{admitted} admitted, {refused} refused"
        );
    }
}
