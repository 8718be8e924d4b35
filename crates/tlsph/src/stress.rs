//! The stress stage: new deformation gradient and constitutive update of one particle.
//!
//! Rotations come from the polar decomposition in `D` dimensions and are embedded in 3 x 3;
//! the first Piola-Kirchhoff stress is `P = J sigma F^-T` (docs/physics.md 1.4), of which the force
//! stage needs `P K^T` in `D x D`.

use crate::bond_state::{RowJumps, RowView, Stencil};
use crate::bonds::{BondKernels, BondLookup, Bonds, Lookup};
use crate::dim::{project, Tensor, Tensor3, Vector};
use crate::material::{BulkViscosity, Material, PointState, PointUpdate, StepKinematics};
use crate::model::{Body, Model};
use crate::numerics::PARALLEL_GRAIN;
use crate::particles::{Deformation, Motion, Reference, Thermo};
use crate::topology::Topology;
use rayon::prelude::*;
use std::ops::Range;

/// Read-only inputs of the stress stage.
pub struct StressInputs<'a, const D: usize> {
    /// Current positions.
    pub x: &'a [Vector<D>],
    /// The state of the bonds: layer offsets, cut planes, stencils, pair damage, jumps.
    pub view: RowView<'a, D>,
    /// Lattice layer of each particle.
    pub layer: &'a [u32],
    /// Reference positions.
    pub x0: &'a [Vector<D>],
    /// Reference volumes.
    pub volume0: &'a [f64],
    /// Kinematic correction matrices (all bonds, as the stencil of [`deformation_gradient_solid`]).
    pub correction: &'a [Tensor<D>],
    /// Material index of each particle.
    pub material_of: &'a [u16],
    /// Body index of each particle.
    pub body_of: &'a [u16],
    /// Bodies (their reference boxes place the bonded interfaces, [`own_share`]).
    pub bodies: &'a [Body],
    /// Materials.
    pub materials: &'a [Material],
    /// Deformation gradient at the start of the step.
    pub f_old: &'a [Tensor<D>],
    /// Bonds.
    pub bonds: &'a Bonds,
    /// Kernel data of the bonds.
    pub kernels: &'a BondKernels<D>,
    /// The longest span of a bond in lattice layers (`Topology::layer_reach`).
    pub layer_reach: usize,
    /// Step.
    pub dt: f64,
    /// Bulk viscosity.
    pub viscosity: BulkViscosity,
}

impl<'a, const D: usize> StressInputs<'a, D> {
    /// The inputs of the stress stage of a step of `dt` from the start-of-step `F` `f_old`.
    pub fn new(
        reference: &'a Reference<D>,
        motion: &'a Motion<D>,
        topology: &'a Topology<D>,
        model: &'a Model,
        view: RowView<'a, D>,
        f_old: &'a [Tensor<D>],
        dt: f64,
    ) -> Self {
        StressInputs {
            x: &motion.x,
            view,
            layer: &reference.layer,
            x0: &reference.x0,
            volume0: &reference.volume0,
            correction: &reference.correction,
            material_of: &reference.material,
            body_of: &reference.body,
            bodies: model.bodies(),
            materials: model.materials(),
            f_old,
            bonds: topology.bonds(),
            kernels: topology.kernels(),
            layer_reach: topology.layer_reach(),
            dt,
            viscosity: model.viscosity(),
        }
    }
}

/// What the stress stage keeps through a step: the start-of-step `F` (swapped out of the
/// particles, which the stage writes in place), the start-of-step point state and stress of
/// the particles a return map may update again, and the volumetric rate of every particle over
/// the step.
#[derive(Debug, Clone, Default)]
pub struct StressScratch<const D: usize> {
    /// Deformation gradient at the start of the step.
    pub f_old: Vec<Tensor<D>>,
    /// The start-of-step state of the particles the return maps may update again.
    pub start: StartState,
    /// `tr(F_dot F^-1)` of every particle over the last step (1/s).
    pub volumetric_rate: Vec<f64>,
}

/// The start-of-step point state and stress of the particles `range`: the hull of the
/// particles that the return maps may update again (`damage::Damage::restressed`).
#[derive(Debug, Clone, Default)]
pub struct StartState {
    /// The particles.
    pub range: Range<usize>,
    /// Their point state at the start of the step.
    pub state: Vec<PointState>,
    /// Their stress at the start of the step.
    pub stress: Vec<Tensor3>,
}

impl StartState {
    /// The buffers for the particles `range`.
    pub fn new(range: Range<usize>) -> Self {
        StartState {
            state: vec![PointState::default(); range.len()],
            stress: vec![Tensor3::zeros(); range.len()],
            range,
        }
    }
}

