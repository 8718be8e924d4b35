//! Cracks in any direction: Cochran-Banner openings on the faces of the lattice's cells
//! (docs/physics.md 3.8, the "facet openings" design; `docs/cracks.md` compares it with the others).
//!
//! **Faces.** Two face-adjacent lattice sites share a cell face `f` with normal `N_f` (a lattice
//! axis, in the case's frame). A face inside a body whose material has the facet variant of
//! Cochran-Banner damage is *cohesive*; a face between two bodies in contact is a *contact* face,
//! cut from the start. Each face carries an opening `delta_f >= 0` (m) along a direction `n_f`:
//! the jump of the displacement from its lower to its upper cell is `J_f = delta_f n_f`, and it
//! is not strain of the solid. A contact face's direction is the normal of the bodies'
//! interface; a cohesive face's is fixed when it starts to open, from the principal direction of
//! the largest principal stress of its two particles (oriented so that `n_f . N_f > 0`).
//!
//! **Kinematics.** The solid separation of a bond `k` (from `i` to `j`) subtracts the jumps of the
//! faces its reference segment crosses (`faces`, with weights where it passes an edge or a
//! corner):
//! ```text
//! s_k = x_j - x_i - J_k,    J_k = sum_f c_kf M_kf J_f
//! ```
//! with `c_kf` the signed weight and `M_kf` the mirror of the ghost region the face lies in
//! (the identity for real and periodic faces). Every bond that crosses a surface of faces that
//! share one jump subtracts it exactly once, so a staircase of faces opened by the same jump is
//! a flat crack to the solid, whatever the lattice's orientation.
//!
//! **Traction and law.** The force conjugate to `delta_f` is
//! `G_f = 1/2 sum_k c_kf (M_kf n_f) . f_k` over the directed bonds of the real particles (each
//! pair once from each side; `f_k` the pair stress force on `i`). Under a uniform stress with a
//! principal direction `n_f` it is `sigma_1 (n_f . N_f) dx^(D-1)`: the face's area projected on
//! the crack plane, so that the traction `T_f = G_f / (A_f n_f . N_f)` is `sigma_1` on every
//! face of a staircase and the criterion has no orientation bias (docs/physics.md 3.8 2(iii)). The
//! Cochran-Banner law holds `T_f <= sigma_s (1 - delta_f/D_c)`; the face is cut at `D_c` and
//! then carries compression only (it closes first); a contact face is cut from the start.
//!
//! **A unique step.** Faces that share particles couple, and the coupling is singular for some
//! patterns of openings (docs/physics.md 3.8 2(ii)), so the per-step problem with a softening law has
//! many solutions, and a sweep order would pick one. The opening law therefore carries a
//! viscous term that vanishes as `dt -> 0`:
//! ```text
//! T_f = sigma_s (1 - delta_f/D_c) + kappa sigma_s (delta_f - delta_f^n) / D_c   (opening)
//! ```
//! (`Numerics::opening_regularisation`, `kappa = 1.5` by default: an over-stress of 1.5 sigma_s
//! times the fraction of `D_c` opened in one step). With `kappa > 1` the law of a step is
//! increasing in `delta_f`, the problem of a step is strongly monotone and has one solution,
//! which the coupled Newton iteration of `return_map` converges to (projected Gauss-Seidel on
//! the linearised coupling, Anderson-accelerated across iterations). The active faces fall
//! into independent clusters, faces coupled through a particle of their stencils (`clusters`):
//! each cluster is solved on its own, to its own tolerance (a face whose Newton correction is
//! within it keeps its opening, and its particles are restressed only for the faces that
//! move), the clusters at once on the threads, each in face order, so that the result depends
//! on no thread or rank count.
//!
//! **One opening per band.** Two faces stacked along a crack's normal within the bonds' reach
//! are crossed by nearly the same bonds, so the kinematics cannot tell their openings apart;
//! left free, a crack's opening spreads over two or three of them, each has to reach `D_c` by
//! itself, and the crack is that much tougher than the law (docs/cracks.md measures it in 1D: a
//! cut 0.03 us late and a crack too many). A face therefore starts to open only where the crack
//! plane of the nearest open or cut cohesive face within its band separates the face's two
//! sites, and so do those of the other cracks there (`band`): the crack that opens first
//! decides the staircase its neighbours may open on, so that a staircase on a turned lattice is
//! picked as a whole, and a crack tip that opens its faces one at a time follows its own line
//! (each face's plane through the point of the last one's next to it) as it turns. In 1D this is
//! the band of a lattice line.
//!
//! **The comb's share.** In a spall zone the band leaves a comb of open faces, each
//! `W + dx/2` from the next, and each carries the opening of the lattice faces around it that the
//! band keeps shut. Its law therefore softens with its own share of the opening, the damage
//! opening `omega_f`, not with all of it: while it stands for `m_f` lattice faces
//! (`band::Band::shares`, from how fast its comb neighbours open against it),
//! ```text
//! T_f <= sigma_s (1 - omega_f/D_c),   d omega_f = d delta_f / m_f   (opening),
//! omega_f = omega_f^n delta_f / delta_f^n   (closing)
//! ```
//! and the face is cut when `omega_f = D_c`. While a comb opens alike its faces soften as the
//! lattice faces of a per-cell law would; as the opening localises its neighbours slow down,
//! `m_f` falls to 1 and the face softens with all of its opening, as before. `m_f` is taken from
//! the last step's openings, so the problem of a step stays as unique as without it. Without the
//! share a comb face softened four times as fast as its stretch of the zone, and the piece
//! between two cuts broke again (docs/cracks.md, "The comb's share").
//!
//! **Energy.** The opening work `1/2 (G_f^n + G_f^(n+1)) d delta_f` goes to heat in the
//! particles whose bonds cross the face, in proportion to their weight in `G_f`.
//!
//! The step reaches the faces through the interface of every model of what opens between
//! particles (`opening`, implemented in `model`); the stress and force stages read the jumps of
//! the bonds through [`Jumps`] (`bond_state`).

