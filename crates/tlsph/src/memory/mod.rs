//! Memory known before the run: the peak resident memory a case needs, estimated from its
//! geometry before anything large is allocated, and the refusal of a case that needs more than
//! the machine has (docs/performance.md, "Memory known before the run").
//!
//! The estimate is the counts of [`counts`] (particles, ghosts, bonds, cell faces, crossings,
//! slots, pairs, layers) times the bytes each of them holds in the data structures, taken from
//! the sizes of their elements (`size_of`, so they follow the code), at the two moments that set
//! the peak of a run:
//! - **the crack build** (bodies with cell faces): the set-up's per-particle arrays so far and
//!   the bonds, and in `Cracks::build` the lattice sites and their hash index, and the faces;
//! - **the built state and the run's output**: every per-particle array of the simulation
//!   (792 B per particle slot in 3D, ghosts included), the arrays of the set-up still held at its
//!   end, the bonds (4 B neighbour and 1 B kernel-table offset each, plus the bonds of the
//!   ghosts' rows, found and then dropped from the rows), the faces and what finds their
//!   crossings (the site index, the ghosts by source, the particles near a face), the pairs of
//!   the seed's literal bond damage, the start-of-step state of the particles a step may update
//!   twice, the planes of the layers; and the output the run writes from memory with all of
//!   that held (a snapshot, `final.csv`).
//!
//! The larger of the two plus the fixed part of a run ([`FIXED_BYTES`]) is the estimate. What a
//! run adds that the geometry cannot tell is not in it, only bounded: the crossings of the
//! cohesive faces, found when a face first nears its strength (8 B each, about 145 per
//! particle in 3D), and their opening state (100 B a face in 3D): [`Estimate::crossings_bytes`]
//! if every face neared it; released again where a face falls back; the jump slots of the bonds that cross the faces that open (a slot of
//! 56 B in 3D for each such bond, and a 4-byte slot index for every bond of its particle;
//! `Counts::slots` bounds the bonds, about 3.4 kB per particle if every face opened) and the
//! coupled return map of the faces that open at once; docs/performance.md measures how close
//! the estimate is.

pub mod counts;
mod limit;

pub use counts::{count, Counts};
pub use limit::{available, parse_size, Available, Budget, Limit};

use crate::cracks::{Crossing, FaceKind, FaceOpening};
use crate::dim::{Tensor, Tensor3, Vector};
use crate::material::PointState;
use crate::planes::PlaneKind;
use crate::setup::Setup;

pub use crate::error::format_bytes;
use std::mem::size_of;

/// Resident memory of a run besides its case (the program, its libraries, the allocator's
/// arenas, the worker threads' stacks, the figures' fonts and bitmaps) (B): a run of 195
/// particles (`cases/plate_impact_1d_nodamage.toml` at dx = 100 um) peaks at 13.3 MB.
pub const FIXED_BYTES: f64 = 13.0e6;

/// The estimate of a case's peak memory.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Estimate {
    /// What the case holds.
    pub counts: Counts,
    /// Peak resident memory (B): the larger of the two moments below, plus [`FIXED_BYTES`].
    pub bytes: f64,
    /// At the crack build (B; 0 without cell faces).
    pub crack_build_bytes: f64,
    /// The built state (B).
    pub state_bytes: f64,
    /// The crossings and the opening state of the cohesive faces if every face neared its
    /// strength (B): a run adds those of the faces that do, beyond the estimate.
    pub crossings_bytes: f64,
}