impl<const D: usize> StressScratch<D> {
    /// Keeps the start-of-step state for the stress stage, which writes the new one in place:
    /// `F` by swapping buffers (`F_dot` and the buffer swapped out are rewritten in full by
    /// the stress stage before they are read), the point state and the stress by a copy for
    /// the particles of `start`.
    pub fn begin(&mut self, d: &mut Deformation<D>, t: &Thermo) {
        std::mem::swap(&mut self.f_old, &mut d.f);
        let s = &mut self.start;
        s.state.copy_from_slice(&t.state[s.range.clone()]);
        s.stress.copy_from_slice(&t.stress[s.range.clone()]);
    }
}

/// Stress update of the particles `owned` (`only = None`), or again of the listed particles
/// (ascending, within `start`) from the start of the step (the return map of a plane or a
/// face): new `F`, `F_dot`, `P K^T`, point state, stress, viscous pressure, sound speed,
/// tangent and volumetric rate, written in place.
pub fn update_rows<const D: usize>(
    inp: &StressInputs<D>,
    d: &mut Deformation<D>,
    t: &mut Thermo,
    volumetric_rate: &mut [f64],
    start: &StartState,
    owned: Range<usize>,
    only: Option<&[u32]>,
) {
    if let Some(list) = only {
        let from = start.range.start;
        let update = |&i: &u32| {
            let k = i as usize - from;
            update_particle(inp, i as usize, &start.state[k], &start.stress[k])
        };
        // A stencil of a plane or a few faces is a handful of particles, not worth a parallel
        // dispatch; the particles of a crack's faces are computed on every thread, then
        // written in place.
        let updates: Vec<_> = if list.len() < 64 {
            list.iter().map(update).collect()
        } else {
            list.par_iter().with_min_len(16).map(update).collect()
        };
        for (&i, (f_new, f_dot, u, pk_new)) in list.iter().zip(updates) {
            let i = i as usize;
            d.f[i] = f_new;
            d.f_dot[i] = f_dot;
            d.pk[i] = pk_new;
            t.state[i] = u.state;
            t.stress[i] = u.stress;
            t.viscous_pressure[i] = u.viscous_pressure;
            t.sound_speed[i] = u.sound_speed;
            t.tangent[i] = u.tangent;
            volumetric_rate[i] = u.volumetric_rate;
        }
        return;
    }
    // The owned particles; the halo's state comes from its owners (`halo::Halo::exchange_trial`).
    let range = owned;
    let start = range.start;
    let r = || range.clone();
    (
        d.f[r()].par_iter_mut(),
        d.f_dot[r()].par_iter_mut(),
        d.pk[r()].par_iter_mut(),
        t.state[r()].par_iter_mut(),
        t.stress[r()].par_iter_mut(),
        t.viscous_pressure[r()].par_iter_mut(),
        t.sound_speed[r()].par_iter_mut(),
        t.tangent[r()].par_iter_mut(),
        volumetric_rate[r()].par_iter_mut(),
    )
        .into_par_iter()
        .with_max_len(PARALLEL_GRAIN)
        .enumerate()
        .for_each(|(k, (f, fd, pk, state, stress, q, c, tangent, tr))| {
            // Inlined (`update_particle`), so that the update is written in place.
            let (f_new, f_dot, u, pk_new) = update_particle(inp, start + k, state, stress);
            *f = f_new;
            *fd = f_dot;
            *pk = pk_new;
            *state = u.state;
            *stress = u.stress;
            *q = u.viscous_pressure;
            *c = u.sound_speed;
            *tangent = u.tangent;
            *tr = u.volumetric_rate;
        });
}

/// Solid position of particle `j`: its position minus the offset of its layer along x.
#[inline]
pub fn solid_position<const D: usize>(
    x: &[Vector<D>],
    layer: &[u32],
    offsets: &[f64],
    j: usize,
) -> Vector<D> {
    let mut p = x[j];
    p[0] -= offsets[layer[j] as usize];
    p
}

/// New `F`, its rate, the constitutive update and the new `P K^T` of particle `i`, from its
/// point state `old` and total stress `stress_old` at the start of the step (passed apart from
/// the inputs, because the stress stage writes the new ones in place). Inlined into the stress
/// row, so that the update is written into the particle's arrays without a copy.
#[inline(always)]
pub fn update_particle<const D: usize>(
    inp: &StressInputs<D>,
    i: usize,
    old: &PointState,
    stress_old: &Tensor3,
) -> (Tensor<D>, Tensor<D>, PointUpdate, Tensor<D>) {
    let kin = StepKinematics::new(inp.f_old[i], deformation_gradient_solid(inp, i), inp.dt);
    let material = &inp.materials[inp.material_of[i] as usize];
    let out = material.update(old, stress_old, &kin, &inp.viscosity);
    // The forces use the kinematic correction (recomputed for a particle with failed bonds,
    // `damage::bond`), so that the pair forces stay work-conjugate to `F`.
    let pk = pk_of(&out.stress, kin.j_new, &kin.f_new_inv, &inp.correction[i]);
    (kin.f_new, kin.f_dot, out, pk)
}