mod anderson;
mod band;
mod clusters;
mod crossings;
mod embedded;
mod faces;
mod law;
mod model;
mod notch;
mod openings;
mod ranks;
mod return_map;

pub use clusters::ClusterCounts;
pub use faces::{crossed_faces, CrossedFace};
pub use model::{CRACK_SLOTS, FACE_ARRAYS, FACE_KEYS, SLOT_INDEX, SLOT_NEIGHBOURS, SLOT_START};
pub use notch::{Notch, ANGLE_WINDOW};

use crate::bond_state::{Jumps, RowJumps, Slot};
use crate::bonds::Bonds;
use crate::dim::{Tensor3, Vector};
use crate::halo::Period;
use crate::particles::Lattice;
use band::Band;
use crossings::{site_of, Finder};
pub use openings::FaceOpening;
use openings::Openings;
use rayon::prelude::*;
use std::collections::HashMap;

/// Smallest `n_f . N_f` of a face that opens along `n_f`: a face nearly parallel to the crack
/// plane has almost no projected area (and an ill-defined traction), and does not open. A crack
/// within about 6 degrees of a lattice plane therefore runs on that plane.
const MIN_PROJECTION: f64 = 0.1;

/// The range of a face whose crossings have not been found yet.
const UNBUILT: (u32, u32) = (u32::MAX, u32::MAX);

/// What a face does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaceKind {
    /// Between two bodies in contact: cut from the start.
    Contact,
    /// Cut by a notch (`notch`): cut from the start, as a contact face, and reported as a cut
    /// face (damage 1, cut at t = 0).
    Notch,
    /// Inside a body with the facet variant of Cochran-Banner damage.
    Cohesive {
        /// Spall strength `sigma_s` (Pa).
        spall_strength: f64,
        /// Critical opening `D_c` (m).
        critical_opening: f64,
    },
}

impl FaceKind {
    /// Whether a face of this kind is cut from the start (a contact or a notch face).
    pub fn cut_from_start(&self) -> bool {
        matches!(self, FaceKind::Contact | FaceKind::Notch)
    }
}

/// A bond that crosses a face (8 bytes: the owner and the axes its mirror flips share one
/// word; the bond is named by its place in its owner's row, `Cracks::bond_of`, and its signed
/// weight by its place among the case's weights, [`Weights`]; its slot in [`Jumps::slots`]
/// follows from the owner's row, `Cracks::slot_of`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// The particle that owns the bond's row (the low [`OWNER_BITS`] bits) and the axes along
    /// which the mirror `M_kf` flips (bit `OWNER_BITS + a` for axis `a`).
    owner_flips: u32,
    /// The directed bond's place in its owner's row of the CSR.
    row_bond: u16,
    /// The signed weight `c_kf`, as its index in the case's [`Weights`].
    weight: u16,
}

/// The signed weights `c_kf` a case's crossings can take, ascending and each once: `+-w` of
/// every face a bond offset of the case crosses (`crossed_faces`: 1, or the sums of `1/n!` where
/// a segment passes an edge or a corner) and the `+-1/2` and `+-1` of the embedded cracks. A
/// [`Crossing`] names its weight by its index here, so that it holds the value to the bit in two
/// bytes.
#[derive(Debug, Clone, Default)]
pub struct Weights(Vec<f64>);

impl Weights {
    /// The weights of the crossings of bonds at the lattice offsets `offsets`.
    pub fn of<const D: usize>(offsets: impl IntoIterator<Item = [i64; D]>) -> Self {
        let mut all = vec![-1.0, -0.5, 0.5, 1.0];
        for o in offsets {
            for cf in crossed_faces(o) {
                all.extend([-cf.weight, cf.weight]);
            }
        }
        all.sort_by(f64::total_cmp);
        all.dedup_by(|a, b| a.to_bits() == b.to_bits());
        assert!(
            all.len() <= usize::from(u16::MAX),
            "{} distinct crossing weights exceed what a crossing can name",
            all.len()
        );
        Weights(all)
    }

