//! Building a [`Simulation`] from bodies on the reference lattice: particles, bonds, planes.
//!
//! The builder is dimension-generic; the case loader (`case`) is the one place that picks `D`.

use crate::bond_state::RowJumps;
use crate::bonds;
use crate::cracks::{CrackGeometry, Cracks, FaceKind, Notch};
use crate::damage::bond::BondDamage;
use crate::damage::particle_failure::ParticleFailure;
use crate::damage::Damage;
use crate::dim::{det, Tensor, Tensor3, Vector};
use crate::domain::{Communicator, Slab};
use crate::error::{Error, Result};
use crate::halo::{Ghosts, Halo, Period, SymmetryPlane};
use crate::interface_work::InterfaceWork;
use crate::kernel::Kernel;
use crate::kinematics::compute_correction_with;
use crate::material::{DamageModel, Material, PointState};
use crate::model::{Body, Model};
use crate::numerics::Numerics;
use crate::opening::OpeningModel;
use crate::particles::{fill_box, fill_box_turned, Lattice, Particles};
use crate::planes::{PlaneKind, Planes};
use crate::simulation::{Components, Simulation};
use crate::topology::{Topology, TopologyParts};
use crate::velocity_boundary::{History, Holding, VelocityBoundaries};
use std::sync::Arc;

/// A body to fill with particles.
#[derive(Debug, Clone, PartialEq)]
pub struct BodySetup<const D: usize> {
    /// Name (unique).
    pub name: String,
    /// Index into [`Setup::materials`].
    pub material: usize,
    /// Lower corner of the box (m).
    pub lo: Vector<D>,
    /// Upper corner of the box (m).
    pub hi: Vector<D>,
    /// 3D: the body is the part of the box within this distance of the x axis (m).
    pub radius: Option<f64>,
    /// Initial velocity (m/s).
    pub velocity: Vector<D>,
}

/// How two touching bodies interact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InterfaceKind {
    /// Compression only, free to separate (the default for touching bodies).
    Contact,
    /// Bonds across the interface, like one body (a glued gauge package).
    Bonded,
}

/// An interface between two bodies (indices into [`Setup::bodies`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InterfaceSetup {
    /// The two bodies.
    pub bodies: [usize; 2],
    /// Contact or bonded.
    pub kind: InterfaceKind,
}

/// A symmetry plane as the case gives it: a normal and a point on the plane (2D and 3D only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymmetrySetup<const D: usize> {
    /// Normal of the plane (along y or z).
    pub normal: Vector<D>,
    /// A point on the plane (m).
    pub point: Vector<D>,
}

/// A notch as the case gives it (2D and 3D only): the body it cuts and its geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct NotchSetup<const D: usize> {
    /// Index of the body.
    pub body: usize,
    /// The segment (2D) or rectangle (3D).
    pub notch: Notch<D>,
    /// Whether its faces touch (cut faces, with bonds across them that carry compression) or
    /// not (no bond crosses it: its sides slide, open and pass each other freely).
    pub contact: bool,
}

/// A periodic lateral boundary as the case gives it (2D and 3D only): along `axis` (1 = y,
/// 2 = z) every body spans the same range, which is the period.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PeriodicSetup {
    /// The axis (1 or 2).
    pub axis: usize,
    /// Index of the `[[boundary]]` table in the case (for messages).
    pub key: usize,
}

/// A prescribed-velocity boundary as the case gives it (`velocity_boundary`): the particles of
/// body `body` whose reference position lies in the box `[lo, hi]` follow `history` on its
/// prescribed components.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocitySetup<const D: usize> {
    /// Index into [`Setup::bodies`].
    pub body: usize,
    /// Lower corner of the box of reference positions (m).
    pub lo: Vector<D>,
    /// Upper corner of the box (m).
    pub hi: Vector<D>,
    /// The velocity history and the components it prescribes.
    pub history: History<D>,
    /// Index of the `[[boundary]]` table in the case (for messages).
    pub key: usize,
}

/// Everything needed to build a simulation.
#[derive(Debug, Clone, Default)]
pub struct Setup<const D: usize> {
    /// Particle spacing `dx` (m).
    pub spacing: f64,
    /// Materials.
    pub materials: Vec<Material>,
    /// Material names (for messages and outputs).
    pub material_names: Vec<String>,
    /// Bodies.
    pub bodies: Vec<BodySetup<D>>,
    /// Interfaces that differ from the default (contact).
    pub interfaces: Vec<InterfaceSetup>,
    /// Symmetry planes (the lateral faces of a column; see `symmetry`).
    pub symmetry: Vec<SymmetrySetup<D>>,
    /// Periodic lateral axes (see `halo`).
    pub periodic: Vec<PeriodicSetup>,
    /// Notches: the cell faces they cut are cut at t = 0 (`cracks::Notch`).
    pub notches: Vec<NotchSetup<D>>,
    /// Prescribed-velocity boundaries (see `velocity_boundary`).
    pub velocity: Vec<VelocitySetup<D>>,
    /// Rotation of the lattice relative to the case's frame (`None`: unturned).
    pub lattice_rotation: Option<Tensor<D>>,
    /// Numerical parameters.
    pub numerics: Numerics,
}