/// `P K^T` with `P = J sigma F^-T`, in `D x D`, from the Jacobian `j` and the inverse `f_inv`
/// of `F` (zero where `F` is singular).
fn pk_of<const D: usize>(
    stress: &Tensor3,
    j: f64,
    f_inv: &Tensor<D>,
    correction: &Tensor<D>,
) -> Tensor<D> {
    project::<D>(stress) * f_inv.transpose() * j * correction.transpose()
}

/// `kinematics::deformation_gradient` over the kinematic stencil of `i`, written out so that the
/// data of `i` is loaded once per row.
///
/// **Bonded material interfaces: the mapped neighbour.** A bond `i -> j` into another material
/// across a bonded interface crosses the interface at the fraction `t` of its reference segment
/// ([`own_share`]). For the piecewise-linear field of the bonded interface (each side strained
/// as its own material, `F_i` and `F_j`) the solid separation is
/// `s_ij = F_i t X_ij + F_j (1 - t) X_ij`, so the separation the bond would have were it all
/// in `i`'s material is
///
/// ```text
/// s~_ij = s_ij + (F_i - F_j) (1 - t) X_ij
/// ```
/// with the start-of-step `F_i`, `F_j` (an explicit lag of one step; the map contracts, the
/// weight of the cross bonds in `B_i` times `1 - t` being about 0.27 on either side). With `s~`
/// the whole stencil is used (the all-bond correction): the result is exactly `F_i` for that
/// field, so the two strains are not mixed (the odd-even pattern a straddling kernel gives,
/// `hourglass`), and unlike a one-sided stencil (own-material bonds only) the interface
/// particles' stress sees the gap between the two sides. With the one-sided stencil that gap
/// was held only by the gap control (`hourglass::interface_pair_force`), a Kelvin-Voigt element
/// of stiffness ~0.16 M_PMMA/dx and damping ~0.19 (Z_Cu + Z_PMMA)/2: the transmitted stress rose
/// with the time constant `(c + Z_series)/k` ~ 28 ns at dx = 5 um (docs/interfaces.md).
///
/// The plain rows (most of a run's: `plain_gradient_row`) are inlined into the point update;
/// the others are a call.
#[inline(always)]
pub fn deformation_gradient_solid<const D: usize>(inp: &StressInputs<D>, i: usize) -> Tensor<D> {
    match inp.kernels.lookup() {
        Lookup::Table(lookup) => gradient_row(inp, &lookup, i),
        Lookup::Computed(lookup) => gradient_row(inp, &lookup, i),
    }
}

#[inline(always)]
fn gradient_row<const D: usize>(
    inp: &StressInputs<D>,
    lookup: &impl BondLookup<D>,
    i: usize,
) -> Tensor<D> {
    if !inp.view.jumps.has(i) {
        if let Some(f) = plain_gradient_row(inp, lookup, i) {
            return f;
        }
    }
    general_gradient_row(inp, lookup, i)
}

#[inline(never)]
fn general_gradient_row<const D: usize>(
    inp: &StressInputs<D>,
    lookup: &impl BondLookup<D>,
    i: usize,
) -> Tensor<D> {
    match inp.view.jumps.row(i, inp.bonds.row(i).len()) {
        None => gradient_row_with(inp, lookup, i, ()),
        Some(slots) => gradient_row_with(inp, lookup, i, slots),
    }
}

/// The row of [`gradient_row_with`] where nothing but the bonds themselves enters: no crack
/// jump on any bond (the caller checks), no failed bond in the stencil, one layer offset
/// `o` over all the layers a bond of `i` can reach, and every neighbour of `i`'s material;
/// `None` where one of these fails (then the general row). It sums the same terms in the same
/// order, `((x_j - o) - (x_i - o)) grad_w0^T V_j`, so the result is the same to the bit; it
/// only loads less per bond (most rows of a run are plain).
#[inline(always)]
fn plain_gradient_row<const D: usize>(
    inp: &StressInputs<D>,
    lookup: &impl BondLookup<D>,
    i: usize,
) -> Option<Tensor<D>> {
    if inp.view.stencil.get(i).is_some_and(|&s| s != Stencil::Full) {
        return None;
    }
    let layer_i = inp.layer[i] as usize;
    let reach = layer_i.saturating_sub(inp.layer_reach)
        ..(layer_i + inp.layer_reach + 1).min(inp.view.offsets.len());
    let o = inp.view.offsets[layer_i];
    if !inp.view.offsets[reach]
        .iter()
        .all(|p| p.to_bits() == o.to_bits())
    {
        return None;
    }
    let n = inp.x.len();
    let (x, material_of, volume0) = (&inp.x[..n], &inp.material_of[..n], &inp.volume0[..n]);
    let material_i = material_of[i];
    let mut xi_i = x[i];
    xi_i[0] -= o;
    let mut sum = Tensor::<D>::zeros();
    let row = inp.bonds.row(i);
    let start = row.start;
    for (k, &j) in inp.bonds.neighbour[row].iter().enumerate() {
        let j = j as usize;
        assert!(j < n, "bond {} of particle {i} to {j} of {n}", start + k);
        if material_of[j] != material_i {
            return None;
        }
        let mut xi_j = x[j];
        xi_j[0] -= o;
        let grad_w0 = lookup.grad_w0(start + k, inp.x0, i, j);
        sum += (xi_j - xi_i) * grad_w0.transpose() * volume0[j];
    }
    Some(sum * inp.correction[i])
}