    /// The index of weight `c` (one of these).
    pub fn id(&self, c: f64) -> u16 {
        let id = self
            .0
            .binary_search_by(|w| w.total_cmp(&c))
            .unwrap_or_else(|_| panic!("a crossing weight {c} outside the case's weights"));
        id as u16
    }

    /// The weight of index `id`.
    #[inline]
    pub fn value(&self, id: u16) -> f64 {
        self.0[usize::from(id)]
    }
}

/// The bits of [`Crossing`]'s word that hold its owner: a rank holds fewer than `2^29`
/// particle slots (about 540 million, far beyond what one machine's memory takes).
const OWNER_BITS: u32 = 29;

impl Crossing {
    /// The crossing of the bond at place `row_bond` in the row of `owner`, with the weight of
    /// index `weight` ([`Weights::id`]) and the mirror `mirror` (diagonal signs, each `+1` or
    /// `-1`).
    pub fn new<const D: usize>(
        row_bond: usize,
        owner: u32,
        weight: u16,
        mirror: &Vector<D>,
    ) -> Self {
        assert!(
            owner < 1 << OWNER_BITS,
            "particle {owner} is beyond the 2^{OWNER_BITS} slots a rank's crossings can name"
        );
        let row_bond = u16::try_from(row_bond).unwrap_or_else(|_| {
            panic!(
                "bond {row_bond} of particle {owner}: a crossing names at most 65536 bonds a row"
            )
        });
        let flips = (0..D)
            .filter(|&a| mirror[a] < 0.0)
            .fold(0u32, |m, a| m | (1 << (OWNER_BITS as usize + a)));
        Crossing {
            owner_flips: owner | flips,
            row_bond,
            weight,
        }
    }

    /// The bond's place in its owner's row.
    #[inline]
    pub fn row_bond(&self) -> u32 {
        u32::from(self.row_bond)
    }

    /// The particle that owns the bond's row.
    #[inline]
    pub fn owner(&self) -> u32 {
        self.owner_flips & ((1 << OWNER_BITS) - 1)
    }

    /// Mirror `M_kf` (diagonal signs).
    #[inline]
    pub fn mirror<const D: usize>(&self) -> Vector<D> {
        Vector::<D>::from_fn(|a, _| {
            if self.owner_flips & (1 << (OWNER_BITS as usize + a)) != 0 {
                -1.0
            } else {
                1.0
            }
        })
    }
}

/// The input of [`Cracks::build`].
pub struct CrackGeometry<'a, const D: usize> {
    /// The lattice.
    pub lattice: &'a Lattice<D>,
    /// Reference positions, real particles then ghosts.
    pub x0: &'a [Vector<D>],
    /// Number of real particles.
    pub real: usize,
    /// Source of each ghost.
    pub ghost_source: &'a [u32],
    /// Mirror (diagonal signs) of each ghost.
    pub ghost_sign: &'a [Vector<D>],
    /// The bonds (rows of the real particles).
    pub bonds: &'a Bonds,
    /// The periodic axes.
    pub periods: &'a [Period],
}

/// The faces of a simulation and their state.
#[derive(Debug, Clone, Default)]
pub struct Cracks<const D: usize> {
    /// The kinds of the case's faces, each once (`kind_index` names them).
    kinds: Vec<FaceKind>,
    /// The kind of each face, its place in `kinds`.
    kind_index: Vec<u16>,
    /// Lower and upper particle of each face (the upper may be a ghost).
    pub sides: Vec<[u32; 2]>,
    /// The lattice's axes in the case's frame: the normal `N_f` of a face normal to axis `a`,
    /// from its lower to its upper cell (`Cracks::normal`).
    axes: Vec<Vector<D>>,
    /// The state of the faces that have left their rest: their opening directions, crack
    /// planes, openings, damage openings (the face's own share of its opening, which its
    /// Cochran-Banner law softens with and which cuts it at `D_c`: the opening itself where the
    /// face stands for itself alone, see "The comb's share" in the module docs), increments,
    /// tractions and cut times (`openings`).
    openings: Openings<D>,
    /// The key of each face, `global lower particle x D + axis` (the embedded cracks after the
    /// faces): ascending, the global face order (`ranks`).
    key: Vec<u64>,
    /// Over several ranks, this rank's part of the faces (`ranks`).
    ranks: Option<ranks::FaceRanks>,
    /// The face this rank holds of each active face of the last step, in the global order
    /// (`None` where it holds none).
    last_active: Vec<Option<u32>>,
    /// Cohesive faces cut by damage.
    pub cut: Vec<bool>,
    /// Crossings of each face: `crossings[range[f].0..range[f].1]`, by owner; [`UNBUILT`]
    /// while a face's crossings have not been found (`crossings`: they are found when the
    /// face first nears its strength).
    range: Vec<(u32, u32)>,
    crossings: Vec<Crossing>,
    /// The signed weights the crossings name.
    weights: Weights,
    /// What finds the crossings of a face when they are first needed (`crossings`).
    finder: Finder<D>,
    /// Whether each face passed the first test of its step (its particles' stress) since the
    /// crossings were last released, and the steps since then (`Cracks::release_crossings`).
    neared: Vec<bool>,
    since_release: u32,
    /// The jumps of the bonds.
    pub jumps: Jumps<D>,
    /// The bond rows of the real particles (`Bonds::offsets`), to place a row of slots.
    rows: Vec<u32>,
    /// The real particles that own a crossing, as the hull of their indices.
    owners: std::ops::Range<usize>,
    /// Area `dx^(D-1)` of a face.
    area: f64,
    /// `kappa` of the opening law.
    regularisation: f64,
    /// Whether each face was evaluated in the last step (its `traction` is current).
    evaluated: Vec<bool>,
    /// Which entities are embedded cracks of particles (the comparison design, see
    /// `Cracks::embed`) rather than cell faces.
    pub embedded: Vec<bool>,
    /// Reference positions (real and ghosts), ghost sources and mirrors, for the crossings of an
    /// embedded crack (empty without embedded cracks).
    geometry: (Vec<Vector<D>>, Vec<u32>, Vec<Vector<D>>),
    /// Spacing (m).
    spacing: f64,
    /// The band rule of the faces' initiation (`band`).
    band: Band<D>,
    /// What the clusters' Newton iterations did on this rank since the run (or its restart)
    /// began: the clusters whose first face it owns.
    solves: ClusterCounts,
    /// The notches of the case (`[[crack]]`), where the cracks that run from their tips start
    /// (`crate::output::crack_tips`).
    notches: Vec<Notch<D>>,
}

