//! The bonds that cross a face, found when the face first nears its strength rather than for
//! every face at set-up (docs/cracks.md, "The crossings built when a face nears its strength").
//!
//! A bond from site `s_i` to the site at lattice offset `o` crosses the faces `crossed_faces(o)`
//! (`faces`), each named by its lower cell relative to `s_i` and its axis. The *forward* map
//! takes a bond to the faces it crosses: the lower cell `c` at `s_i + cell`, the upper at
//! `c + e_a`, both of them particles (real or ghost); the face is that of `c`'s source, or,
//! where `c`'s mirror flips the face's axis, the face below the source (whose upper particle is
//! the source of the upper cell). Its crossing is `(k, i, direction x orientation x weight,
//! M_c)`. This is what the eager build did for every bond.
//!
//! The *inverse* finds the bonds of one face `f` (lower particle `p`, axis `a`): the lower cell
//! of any crossing of `f` is `p`, a ghost of `p`, or a ghost of the particle above `p` along
//! `a`; for each such cell `c` and each face of axis `a` that a bond offset `o` crosses, at
//! `cell` from the bond's first site, the owner sits at `s_c - cell` and its neighbour at
//! `s_c - cell + o`. The candidate bonds so found are a superset of the face's bonds, and each is
//! then put through the forward map, which keeps the crossings that land on `f`: so a face's
//! crossings are those of the eager build, entry for entry, in its order (by owner, then bond,
//! then the order of `crossed_faces`).

use super::faces::{crossed_faces, CrossedFace};
use super::{CrackGeometry, Crossing, Weights};
use crate::dim::Vector;
use crate::particles::Lattice;
use std::collections::HashMap;

/// What finds the crossings of a face after the set-up: the lattice sites of the particles,
/// the ghosts of each particle, and the faces that each bond offset of the case crosses (the
/// lattice itself comes with the geometry, `CrackGeometry::lattice`).
#[derive(Debug, Clone, Default)]
pub(super) struct Finder<const D: usize> {
    /// The particle (real or ghost) at each lattice site.
    index: HashMap<[i64; D], u32>,
    /// `(source, ghost)` of every ghost, ascending.
    images: Vec<(u32, u32)>,
    /// The signed weights the crossings name (`Weights`).
    weights: Weights,
    /// The real particles whose bonds may cross a face (`None`: all of them), as the eager build
    /// searched them (`near_faces`).
    near: Option<Vec<bool>>,
    /// The faces crossed by each bond offset of the case.
    offsets: HashMap<[i64; D], Vec<CrossedFace<D>>>,
    /// Of each axis `a`: the offsets `o` and the cells of the faces of axis `a` they cross.
    by_axis: Vec<Vec<([i64; D], [i64; D])>>,
}

/// Integer lattice coordinates of a site.
pub(super) fn site_of<const D: usize>(lattice: &Lattice<D>, x: &Vector<D>) -> [i64; D] {
    let u = lattice.rotation.transpose() * (x - lattice.origin) / lattice.spacing;
    std::array::from_fn(|a| (u[a] - 0.5).round() as i64)
}

impl<const D: usize> Finder<D> {
    /// The finder of the geometry `g` whose particles sit at the sites of `index`, with the
    /// bond offsets `offsets` and the real particles `near` whose bonds may cross a face.
    pub fn new(
        g: &CrackGeometry<'_, D>,
        index: HashMap<[i64; D], u32>,
        offsets: impl IntoIterator<Item = [i64; D]>,
        weights: Weights,
        near: Option<Vec<bool>>,
    ) -> Self {
        let mut images: Vec<(u32, u32)> = g
            .ghost_source
            .iter()
            .enumerate()
            .map(|(k, &s)| (s, (g.real + k) as u32))
            .collect();
        images.sort_unstable();
        let offsets: HashMap<[i64; D], Vec<CrossedFace<D>>> =
            offsets.into_iter().map(|o| (o, crossed_faces(o))).collect();
        let mut by_axis = vec![Vec::new(); D];
        for (o, faces) in &offsets {
            for cf in faces {
                by_axis[cf.axis].push((*o, cf.cell));
            }
        }
        for list in &mut by_axis {
            list.sort_unstable();
            list.dedup();
        }
        Finder {
            index,
            images,
            weights,
            near,
            offsets,
            by_axis,
        }
    }

