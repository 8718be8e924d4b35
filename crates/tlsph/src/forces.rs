//! Forces: the TLSPH momentum equation in interaction-area form, plus hourglass control.
//!
//! ```text
//! m_i a_i = sum_j (P_i K_i^T + P_j K_j^T) A0_ij (1 - D_ij) + f_i^HG,    A0_ij = V0_i V0_j grad_w0_ij
//! ```
//! This is the seed's `F_i = sum_j (sigma_i rho_j/rho_i + sigma_j rho_i/rho_j) A_ij (1 - D_ij)`
//! written in the reference configuration with the nominal stress (transposed into PK1) and the
//! corrected gradient (docs/physics.md 1.5; LAMMPS `pair_smd_tlsph` writes the same). The pair term
//! is antisymmetric, so linear momentum is conserved to round-off, and its power is exactly
//! `-sum_i V0_i P_i : F_dot_i`, the rate of the stress work in the energy equation. The factor
//! `(1 - D_ij)` multiplies the whole pair term, both halves. Each row writes only its own
//! particle.

use crate::bond_state::{RowJumps, RowView};
use crate::bonds::{grad_w0, BondKernels, BondLookup, Bonds, Lookup};
use crate::dim::{Tensor, Vector};
use crate::hourglass;
use crate::kernel::Kernel;
use crate::model::Model;
use crate::particles::Particles;
use crate::topology::Topology;
use rayon::prelude::*;

/// Read-only inputs of the force stage.
pub struct ForceInputs<'a, const D: usize> {
    /// Reference positions.
    pub x0: &'a [Vector<D>],
    /// Reference volumes.
    pub volume0: &'a [f64],
    /// Masses.
    pub mass: &'a [f64],
    /// Lattice layer of each particle.
    pub layer: &'a [u32],
    /// `P K^T` of each particle.
    pub pk: &'a [Tensor<D>],
    /// `F_dot` of each particle over the last step.
    pub f_dot: &'a [Tensor<D>],
    /// `F` at the end of the last step.
    pub f: &'a [Tensor<D>],
    /// Solid positions at the end of the last step.
    pub xi: &'a [Vector<D>],
    /// Material of each particle.
    pub material: &'a [u16],
    /// Ambient longitudinal modulus of each particle (Pa).
    pub modulus: &'a [f64],
    /// Actual velocities.
    pub v: &'a [Vector<D>],
    /// Solid velocities (crack-opening rates removed).
    pub xi_dot: &'a [Vector<D>],
    /// Hourglass impedance `Z` of each particle (kg/(m^2 s)).
    pub impedance: &'a [f64],
    /// Bonds.
    pub bonds: &'a Bonds,
    /// Kernel data of the bonds.
    pub kernels: &'a BondKernels<D>,
    /// The state of the bonds: cut planes, pair damage (0 = intact; empty where there are no
    /// pairs), crack jumps and their rates.
    pub view: RowView<'a, D>,
    /// Smoothing length (m).
    pub h: f64,
    /// Hourglass coefficient `alpha` (-).
    pub hourglass: f64,
    /// Stiffness coefficient `beta` of the interface gap control (-).
    pub interface_stiffness: f64,
    /// Damping coefficient of the interface gap control (-).
    pub interface_damping: f64,
    /// Particles per block of the pair loop ([`pair_block`]).
    pub pair_block: usize,
    /// Global index of particle 0: the blocks are counted from global index 0, so that a
    /// rank's part of a decomposed simulation (`domain`) sums every pair in the order one
    /// process does; 0 in one process.
    pub block_origin: usize,
}