/// Bytes per item, for dimension `D`.
struct Bytes {
    /// A particle slot of the simulation (real or ghost): every per-particle array.
    particle: f64,
    /// A particle slot while the set-up builds (reference positions, body, velocity, layer,
    /// volume, material, mass, row offset).
    particle_setup: f64,
    /// The set-up's first, unsorted arrays of a real particle (position, body, velocity, order),
    /// held to its end.
    real_setup: f64,
    /// The map of a ghost (source, reflection, shift).
    ghost: f64,
    /// A directed bond: neighbour index and kernel-table offset id.
    bond: f64,
    /// A directed bond of a ghost's row (found, then dropped from the rows).
    ghost_bond: f64,
    /// A cell face: its kind's index, sides, key, band centre, crossing range, flags and the
    /// index of its opening state.
    face: f64,
    /// The opening state of a face that has left its rest (direction, crack plane and crack,
    /// openings, damage openings, increment, traction, cut time) and its face's number.
    held_face: f64,
    /// A crossing in the simulation.
    crossing: f64,
    /// The lattice site of a particle slot while the faces are found.
    site_build: f64,
    /// The entry of a particle slot in the site index, kept to find the crossings of a face
    /// (a hash map: a bucket and a control byte, at the map's load).
    site_index: f64,
    /// What finds the crossings per ghost (its source and index) and per real particle
    /// (whether it is near a face).
    finder_ghost: f64,
    finder_particle: f64,
    /// A pair of the seed's literal bond damage (`i`, `j`, area, damage) with the pair index of
    /// its two bonds.
    pair: f64,
    /// The start-of-step point state and stress of a particle whose stress a step may update
    /// twice (the stencils of the spall planes, the particles with jump slots).
    saved_particle: f64,
    /// An embedded crack: its entity, and the copies of the reference positions and ghost maps.
    embedded: f64,
    /// A lattice layer along x: its plane (kind, openings, traction, area, stiffness, cut, cut
    /// time, cut count, layer offset, start) and its entries of the bond damage.
    layer: f64,
    /// The run's output per real particle, written from memory with the simulation still held:
    /// a snapshot's point arrays (23 numbers, 184 B) or `final.csv`'s row (`3 D + 4` numbers in
    /// full precision), and the particle's damage; calibrated as 22 B per number of the row
    /// (docs/performance.md: 180 B per particle measured in 1D, 200-240 in 2D, 220-390 in 3D).
    output: f64,
}

/// Buckets per entry of a `HashMap` (hashbrown: at most 7/8 full, a power of two).
fn buckets_per_entry(entries: f64) -> f64 {
    if entries < 8.0 {
        return 2.0;
    }
    let buckets = 2f64.powf((entries * 8.0 / 7.0).log2().ceil());
    buckets / entries
}

impl Bytes {
    fn of<const D: usize>(c: &Counts) -> Self {
        let v = size_of::<Vector<D>>() as f64;
        let t = size_of::<Tensor<D>>() as f64;
        let state = size_of::<PointState>() as f64;
        let t3 = size_of::<Tensor3>() as f64;
        let n = c.particles + c.ghosts;
        Bytes {
            // Reference x0, volume, mass, body, material, layer, correction; motion x, v, acc;
            // deformation F, F_dot, P K^T; thermo state, stress, q, c, tangent; impedance,
            // modulus; scratch volumetric rate, xi, xi_dot, f_old, hourglass force, heating; the
            // row offset and the jump start.
            particle: (v + 24.0 + t)
                + 3.0 * v
                + 3.0 * t
                + (state + t3 + 24.0)
                + 16.0
                + (16.0 + 3.0 * v + t)
                + 8.0,
            particle_setup: 2.0 * v + 2.0 + 4.0 + 8.0 + 2.0 + 8.0 + 4.0,
            real_setup: 2.0 * v + 2.0 + 8.0,
            ghost: 4.0 + 2.0 * v,
            bond: 5.0,
            ghost_bond: 4.0,
            face: 2.0 + 8.0 + 8.0 + v + 8.0 + 4.0 + 4.0,
            held_face: size_of::<FaceOpening<D>>() as f64 + 4.0,
            crossing: size_of::<Crossing>() as f64,
            site_build: 8.0 * D as f64,
            site_index: buckets_per_entry(n) * (size_of::<([i64; D], u32)>() as f64 + 1.0),
            finder_ghost: 8.0,
            finder_particle: 1.0,
            pair: 24.0,
            saved_particle: state + t3,
            embedded: size_of::<FaceKind>() as f64 + 8.0 + 3.0 * v + 7.0 * 8.0 + 4.0 + 8.0,
            layer: size_of::<PlaneKind>() as f64 + 24.0 + 9.0 * 8.0 + 1.0 + 4.0,
            output: 16.0 + 22.0 * (3 * D + 4) as f64 + 8.0,
        }
    }
}

