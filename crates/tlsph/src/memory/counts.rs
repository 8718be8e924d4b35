//! What a set-up will hold, counted from its geometry alone: the boxes, the radius of a disc,
//! the spacing, the lattice rotation, the symmetry planes and periodic axes, the kernel's reach
//! and the damage model of each body. Nothing here allocates per particle, so a case of 1e15
//! particles is counted as fast as one of ten (every count is an `f64`).
//!
//! Per body, in lattice steps: `n_a` sites along each axis (`(max - min) / dx`, rounded on the
//! unturned lattice; on a turned lattice the box's measure over `dx^D`, which is its density of
//! sites). Each face of a box is one of
//! - *free*: no neighbour beyond it;
//! - *joined*: another body touches it (bonds cross it, contact or bonded: a bulk neighbourhood);
//! - *bounded*: a symmetry plane or a periodic axis, whose images (ghosts) lie beyond it in rows
//!   at gaps `k dx`, `k dx < 2h` (the kernel support), as many rows as the body has where the
//!   opposite face is not bounded too (`halo`).
//!
//! Then, with the lattice offsets `o` of the bonds (`|o| dx < 2h`: 4 in 1D, 20 in 2D and 56 in
//! 3D at `h = 1.2 dx`) and, per axis, the sites `i` of the body whose neighbour `i + o_a` exists
//! (`c_a(o_a)`, a product over the axes since a body is a box):
//! - bonds of the real particles: `sum_o prod_a c_a(o_a)`, neighbours in joined bodies and in
//!   the ghost rows included; the bonds to the ghosts are also found from the ghosts' side by the
//!   neighbour search (and their memory stays with the bond array after the ghost rows are
//!   dropped), counted as `ghost_bonds`;
//! - ghosts: the images within `2h` of the box (the rows of every axis combined, the corners cut
//!   by the distance as in `halo`);
//! - in a body with the facet variant of Cochran-Banner damage (`cracks`), the cell faces
//!   (`n_a - 1` per line of sites along each axis, plus the face to the image above a bounded
//!   upper face), the crossings (each face of `crossed_faces(o)` of the bonds that stay within
//!   the body and its images, where it is a face of the body) and the bond slots of the jumps
//!   (every bond of the body's particles); in a body without them, the slots of the particles
//!   within the kernel's reach of a face in contact with another body (the contact faces,
//!   `cracks`, give them slots from the start);
//! - the pairs of the seed's literal bond damage, the particles whose start-of-step state is
//!   kept (bodies with spall planes or cell faces) and those of a body with embedded cracks;
//! - the lattice layers along x (the planes normal to x), over the bodies' extent.
//!
//! A body with a `radius` (3D) is counted as its box cut to the radius, scaled by the share of
//! the box's lateral sites within the radius (its ghosts, along the symmetry planes through the
//! axis, are those of the box). The counts of the unturned lattice are exact for boxes that are
//! alone or joined face to face with the same cross-section; elsewhere (partly touching faces,
//! turned lattices, discs, the bonds that cross a joined face into a body with faces) they are
//! close, within a few per cent on the cases of `cases/` (docs/performance.md, "Memory known
//! before the run").

use crate::cracks::{crossed_faces, CrossedFace};
use crate::kernel::Kernel;
use crate::material::DamageModel;
use crate::particles::integer_points;
use crate::setup::{touching, Setup};

/// Rows of lateral sites up to which the share of a disc is counted site by site (beyond, by its
/// area).
const DISC_ROWS_EXACT: f64 = 1e6;

/// Largest kernel reach, in lattice steps, whose offsets are enumerated (`Numerics::validate`
/// allows 6).
const REACH_MAX: f64 = 16.0;

/// What a set-up holds, before it is built (each an `f64`, so that no count overflows).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Counts {
    /// Real particles.
    pub particles: f64,
    /// Ghosts (mirror and periodic images).
    pub ghosts: f64,
    /// Directed bonds in the rows of the real particles.
    pub bonds: f64,
    /// Directed bonds from the ghosts to the real particles: found by the neighbour search with
    /// the rest, then dropped from the rows.
    pub ghost_bonds: f64,
    /// Openable cell faces (the facet variant of Cochran-Banner damage).
    pub faces: f64,
    /// Crossings of the faces by the bonds (`cracks::Crossing`).
    pub crossings: f64,
    /// Bonds that may get a jump slot (`cracks::Slot`): every bond of a particle whose bonds
    /// cross a face. A slot is added only for a bond that crosses a face that opens (and a
    /// row of slot indices for its particle), so this bounds them.
    pub slots: f64,
    /// Undirected pairs of the seed's literal bond damage (`bonds::Pairs`).
    pub pairs: f64,
    /// Particles whose start-of-step state is kept for a second stress update in the step
    /// (`stress::StartState`): those of bodies with spall planes or with cell faces.
    pub saved_particles: f64,
    /// Particles of bodies with embedded cracks (one crack entity each).
    pub embedded: f64,
    /// Lattice layers along x (the planes normal to x: each has its state, in every model).
    pub layers: f64,
}