    /// The forward map of bond `k` of real particle `i` (module docs): `emit(p, axis,
    /// crossing)` for each face it crosses, named by its lower real particle `p` and axis, in
    /// the order of `crossed_faces`, where `has_face(p, axis)` says there is such a face.
    pub fn forward(
        &self,
        g: &CrackGeometry<'_, D>,
        i: usize,
        k: usize,
        has_face: impl Fn(usize, usize) -> bool,
        mut emit: impl FnMut(usize, usize, Crossing),
    ) {
        let lattice = g.lattice;
        let j = g.bonds.neighbour[k] as usize;
        let Some(o) = lattice.offset_of(&(g.x0[j] - g.x0[i])) else {
            return;
        };
        let Some(list) = self.offsets.get(&o) else {
            return;
        };
        let source = |p: usize| {
            if p < g.real {
                p
            } else {
                g.ghost_source[p - g.real] as usize
            }
        };
        let mirror = |p: usize| {
            if p < g.real {
                Vector::<D>::repeat(1.0)
            } else {
                g.ghost_sign[p - g.real]
            }
        };
        let site_i = site_of(lattice, &g.x0[i]);
        for cf in list {
            let mut lo = site_i;
            for a in 0..D {
                lo[a] += cf.cell[a];
            }
            let mut hi = lo;
            hi[cf.axis] += 1;
            let (Some(&c), Some(&c_up)) = (self.index.get(&lo), self.index.get(&hi)) else {
                continue;
            };
            let m = mirror(c as usize);
            let (p, orientation) = if m[cf.axis] > 0.0 {
                (source(c as usize), 1.0)
            } else {
                // Mirrored along the face's axis: the real face lies below the source.
                let mut below = site_of(lattice, &g.x0[source(c as usize)]);
                below[cf.axis] -= 1;
                match self.index.get(&below) {
                    Some(&r) if (r as usize) < g.real && source(c_up as usize) == r as usize => {
                        (r as usize, -1.0)
                    }
                    _ => continue,
                }
            };
            if !has_face(p, cf.axis) {
                continue;
            }
            emit(
                p,
                cf.axis,
                Crossing::new(
                    k - g.bonds.offsets[i] as usize,
                    i as u32,
                    self.weights
                        .id(cf.direction as f64 * orientation * cf.weight),
                    &m,
                ),
            );
        }
    }

    /// Whether a bond of real particle `i` crosses a face (`has_face` as in
    /// [`Finder::forward`]).
    pub fn owns(
        &self,
        g: &CrackGeometry<'_, D>,
        i: usize,
        has_face: impl Fn(usize, usize) -> bool + Copy,
    ) -> bool {
        if self.near.as_ref().is_some_and(|n| !n[i]) {
            return false;
        }
        let mut any = false;
        for k in g.bonds.row(i) {
            self.forward(g, i, k, has_face, |_, _, _| any = true);
            if any {
                return true;
            }
        }
        false
    }