impl<'a, const D: usize> ForceInputs<'a, D> {
    /// The inputs of the force stage: the particles' state, the solid positions `xi` and
    /// velocities `xi_dot` (the plane openings and their rates removed), and `block_origin`,
    /// the global index of particle 0 (0 in one process).
    pub fn new(
        particles: &'a Particles<D>,
        topology: &'a Topology<D>,
        model: &'a Model,
        view: RowView<'a, D>,
        xi: &'a [Vector<D>],
        xi_dot: &'a [Vector<D>],
        block_origin: usize,
    ) -> Self {
        let p = particles;
        let numerics = model.numerics();
        ForceInputs {
            x0: &p.reference.x0,
            volume0: &p.reference.volume0,
            mass: &p.reference.mass,
            layer: &p.reference.layer,
            material: &p.reference.material,
            pk: &p.deformation.pk,
            f_dot: &p.deformation.f_dot,
            f: &p.deformation.f,
            xi,
            v: &p.motion.v,
            xi_dot,
            impedance: model.impedance(),
            modulus: model.modulus(),
            bonds: topology.bonds(),
            kernels: topology.kernels(),
            view,
            h: topology.h(),
            hourglass: numerics.hourglass,
            interface_stiffness: numerics.interface_stiffness,
            interface_damping: numerics.interface_damping,
            pair_block: topology.pair_block(),
            block_origin,
        }
    }
}

/// The fewest particles in a block of the pair loop: blocks are the loop's parallel tasks.
const MIN_BLOCK: usize = crate::numerics::PARALLEL_GRAIN;

/// The block length of the pair loop for `bonds` among `real` particles: the longest index
/// span `j - i` of a bond between two real particles (the particles are sorted by lattice
/// layer, so it is about the particles of the layers a bond spans), and at least 256
/// (`numerics::PARALLEL_GRAIN`). A pair computed in block `b` then writes only into blocks
/// `b` and `b + 1`. It depends on the bonds alone, never on the thread count, so the sums are
/// the same on any number of threads.
pub fn pair_block(bonds: &Bonds, real: usize) -> usize {
    let span = (0..real)
        .map(|i| {
            bonds.neighbour[bonds.row(i)]
                .iter()
                .map(|&j| j as usize)
                .filter(|&j| j < real && j > i)
                .map(|j| j - i)
                .max()
                .unwrap_or(0)
        })
        .max()
        .unwrap_or(0);
    span.max(MIN_BLOCK)
}

/// Computes accelerations and the hourglass heating rate (per unit mass) of every particle.
///
/// `hourglass_force` holds, per particle, the hourglass part of the force of the last
/// evaluation (`f_n`, N); it is read for the heat booking and overwritten with `f_(n+1)`.
pub fn compute_forces<const D: usize>(
    inp: &ForceInputs<D>,
    acc: &mut [Vector<D>],
    heating: &mut [f64],
    hourglass_force: &mut [Vector<D>],
) {
    // Without pair damage (no bond damage model) the loop reads neither the pair index nor
    // the damage of a bond.
    let out = (acc, heating, hourglass_force);
    match (inp.kernels.lookup(), inp.view.pair_damage.is_empty()) {
        (Lookup::Table(lookup), true) => rows::<D, false>(inp, &lookup, out),
        (Lookup::Table(lookup), false) => rows::<D, true>(inp, &lookup, out),
        (Lookup::Computed(lookup), true) => rows::<D, false>(inp, &lookup, out),
        (Lookup::Computed(lookup), false) => rows::<D, true>(inp, &lookup, out),
    }
}

/// The outputs of the force rows: accelerations, heating rates, hourglass forces.
type RowOutputs<'a, const D: usize> = (&'a mut [Vector<D>], &'a mut [f64], &'a mut [Vector<D>]);