/// What lies beyond a face of a body's box.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Side {
    /// Nothing.
    Free,
    /// Another body.
    Joined,
    /// The mirror images of a symmetry plane.
    Mirror,
    /// The translated images of a periodic axis.
    Periodic,
}

impl Side {
    /// Whether images lie beyond the face.
    fn bounded(self) -> bool {
        matches!(self, Side::Mirror | Side::Periodic)
    }
}

/// A body's box in lattice steps, with what lies beyond each of its faces.
struct Block<const D: usize> {
    /// Sites along each axis.
    n: [f64; D],
    /// Beyond the lower and the upper face along each axis.
    side: [[Side; 2]; D],
    /// Rows of ghosts beyond the lower and the upper face along each axis.
    ghost_rows: [[f64; 2]; D],
}

/// Sites `i` in `[0, n)` whose neighbour `i + o` lies in `[-lo, n + hi)` (`lo`, `hi` the rows
/// beyond the faces).
fn reaching(n: f64, o: i64, lo: f64, hi: f64) -> f64 {
    let beyond = if o > 0 { hi } else { lo };
    let cut = (o.unsigned_abs() as f64 - beyond).max(0.0);
    (n - cut.min(n)).max(0.0)
}

/// The integer offsets `o != 0` with `|o| < reach` (in lattice steps), as the cell list finds
/// them (`bonds::neighbour_csr`).
fn offsets<const D: usize>(reach: f64) -> Vec<[i64; D]> {
    let r = reach.min(REACH_MAX);
    let k = r.ceil() as i64;
    let r2 = r * r * (1.0 - 1e-12);
    integer_points([-k; D], [k; D])
        .filter(|o| {
            let norm2: i64 = o.iter().map(|v| v * v).sum();
            norm2 > 0 && (norm2 as f64) < r2
        })
        .collect()
}

impl<const D: usize> Block<D> {
    /// Bonds from the body's sites to the sites at offset `o`, with the rows beyond each face
    /// given by `beyond` (per axis and side).
    fn bonds(&self, o: &[i64; D], beyond: impl Fn(usize, usize) -> f64) -> f64 {
        (0..D)
            .map(|a| reaching(self.n[a], o[a], beyond(a, 0), beyond(a, 1)))
            .product()
    }

    /// The rows beyond a face for a neighbour search over the real particles and the ghosts.
    fn with_ghosts(&self, a: usize, s: usize) -> f64 {
        match self.side[a][s] {
            Side::Free => 0.0,
            Side::Joined => f64::INFINITY,
            Side::Mirror | Side::Periodic => self.ghost_rows[a][s],
        }
    }

    /// The rows beyond a face for the real particles alone.
    fn real_only(&self, a: usize, s: usize) -> f64 {
        match self.side[a][s] {
            Side::Joined => f64::INFINITY,
            _ => 0.0,
        }
    }

    /// The rows beyond a face within the body and its images (the faces of the body).
    fn own(&self, a: usize, s: usize) -> f64 {
        if self.side[a][s].bounded() {
            self.ghost_rows[a][s]
        } else {
            0.0
        }
    }