    /// The crossings of the face of lower real particle `p` and axis `a`, those of the eager
    /// build in its order (module docs).
    pub fn find(&self, g: &CrackGeometry<'_, D>, p: usize, a: usize) -> Vec<Crossing> {
        let lattice = g.lattice;
        let site_p = site_of(lattice, &g.x0[p]);
        let ghosts_of = |s: usize| {
            let from = self.images.partition_point(|&(q, _)| (q as usize) < s);
            self.images[from..]
                .iter()
                .take_while(move |&&(q, _)| q as usize == s)
                .map(|&(_, gh)| gh as usize)
        };
        let mut lower: Vec<usize> = vec![p];
        lower.extend(ghosts_of(p));
        let mut above = site_p;
        above[a] += 1;
        if let Some(&s) = self.index.get(&above) {
            if (s as usize) < g.real {
                lower.extend(ghosts_of(s as usize));
            }
        }
        let mut bonds: Vec<(u32, u32)> = Vec::new();
        for &c in &lower {
            let site_c = if c == p {
                site_p
            } else {
                site_of(lattice, &g.x0[c])
            };
            for (o, cell) in &self.by_axis[a] {
                let owner: [i64; D] = std::array::from_fn(|b| site_c[b] - cell[b]);
                let Some(&i) = self.index.get(&owner) else {
                    continue;
                };
                let i = i as usize;
                if i >= g.real || self.near.as_ref().is_some_and(|n| !n[i]) {
                    continue;
                }
                let end: [i64; D] = std::array::from_fn(|b| owner[b] + o[b]);
                let Some(&j) = self.index.get(&end) else {
                    continue;
                };
                for k in g.bonds.row(i) {
                    if g.bonds.neighbour[k] == j {
                        bonds.push((i as u32, k as u32));
                    }
                }
            }
        }
        bonds.sort_unstable();
        bonds.dedup();
        let mut out = Vec::new();
        for (i, k) in bonds {
            self.forward(
                g,
                i as usize,
                k as usize,
                |q, b| q == p && b == a,
                |_, _, x| out.push(x),
            );
        }
        out
    }
}

/// Steps between two releases of the crossings of the faces that have fallen back
/// (`Cracks::release_crossings`).
const RELEASE_EVERY: u32 = 32;

impl<const D: usize> super::Cracks<D> {
    /// Every [`RELEASE_EVERY`] steps, drops the crossings of the faces this rank owns that no
    /// step since the last release has tested near their strength and that keep no state of
    /// their own (a cohesive face, shut, never opened, without a direction, not cut and not
    /// evaluated), and packs the others' in place. Such a face is read again only once its
    /// first test passes, and its crossings are then found again, the same entries in the
    /// same order (docs/cracks.md, "The crack state released and packed"); so a run's results
    /// do not depend on when this runs.
    pub(super) fn release_crossings(&mut self) {
        self.since_release += 1;
        if self.since_release < RELEASE_EVERY {
            return;
        }
        self.since_release = 0;
        let zero = Vector::<D>::zeros();
        for f in self.owned_faces() {
            let quiet = !self.embedded[f]
                && !self.neared[f]
                && self.is_built(f)
                && matches!(self.kind(f), super::FaceKind::Cohesive { .. })
                && !self.cut[f]
                && !self.evaluated[f]
                && self.openings.get(f).opening == 0.0
                && self.openings.get(f).opening_old == 0.0
                && self.openings.get(f).damage_opening == 0.0
                && self.openings.get(f).direction == zero;
            if quiet {
                self.range[f] = super::UNBUILT;
            }
            self.neared[f] = false;
        }
        // The kept spans, moved down in the order they lie in (an empty one to the start).
        let mut kept: Vec<usize> = Vec::new();
        for f in 0..self.range.len() {
            let (a, b) = self.range[f];
            if (a, b) == super::UNBUILT {
                continue;
            }
            if a == b {
                self.range[f] = (0, 0);
            } else {
                kept.push(f);
            }
        }
        kept.sort_unstable_by_key(|&f| self.range[f].0);
        let mut end = 0u32;
        for f in kept {
            let (a, b) = self.range[f];
            self.crossings
                .copy_within(a as usize..b as usize, end as usize);
            self.range[f] = (end, end + b - a);
            end += b - a;
        }
        self.crossings.truncate(end as usize);
        self.crossings.shrink_to(end as usize + end as usize / 4);
        self.openings.release();
    }
}

#[cfg(test)]
mod tests {
    use crate::case::{self, Prepared};
    use crate::cracks::{Cracks, Crossing};
    use crate::opening::Outputs;
    use crate::simulation::Simulation;