/// Each pair once: the stress force and the hourglass force of a pair are antisymmetric
/// (`f_ji = -f_ij`: the kernel gradient, the reference separation and the relative motion
/// change sign, the pair stress `P_i K_i^T + P_j K_j^T`, the weights and the impedance do not),
/// and the heat a pair books is the same on both sides, so a pair is computed from the bond of
/// its lower particle `i < j` and added to both. A bond to a ghost is computed from the real
/// particle's side alone (a ghost is never integrated).
///
/// The pairs are summed by blocks of [`pair_block`] particles in two colours: the even blocks
/// in parallel, then the odd ones. A block writes only into itself and the next block, so two
/// blocks of a colour never write the same particle, and every particle receives its terms in
/// an order fixed by the blocks: the same on any number of threads.
fn rows<const D: usize, const DAMAGE: bool>(
    inp: &ForceInputs<D>,
    lookup: &impl BondLookup<D>,
    (acc, heating, hourglass_force): RowOutputs<D>,
) {
    let n = acc.len();
    // The time-centred heat booking (see `row_pairs`) starts with the last step's hourglass
    // force of each particle: `-1/2 f_n . v_i`.
    acc.par_iter_mut()
        .zip(heating.par_iter_mut())
        .zip(hourglass_force.par_iter_mut())
        .with_max_len(crate::numerics::PARALLEL_GRAIN)
        .enumerate()
        .for_each(|(i, ((a, q), hg))| {
            *q = -0.5 * hg.dot(&inp.v[i]);
            *a = Vector::<D>::zeros();
            *hg = Vector::<D>::zeros();
        });
    let block = inp.pair_block.max(1);
    // Where the first block of the global numbering that holds a local particle starts,
    // relative to particle 0 (at or before it).
    let phase = inp.block_origin % (2 * block);
    for colour in 0..2 {
        // The first block of this colour with a row at or after particle 0 starts at
        // `first - skip` (blocks are cut from the front when they start before particle 0).
        let mut first = (colour * block) as isize - phase as isize;
        if first + block as isize <= 0 {
            first += 2 * block as isize;
        }
        let from = (first.max(0) as usize).min(n);
        let head = (first + 2 * block as isize).clamp(0, n as isize) as usize - from;
        let (acc_head, acc_rest) = acc[from..].split_at_mut(head);
        let (heat_head, heat_rest) = heating[from..].split_at_mut(head);
        let (hg_head, hg_rest) = hourglass_force[from..].split_at_mut(head);
        let rest = from + head;
        let head_rows = from..((first + block as isize).max(0) as usize).min(n);
        rayon::iter::once((from, head_rows, (acc_head, heat_head, hg_head)))
            .chain(
                acc_rest
                    .par_chunks_mut(2 * block)
                    .zip(heat_rest.par_chunks_mut(2 * block))
                    .zip(hg_rest.par_chunks_mut(2 * block))
                    .enumerate()
                    .map(|(c, ((a, q), hg))| {
                        let lo = rest + 2 * block * c;
                        (lo, lo..(lo + block).min(n), (a, q, hg))
                    }),
            )
            .for_each(|(lo, rows, (acc, heating, hourglass_force))| {
                let mut out = Block {
                    acc,
                    heating,
                    hourglass_force,
                    lo,
                    n,
                };
                let arrays = RowArrays::new(inp);
                for i in rows {
                    row_pairs::<D, DAMAGE>(inp, &arrays, lookup, i, &mut out);
                }
            });
    }
    // Completes the booking: `+1/2 f_(n+1) . v_i` of the particle's own new hourglass force.
    acc.par_iter_mut()
        .zip(heating.par_iter_mut())
        .zip(hourglass_force.par_iter())
        .with_max_len(crate::numerics::PARALLEL_GRAIN)
        .enumerate()
        .for_each(|(i, ((a, q), hg))| {
            *q = (*q + 0.5 * hg.dot(&inp.v[i])) / inp.mass[i];
            *a /= inp.mass[i];
        });
}

/// The outputs of a block of [`rows`] and the next one (its pairs reach at most one block on),
/// from particle `lo`; `n` real particles.
struct Block<'a, const D: usize> {
    acc: &'a mut [Vector<D>],
    heating: &'a mut [f64],
    hourglass_force: &'a mut [Vector<D>],
    lo: usize,
    n: usize,
}