    /// Crossings of the body's faces by the bonds at offset `o` whose crossed face `f` (lower
    /// cell `i + f.cell` for the bond's owner `i`) is a face of the body: its cells lie in the
    /// body or its images, and it is not the face on a symmetry plane below the body (no real
    /// particle owns one, `cracks`). The owner is a real particle, of the body or of a body
    /// joined to it, and the bond's other end lies in the body, its images or a joined body.
    fn crossings(&self, o: &[i64; D], f: &CrossedFace<D>) -> f64 {
        (0..D)
            .map(|a| {
                let n = self.n[a];
                let (images_lo, images_hi) = (self.own(a, 0), self.own(a, 1));
                let joined = |s: usize| {
                    if self.side[a][s] == Side::Joined {
                        f64::INFINITY
                    } else {
                        0.0
                    }
                };
                let (c, o) = (f.cell[a] as f64, o[a] as f64);
                // Owners i: real; the other end i + o; the face's lower cell i + c (and its upper
                // cell, along the face's axis).
                let upper = if a == f.axis { 1.0 } else { 0.0 };
                let first = (-joined(0))
                    .max(-self.with_ghosts(a, 0) - o)
                    .max(-images_lo - c);
                let end = (n + joined(1))
                    .min(n + self.with_ghosts(a, 1) - o)
                    .min(n + images_hi - upper - c);
                let mut count = (end - first).max(0.0);
                let on_plane = -1.0 - c;
                if a == f.axis
                    && self.side[a][0] == Side::Mirror
                    && on_plane >= first
                    && on_plane < end
                {
                    count -= 1.0;
                }
                count
            })
            .product()
    }

    fn sites(&self) -> f64 {
        self.n.iter().product()
    }

    /// Images within the reach of the box, on the unturned lattice: the rows at gaps `k` beyond
    /// each bounded face, combined over the axes where their distance `|gap|` is below the reach.
    fn ghosts_on_lattice(&self, reach: f64) -> f64 {
        // Per axis: (gap, sites) of the real rows (gap 0) and of the rows of images.
        let slices: Vec<Vec<(f64, f64)>> = (0..D)
            .map(|a| {
                let mut s = vec![(0.0, self.n[a])];
                for side in 0..2 {
                    let rows = self.ghost_rows[a][side].min(REACH_MAX) as i64;
                    s.extend((1..=rows).map(|k| (k as f64, 1.0)));
                }
                s
            })
            .collect();
        let total: usize = slices.iter().map(Vec::len).product();
        (1..total)
            .map(|combo| {
                let mut rest = combo;
                let (mut gap2, mut sites) = (0.0, 1.0);
                for s in &slices {
                    let (gap, count) = s[rest % s.len()];
                    rest /= s.len();
                    gap2 += gap * gap;
                    sites *= count;
                }
                if gap2 < reach * reach {
                    sites
                } else {
                    0.0
                }
            })
            .sum()
    }

    /// Images within the reach of the box on a turned lattice: the bands beyond the bounded
    /// faces (their density of sites is the lattice's), less the corners of two bands outside
    /// the reach (a square less a quarter disc).
    fn ghosts_turned(&self) -> f64 {
        let grown: f64 = (0..D)
            .map(|a| self.n[a] + self.ghost_rows[a][0] + self.ghost_rows[a][1])
            .product();
        let mut corners = 0.0;
        for a in 0..D {
            for b in a + 1..D {
                let rest: f64 = (0..D)
                    .filter(|&k| k != a && k != b)
                    .map(|k| self.n[k])
                    .product();
                for sa in 0..2 {
                    for sb in 0..2 {
                        corners += (1.0 - std::f64::consts::FRAC_PI_4)
                            * self.ghost_rows[a][sa]
                            * self.ghost_rows[b][sb]
                            * rest;
                    }
                }
            }
        }
        grown - self.sites() - corners
    }

    /// Cell faces inside the body: along each axis one fewer than the sites of a line, and one
    /// more where an image lies above the upper face.
    fn faces(&self) -> f64 {
        (0..D)
            .map(|a| {
                let above = if self.ghost_rows[a][1] >= 1.0 {
                    1.0
                } else {
                    0.0
                };
                let along = (self.n[a] - 1.0 + above).max(0.0);
                (0..D)
                    .filter(|&b| b != a)
                    .map(|b| self.n[b])
                    .product::<f64>()
                    * along
            })
            .sum()
    }
}