/// How two boxes touch: along which axis and whether the lateral faces coincide exactly.
pub(crate) fn touching<const D: usize>(
    a: &BodySetup<D>,
    b: &BodySetup<D>,
    tol: f64,
) -> Option<(usize, bool)> {
    for axis in 0..D {
        let meet = (a.hi[axis] - b.lo[axis]).abs() < tol || (b.hi[axis] - a.lo[axis]).abs() < tol;
        if !meet {
            continue;
        }
        let mut overlap = true;
        let mut same = true;
        for o in (0..D).filter(|&o| o != axis) {
            let lo = a.lo[o].max(b.lo[o]);
            let hi = a.hi[o].min(b.hi[o]);
            overlap &= hi - lo > tol;
            same &= (a.lo[o] - b.lo[o]).abs() < tol && (a.hi[o] - b.hi[o]).abs() < tol;
        }
        if overlap {
            return Some((axis, same));
        }
    }
    None
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// The symmetry planes of a set-up, checked against the lattice and the bodies (the key of
/// plane `n` is `boundary.n`, as in the case file).
fn symmetry_planes<const D: usize>(
    setup: &Setup<D>,
    origin: &Vector<D>,
    tol: f64,
) -> Result<Vec<SymmetryPlane>> {
    let dx = setup.spacing;
    let mut out: Vec<SymmetryPlane> = Vec::new();
    for (n, s) in setup.symmetry.iter().enumerate() {
        let key = |f: &str| format!("boundary.{n}.{f}");
        if D == 1 {
            return Err(Error::invalid(
                key("kind"),
                "symmetry planes are for dimension 2 and 3 (a 1D column is already in \
                 uniaxial strain)",
            ));
        }
        let norm = s.normal.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(Error::invalid(
                key("normal"),
                "must be a non-zero, finite vector",
            ));
        }
        let axis = (0..D)
            .max_by(|&a, &b| s.normal[a].abs().total_cmp(&s.normal[b].abs()))
            .unwrap_or(0);
        let off_axis = (0..D)
            .filter(|&a| a != axis)
            .map(|a| s.normal[a].abs())
            .fold(0.0, f64::max);
        if off_axis > 1e-12 * norm {
            return Err(Error::invalid(
                key("normal"),
                format!(
                    "must be axis-aligned (along y or z), got {:?}",
                    s.normal.as_slice()
                ),
            ));
        }
        if axis == 0 {
            return Err(Error::invalid(
                key("normal"),
                "must be normal to y or z: symmetry planes are the lateral faces of the \
                 column (along x the bodies end in free faces or in contact)",
            ));
        }
        let ax = AXES[axis];
        let raw = s.point[axis];
        let u = (raw - origin[axis]) / dx;
        if !u.is_finite() || (u - u.round()).abs() > 1e-6 * u.abs().max(1.0) {
            return Err(Error::invalid(
                key("point"),
                format!(
                    "the plane {ax} = {raw:e} m is not a mid-plane of the lattice (halfway \
                     between two rows of particles: {ax} = {:e} + k dx with dx = {dx:e} and k \
                     an integer), so its mirror images would not sit on the lattice",
                    origin[axis]
                ),
            ));
        }
        let position = origin[axis] + u.round() * dx;
        if let Some(b) = setup
            .bodies
            .iter()
            .find(|b| b.lo[axis] < position - tol && b.hi[axis] > position + tol)
        {
            return Err(Error::invalid(
                key("point"),
                format!(
                    "the plane {ax} = {position:e} m cuts body `{}`; a symmetry plane bounds \
                     the bodies",
                    b.name
                ),
            ));
        }
        let below = |p: f64| setup.bodies.iter().all(|b| b.lo[axis] >= p - tol);
        let above = |p: f64| setup.bodies.iter().all(|b| b.hi[axis] <= p + tol);
        if !below(position) && !above(position) {
            return Err(Error::invalid(
                key("point"),
                format!(
                    "the plane {ax} = {position:e} m has bodies on both sides; all bodies \
                     must lie on one side of a symmetry plane"
                ),
            ));
        }
        if out
            .iter()
            .any(|p| p.axis == axis && below(p.position) == below(position))
        {
            return Err(Error::invalid(
                key("point"),
                format!(
                    "a second symmetry plane on the same side of the bodies along {ax}; at \
                     most one per side"
                ),
            ));
        }
        out.push(SymmetryPlane { axis, position });
    }
    Ok(out)
}