    /// Every face's crossings found one face at a time against those of the eager build (every
    /// bond through the forward map, sorted by face, owner and bond): the same entries, in the
    /// same order, to the bit (cases with cohesive faces: with contact faces alone, every face
    /// is found at the set-up and the finder is dropped).
    fn check<const D: usize>(name: &str, s: &Simulation<D>) -> usize {
        let c = s.damage().faces().expect("a case with cell faces");
        let state = Outputs {
            particles: s.particles(),
            topology: s.topology(),
            halo: s.halo(),
        };
        let g = Cracks::<D>::geometry(state.particles, state.halo, state.topology);
        let faces = c.embedded.iter().filter(|&&e| !e).count();
        let keys = &c.keys()[..faces];
        let face_of = |p: usize, a: usize| keys.binary_search(&((p * D + a) as u64)).ok();
        let mut eager: Vec<(usize, Crossing)> = Vec::new();
        for i in 0..g.real {
            if c.finder.near.as_ref().is_some_and(|n| !n[i]) {
                continue;
            }
            for k in g.bonds.row(i) {
                c.finder.forward(
                    &g,
                    i,
                    k,
                    |p, a| face_of(p, a).is_some(),
                    |p, a, x| eager.push((face_of(p, a).unwrap(), x)),
                );
            }
        }
        eager.sort_by_key(|&(f, x)| (f, x.owner(), x.row_bond()));
        // The hull of the owners, found from both ends at the set-up, is the eager build's.
        let lo = eager.iter().map(|e| e.1.owner() as usize).min();
        let hi = eager.iter().map(|e| e.1.owner() as usize + 1).max();
        assert_eq!(
            c.particle_hull(),
            lo.zip(hi).map_or(0..0, |(a, b)| a..b),
            "{name}"
        );
        let mut at = 0;
        for f in 0..faces {
            let found = c.found_crossings(&state, f);
            let end = at + eager[at..].iter().take_while(|e| e.0 == f).count();
            let built: Vec<Crossing> = eager[at..end].iter().map(|e| e.1).collect();
            assert_eq!(found, built, "{name}: face {f}");
            at = end;
        }
        assert_eq!(at, eager.len());
        eager.len()
    }

    #[test]
    fn a_face_finds_the_crossings_of_the_eager_build() {
        let turned = crate::validation::cases::turned_2d_overrides(
            0.5f64.atan().to_degrees(),
            5.0 * 5f64.sqrt() * 2e-5,
        );
        let turned: Vec<&str> = turned.iter().map(String::as_str).collect();
        let cases: [(&str, &[&str]); 6] = [
            ("plate_impact_1d.toml", &["discretisation.spacing=2e-5"]),
            ("plate_impact_2d.toml", &[]),
            ("plate_impact_2d_turned.toml", &turned),
            (
                "plate_impact_3d_turned.toml",
                &[
                    "body.flyer.box.max=[0.0, 2.23606797749979e-04, 2.0e-05]",
                    "body.target.box.max=[5.0e-3, 2.23606797749979e-04, 2.0e-05]",
                    "body.window.box.max=[17.0e-3, 2.23606797749979e-04, 2.0e-05]",
                    "gauge.gauge.position=[5.0e-3, 1.1e-04, 1.0e-05]",
                    "gauge.interface_velocity.position=[5.0e-3, 1.1e-04, 1.0e-05]",
                ],
            ),
            (
                "plate_impact_3d_disc.toml",
                &["discretisation.spacing=5e-4"],
            ),
            ("plate_impact_3d.toml", &[]),
        ];
        for (name, sets) in cases {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../cases")
                .join(name);
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            let loaded = case::load(&path, &sets).unwrap();
            let n = match case::build(&loaded).unwrap() {
                Prepared::One(p) => check(name, &p.sim),
                Prepared::Two(p) => check(name, &p.sim),
                Prepared::Three(p) => check(name, &p.sim),
            };
            assert!(n > 0, "{name}: no crossings");
        }
    }
}