/// The share of the lateral sites of the box `lo..hi` (3D, axes y and z) that lie within
/// `radius` of the x axis, counted site by site on the unturned lattice (by area on a turned one,
/// or for more than [`DISC_ROWS_EXACT`] rows).
fn disc_share(lo: [f64; 2], hi: [f64; 2], radius: f64, dx: f64, exact: bool) -> f64 {
    let (ny, nz) = ((hi[0] - lo[0]) / dx, (hi[1] - lo[1]) / dx);
    if !(ny >= 1.0 && nz >= 1.0) {
        return 0.0;
    }
    let (rows, site_by_site) = if exact && ny <= DISC_ROWS_EXACT {
        (ny.round(), true)
    } else {
        (ny.min(DISC_ROWS_EXACT / 10.0).floor().max(1.0), false)
    };
    let step = (hi[0] - lo[0]) / rows;
    let mut inside = 0.0;
    for j in 0..rows as usize {
        let y = lo[0] + (j as f64 + 0.5) * step;
        let w2 = radius * radius - y * y;
        if w2 <= 0.0 {
            continue;
        }
        let w = w2.sqrt();
        let (a, b) = ((-w).max(lo[1]), w.min(hi[1]));
        if b <= a {
            continue;
        }
        inside += if site_by_site {
            // Sites z = lo + (k + 1/2) dx with a < z < b.
            let first = ((a - lo[1]) / dx - 0.5).floor() + 1.0;
            let last = ((b - lo[1]) / dx - 0.5).ceil() - 1.0;
            (last.min(nz.round() - 1.0) - first.max(0.0) + 1.0).max(0.0)
        } else {
            (b - a) / dx
        };
    }
    let lateral = if site_by_site {
        rows * nz.round()
    } else {
        rows * nz
    };
    (inside / lateral).clamp(0.0, 1.0)
}