#[inline(always)]
fn gradient_row_with<const D: usize>(
    inp: &StressInputs<D>,
    lookup: &impl BondLookup<D>,
    i: usize,
    slots: impl RowJumps<D>,
) -> Tensor<D> {
    let stencil = inp.view.stencil.get(i).copied().unwrap_or_default();
    if stencil == Stencil::Isolated {
        return inp.f_old[i];
    }
    let detached = stencil == Stencil::Detached;
    // Every array read at a neighbour `j` cut to one length: after the one test of `j`
    // below, the compiler drops the bounds checks of the reads.
    let n = inp.x.len();
    let (x, layer, material_of, volume0) = (
        &inp.x[..n],
        &inp.layer[..n],
        &inp.material_of[..n],
        &inp.volume0[..n],
    );
    let material_i = material_of[i];
    let layer_i = layer[i];
    let f_old_i = inp.f_old[i];
    let xi_i = solid_position(x, layer, inp.view.offsets, i);
    let mut sum = Tensor::<D>::zeros();
    let row = inp.bonds.row(i);
    let start = row.start;
    for (k, &j) in inp.bonds.neighbour[row].iter().enumerate() {
        let j = j as usize;
        assert!(j < n, "bond {} of particle {i} to {j} of {n}", start + k);
        let layer_j = layer[j];
        let slot = slots.slot(k);
        let bonded_interface = material_of[j] != material_i
            && !inp.view.cuts.crosses_cut(layer_i, layer_j)
            && !slot.is_some_and(|s| s.cut);
        // Failed bonds of the seed's literal bond damage leave the stencil (`damage::bond`).
        if detached && inp.view.pair_damage[inp.bonds.pair[start + k] as usize] >= 1.0 {
            continue;
        }
        let mut xi_j = x[j];
        xi_j[0] -= inp.view.offsets[layer_j as usize];
        if let Some(s) = slot {
            xi_j -= s.jump;
        }
        if bonded_interface {
            let x0_ij = lookup.bond(start + k, inp.x0, i, j).x0_ij;
            let t = own_share(
                &inp.x0[i],
                &x0_ij,
                &inp.bodies[inp.body_of[i] as usize],
                &inp.bodies[inp.body_of[j] as usize],
            );
            xi_j += (f_old_i - inp.f_old[j]) * x0_ij * (1.0 - t);
        }
        let grad_w0 = lookup.grad_w0(start + k, inp.x0, i, j);
        sum += (xi_j - xi_i) * grad_w0.transpose() * volume0[j];
    }
    sum * inp.correction[i]
}

/// Fraction `t` of the reference segment `X_i -> X_i + X_ij` of a bond that lies in the box of
/// `own` (the body of `i`) before it crosses the face that `own` shares with `other` (the body
/// of `j`): `t = (X_face - X_i,a) / X_ij,a` on the axis `a` along which the two boxes touch
/// (the smallest such `t` where they touch along several), clamped to `[0, 1]`; 1/2 where no
/// shared face is crossed.
pub fn own_share<const D: usize>(
    x0_i: &Vector<D>,
    x0_ij: &Vector<D>,
    own: &Body,
    other: &Body,
) -> f64 {
    let touch = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (a.abs() + b.abs()).max(1e-300);
    let mut share = f64::INFINITY;
    for a in 0..D {
        let face = if x0_ij[a] > 0.0 && touch(own.hi[a], other.lo[a]) {
            own.hi[a]
        } else if x0_ij[a] < 0.0 && touch(own.lo[a], other.hi[a]) {
            own.lo[a]
        } else {
            continue;
        };
        share = share.min((face - x0_i[a]) / x0_ij[a]);
    }
    if share.is_finite() {
        share.clamp(0.0, 1.0)
    } else {
        0.5
    }
}