/// The real particles whose bonds may cross one of the faces with the sides `sides`, or `None`
/// where the faces are in most cells (then every particle's bonds are searched). A bond from
/// `i` crosses a face where it passes between two cells `c`, `c_up` of particles (real or
/// ghost) whose sources are the face's sides; `c` lies within `reach` lattice steps of `i` on
/// every axis: on a grid of cells at least that wide, in the cell of `i` or one beside it. The
/// cells are marked from every particle whose source is a side, ghosts included, so that a bond
/// through a periodic or mirror image of a face is found. Where the faces lie on a few planes
/// (the contact faces between bodies), the bonds of the other particles are not searched at
/// all.
fn near_faces<const D: usize>(
    lattice: &Lattice<D>,
    g: &CrackGeometry<'_, D>,
    sides: &[[u32; 2]],
    reach: i64,
) -> Option<Vec<bool>> {
    if 2 * sides.len() >= g.real {
        return None;
    }
    let width = (reach as f64 + 2.0) * lattice.spacing * (D as f64).sqrt();
    let cell =
        |x: &Vector<D>| -> [i64; D] { std::array::from_fn(|a| (x[a] / width).floor() as i64) };
    let source = |k: usize| {
        if k < g.real {
            k
        } else {
            g.ghost_source[k - g.real] as usize
        }
    };
    let mut side = vec![false; g.real];
    for &[p, q] in sides {
        side[p as usize] = true;
        side[source(q as usize)] = true;
    }
    let occupied: std::collections::HashSet<[i64; D]> = (0..g.x0.len())
        .filter(|&k| side[source(k)])
        .map(|k| cell(&g.x0[k]))
        .collect();
    let neighbours = 3usize.pow(D as u32);
    Some(
        (0..g.real)
            .map(|i| {
                let c = cell(&g.x0[i]);
                (0..neighbours).any(|m| {
                    let mut rest = m;
                    let around: [i64; D] = std::array::from_fn(|a| {
                        let d = (rest % 3) as i64 - 1;
                        rest /= 3;
                        c[a] + d
                    });
                    occupied.contains(&around)
                })
            })
            .collect(),
    )
}

/// The largest principal stress of the in-plane block of `sigma` and its direction.
fn principal<const D: usize>(sigma: &Tensor3) -> (f64, Vector<D>) {
    let mut m = Tensor3::zeros();
    for r in 0..D {
        for c in 0..D {
            m[(r, c)] = sigma[(r, c)];
        }
    }
    let eig = m.symmetric_eigen();
    let mut best = 0;
    for k in 1..3 {
        if eig.eigenvalues[k] > eig.eigenvalues[best] {
            best = k;
        }
    }
    let v = eig.eigenvectors.column(best);
    let n = Vector::<D>::from_fn(|a, _| v[a]);
    let norm = n.norm();
    if norm > 0.0 {
        (eig.eigenvalues[best], n / norm)
    } else {
        (f64::NEG_INFINITY, n)
    }
}