/// Estimates the peak resident memory of `setup` from its geometry (see the module's
/// documentation for what is counted).
pub fn estimate<const D: usize>(setup: &Setup<D>) -> Estimate {
    let c = count(setup);
    let b = Bytes::of::<D>(&c);
    let n = c.particles + c.ghosts;
    let bonds = c.bonds * b.bond + c.ghost_bonds * b.ghost_bond;
    let pairs = c.pairs * b.pair + 4.0 * (c.bonds + c.ghost_bonds) * f64::from(c.pairs > 0.0);
    let faces = c.faces + c.embedded;
    // What finds the crossings is kept where there are cohesive faces (the contact faces'
    // are found at the set-up).
    let finder = if c.faces > 0.0 {
        n * b.site_index + c.ghosts * b.finder_ghost + c.particles * b.finder_particle
    } else {
        0.0
    };
    let state_bytes = n * b.particle
        + c.layers * b.layer
        + c.particles * b.real_setup
        + c.ghosts * b.ghost
        + bonds
        + pairs
        + faces * b.face
        + finder
        + c.saved_particles * b.saved_particle
        + c.embedded * b.embedded;
    let crack_build_bytes = if faces > 0.0 {
        n * (b.particle_setup + b.site_build)
            + finder
            + c.layers * b.layer
            + c.particles * b.real_setup
            + c.ghosts * b.ghost
            + bonds
            + pairs
            + faces * b.face
            + c.embedded * b.embedded
    } else {
        0.0
    };
    let output_bytes = c.particles * b.output;
    Estimate {
        counts: c,
        bytes: FIXED_BYTES + (state_bytes + output_bytes).max(crack_build_bytes),
        crack_build_bytes,
        state_bytes,
        crossings_bytes: c.crossings * b.crossing + c.faces * b.held_face,
    }
}