/// The periods of the periodic axes of a set-up, checked against the bodies and the symmetry
/// planes (the key of boundary `n` is `boundary.n`, as in the case file).
fn periods<const D: usize>(
    setup: &Setup<D>,
    lattice: &Lattice<D>,
    symmetry: &[SymmetryPlane],
    tol: f64,
) -> Result<Vec<Period>> {
    let mut out: Vec<Period> = Vec::new();
    for p in &setup.periodic {
        let key = format!("boundary.{}.axis", p.key);
        if D == 1 || p.axis == 0 || p.axis >= D {
            return Err(Error::invalid(
                key,
                format!(
                    "a periodic axis must be a lateral axis of the column (y in 2D, y or z in                      3D), got axis {} in dimension {D}",
                    p.axis
                ),
            ));
        }
        let ax = AXES[p.axis];
        if out.iter().any(|q| q.axis == p.axis) {
            return Err(Error::invalid(key, format!("{ax} is periodic twice")));
        }
        if symmetry.iter().any(|s| s.axis == p.axis) {
            return Err(Error::invalid(
                key,
                format!("{ax} cannot be periodic and bounded by a symmetry plane at once"),
            ));
        }
        let first = &setup.bodies[0];
        let (lo, hi) = (first.lo[p.axis], first.hi[p.axis]);
        if let Some(b) = setup
            .bodies
            .iter()
            .find(|b| (b.lo[p.axis] - lo).abs() > tol || (b.hi[p.axis] - hi).abs() > tol)
        {
            return Err(Error::invalid(
                format!("body.{}.box", b.name),
                format!(
                    "spans [{:e}, {:e}] m along the periodic axis {ax}, but body `{}` spans                      [{lo:e}, {hi:e}] m; every body must span the period",
                    b.lo[p.axis], b.hi[p.axis], first.name
                ),
            ));
        }
        // The period must be a translation of the lattice, exactly (1e-9 dx).
        let dx = lattice.spacing;
        let Some(shortest) = lattice.period(p.axis) else {
            return Err(Error::invalid(
                key,
                format!(
                    "no translation of at most 1000 dx along {ax} maps the turned lattice onto \
                     itself (periods exist where the tangent of the lattice angle is a ratio \
                     of small integers, e.g. atan(1/2))"
                ),
            ));
        };
        let n = ((hi - lo) / shortest).round().max(1.0);
        if ((hi - lo) - n * shortest).abs() > 1e-9 * dx {
            let k = ((hi - lo) / shortest).floor();
            let nearest = if k >= 1.0 {
                format!(
                    "the nearest periods that do are {:.15e} m and {:.15e} m",
                    k * shortest,
                    (k + 1.0) * shortest
                )
            } else {
                format!("the shortest period that does is {shortest:.15e} m")
            };
            return Err(Error::invalid(
                format!("body.{}.box", first.name),
                format!(
                    "its extent {:.15e} m along the periodic axis {ax} does not map the lattice \
                     onto itself (to 1e-9 dx); {nearest} (multiples of {shortest:.15e} m)",
                    hi - lo
                ),
            ));
        }
        out.push(Period {
            axis: p.axis,
            length: n * shortest,
        });
    }
    Ok(out)
}

/// Whether the point `c` of the plane normal to `axis` between two bodies lies within the
/// cross-section of body `b`: inside its box along every other axis and within its radius. A
/// point beyond a symmetry plane is taken back to its image first, a periodic axis is spanned
/// by every body; the box is closed at a symmetry plane (the body continues in its image) and
/// open at a free edge, so that a segment through the edge of the shared face counts as
/// outside.
fn shared_face<const D: usize>(
    b: &BodySetup<D>,
    axis: usize,
    symmetry: &[SymmetryPlane],
    periods: &[Period],
    c: &Vector<D>,
    tol: f64,
) -> bool {
    let mut c = *c;
    for k in (0..D).filter(|&k| k != axis) {
        if periods.iter().any(|p| p.axis == k) {
            continue;
        }
        let planes: Vec<f64> = symmetry
            .iter()
            .filter(|s| s.axis == k)
            .map(|s| s.position)
            .collect();
        // Reflections until the point lies on the bodies' side of every plane (at most one
        // plane a side, so twice each suffices).
        for _ in 0..2 * planes.len() {
            for &p in &planes {
                let above = b.lo[k] >= p - tol;
                if (above && c[k] < p) || (!above && c[k] > p) {
                    c[k] = 2.0 * p - c[k];
                }
            }
        }
        let mirrored = |x: f64| planes.iter().any(|&p| (p - x).abs() <= tol);
        let inside_lo = if mirrored(b.lo[k]) {
            c[k] >= b.lo[k] - tol
        } else {
            c[k] > b.lo[k] + tol
        };
        let inside_hi = if mirrored(b.hi[k]) {
            c[k] <= b.hi[k] + tol
        } else {
            c[k] < b.hi[k] - tol
        };
        if !(inside_lo && inside_hi) {
            return false;
        }
    }
    match (b.radius, D, axis) {
        (Some(r), 3, 0) => c[1] * c[1] + c[2] * c[2] < r * r,
        _ => true,
    }
}

fn overlaps<const D: usize>(a: &BodySetup<D>, b: &BodySetup<D>, tol: f64) -> bool {
    (0..D).all(|k| a.lo[k].max(b.lo[k]) < a.hi[k].min(b.hi[k]) - tol)
}

impl<const D: usize> Simulation<D> {
    /// Builds a simulation: fills the bodies, sorts the particles by layer, finds the bonds,
    /// computes the correction matrices and sets up what opens between particles.
    pub fn new(setup: Setup<D>) -> Result<Self> {
        Self::build(setup, None)
    }

    /// Builds this rank's part of a simulation decomposed over the ranks of `comm`
    /// (docs/parallel.md): the layers are cut into slabs balanced by bonds, and the rank keeps
    /// the particles of its slab and of the halo around it. Collective: every rank calls it
    /// with the same setup.
    pub fn new_on(setup: Setup<D>, comm: Arc<dyn Communicator>) -> Result<Self> {
        Self::build(setup, Some(comm))
    }