/// An upper bound of the largest eigenvalue of a symmetric tensor (Gershgorin).
fn bound(sigma: &Tensor3) -> f64 {
    (0..3)
        .map(|r| {
            sigma[(r, r)]
                + (0..3)
                    .filter(|&c| c != r)
                    .map(|c| sigma[(r, c)].abs())
                    .sum::<f64>()
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

impl<const D: usize> Cracks<D> {
    /// Finds the faces and the bonds that cross them. `kind_of(p, q, u)` says what the face
    /// between the real particle `p` (lower cell) and the particle `u` (upper cell, real or
    /// ghost) whose source is the real particle `q` is, with the direction of a contact or
    /// notch face; faces it returns `None` for never open.
    pub fn build(
        g: &CrackGeometry<D>,
        regularisation: f64,
        kind_of: impl Fn(usize, usize, usize) -> Option<(FaceKind, Option<Vector<D>>)>,
        embedded_of: impl Fn(usize) -> Option<FaceKind>,
    ) -> Self {
        let lattice = g.lattice;
        let mut cracks = Cracks {
            area: lattice.spacing.powi(D as i32 - 1),
            regularisation,
            spacing: lattice.spacing,
            axes: (0..D)
                .map(|a| lattice.rotation.column(a).into_owned())
                .collect(),
            ..Default::default()
        };
        // The directions of the contact and notch faces.
        let mut directions = Vec::new();
        let n = g.x0.len();
        let sites: Vec<[i64; D]> = g.x0.iter().map(|x| site_of(lattice, x)).collect();
        let index: HashMap<[i64; D], u32> = sites
            .iter()
            .enumerate()
            .map(|(i, &s)| (s, i as u32))
            .collect();
        let source = |p: usize| {
            if p < g.real {
                p
            } else {
                g.ghost_source[p - g.real] as usize
            }
        };
        // The faces: one per real lower particle and axis.
        for p in 0..g.real {
            for a in 0..D {
                let mut up = sites[p];
                up[a] += 1;
                let Some(&q) = index.get(&up) else { continue };
                let Some((kind, contact)) = kind_of(p, source(q as usize), q as usize) else {
                    continue;
                };
                let normal = cracks.axes[a];
                let direction = match contact {
                    Some(d) => {
                        let d = d * d.dot(&normal).signum();
                        if d.dot(&normal) < MIN_PROJECTION {
                            continue;
                        }
                        d
                    }
                    None => Vector::<D>::zeros(),
                };
                cracks.key.push((p * D + a) as u64);
                cracks.push_kind(kind);
                cracks.sides.push([p as u32, q]);
                if direction != Vector::<D>::zeros() {
                    directions.push((cracks.sides.len() - 1, direction));
                }
            }
        }
        let faces = cracks.sides.len();
        // The band (see `band`): its reach is that of the bonds, in lattice steps.
        let reach = (0..g.real)
            .flat_map(|i| g.bonds.row(i).map(move |k| (i, k)))
            .filter_map(|(i, k)| {
                lattice.offset_of(&(g.x0[g.bonds.neighbour[k] as usize] - g.x0[i]))
            })
            .flat_map(|o| o.into_iter().map(i64::abs))
            .max()
            .unwrap_or(0);
        let centre = cracks
            .sides
            .iter()
            .map(|&[p, q]| (g.x0[p as usize] + g.x0[q as usize]) * 0.5)
            .collect();
        let periods = g.periods.iter().map(|p| (p.axis, p.length)).collect();
        cracks.band = Band::new(centre, periods, lattice.spacing, reach);
        // The embedded cracks of the particles (no crossings until they start to open).
        let mut any_embedded = false;
        for p in 0..g.real {
            if let Some(kind) = embedded_of(p) {
                any_embedded = true;
                cracks.key.push((g.real * D + p) as u64);
                cracks.push_kind(kind);
                cracks.sides.push([p as u32, p as u32]);
            }
        }
        let entities = cracks.sides.len();
        cracks.embedded = (0..entities).map(|e| e >= faces).collect();
        cracks.openings = Openings::new(entities);
        for (f, d) in directions {
            cracks.openings.get_mut(f).direction = d;
        }
        cracks.cut = vec![false; entities];
        cracks.evaluated = vec![false; entities];
        cracks.neared = vec![false; entities];
        if entities == 0 {
            return cracks;
        }
        if any_embedded {
            cracks.geometry = (
                g.x0.to_vec(),
                g.ghost_source.to_vec(),
                g.ghost_sign.to_vec(),
            );
        }
        // The crossings are found when a face first nears its strength (`crossings`), those of
        // the contact faces now: they are cut from the start.
        type Offsets<const D: usize> = std::collections::BTreeSet<[i64; D]>;
        let offsets: Offsets<D> = (0..g.real)
            .into_par_iter()
            .fold(Offsets::new, |mut set, i| {
                set.extend(g.bonds.row(i).filter_map(|k| {
                    lattice.offset_of(&(g.x0[g.bonds.neighbour[k] as usize] - g.x0[i]))
                }));
                set
            })
            .reduce(Offsets::new, |mut a, b| {
                a.extend(b);
                a
            });
        let near = near_faces(lattice, g, &cracks.sides[..faces], reach);
        cracks.weights = Weights::of(offsets.iter().copied());
        cracks.finder = Finder::new(g, index, offsets, cracks.weights.clone(), near);
        cracks.range = vec![UNBUILT; faces];
        cracks
            .range
            .extend(std::iter::repeat_n((0, 0), entities - faces));
        let contact: Vec<usize> = (0..faces)
            .filter(|&f| cracks.kind(f).cut_from_start())
            .collect();
        for &f in &contact {
            if cracks.kind(f) == FaceKind::Notch {
                cracks.openings.get_mut(f).cut_time = 0.0;
            }
        }
        cracks.build_crossings(g, &contact);
        // The bonds that need slots from the start: those of the contact faces' crossings,
        // and, with embedded cracks, every bond of the particles within a bond of one.
        let mut has = vec![false; g.real];
        for &f in &contact {
            for x in cracks.crossings(f) {
                has[x.owner() as usize] = true;
            }
        }
        let mut beside_embedded = vec![false; g.real];
        if any_embedded {
            for i in 0..g.real {
                if embedded_of(i).is_some()
                    || g.bonds
                        .row(i)
                        .any(|k| embedded_of(source(g.bonds.neighbour[k] as usize)).is_some())
                {
                    has[i] = true;
                    beside_embedded[i] = true;
                }
            }
        }
        // The hull of the particles that own a crossing of any face: the first and the last
        // (the forward map of their bonds, `crossings`).
        let keys = &cracks.key[..faces];
        let has_face = |p: usize, a: usize| keys.binary_search(&((p * D + a) as u64)).is_ok();
        let owner = |i: &usize| has[*i] || cracks.finder.owns(g, *i, has_face);
        let lo = (0..g.real).into_par_iter().find_first(owner);
        let hi = (0..g.real).into_par_iter().find_last(owner);
        cracks.owners = match (lo, hi) {
            (Some(a), Some(b)) => a..b + 1,
            _ => 0..0,
        };
        cracks.rows = g.bonds.offsets[..=g.real].to_vec();
        cracks.jumps = Jumps {
            start: vec![u32::MAX; n],
            index: Vec::new(),
            slots: Vec::new(),
        };
        for &f in &contact {
            cracks.ensure_slots(f);
        }
        for i in (0..g.real).filter(|&i| beside_embedded[i]) {
            for k in cracks.rows[i]..cracks.rows[i + 1] {
                cracks.add_slot(i, k);
            }
        }
        cracks.refresh_cut_flags();
        if contact.len() == faces {
            // Every face was found now: nothing is left to find.
            cracks.finder = Finder::default();
        }
        cracks
    }

    /// Keeps the notches of the case, where the cracks that run from their tips start.
    pub fn set_notches(&mut self, notches: Vec<Notch<D>>) {
        self.notches = notches;
    }

    /// The notches of the case, in case-file order.
    pub fn notches(&self) -> &[Notch<D>] {
        &self.notches
    }

    /// The cohesive faces this rank owns that damage cut, as `D + 1` words each: the reference
    /// centre of the face (m) and its cut time (s).
    pub fn cut_face_words(&self, x0: &[Vector<D>]) -> Vec<f64> {
        let mut out = Vec::new();
        for f in self.owned_faces() {
            if self.embedded[f] || !self.cut[f] {
                continue;
            }
            let [p, q] = self.sides[f];
            let centre = (x0[p as usize] + x0[q as usize]) * 0.5;
            out.extend(centre.iter());
            out.push(self.openings.get(f).cut_time);
        }
        out
    }

    /// Whether the crossings of face `f` have been found.
    pub fn is_built(&self, f: usize) -> bool {
        self.range[f] != UNBUILT
    }

    /// Finds the crossings of the lattice faces `faces` that have none yet (`crossings`), on
    /// every thread, and appends them in the order of `faces`; over several ranks, marks the
    /// faces whose crossings reach a particle another rank holds.
    pub(super) fn build_crossings(&mut self, g: &CrackGeometry<'_, D>, faces: &[usize]) {
        let finder = &self.finder;
        let (sides, key, range) = (&self.sides, &self.key, &self.range);
        let found: Vec<(usize, Vec<Crossing>)> = faces
            .par_iter()
            .filter(|&&f| range[f] == UNBUILT)
            .map(|&f| {
                let axis = (key[f] % D as u64) as usize;
                (f, finder.find(g, sides[f][0] as usize, axis))
            })
            .collect();
        // Grown by an eighth rather than doubled: between two releases the list may grow on
        // many steps, and a doubled vector held up to twice what it used at the run's peak.
        let need: usize = found.iter().map(|(_, list)| list.len()).sum();
        let len = self.crossings.len();
        if self.crossings.capacity() < len + need {
            self.crossings.reserve_exact(need.max(len / 8));
        }
        for (f, list) in found {
            if let Some(r) = self.ranks.as_mut() {
                r.boundary[f] = list.iter().any(|x| r.is_shared(x.owner() as usize));
            }
            let begin = self.crossings.len() as u32;
            self.crossings.extend(list);
            self.range[f] = (begin, self.crossings.len() as u32);
        }
    }

    /// The crossings of lattice face `f` as `Cracks::build_crossings` finds them, without
    /// keeping them (for the counts of the memory estimate and their tests).
    pub fn found_crossings(
        &self,
        state: &crate::opening::Outputs<'_, D>,
        f: usize,
    ) -> Vec<Crossing> {
        let g = Self::geometry(state.particles, state.halo, state.topology);
        let axis = (self.key[f] % D as u64) as usize;
        self.finder.find(&g, self.sides[f][0] as usize, axis)
    }

    /// After a restart: the crossings of the faces that had started to open, were cut or had
    /// their traction evaluated (the others are found when they near their strength, as in the
    /// run that wrote the checkpoint).
    pub(crate) fn restore_crossings(&mut self, state: &crate::opening::Outputs<'_, D>) {
        let faces: Vec<usize> = (0..self.len())
            .filter(|&f| !self.embedded[f] && !self.is_built(f))
            .filter(|&f| {
                self.openings.get(f).opening != 0.0
                    || self.cut[f]
                    || self.evaluated[f]
                    || self.openings.get(f).direction != Vector::<D>::zeros()
            })
            .collect();
        let g = Self::geometry(state.particles, state.halo, state.topology);
        self.build_crossings(&g, &faces);
    }

    /// The geometry of the simulation's particles, halo and topology, for the crossings found
    /// after the set-up (`build_crossings`).
    fn geometry<'a>(
        particles: &'a crate::particles::Particles<D>,
        halo: &'a crate::halo::Halo<D>,
        topology: &'a crate::topology::Topology<D>,
    ) -> CrackGeometry<'a, D> {
        let ghosts = halo.ghosts();
        CrackGeometry {
            lattice: topology.lattice(),
            x0: &particles.reference.x0,
            real: halo.real(),
            ghost_source: &ghosts.source,
            ghost_sign: &ghosts.sign,
            bonds: topology.bonds(),
            periods: &[],
        }
    }

    /// Gives bond `k` (its index in the bonds' CSR) of real particle `i` its slot (no jump
    /// yet), where it has none, and `i` its row of slot indices, where it has none.
    fn add_slot(&mut self, i: usize, k: u32) {
        let jumps = &mut self.jumps;
        if jumps.start[i] == u32::MAX {
            let len = (self.rows[i + 1] - self.rows[i]) as usize;
            jumps.start[i] = jumps.index.len() as u32;
            jumps.index.extend(std::iter::repeat_n(u32::MAX, len));
        }
        let at = (jumps.start[i] + k - self.rows[i]) as usize;
        if jumps.index[at] == u32::MAX {
            jumps.index[at] = jumps.slots.len() as u32;
            jumps.slots.push(Slot::default());
        }
    }

    /// Gives the bonds of face `f`'s crossings their slots, in the order of the crossings (so
    /// that the layout depends on no thread count), before the face opens.
    pub(super) fn ensure_slots(&mut self, f: usize) {
        for c in self.span(f) {
            let x = self.crossings[c];
            self.add_slot(x.owner() as usize, self.bond_of(&x) as u32);
        }
    }

    /// The slot of crossing `x` in [`Jumps::slots`] (its bond has a slot).
    #[inline]
    fn slot_of(&self, x: &Crossing) -> usize {
        let o = x.owner() as usize;
        self.jumps.index[(self.jumps.start[o] + x.row_bond()) as usize] as usize
    }

    /// The directed bond of crossing `x` (its index in the bonds' CSR).
    #[inline]
    pub fn bond_of(&self, x: &Crossing) -> usize {
        (self.rows[x.owner() as usize] + x.row_bond()) as usize
    }

    /// The signed weight `c_kf` of crossing `x`.
    #[inline]
    pub fn coef_of(&self, x: &Crossing) -> f64 {
        self.weights.value(x.weight)
    }

    /// The key of each face, `global lower particle x D + axis` (the embedded cracks after the
    /// faces), ascending.
    pub fn keys(&self) -> &[u64] {
        &self.key
    }

    /// Number of faces (this rank's, over several ranks).
    pub fn len(&self) -> usize {
        self.sides.len()
    }

    /// What the Newton iterations of the clusters whose first face this rank owns did since
    /// the run (or its restart) began.
    pub fn cluster_counts(&self) -> ClusterCounts {
        self.solves
    }

    /// Whether there are no faces (on any rank: a rank without faces of its own still takes
    /// part in the return map of the others).
    pub fn is_empty(&self) -> bool {
        self.sides.is_empty() && self.ranks.is_none()
    }

    /// The crossings of face `f` (found before they are read: a face is read only once it
    /// has neared its strength, docs/cracks.md).
    pub fn crossings(&self, f: usize) -> &[Crossing] {
        &self.crossings[self.span(f)]
    }

    /// Where the crossings of face `f` lie in `crossings`.
    #[inline]
    fn span(&self, f: usize) -> std::ops::Range<usize> {
        let (a, b) = self.range[f];
        assert!(
            (a, b) != UNBUILT,
            "face {f}: its crossings are read before they were found"
        );
        a as usize..b as usize
    }

    /// The real particles that own a crossing of a face (those a face's return map may update
    /// again), as the hull of their indices (`0..0` without).
    pub fn particle_hull(&self) -> std::ops::Range<usize> {
        self.owners.clone()
    }

    /// Whether face `f` is cut (carries no tension): a contact or notch face, or a cut
    /// cohesive face.
    pub fn is_cut(&self, f: usize) -> bool {
        self.cut[f] || self.kind(f).cut_from_start()
    }

    /// Damage of face `f` in [0, 1]: `omega/D_c` of a cohesive face, 1 once cut (0 for contact,
    /// 1 for a notch).
    pub fn damage(&self, f: usize) -> f64 {
        match self.kind(f) {
            FaceKind::Contact => 0.0,
            FaceKind::Notch => 1.0,
            FaceKind::Cohesive {
                critical_opening, ..
            } => {
                if self.cut[f] {
                    1.0
                } else if critical_opening > 0.0 {
                    (self.openings.get(f).damage_opening / critical_opening).min(1.0)
                } else {
                    0.0
                }
            }
        }
    }

    /// Keeps the openings of the start of the step, and how much each face opened in the last
    /// (a face at rest stays at rest).
    pub fn begin_step(&mut self) {
        for s in self.openings.held_mut() {
            s.increment = (s.opening - s.opening_old).max(0.0);
            s.opening_old = s.opening;
            s.damage_opening_old = s.damage_opening;
        }
    }

    /// The kind of face `f`.
    #[inline]
    pub fn kind(&self, f: usize) -> FaceKind {
        self.kinds[self.kind_index[f] as usize]
    }

    /// Adds the kind of the next face.
    fn push_kind(&mut self, kind: FaceKind) {
        let at = match self.kinds.iter().position(|k| *k == kind) {
            Some(at) => at,
            None => {
                self.kinds.push(kind);
                self.kinds.len() - 1
            }
        };
        let at = u16::try_from(at).expect("at most 65,536 kinds of faces in a case");
        self.kind_index.push(at);
    }

    /// The normal `N_f` of face `f`, from its lower to its upper cell, in the case's frame: its
    /// lattice axis (an embedded crack's is its direction, zero until it starts).
    #[inline]
    pub fn normal(&self, f: usize) -> Vector<D> {
        if self.embedded[f] {
            self.openings.get(f).direction
        } else {
            self.axes[(self.key[f] % D as u64) as usize]
        }
    }

    /// The opening `delta_f` of face `f` (m).
    pub fn opening(&self, f: usize) -> f64 {
        self.openings.get(f).opening
    }

    /// The opening direction `n_f` of face `f` (zero while a cohesive face has not started to
    /// open).
    pub fn direction(&self, f: usize) -> Vector<D> {
        self.openings.get(f).direction
    }

    /// The time face `f` was cut (s), NaN while intact.
    pub fn cut_time(&self, f: usize) -> f64 {
        self.openings.get(f).cut_time
    }

    /// The opening of every face (m), in face order.
    pub fn all_openings(&self) -> Vec<f64> {
        self.openings.dense(|s| s.opening)
    }

    /// The cut time of every face (s, NaN while intact), in face order.
    pub fn all_cut_times(&self) -> Vec<f64> {
        self.openings.dense(|s| s.cut_time)
    }

    /// The cut flags of the slots from the faces.
    pub(crate) fn refresh_cut_flags(&mut self) {
        for s in &mut self.jumps.slots {
            s.cut = false;
        }
        for f in 0..self.len() {
            if !self.is_cut(f) {
                continue;
            }
            for c in self.span(f) {
                let x = self.crossings[c];
                let slot = self.slot_of(&x);
                self.jumps.slots[slot].cut = true;
            }
        }
    }

    /// The directed bonds that cross a cohesive face cut by damage.
    pub fn damage_cut_bonds(&self) -> std::collections::HashSet<u32> {
        let mut out = std::collections::HashSet::new();
        for f in 0..self.len() {
            if self.cut[f] {
                out.extend(self.crossings(f).iter().map(|x| self.bond_of(x) as u32));
            }
        }
        out
    }

    /// Whether a bond from `i` (its `k`-th, `row_start` the first) crosses a cut face.
    pub fn crosses_cut(&self, i: usize, k: usize, row_start: usize) -> bool {
        self.jumps
            .row(i, k - row_start + 1)
            .and_then(|s| s.slot(k - row_start).copied())
            .is_some_and(|s| s.cut)
    }

    /// The particle damage of every real particle: the largest damage of the faces of its
    /// cell (`len` real particles).
    pub fn particle_damage(&self, out: &mut [f64]) {
        for f in 0..self.len() {
            let d = self.damage(f);
            for &p in &self.sides[f] {
                if let Some(v) = out.get_mut(p as usize) {
                    *v = v.max(d);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn principal_direction_of_a_uniaxial_stress() {
        let theta = 0.3f64;
        let n = Vector::<2>::new(theta.cos(), theta.sin());
        let mut s = Tensor3::zeros();
        for r in 0..2 {
            for c in 0..2 {
                s[(r, c)] = 2.0 * n[r] * n[c];
            }
        }
        s[(2, 2)] = 1.0;
        let (s1, v) = principal::<2>(&s);
        assert!((s1 - 2.0).abs() < 1e-12);
        assert!((v.dot(&n).abs() - 1.0).abs() < 1e-12);
        assert!(bound(&s) >= s1);
    }
}