/// The estimate of `setup` checked against `limit`, before anything of the case is allocated:
/// a [`Budget`], or [`crate::Error::Memory`] (naming the spacing, the estimate, the memory
/// there is and the spacing that would fit) where the case needs more.
pub fn budget<const D: usize>(setup: &Setup<D>, limit: Limit) -> crate::Result<Budget> {
    let estimate_at = |dx: f64| {
        let mut other = Setup {
            spacing: dx,
            ..Setup::default()
        };
        other.materials.clone_from(&setup.materials);
        other.bodies.clone_from(&setup.bodies);
        other.symmetry.clone_from(&setup.symmetry);
        other.periodic.clone_from(&setup.periodic);
        other.lattice_rotation = setup.lattice_rotation;
        other.numerics = setup.numerics;
        estimate(&other).bytes
    };
    // On the unturned lattice every box's extents and offsets from the lattice's origin must be
    // whole numbers of spacings (`setup`).
    let origin: Vec<f64> = (0..D)
        .map(|a| {
            setup
                .bodies
                .iter()
                .map(|b| b.lo[a])
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let lengths: Vec<f64> = setup
        .bodies
        .iter()
        .flat_map(|b| (0..D).flat_map(|a| [b.hi[a] - b.lo[a], b.lo[a] - origin[a]]))
        .collect();
    let turned = setup
        .lattice_rotation
        .is_some_and(|r| r != Tensor::<D>::identity());
    let dividing = |dx: f64| {
        if turned {
            return None;
        }
        let (below, above) = crate::particles::dividing_spacings(&lengths, dx)?;
        if (below - dx).abs() <= 1e-9 * dx {
            Some(below)
        } else {
            above
        }
    };
    let resolution = limit::Resolution {
        spacing: setup.spacing,
        dimension: D,
        estimate_at: &estimate_at,
        dividing: &dividing,
    };
    limit::check(estimate(setup), limit, &resolution)
}

impl Estimate {
    /// The estimate and what it counts: `about 2.1 GB (162610 particles, ...)`, and the
    /// crossings a run may add.
    pub fn describe(&self) -> String {
        let mut text = format!("about {} ({})", format_bytes(self.bytes), self.what());
        if self.crossings_bytes > 0.0 {
            text.push_str(&format!(
                ", and up to {} more for the crossings and the opening state of the faces that \
                 near their strength",
                format_bytes(self.crossings_bytes)
            ));
        }
        text
    }

    /// What the estimate counts: particles, ghosts, bonds, faces and crossings, pairs.
    pub fn what(&self) -> String {
        let c = &self.counts;
        let mut what = format!(
            "{} particles, {} ghosts, {} bonds",
            count_text(c.particles),
            count_text(c.ghosts),
            count_text(c.bonds)
        );
        if c.faces > 0.0 {
            what.push_str(&format!(
                ", {} cell faces crossed {} times",
                count_text(c.faces),
                count_text(c.crossings)
            ));
        }
        if c.pairs > 0.0 {
            what.push_str(&format!(", {} pairs", count_text(c.pairs)));
        }
        what
    }
}

/// A count for people: exact below a million, else three significant digits.
fn count_text(x: f64) -> String {
    if x < 1e6 {
        format!("{:.0}", x)
    } else {
        format!("{x:.2e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 3D column at a spacing of 1 nm (3.1e16 particles) is refused under 16 GB, with the
    /// estimate and the finest spacing that fits: the estimate at that spacing fits, and at a
    /// tenth less it does not.
    #[test]
    fn a_huge_case_is_refused_with_its_estimate_and_a_spacing_that_fits() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../cases/plate_impact_3d.toml");
        let sets = vec![String::from("discretisation.spacing=1e-9")];
        let loaded = crate::case::load(&path, &sets).unwrap();
        let limit = Limit::Bytes(16_000_000_000);
        let Err(e) = crate::case::build_within(&loaded, limit, &mut |_| {}) else {
            panic!("built");
        };
        let text = e.to_string();
        let crate::Error::Memory {
            key,
            needed,
            available,
            ..
        } = e
        else {
            panic!("{text}");
        };
        assert_eq!(
            (key.as_str(), available),
            ("discretisation.spacing", 16_000_000_000)
        );
        assert!(needed > 1e18, "{needed:e}");
        assert!(
            text.contains("3.12e16 particles") && text.contains("16.0 GB it may have"),
            "{text}"
        );
        let fits: f64 = text
            .split("a spacing of ")
            .nth(1)
            .and_then(|t| t.split(' ').next())
            .and_then(|t| t.parse().ok())
            .unwrap_or_else(|| panic!("{text}"));
        // The estimate at another spacing, from a build refused at once (a limit of 1 byte), so
        // that nothing is allocated.
        let estimate_at = |dx: f64| {
            let sets = vec![format!("discretisation.spacing={dx:e}")];
            let loaded = crate::case::load(&path, &sets).unwrap();
            match crate::case::build_within(&loaded, Limit::Bytes(1), &mut |_| {}) {
                Err(crate::Error::Memory { needed, .. }) => needed,
                other => panic!("{other:?}"),
            }
        };
        assert!(
            estimate_at(fits) <= 16e9,
            "{fits:e}: {:e}",
            estimate_at(fits)
        );
        assert!(estimate_at(0.9 * fits) > 16e9, "{fits:e}");
    }

    #[test]
    fn a_hash_map_holds_a_power_of_two_of_buckets_at_most_seven_eighths_full() {
        assert_eq!(buckets_per_entry(7.0 * 1024.0 / 8.0), 1024.0 / 896.0);
        assert_eq!(buckets_per_entry(897.0), 2048.0 / 897.0);
    }
}