    fn build(setup: Setup<D>, comm: Option<Arc<dyn Communicator>>) -> Result<Self> {
        let dx = setup.spacing;
        if !(dx > 0.0 && dx.is_finite()) {
            return Err(Error::invalid(
                "discretisation.spacing",
                format!("must be a positive length in m, got {dx}"),
            ));
        }
        if setup.bodies.is_empty() {
            return Err(Error::invalid("body", "at least one body is needed"));
        }
        let tol = 1e-6 * dx;
        let mut origin = setup.bodies[0].lo;
        for b in &setup.bodies {
            origin = origin.inf(&b.lo);
        }
        let rotation = setup.lattice_rotation.unwrap_or_else(Tensor::<D>::identity);
        let orthonormal = (rotation.transpose() * rotation - Tensor::<D>::identity()).norm();
        if !(orthonormal < 1e-12 && det(&rotation) > 0.0) {
            return Err(Error::invalid(
                "discretisation.lattice_rotation",
                "is not a rotation (orthonormal, determinant 1)",
            ));
        }
        let mut lattice = Lattice {
            spacing: dx,
            origin,
            layers: 0,
            rotation,
        };
        let turned = lattice.is_turned();
        // Fill every body; particles stay grouped by body, x slowest.
        let mut x0 = Vec::new();
        let mut body_of = Vec::new();
        let mut velocity = Vec::new();
        for (bi, b) in setup.bodies.iter().enumerate() {
            let pts = if turned {
                let pts = fill_box_turned(&lattice, &b.lo, &b.hi);
                if pts.is_empty() {
                    return Err(Error::invalid(
                        format!("body.{}.box", b.name),
                        "holds no lattice site: make it larger than the spacing",
                    ));
                }
                pts
            } else {
                let mut counts = [0usize; D];
                for a in 0..D {
                    counts[a] = lattice.cells(a, b.lo[a], b.hi[a]).ok_or_else(|| {
                        // Every box's extents and offsets from the origin must be multiples.
                        let lengths: Vec<f64> = setup
                            .bodies
                            .iter()
                            .flat_map(|o| {
                                (0..D).flat_map(move |k| [o.hi[k] - o.lo[k], o.lo[k] - origin[k]])
                            })
                            .collect();
                        let hint = crate::particles::dividing_hint(&lengths, dx);
                        Error::invalid(
                            format!("body.{}.box", b.name),
                            format!(
                                "extent [{:e}, {:e}] along axis {a} is not a whole number of \
                                 spacings dx = {dx:e} on the common lattice (boxes must start \
                                 and end on lattice planes, at least one spacing thick){hint}",
                                b.lo[a], b.hi[a]
                            ),
                        )
                    })?;
                }
                fill_box(&b.lo, counts, dx)
            };
            let mut pts = pts;
            if let (Some(r), 3) = (b.radius, D) {
                pts.retain(|x| x[1] * x[1] + x[2] * x[2] < r * r);
                if pts.is_empty() {
                    return Err(Error::invalid(
                        format!("body.{}.radius", b.name),
                        format!(
                            "no lattice site of the box lies within {r:e} m of the x axis (the \
                             body would be empty)"
                        ),
                    ));
                }
            }
            body_of.extend(std::iter::repeat_n(bi as u16, pts.len()));
            velocity.extend(std::iter::repeat_n(b.velocity, pts.len()));
            x0.extend(pts);
        }
        for a in 0..setup.bodies.len() {
            for b in a + 1..setup.bodies.len() {
                if overlaps(&setup.bodies[a], &setup.bodies[b], tol) {
                    return Err(Error::invalid(
                        format!("body.{}.box", setup.bodies[b].name),
                        format!("overlaps body `{}`", setup.bodies[a].name),
                    ));
                }
            }
        }
        // Layers: the lattice planes normal to x, or bins of width dx along x when turned.
        let layer_of = |x: &Vector<D>| ((x[0] - origin[0]) / dx).floor().max(0.0) as u32;
        // Sort by layer (stable: within a layer by body, then the lateral coordinates).
        let mut order: Vec<usize> = (0..x0.len()).collect();
        order.sort_by_key(|&i| layer_of(&x0[i]));
        let x0: Vec<Vector<D>> = order.iter().map(|&i| x0[i]).collect();
        let body_of: Vec<u16> = order.iter().map(|&i| body_of[i]).collect();
        let velocity: Vec<Vector<D>> = order.iter().map(|&i| velocity[i]).collect();
        let layer: Vec<u32> = x0.iter().map(layer_of).collect();
        let layers = layer.iter().max().map_or(0, |&l| l as usize + 1);
        lattice.layers = layers;
        let mut layer_start = vec![0usize; layers + 1];
        for &l in &layer {
            layer_start[l as usize + 1] += 1;
        }
        for k in 0..layers {
            layer_start[k + 1] += layer_start[k];
        }

        // Which bodies touch, the planes of their interfaces, and which of them are in contact.
        let nb = setup.bodies.len();
        let mut connected = vec![false; nb * nb];
        let mut contact_axis: Vec<Option<usize>> = vec![None; nb * nb];
        let mut interface_plane: Vec<Option<(usize, f64)>> = vec![None; nb * nb];
        for a in 0..nb {
            connected[a * nb + a] = true;
            for b in a + 1..nb {
                let (ba, bb) = (&setup.bodies[a], &setup.bodies[b]);
                let Some((axis, _)) = touching(ba, bb, tol) else {
                    continue;
                };
                connected[a * nb + b] = true;
                connected[b * nb + a] = true;
                let position = if (ba.hi[axis] - bb.lo[axis]).abs() < tol {
                    ba.hi[axis]
                } else {
                    bb.hi[axis]
                };
                interface_plane[a * nb + b] = Some((axis, position));
                interface_plane[b * nb + a] = Some((axis, position));
                let kind = setup
                    .interfaces
                    .iter()
                    .find(|f| f.bodies == [a, b] || f.bodies == [b, a])
                    .map_or(InterfaceKind::Contact, |f| f.kind);
                if kind == InterfaceKind::Contact {
                    // Contact on the faces of the cells between the two bodies (`cracks`), on
                    // any lattice and over any part of a face the bodies share.
                    contact_axis[a * nb + b] = Some(axis);
                    contact_axis[b * nb + a] = Some(axis);
                }
            }
        }
        let mut plane_kind = vec![PlaneKind::Solid; layers.saturating_sub(1)];

        // The symmetry planes (their mirror images follow the real particles, below).
        let symmetry = symmetry_planes(&setup, &origin, tol)?;
        // A body is bounded laterally when each of its lateral faces is a symmetry plane or
        // periodic: a plane normal to x across it is then a plane across the column, which is
        // what the plane model of spall represents. A body with a free lateral edge (a plate,
        // a disc) can only crack on the cell faces.
        let bounded = |b: &BodySetup<D>| {
            (1..D).all(|k| {
                let at = |x: f64| {
                    symmetry
                        .iter()
                        .any(|s| s.axis == k && (s.position - x).abs() <= tol)
                };
                setup.periodic.iter().any(|p| p.axis == k) || (at(b.lo[k]) && at(b.hi[k]))
            })
        };
        let planes_fit: Vec<bool> = setup.bodies.iter().map(|b| !turned && bounded(b)).collect();
        // Planes inside a body whose material has the plane variant of Cochran-Banner damage
        // (`opening`) can open and be cut.
        for (bi, b) in setup.bodies.iter().enumerate() {
            let Some((spall_strength, critical_opening)) = setup.materials[b.material]
                .damage
                .as_ref()
                .and_then(DamageModel::plane_law)
            else {
                continue;
            };
            if !planes_fit[bi] {
                // No lattice plane normal to x spans the column (a turned lattice, or a body
                // with a free lateral edge): the plane variant cannot be set up.
                let why = if turned {
                    "needs an unturned lattice".to_string()
                } else {
                    format!(
                        "needs a column bounded laterally (symmetry planes or periodic \
                         boundaries on both sides of every lateral axis), and body `{}` has a \
                         free lateral edge",
                        b.name
                    )
                };
                return Err(Error::invalid(
                    format!(
                        "material.{}.damage.variant",
                        setup.material_names[b.material]
                    ),
                    format!(
                        "`opening` (spall on lattice planes normal to x) {why}; leave \
                         `variant` out for the cell faces (`facets`)"
                    ),
                ));
            }
            let layers_of_body: Vec<u32> = (0..x0.len())
                .filter(|&i| body_of[i] as usize == bi)
                .map(|i| layer[i])
                .collect();
            let (Some(&first), Some(&last)) =
                (layers_of_body.iter().min(), layers_of_body.iter().max())
            else {
                continue;
            };
            for k in first as usize..last as usize {
                plane_kind[k] = PlaneKind::Cohesive {
                    spall_strength,
                    critical_opening,
                };
            }
        }
        let numerics = setup.numerics;
        let h = numerics.smoothing_ratio * dx;
        if turned && !symmetry.is_empty() {
            return Err(Error::invalid(
                "boundary",
                "symmetry planes need an unturned lattice (a mirror does not map a turned \
                 lattice onto itself); use periodic lateral boundaries",
            ));
        }
        let periods = periods(&setup, &lattice, &symmetry, tol)?;
        // The area of each plane over the whole cross-section, before a rank keeps its slab.
        let lateral_area = dx.powi(D as i32 - 1);
        let area: Vec<f64> = (0..plane_kind.len())
            .map(|k| (layer_start[k + 1] - layer_start[k]) as f64 * lateral_area)
            .collect();
        let (mut x0, mut body_of, mut velocity, mut layer) = (x0, body_of, velocity, layer);
        let domain = match comm {
            None => None,
            Some(comm) => {
                let slab = Slab::cut(
                    comm,
                    &x0,
                    &layer,
                    &layer_start,
                    &body_of,
                    setup.bodies.len(),
                    h,
                    |a, b| connected[a as usize * nb + b as usize],
                )?;
                let keep = slab.keep.clone();
                x0 = x0[keep.clone()].to_vec();
                body_of = body_of[keep.clone()].to_vec();
                velocity = velocity[keep.clone()].to_vec();
                layer = layer[keep.clone()].to_vec();
                for s in &mut layer_start {
                    *s = (*s).clamp(keep.start, keep.end) - keep.start;
                }
                Some(slab.domain)
            }
        };
        let owned = domain.as_ref().map_or(0..x0.len(), |d| d.owned.clone());
        let boundary = held_particles(
            &setup,
            &x0,
            &body_of,
            &mut velocity,
            owned,
            domain.as_ref().map(|d| &*d.comm),
            tol,
        )?;
        let real = x0.len();
        let ghosts = Ghosts::find(&x0, &symmetry, &periods, Kernel::SUPPORT * h, tol);
        for g in 0..ghosts.len() {
            let s = ghosts.source[g] as usize;
            x0.push(ghosts.point(g, &x0[s]));
            body_of.push(body_of[s]);
            velocity.push(ghosts.vector(g, &velocity[s]));
            layer.push(layer[s]);
        }
        let n = x0.len();
        let cell_volume = dx.powi(D as i32);
        let volume0 = vec![cell_volume; n];
        let material_of: Vec<u16> = body_of
            .iter()
            .map(|&b| setup.bodies[b as usize].material as u16)
            .collect();
        let mass: Vec<f64> = material_of
            .iter()
            .map(|&m| setup.materials[m as usize].density * cell_volume)
            .collect();
        // A bond between two bodies only where its reference segment crosses the face they
        // share inside both bodies' cross-sections: a flyer narrower than its target has no
        // bonds from its corner to the target beyond its edge, through the empty space beside
        // it (`shared_face`).
        let within = |b: usize, axis: usize, c: &Vector<D>| {
            shared_face(&setup.bodies[b], axis, &symmetry, &periods, c, tol)
        };
        let may_bond = |i: usize, j: usize| {
            let (a, b) = (body_of[i] as usize, body_of[j] as usize);
            if setup
                .notches
                .iter()
                .any(|n| !n.contact && n.body == a && a == b && n.notch.cuts(&x0[i], &x0[j]))
            {
                return false;
            }
            if !((i < real || j < real) && connected[a * nb + b]) {
                return false;
            }
            let Some((axis, p)) = interface_plane[a * nb + b] else {
                return true;
            };
            let (xi, xj) = (&x0[i], &x0[j]);
            if (xj[axis] - xi[axis]).abs() < tol {
                return false;
            }
            let t = (p - xi[axis]) / (xj[axis] - xi[axis]);
            let c = xi + (xj - xi) * t;
            within(a, axis, &c) && within(b, axis, &c)
        };
        // The pairs (and the pair index of a bond) exist for the seed's literal bond damage
        // only; every other model keeps its state on particles and planes.
        let bond_damage_model = setup
            .materials
            .iter()
            .any(|m| m.damage.as_ref().and_then(DamageModel::bond_law).is_some());
        let (mut bonds, pairs) = if bond_damage_model {
            bonds::build(&x0, &volume0, numerics.kernel, h, may_bond)
        } else {
            (bonds::build_csr(&x0, h, may_bond), bonds::Pairs::default())
        };
        // Ghosts own no row: their bonds are the reverse bonds of real particles.
        let owned = bonds.offsets[real];
        bonds.neighbour.truncate(owned as usize);
        bonds.pair.truncate(owned as usize);
        for o in &mut bonds.offsets[real + 1..] {
            *o = owned;
        }
        let mirror = |k: &mut Vec<Tensor<D>>| {
            for g in 0..ghosts.len() {
                k[real + g] = ghosts.tensor(g, &k[ghosts.source[g] as usize]);
            }
        };
        let mut bond_kernels = bonds::BondKernels::new(&x0, &bonds, &lattice, numerics.kernel, h);
        if let Some(d) = &domain {
            // One way of getting a bond's kernel on every rank: a table's entries and the
            // kernel evaluated per bond need not agree to the bit.
            let computed = matches!(bond_kernels, bonds::BondKernels::Computed { .. });
            if d.comm.max_u64(u64::from(computed)) > 0 {
                bond_kernels = bonds::BondKernels::Computed {
                    kernel: numerics.kernel,
                    h,
                };
            }
        }
        // The faces that can open: inside bodies with the facet variant of Cochran-Banner
        // damage, and between bodies in contact (on any lattice).
        let facet_law = |b: usize| {
            let damage = setup.materials[setup.bodies[b].material].damage.as_ref()?;
            damage.facet_law()
        };
        // The faces each notch cuts on this rank (each face once, on the rank of its lower side).
        let notch_faces: Vec<std::cell::Cell<u64>> =
            setup.notches.iter().map(|_| Default::default()).collect();
        let mut cracks = Cracks::build(
            &CrackGeometry {
                lattice: &lattice,
                x0: &x0,
                real,
                ghost_source: &ghosts.source,
                ghost_sign: &ghosts.sign,
                bonds: &bonds,
                periods: &periods,
            },
            numerics.opening_regularisation,
            |p, q, u| {
                let (a, b) = (body_of[p] as usize, body_of[q] as usize);
                let notch = setup
                    .notches
                    .iter()
                    .position(|n| n.body == a && n.body == b && n.notch.cuts(&x0[p], &x0[u]));
                if let Some(k) = notch {
                    notch_faces[k].set(notch_faces[k].get() + 1);
                    return Some((FaceKind::Notch, setup.notches[k].notch.normal()));
                }
                if a == b {
                    let (spall_strength, critical_opening) = facet_law(a)?;
                    return Some((
                        FaceKind::Cohesive {
                            spall_strength,
                            critical_opening,
                        },
                        None,
                    ));
                }
                let axis = contact_axis[a * nb + b]?;
                let e = Vector::<D>::from_fn(|k, _| if k == axis { 1.0 } else { 0.0 });
                Some((FaceKind::Contact, Some(e)))
            },
            |p| {
                let b = &setup.bodies[body_of[p] as usize];
                let (spall_strength, critical_opening) = setup.materials[b.material]
                    .damage
                    .as_ref()
                    .and_then(DamageModel::embedded_law)?;
                Some(FaceKind::Cohesive {
                    spall_strength,
                    critical_opening,
                })
            },
        );
        cracks.set_notches(setup.notches.iter().map(|n| n.notch.clone()).collect());
        for (k, count) in notch_faces.iter().enumerate() {
            let count = match &domain {
                Some(d) => d.comm.sum_u64(count.get()),
                None => count.get(),
            };
            if count == 0 {
                return Err(Error::invalid(
                    format!("crack.{k}"),
                    format!(
                        "cuts no cell face of body `{}`: the notch must pass between two \
                         neighbouring particles of the body (spacing {:e} m)",
                        setup.bodies[setup.notches[k].body].name, setup.spacing
                    ),
                ));
            }
        }
        let mut contact_pairs = std::collections::HashSet::new();
        for i in 0..real {
            let row = bonds.row(i);
            if let Some(slots) = cracks.jumps.row(i, row.len()) {
                for (n, k) in row.enumerate() {
                    if slots.slot(n).is_some_and(|s| s.cut) {
                        contact_pairs.insert((i, bonds.neighbour[k] as usize));
                    }
                }
            }
        }
        // The correction over all bonds: the stress stage maps the bonds across a bonded
        // interface onto the particle's material (`stress`), so its stencil is the whole
        // neighbourhood, and the pair forces use the same correction.
        let mut correction =
            compute_correction_with(&x0, &volume0, &bonds, &bond_kernels, |_, _| true);
        mirror(&mut correction);
        // A bond within a material, or across a contact face; a particle with any other bond
        // sits at a bonded material interface.
        let crosses_contact =
            |i: usize, j: usize| contact_pairs.contains(&(i, j)) || contact_pairs.contains(&(j, i));
        let own_side =
            |i: usize, j: usize| material_of[i] == material_of[j] || crosses_contact(i, j);
        // A rank books the interface work of its own particles only.
        let booked = domain.as_ref().map_or(0..real, |d| d.owned.clone());
        let interface_particles: Vec<usize> = booked
            .filter(|&i| {
                bonds
                    .row(i)
                    .any(|k| !own_side(i, bonds.neighbour[k] as usize))
            })
            .collect();
        let mut layer_reach = 0usize;
        for i in 0..n {
            for k in bonds.row(i) {
                let j = bonds.neighbour[k] as usize;
                layer_reach = layer_reach.max(layer[i].abs_diff(layer[j]) as usize);
            }
        }
        // The seed's bond damage on the pairs inside a body of a `seed_literal` material.
        let bond_damage =
            BondDamage::new(&x0, &layer, dx, &bonds, &pairs, plane_kind.len(), |i, j| {
                let law = setup.materials[material_of[i] as usize]
                    .damage
                    .as_ref()
                    .and_then(DamageModel::bond_law)?;
                (material_of[i] == material_of[j] && !crosses_contact(i, j)).then_some(law)
            });
        let planes = Planes::new(plane_kind, area);

        let mut particles = Particles::<D>::default();
        let r = &mut particles.reference;
        r.x0 = x0.clone();
        r.volume0 = volume0;
        r.mass = mass;
        r.body = body_of;
        r.material = material_of.clone();
        r.layer = layer;
        r.correction = correction;
        particles.motion.x = x0;
        particles.motion.v = velocity;
        particles.motion.acc = vec![Vector::<D>::zeros(); n];
        particles.deformation.f = vec![Tensor::<D>::identity(); n];
        particles.deformation.f_dot = vec![Tensor::<D>::zeros(); n];
        particles.deformation.pk = vec![Tensor::<D>::zeros(); n];
        let mat = |i: usize| &setup.materials[material_of[i] as usize];
        let t = &mut particles.thermo;
        t.state = vec![PointState::default(); n];
        t.stress = vec![Tensor3::zeros(); n];
        t.viscous_pressure = vec![0.0; n];
        t.sound_speed = (0..n).map(|i| mat(i).longitudinal_speed0()).collect();
        t.tangent = (0..n)
            .map(|i| mat(i).density * mat(i).longitudinal_speed0().powi(2))
            .collect();
        let bodies = setup
            .bodies
            .iter()
            .map(|b| Body {
                name: b.name.clone(),
                material: b.material,
                lo: b.lo.iter().copied().collect(),
                hi: b.hi.iter().copied().collect(),
            })
            .collect();
        let mut pair_block = crate::forces::pair_block(&bonds, real);
        if let Some(d) = &domain {
            // The blocks of the pair loop are those of the whole particle set, so that every
            // particle receives its terms in the same order on any number of ranks; the
            // owned rows hold the longest spans.
            pair_block = d.comm.max_u64(pair_block as u64) as usize;
            layer_reach = d.comm.max_u64(layer_reach as u64) as usize;
            if d.size() > 1 {
                // Decided on what any rank holds, so that every rank refuses alike.
                let any = |b: bool| d.comm.max_u64(u64::from(b)) > 0;
                let embedded = cracks.embedded.iter().any(|&e| e);
                refuse_across_ranks(any(embedded), any(bond_damage.is_active()))?;
                let shared = [&d.halo_lower, &d.halo_upper, &d.send_lower, &d.send_upper]
                    .map(|r| r.clone())
                    .to_vec();
                let faces = any(!cracks.is_empty());
                cracks.distribute(d.comm.clone(), d.first, d.owned.clone(), shared, faces);
            }
        }
        let layers = lattice.layers;
        let model = Model::new(
            setup.materials,
            setup.material_names,
            bodies,
            numerics,
            dx,
            &material_of,
        );
        // The models of what opens between particles, in the order the step runs them
        // (`damage`): a model without anything to do in this run is left out.
        let mut models: Vec<Box<dyn OpeningModel<D>>> = Vec::new();
        if !planes.active.is_empty() {
            models.push(Box::new(planes));
        }
        if !cracks.is_empty() {
            models.push(Box::new(cracks));
        }
        if !pairs.i.is_empty() {
            models.push(Box::new(bond_damage));
        }
        if model.materials().iter().any(|m| {
            m.damage
                .as_ref()
                .and_then(DamageModel::particle_failure)
                .is_some()
        }) {
            models.push(Box::new(ParticleFailure));
        }
        let topology = Topology::new(TopologyParts {
            bonds,
            kernels: bond_kernels,
            pairs,
            lattice,
            layer_start,
            layer_reach,
            pair_block,
            h,
        });
        Ok(Simulation::assemble(Components {
            particles,
            topology,
            model,
            damage: Damage::new(models, layers),
            halo: Halo::new(real, ghosts, domain),
            interface: InterfaceWork::new(interface_particles),
            boundary,
        }))
    }
}