impl<const D: usize> Block<'_, D> {
    /// Adds the pair `i`-`j`: the force `f` of `j` on `i` (its hourglass part `f_hg`) to `i` and
    /// its opposite to `j` if `j` is real, and the pair's heat `heat` (W) to both.
    #[inline(always)]
    fn add(&mut self, i: usize, j: usize, f: Vector<D>, f_hg: Vector<D>, heat: f64) {
        let k = i - self.lo;
        self.acc[k] += f;
        self.hourglass_force[k] += f_hg;
        self.heating[k] += heat;
        if j < self.n {
            let k = j - self.lo;
            self.acc[k] -= f;
            self.hourglass_force[k] -= f_hg;
            self.heating[k] += heat;
        }
    }
}

/// The per-particle arrays the pair loop reads at a neighbour `j`, every one cut to the same
/// length `n` once per block of rows: after the one test `j < n` of a bond, the compiler drops
/// the bounds checks of the reads.
struct RowArrays<'a, const D: usize> {
    n: usize,
    volume0: &'a [f64],
    pk: &'a [Tensor<D>],
    material: &'a [u16],
    layer: &'a [u32],
    impedance: &'a [f64],
    f_dot: &'a [Tensor<D>],
    xi_dot: &'a [Vector<D>],
    xi: &'a [Vector<D>],
    v: &'a [Vector<D>],
}

impl<'a, const D: usize> RowArrays<'a, D> {
    #[inline(always)]
    fn new(inp: &ForceInputs<'a, D>) -> Self {
        let n = inp.pk.len();
        RowArrays {
            n,
            volume0: &inp.volume0[..n],
            pk: &inp.pk[..n],
            material: &inp.material[..n],
            layer: &inp.layer[..n],
            impedance: &inp.impedance[..n],
            f_dot: &inp.f_dot[..n],
            xi_dot: &inp.xi_dot[..n],
            xi: &inp.xi[..n],
            v: &inp.v[..n],
        }
    }
}

/// The pairs of particle `i` it computes ([`rows`]): its bonds to real particles `j > i` and to
/// ghosts. Each is added into `out` ([`Block::add`]): the total force of `j` on `i`, its
/// hourglass part, and the pair's heat (W) for each of the two particles.
///
/// The heat books the work of the hourglass forces over the two half kicks they act in,
/// time-centred: in total `-1/2 sum_i (f_i^n + f_i^(n+1)) . v_i^(n+1/2)` (`f_i` the hourglass
/// force on particle `i`), so total energy is conserved. Each particle of a pair books
/// `1/2 f_ij^(n+1) . v_ji`, the dissipation where it happens; since
/// `sum_ij f_ij . v_ji = -2 sum_i f_i . v_i`, adding `1/2 (f_i^(n+1) - f_i^n) . v_i` per
/// particle (`rows`) makes the total exactly the time-centred one, and needs only the
/// particle's hourglass force of the step before, not a second evaluation of every pair
/// force from the rates of the step before.
#[inline(always)]
fn row_pairs<const D: usize, const DAMAGE: bool>(
    inp: &ForceInputs<D>,
    arrays: &RowArrays<D>,
    lookup: &impl BondLookup<D>,
    i: usize,
    out: &mut Block<D>,
) {
    match inp.view.jumps.row(i, inp.bonds.row(i).len()) {
        None => row_pairs_with::<D, DAMAGE>(inp, arrays, lookup, i, (), out),
        Some(slots) => row_pairs_with::<D, DAMAGE>(inp, arrays, lookup, i, slots, out),
    }
}