/// Counts what `setup` will hold (all zero where the spacing is not a positive length, which
/// the builder refuses).
pub fn count<const D: usize>(setup: &Setup<D>) -> Counts {
    let dx = setup.spacing;
    let mut c = Counts::default();
    if !(dx > 0.0 && dx.is_finite()) {
        return c;
    }
    let reach = Kernel::SUPPORT * setup.numerics.smoothing_ratio;
    let turned = setup
        .lattice_rotation
        .is_some_and(|r| r != crate::dim::Tensor::<D>::identity());
    let tol = 1e-6 * dx;
    let bonds_of = offsets::<D>(reach);
    let crossed: Vec<Vec<CrossedFace<D>>> = bonds_of.iter().map(|o| crossed_faces(*o)).collect();
    let bond_damage = setup
        .materials
        .iter()
        .any(|m| m.damage.as_ref().and_then(DamageModel::bond_law).is_some());
    // The axes the rotation leaves alone are lattice axes: their images lie in whole rows.
    let lattice_axis: [bool; D] = std::array::from_fn(|a| match setup.lattice_rotation {
        Some(r) => (0..D).all(|k| (r[(k, a)] - f64::from(u8::from(k == a))).abs() < 1e-12),
        None => true,
    });
    // Rows of images beyond a bounded face: the gaps k dx below the reach along a lattice axis,
    // a band of the reach's width along an axis the lattice is turned to.
    let image_rows = |a: usize| {
        if lattice_axis[a] {
            (reach.min(REACH_MAX).ceil() - 1.0).max(0.0)
        } else {
            reach.min(REACH_MAX)
        }
    };
    let (x_lo, x_hi) = setup
        .bodies
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), b| {
            (lo.min(b.lo[0]), hi.max(b.hi[0]))
        });
    c.layers = ((x_hi - x_lo) / dx).max(0.0).round();
    for (bi, b) in setup.bodies.iter().enumerate() {
        let mut lo = b.lo;
        let mut hi = b.hi;
        let radius = b.radius.filter(|_| D == 3);
        if let Some(r) = radius {
            for a in 1..D {
                lo[a] = lo[a].max(-r);
                hi[a] = hi[a].min(r);
            }
        }
        let n: [f64; D] = std::array::from_fn(|a| {
            let cells = ((hi[a] - lo[a]) / dx).max(0.0);
            if turned {
                cells
            } else {
                cells.round()
            }
        });
        let mut side = [[Side::Free; 2]; D];
        // The faces of the box in contact with another body: its contact faces' crossings
        // give the particles within the kernel's reach of them rows of slots from the start.
        let mut contact: Vec<usize> = Vec::new();
        for (oi, other) in setup.bodies.iter().enumerate() {
            if oi == bi {
                continue;
            }
            if let Some((axis, _)) = touching(b, other, tol) {
                let s = usize::from((b.hi[axis] - other.lo[axis]).abs() < tol);
                side[axis][s] = Side::Joined;
                let bonded = setup.interfaces.iter().any(|f| {
                    (f.bodies == [bi, oi] || f.bodies == [oi, bi])
                        && f.kind == crate::setup::InterfaceKind::Bonded
                });
                if !bonded {
                    contact.push(axis);
                }
            }
        }
        for s in &setup.symmetry {
            let Some(axis) =
                (1..D).max_by(|&p, &q| s.normal[p].abs().total_cmp(&s.normal[q].abs()))
            else {
                continue;
            };
            let at = s.point[axis];
            if (b.lo[axis] - at).abs() < 0.5 * dx {
                side[axis][0] = Side::Mirror;
            }
            if (b.hi[axis] - at).abs() < 0.5 * dx {
                side[axis][1] = Side::Mirror;
            }
        }
        for p in &setup.periodic {
            if p.axis < D {
                side[p.axis] = [Side::Periodic; 2];
            }
        }
        let ghost_rows = std::array::from_fn(|a| {
            std::array::from_fn(|s| match side[a][s] {
                x if x.bounded() && side[a][1 - s].bounded() => image_rows(a),
                x if x.bounded() => image_rows(a).min(n[a]),
                _ => 0.0,
            })
        });
        let block = Block {
            n,
            side,
            ghost_rows,
        };
        let share = match radius {
            Some(r) => disc_share([lo[1], lo[2]], [hi[1], hi[2]], r, dx, !turned),
            None => 1.0,
        };
        let particles = share * block.sites();
        let ghosts = if turned {
            block.ghosts_turned()
        } else {
            block.ghosts_on_lattice(reach)
        };
        let bonds = share
            * bonds_of
                .iter()
                .map(|o| block.bonds(o, |a, s| block.with_ghosts(a, s)))
                .sum::<f64>();
        let real_bonds = share
            * bonds_of
                .iter()
                .map(|o| block.bonds(o, |a, s| block.real_only(a, s)))
                .sum::<f64>();
        c.particles += particles;
        c.ghosts += if share > 0.0 { ghosts } else { 0.0 };
        c.bonds += bonds;
        c.ghost_bonds += (bonds - real_bonds).max(0.0);
        let damage = setup
            .materials
            .get(b.material)
            .and_then(|m| m.damage.as_ref());
        if damage.and_then(DamageModel::facet_law).is_none() {
            // The layers whose particles' bonds reach across a contact face (their centres
            // within the reach), a share of the body's bonds each.
            let layers = (reach - 0.5).ceil().max(0.0);
            for &axis in &contact {
                c.slots += bonds * layers.min(n[axis]) / n[axis].max(1.0);
            }
        }
        if damage.and_then(DamageModel::facet_law).is_some() {
            c.faces += share * block.faces();
            c.crossings += share
                * bonds_of
                    .iter()
                    .zip(&crossed)
                    .flat_map(|(o, faces)| faces.iter().map(|f| block.crossings(o, f)))
                    .sum::<f64>();
            c.slots += bonds;
            c.saved_particles += particles;
        }
        // The pairs exist for every bond once any material has a bond damage law: each pair
        // of real particles once, each pair of a real particle and a ghost once.
        if bond_damage {
            c.pairs += bonds - real_bonds / 2.0;
        }
        if damage.and_then(DamageModel::plane_law).is_some() {
            c.saved_particles += particles;
        }
        if damage.and_then(DamageModel::embedded_law).is_some() {
            c.embedded += particles;
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_offsets_of_the_bonds_are_those_of_the_kernel_support() {
        assert_eq!(offsets::<1>(2.4).len(), 4);
        assert_eq!(offsets::<2>(2.4).len(), 20);
        assert_eq!(offsets::<3>(2.4).len(), 56);
    }

    #[test]
    fn a_line_of_sites_reaches_its_neighbours() {
        // 10 sites, offset +2: the last two have no neighbour beyond a free face, all have one
        // beyond a joined face, and one more with a single row of images.
        assert_eq!(reaching(10.0, 2, 0.0, 0.0), 8.0);
        assert_eq!(reaching(10.0, 2, 0.0, f64::INFINITY), 10.0);
        assert_eq!(reaching(10.0, 2, 0.0, 1.0), 9.0);
        assert_eq!(reaching(10.0, -2, 1.0, 0.0), 9.0);
        assert_eq!(reaching(1.0, 3, 0.0, 0.0), 0.0);
    }

    #[test]
    fn a_quarter_disc_holds_a_quarter_of_the_square_of_its_radius() {
        let share = disc_share([0.0, 0.0], [1.0, 1.0], 1.0, 1e-3, true);
        assert!(
            (share - std::f64::consts::FRAC_PI_4).abs() < 2e-3,
            "{share}"
        );
        let by_area = disc_share([0.0, 0.0], [1.0, 1.0], 1.0, 1e-9, true);
        assert!(
            (by_area - std::f64::consts::FRAC_PI_4).abs() < 1e-4,
            "{by_area}"
        );
    }
}

#[cfg(test)]
mod against_the_build {
    use super::*;
    use crate::case::{self, Prepared};
    use crate::cracks::FaceKind;
    use crate::simulation::Simulation;

    /// The counts of a built simulation, as [`Counts`] holds them.
    fn built<const D: usize>(s: &Simulation<D>) -> Counts {
        let state = crate::opening::Outputs {
            particles: s.particles(),
            topology: s.topology(),
            halo: s.halo(),
        };
        let (faces, crossings, slots) = s.damage().faces().map_or((0, 0, 0), |c| {
            let cohesive: Vec<usize> = (0..c.len())
                .filter(|&f| !c.embedded[f] && c.kind(f) != FaceKind::Contact)
                .collect();
            // The crossings of every cohesive face, as they are found when it nears its
            // strength.
            let crossings = cohesive
                .iter()
                .map(|&f| c.found_crossings(&state, f).len())
                .sum();
            (cohesive.len(), crossings, c.jumps.slots.len())
        });
        Counts {
            particles: s.len() as f64,
            ghosts: s.halo().ghosts().len() as f64,
            bonds: s.topology().bonds().len() as f64,
            faces: faces as f64,
            crossings: crossings as f64,
            slots: slots as f64,
            pairs: s.topology().pairs().i.len() as f64,
            layers: s.topology().lattice().layers as f64,
            ..Counts::default()
        }
    }

    /// Counts of the case `name` at `spacing` from its geometry and from its build.
    fn both(name: &str, sets: &[&str]) -> (Counts, Counts) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../cases")
            .join(name);
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let loaded = case::load(&path, &sets).unwrap();
        match case::build(&loaded).unwrap() {
            Prepared::One(p) => (p.memory.estimate.counts, built(&p.sim)),
            Prepared::Two(p) => (p.memory.estimate.counts, built(&p.sim)),
            Prepared::Three(p) => (p.memory.estimate.counts, built(&p.sim)),
        }
    }

    fn close(what: &str, counted: f64, built: f64, tolerance: f64) {
        let error = (counted - built).abs() / built.max(1.0);
        assert!(
            error <= tolerance,
            "{what}: counted {counted}, built {built} ({:.2} %)",
            100.0 * error
        );
    }

    #[test]
    fn the_counts_of_the_cases_are_those_of_their_builds() {
        // Exact on boxes of the unturned lattice; within a few per cent for a quarter disc only
        // six spacings in radius and for the turned lattice.
        for (name, sets, tolerance, ghosts) in [
            ("plate_impact_1d.toml", &[][..], 0.0, 0.0),
            ("plate_impact_1d_seed_literal.toml", &[], 0.0, 0.0),
            ("plate_impact_2d.toml", &[], 0.0, 0.0),
            ("plate_impact_3d.toml", &[], 0.0, 0.0),
            ("bench_column_3d.toml", &[], 0.0, 0.0),
            (
                "plate_impact_2d_plate.toml",
                &["discretisation.spacing=5e-4"],
                0.0,
                0.0,
            ),
            (
                "plate_impact_3d_disc.toml",
                &["discretisation.spacing=5e-4"],
                0.05,
                0.0,
            ),
            ("plate_impact_2d_turned.toml", &[], 0.02, 0.1),
        ] {
            let (counted, built) = both(name, sets);
            println!("{name}: counted {counted:?}\n  built {built:?}");
            close(name, counted.particles, built.particles, tolerance);
            close(name, counted.bonds, built.bonds, tolerance);
            close(name, counted.ghosts, built.ghosts, ghosts);
            close(name, counted.faces, built.faces, tolerance);
            close(name, counted.crossings, built.crossings, tolerance);
            // Built, only the particles beside contact faces have slots; the count bounds them.
            assert!(
                built.slots <= counted.slots * (1.0 + tolerance.max(0.07)),
                "{name}: {} built slots, {} counted",
                built.slots,
                counted.slots
            );
            close(name, counted.pairs, built.pairs, 0.0);
            close(name, counted.layers, built.layers, 0.0);
        }
    }
}