/// The prescribed-velocity boundaries of a set-up (the key of boundary `n` is `boundary.n`, as
/// in the case file): the particles of each boundary's body whose reference position `x0` lies
/// in its box, found among the particles of this rank (the halo's too, whose initial
/// `velocity` takes the history's value at t = 0 as their owners' does); a boundary holds the
/// particles of `owned`. An empty box and a particle held by two boundaries are refused alike
/// on every rank (`comm`: the counts summed over the ranks).
fn held_particles<const D: usize>(
    setup: &Setup<D>,
    x0: &[Vector<D>],
    body_of: &[u16],
    velocity: &mut [Vector<D>],
    owned: std::ops::Range<usize>,
    comm: Option<&dyn Communicator>,
    tol: f64,
) -> Result<VelocityBoundaries<D>> {
    let total = |n: usize| comm.map_or(n, |c| c.sum_u64(n as u64) as usize);
    let mut holder: Vec<Option<usize>> = vec![None; x0.len()];
    let mut held = Vec::new();
    let mut holdings = Vec::new();
    for (b, s) in setup.velocity.iter().enumerate() {
        let inside = |i: usize| {
            body_of[i] as usize == s.body
                && (0..D).all(|a| x0[i][a] >= s.lo[a] - tol && x0[i][a] <= s.hi[a] + tol)
        };
        let (mut count, mut twice) = (0, 0);
        let start = s.history.velocity(0.0);
        for i in (0..x0.len()).filter(|&i| inside(i)) {
            for c in (0..D).filter(|&c| s.history.held()[c]) {
                velocity[i][c] = start[c];
            }
            if owned.contains(&i) {
                count += 1;
                match holder[i] {
                    Some(_) => twice += 1,
                    None => holder[i] = Some(b),
                }
            }
        }
        let key = format!("boundary.{}.region", s.key);
        let name = &setup.bodies[s.body].name;
        if total(count) == 0 {
            return Err(Error::invalid(
                key,
                format!(
                    "holds no particle of body `{name}`: no particle centre of the body lies in \
                     the box (the centres sit half a spacing, {:e} m, inside the body's faces); \
                     widen the box to take in at least one",
                    0.5 * setup.spacing
                ),
            ));
        }
        if total(twice) > 0 {
            let other = setup
                .velocity
                .iter()
                .take(b)
                .find(|o| {
                    o.body == s.body && (0..D).all(|a| o.lo[a] <= s.hi[a] && s.lo[a] <= o.hi[a])
                })
                .map_or(String::from("an earlier velocity boundary"), |o| {
                    format!("`boundary.{}`", o.key)
                });
            return Err(Error::invalid(
                key,
                format!(
                    "holds particles of body `{name}` that {other} holds already; a particle \
                     follows one velocity boundary (prescribe its components in one of them)"
                ),
            ));
        }
        holdings.push(Holding {
            key: s.key,
            body: s.body,
            particles: total(count),
        });
    }
    for (i, b) in holder.into_iter().enumerate() {
        if let Some(b) = b {
            held.push((i, b));
        }
    }
    let histories = setup.velocity.iter().map(|s| s.history.clone()).collect();
    Ok(VelocityBoundaries::new(histories, holdings, held))
}

/// What a run over several ranks cannot hold yet (docs/parallel.md, "What runs over several
/// ranks"): the embedded cracks of the particles (the comparison design of docs/cracks.md) and
/// the seed's bond damage couple particles beyond one slab's halo within a step.
fn refuse_across_ranks(embedded: bool, bond_damage: bool) -> Result<()> {
    let what = if embedded {
        Some("the embedded cracks of the particles (variant = \"embedded\")")
    } else if bond_damage {
        Some("the seed's literal bond damage")
    } else {
        None
    };
    match what {
        None => Ok(()),
        Some(what) => Err(Error::invalid(
            "ranks",
            format!(
                "a run over several ranks does not yet hold {what}; run it on one rank \
                 (without mpirun, or mpirun -n 1)"
            ),
        )),
    }
}