#[inline(always)]
fn row_pairs_with<const D: usize, const DAMAGE: bool>(
    inp: &ForceInputs<D>,
    arrays: &RowArrays<D>,
    lookup: &impl BondLookup<D>,
    i: usize,
    slots: impl RowJumps<D>,
    out: &mut Block<D>,
) {
    let hg_scale = 1.0 / inp.h;
    let &RowArrays {
        n,
        volume0,
        pk,
        material,
        layer,
        impedance,
        f_dot,
        xi_dot,
        xi,
        v,
    } = arrays;
    let volume0_i = volume0[i];
    let pk_i = pk[i];
    let material_i = material[i];
    let uncut = inp.view.cuts.uncut_span(layer[i]);
    let z_i = impedance[i];
    let f_dot_i = f_dot[i];
    let xi_dot_i = xi_dot[i];
    let xi_i = xi[i];
    let v_i = v[i];
    let row = inp.bonds.row(i);
    let neighbours = &inp.bonds.neighbour[row.clone()];
    // A row is sorted by index (`bonds`): the pairs with `j < i` come first and are computed
    // from `j`'s row.
    let first = neighbours.partition_point(|&j| (j as usize) < i);
    let start = row.start;
    for (k, &j) in (first..).zip(&neighbours[first..]) {
        let j = j as usize;
        assert!(j < n, "bond {} of particle {i} to {j} of {n}", start + k);
        let slot = slots.slot(k);
        let damage = if DAMAGE {
            inp.view.pair_damage[inp.bonds.pair[start + k] as usize]
        } else {
            0.0
        };
        let intact = 1.0 - damage;
        let bond = lookup.bond(start + k, inp.x0, i, j);
        let g = bond.grad_w0;
        let volumes = volume0_i * volume0[j];
        let area = g * volumes;
        let stress_force = (pk_i + pk[j]) * area;
        let f = stress_force * intact;
        let mut heat = 0.0;
        if damage > 0.0 && damage < 1.0 {
            // A partly damaged bond keeps its full weight in F (`damage::bond`): the work
            // of the force it no longer carries goes to heat, half to each particle.
            heat += 0.5 * damage * stress_force.dot(&(v_i - v[j]));
        }
        let same_material = material_i == material[j];
        // The gap control across a material interface is part of the coupling, not an option.
        if (same_material && inp.hourglass <= 0.0)
            || uncut.crosses(layer[j])
            || slot.is_some_and(|s| s.cut)
        {
            out.add(i, j, f, Vector::<D>::zeros(), heat);
            continue;
        }
        let x0_ij = bond.x0_ij;
        let weight = volumes * bond.w * hg_scale * intact;
        let z = 0.5 * (z_i + impedance[j]);
        let mut xi_dot_ij = xi_dot[j] - xi_dot_i;
        if let Some(s) = slot {
            xi_dot_ij -= s.rate;
        }
        let now = if same_material {
            hourglass::pair_force(
                inp.hourglass,
                z,
                weight,
                &f_dot_i,
                &f_dot[j],
                &x0_ij,
                &xi_dot_ij,
            )
        } else {
            // The solid separation only for the gap control.
            let mut xi_ij = xi[j] - xi_i;
            if let Some(s) = slot {
                xi_ij -= s.jump;
            }
            let modulus = inp.modulus[i].min(inp.modulus[j]);
            hourglass::interface_pair_force(
                inp.interface_damping,
                inp.interface_stiffness,
                z,
                modulus,
                inp.h,
                weight,
                &inp.f[i],
                &inp.f[j],
                &f_dot_i,
                &f_dot[j],
                &x0_ij,
                &xi_ij,
                &xi_dot_ij,
            )
        };
        heat += 0.5 * now.dot(&(v[j] - v_i));
        out.add(i, j, f + now, now, heat);
    }
}

/// The stress part of the force that particle `j` exerts on particle `i` (no hourglass).
#[inline]
pub fn pair_stress_force<const D: usize>(
    i: usize,
    j: usize,
    x0: &[Vector<D>],
    volume0: &[f64],
    pk: &[Tensor<D>],
    kernel: Kernel,
    h: f64,
) -> Vector<D> {
    let g = grad_w0(kernel, h, &x0[i], &x0[j]);
    (pk[i] + pk[j]) * g * (volume0[i] * volume0[j])
}
