//! `Simulation<D>` owns the state and advances it; `step()` reads like the algorithm.
//!
//! Stage order of one step (velocity Verlet, docs/physics.md 1.9):
//! 1. `dt` from the CFL condition;
//! 2. half kick `v += dt/2 a`, drift `x += dt v`; ghosts (symmetry planes) follow their
//!    sources;
//! 3. `compute_stress`: new `F` of every particle from solid positions, constitutive update;
//! 4. `resolve_openings`: the return map of the openable lattice planes (contact: no tension
//!    across a cut plane, closure first under compression), which re-updates the particles
//!    around a plane whose opening changed;
//! 5. commit the new state, energy of the opening work to heat; bond damage of the seed's
//!    literal variant (`damage::bond`);
//! 6. `compute_forces`: pair stress forces and hourglass control; hourglass power to heat;
//! 7. half kick; stability check (non-finite state or `J <= 0` stops the run with the particle,
//!    its body and the step).

use crate::bonds::{BondKernels, Bonds, Pairs};
use crate::cracks::{CrackHost, Cracks, Jumps};
use crate::damage::bond::BondDamage;
use crate::dim::{det, Tensor, Tensor3, Vector};
use crate::domain::Domain;
use crate::error::{Error, Result};
use crate::forces::{compute_forces, ForceInputs};
use crate::halo::Ghosts;
use crate::integrate::{kick_drift, stable_dt};
use crate::material::{BulkViscosity, Material, PointState};
use crate::numerics::{Numerics, PARALLEL_GRAIN};
use crate::particles::{Lattice, Particles};
use crate::planes::Planes;
use crate::stress::{update_particle, StressInputs};
use rayon::prelude::*;

/// A body of the simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name from the case file.
    pub name: String,
    /// Index into [`Simulation::materials`].
    pub material: usize,
    /// Reference box, lower corner (m).
    pub lo: Vec<f64>,
    /// Reference box, upper corner (m).
    pub hi: Vec<f64>,
}

/// Per-step work arrays, kept to avoid allocation in the loop.
///
/// The stress stage writes the new state in place (`Deformation`, `Thermo`); the start-of-step
/// `F` is kept by swapping it into `f_old` first, the
/// start-of-step point state and stress only where they are read again: for the particles
/// that the return map of the openable planes may update again (`saved`) and, the stress, for
/// the interface particles (`interface_stress_old`).
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch<const D: usize> {
    pub offsets: Vec<f64>,
    /// The particles whose start-of-step point state and stress `state_start` and
    /// `stress_start` hold: the hull of the stencils of the openable planes.
    pub saved: std::ops::Range<usize>,
    pub state_start: Vec<PointState>,
    pub stress_start: Vec<Tensor3>,
    /// Start-of-step stress of each of `Simulation::interface_particles`.
    pub interface_stress_old: Vec<Tensor3>,
    pub volumetric_rate: Vec<f64>,
    pub xi_dot: Vec<Vector<D>>,
    pub xi: Vec<Vector<D>>,
    pub f_old: Vec<Tensor<D>>,
    /// Hourglass part of the force on each particle at the last force evaluation (N), for
    /// the time-centred heat booking of `forces::compute_forces`.
    pub hourglass_force: Vec<Vector<D>>,
    pub heating: Vec<f64>,
}

/// A TLSPH simulation in `D` dimensions.
#[derive(Debug, Clone)]
pub struct Simulation<const D: usize> {
    /// Particle state.
    pub particles: Particles<D>,
    /// Directed reference bonds.
    pub bonds: Bonds,
    /// Kernel data of the bonds (a table by lattice offset).
    pub bond_kernels: BondKernels<D>,
    /// Undirected pairs with their state (empty, and `bonds.pair` too, where no material has a
    /// bond damage law).
    pub pairs: Pairs,
    /// Openable lattice planes normal to x.
    pub planes: Planes,
    /// Openable faces of the lattice's cells (cracks in any direction, contact on a turned
    /// lattice).
    pub cracks: Cracks<D>,
    /// Bond damage of the seed's literal Cochran-Banner variant (inactive otherwise).
    pub bond_damage: BondDamage,
    /// The reference lattice.
    pub lattice: Lattice<D>,
    /// Particles of layer `k` are `layer_start(k)..layer_start(k + 1)`.
    pub layer_start: Vec<usize>,
    /// Materials.
    pub materials: Vec<Material>,
    /// Material names.
    pub material_names: Vec<String>,
    /// Bodies.
    pub bodies: Vec<Body>,
    /// Numerical parameters.
    pub numerics: Numerics,
    /// Smoothing length `h` (m).
    pub h: f64,
    /// Longest bond span in layers.
    pub layer_reach: usize,
    /// Particles per block of the force stage's pair loop (`forces::pair_block`): at least
    /// the longest index span of a bond between two real particles.
    pub pair_block: usize,
    /// Hourglass impedance of each particle (kg/(m^2 s)).
    pub impedance: Vec<f64>,
    /// Ambient longitudinal modulus `rho0 c_L0^2` of each particle (Pa).
    pub modulus: Vec<f64>,
    /// Particles with bonds into another material (mapped across the bonded interface in `F`,
    /// `stress::deformation_gradient_solid`).
    pub interface_particles: Vec<usize>,
    /// Their all-bond deformation gradient at the end of the last step.
    pub interface_f: Vec<Tensor<D>>,
    /// Number of real particles (indices `0..real`); the ghosts follow.
    pub real: usize,
    /// Mirror particles across the symmetry planes (indices `real..`).
    pub ghosts: Ghosts<D>,
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Last time step (s).
    pub last_dt: f64,
    pub(crate) scratch: Scratch<D>,
    /// This rank's slab where the simulation is decomposed over several processes
    /// (`domain`, docs/parallel.md); `None` in one process.
    pub domain: Option<Domain>,
}

impl<const D: usize> Simulation<D> {
    /// Number of (real) particles; the ghosts of the symmetry planes are not counted.
    pub fn len(&self) -> usize {
        self.real
    }

    /// Whether the simulation has no particles.
    pub fn is_empty(&self) -> bool {
        self.real == 0
    }

    /// Bulk-viscosity parameters.
    pub fn viscosity(&self) -> BulkViscosity {
        BulkViscosity {
            quadratic: self.numerics.viscosity_quadratic,
            linear: self.numerics.viscosity_linear,
            length: self.lattice.spacing,
        }
    }

    /// The particles this process owns: all real ones in one process, the slab's over
    /// several.
    pub fn owned(&self) -> std::ops::Range<usize> {
        self.domain
            .as_ref()
            .map_or(0..self.real, |d| d.owned.clone())
    }

    /// Number of real particles over all ranks (`len` in one process).
    pub fn global_len(&self) -> usize {
        self.domain.as_ref().map_or(self.real, |d| d.global_real)
    }

    /// Global index of local particle `i`.
    pub fn global_index(&self, i: usize) -> usize {
        self.domain.as_ref().map_or(i, |d| d.first + i)
    }

    /// `init` with the owned particles folded in by `fold`, in global particle order over all
    /// ranks (`Domain::fold`): collective over several ranks, the same to the bit as one
    /// process's loop.
    pub fn fold_owned(&self, init: &[f64], fold: impl Fn(&mut [f64], usize)) -> Vec<f64> {
        let owned = self.owned();
        let local = |carry: &mut [f64]| owned.clone().for_each(|i| fold(carry, i));
        match &self.domain {
            None => {
                let mut carry = init.to_vec();
                local(&mut carry);
                carry
            }
            Some(d) => d.fold(init, local),
        }
    }

    /// Kinetic energy (J, per unit area in 1D, per unit length in 2D). Collective over ranks.
    pub fn kinetic_energy(&self) -> f64 {
        let r = &self.particles.reference;
        let m = &self.particles.motion;
        self.fold_owned(&[0.0], |e, i| {
            e[0] += 0.5 * r.mass[i] * m.v[i].norm_squared()
        })[0]
    }

    /// Internal energy (elastic, plastic and viscous heat, opening work) (J). Collective over
    /// ranks.
    pub fn internal_energy(&self) -> f64 {
        let r = &self.particles.reference;
        let t = &self.particles.thermo;
        self.fold_owned(&[0.0], |e, i| e[0] += r.mass[i] * t.state[i].energy)[0]
    }

    /// Total linear momentum. Collective over ranks.
    pub fn momentum(&self) -> Vector<D> {
        let r = &self.particles.reference;
        let m = &self.particles.motion;
        let p = self.fold_owned(&[0.0; D], |p, i| {
            let mv = m.v[i] * r.mass[i];
            p.iter_mut().zip(mv.iter()).for_each(|(a, b)| *a += b);
        });
        Vector::<D>::from_fn(|k, _| p[k])
    }

    /// Stable time step of the current state (s): the smallest over all ranks.
    pub fn stable_dt(&self) -> f64 {
        let dt = self.local_stable_dt();
        self.domain.as_ref().map_or(dt, |d| d.comm.min_f64(dt))
    }

    fn local_stable_dt(&self) -> f64 {
        stable_dt(
            self.numerics.cfl,
            self.h,
            self.lattice.spacing,
            self.numerics.viscosity_quadratic,
            self.numerics.viscosity_linear,
            &self.particles.thermo.sound_speed,
            &self.scratch.volumetric_rate,
        )
    }

    /// Advances the simulation by one stable time step.
    pub fn step(&mut self) -> Result<()> {
        let dt = self.stable_dt();
        self.step_by(dt)
    }

    /// Advances the simulation by `dt` (which must not exceed [`Simulation::stable_dt`]).
    pub fn step_by(&mut self, dt: f64) -> Result<()> {
        {
            let m = &mut self.particles.motion;
            kick_drift(&mut m.v, &mut m.x, &m.acc, dt);
        }
        self.exchange_motion();
        self.refresh_ghost_motion();
        self.planes.opening_old.clone_from(&self.planes.opening);
        self.cracks.begin_step();
        self.begin_stress();
        self.compute_stress(dt, None);
        self.resolve_openings(dt);
        self.resolve_cracks(dt);
        self.commit(dt);
        self.update_bond_damage(dt);
        self.compute_forces(dt);
        let unstable = self.finish_step(dt);
        self.refresh_ghost_energy();
        self.time += dt;
        self.steps += 1;
        self.last_dt = dt;
        self.check_stability(unstable)
    }

    /// Runs until `time >= end`, calling `each_step` after every step; stops early when it
    /// returns `false`.
    pub fn run_until(&mut self, end: f64, mut each_step: impl FnMut(&Self) -> bool) -> Result<()> {
        while self.time < end {
            let dt = self.stable_dt().min(end - self.time).max(1e-30);
            self.step_by(dt)?;
            if !each_step(self) {
                break;
            }
        }
        Ok(())
    }

    /// The particles whose start-of-step point state the return map needs: the hull of the
    /// stencils of the openable planes (empty without such planes).
    pub(crate) fn saved_range(&self) -> std::ops::Range<usize> {
        let cracks = self.cracks.particle_hull();
        let (lo, hi) = if cracks.is_empty() {
            (usize::MAX, 0)
        } else {
            (cracks.start, cracks.end)
        };
        let (lo, hi) = self.planes.active.iter().fold((lo, hi), |(lo, hi), &k| {
            let r = self.plane_stencil(k);
            (lo.min(r.start), hi.max(r.end))
        });
        if lo < hi {
            lo..hi
        } else {
            0..0
        }
    }

    /// Keeps the start-of-step state for the stress stage, which writes the new one in place:
    /// `F` by swapping buffers (`F_dot` and the buffer swapped out are rewritten in full by
    /// the stress stage before they are read), the point state and the stress by a copy for
    /// the particles of the plane stencils (`Scratch::saved`), the stress also for the
    /// interface particles (`add_interface_work`).
    fn begin_stress(&mut self) {
        let s = &mut self.scratch;
        let d = &mut self.particles.deformation;
        let t = &mut self.particles.thermo;
        std::mem::swap(&mut s.f_old, &mut d.f);
        s.state_start.copy_from_slice(&t.state[s.saved.clone()]);
        s.stress_start.copy_from_slice(&t.stress[s.saved.clone()]);
        for (old, &i) in s
            .interface_stress_old
            .iter_mut()
            .zip(&self.interface_particles)
        {
            *old = t.stress[i];
        }
    }

    /// Stress update of all particles (`only = None`) or again of the given particle range
    /// from the start of the step (the return map of a plane): new `F`, `F_dot`, `P K^T`, point
    /// state, stress, viscous pressure, sound speed, tangent and volumetric rate, written in
    /// place.
    pub(crate) fn compute_stress(&mut self, dt: f64, only: Option<std::ops::Range<usize>>) {
        let mut offsets = std::mem::take(&mut self.scratch.offsets);
        self.planes.layer_offsets(&mut offsets);
        self.scratch.offsets = offsets;
        let cracks = std::mem::take(&mut self.cracks);
        match only {
            None => self.stress_rows(dt, &cracks.jumps, None),
            Some(r) => {
                let list: Vec<u32> = r.map(|i| i as u32).collect();
                self.stress_rows(dt, &cracks.jumps, Some(&list));
            }
        }
        self.cracks = cracks;
    }

    /// [`Simulation::compute_stress`] with the crack jumps `jumps`, of all particles or again of
    /// the listed ones (ascending, within `Scratch::saved`), with the layer offsets of the
    /// planes as `Scratch::offsets` holds them (the faces' return map, which moves no plane,
    /// restresses a few particles many times a step: the offsets, one per layer, stay).
    fn stress_rows(&mut self, dt: f64, jumps: &Jumps<D>, only: Option<&[u32]>) {
        let offsets = std::mem::take(&mut self.scratch.offsets);
        let viscosity = self.viscosity();
        let owned = self.owned();
        let p = &mut self.particles;
        let s = &mut self.scratch;
        let inp = StressInputs {
            x: &p.motion.x,
            offsets: &offsets,
            layer: &p.reference.layer,
            x0: &p.reference.x0,
            volume0: &p.reference.volume0,
            correction: &p.reference.correction,
            material_of: &p.reference.material,
            body_of: &p.reference.body,
            bodies: &self.bodies,
            materials: &self.materials,
            f_old: &s.f_old,
            bonds: &self.bonds,
            planes: &self.planes,
            stencil: &self.bond_damage.stencil,
            pair_damage: &self.pairs.damage,
            kernels: &self.bond_kernels,
            jumps,
            layer_reach: self.layer_reach,
            dt,
            viscosity,
        };
        let d = &mut p.deformation;
        let t = &mut p.thermo;
        let volumetric_rate = &mut s.volumetric_rate;
        let sources = match only {
            None => 0..self.real,
            Some(list) => match (list.first(), list.last()) {
                (Some(&a), Some(&b)) => a as usize..b as usize + 1,
                _ => 0..0,
            },
        };
        if let Some(list) = only {
            // A stencil of a plane or a face is a handful of particles: not worth a parallel
            // dispatch.
            let from = s.saved.start;
            for &i in list {
                let i = i as usize;
                let k = i - from;
                let (f_new, f_dot, u, pk_new) =
                    update_particle(&inp, i, &s.state_start[k], &s.stress_start[k]);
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
        } else {
            // The owned particles; the halo's state comes from its owners (`exchange_trial`).
            let range = owned.clone();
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
                    let (f_new, f_dot, u, pk_new) = update_particle(&inp, start + k, state, stress);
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
        self.scratch.offsets = offsets;
        if only.is_none() {
            self.exchange_trial();
        }
        self.refresh_ghost_trial(&sources);
    }

    /// The return map of the faces (`cracks`) for this step.
    fn resolve_cracks(&mut self, dt: f64) {
        if self.cracks.is_empty() {
            return;
        }
        let mut cracks = std::mem::take(&mut self.cracks);
        let sweeps = self.numerics.opening_iterations;
        // Openings converged to 1e-9 dx (D_c is a fraction of dx): far below anything a face's
        // law or a gauge can see, and the same solution whatever the order of the faces.
        let tol = 1e-9 * self.lattice.spacing;
        let time = self.time + dt;
        cracks.resolve(dt, time, sweeps, tol, &mut StepHost { sim: self, dt });
        self.cracks = cracks;
    }

    /// The work of the openings and of the bonded interfaces of the step, to heat.
    fn commit(&mut self, dt: f64) {
        self.add_opening_work(dt);
        if !self.cracks.is_empty() {
            let mut cracks = std::mem::take(&mut self.cracks);
            let mut heat = std::mem::take(&mut self.scratch.heating);
            heat.iter_mut().for_each(|q| *q = 0.0);
            cracks.opening_work(&StepHost { sim: self, dt }, &mut heat);
            let p = &mut self.particles;
            for (i, q) in heat.iter().enumerate().take(self.real) {
                if *q != 0.0 {
                    p.thermo.state[i].energy += q / p.reference.mass[i];
                }
            }
            self.scratch.heating = heat;
            self.cracks = cracks;
        }
        self.add_interface_work();
    }

    /// All-bond deformation gradient of particle `i` from solid positions (the bonds across a
    /// bonded interface not mapped).
    fn all_bond_gradient(&self, i: usize) -> Tensor<D> {
        let r = &self.particles.reference;
        let xi = |j| {
            crate::stress::solid_position(
                &self.particles.motion.x,
                &r.layer,
                &self.scratch.offsets,
                j,
            )
        };
        let xi_i = xi(i);
        let mut sum = Tensor::<D>::zeros();
        let row = self.bonds.row(i);
        let slots = self.cracks.jumps.row(i, row.len());
        for (n, k) in row.enumerate() {
            let j = self.bonds.neighbour[k] as usize;
            let g = self.bond_kernels.bond(k, &r.x0, i, j).grad_w0;
            let jump = slots.map_or_else(Vector::<D>::zeros, |s| s[n].jump);
            sum += (xi(j) - xi_i - jump) * g.transpose() * r.volume0[j];
        }
        sum * r.correction[i]
    }

    /// At a bonded material interface the pair forces (all bonds) and the mapped `F` of the
    /// energy equation (`stress`, the mapped neighbour) see slightly different rates; the difference of their work,
    /// `V0 (P_n + P_(n+1))/2 : (dF_all - dF_own)`, is booked into the particle's internal energy
    /// so that total energy stays conserved.
    fn add_interface_work(&mut self) {
        for idx in 0..self.interface_particles.len() {
            let i = self.interface_particles[idx];
            let f_all = self.all_bond_gradient(i);
            let p = &self.particles;
            let f_old = self.scratch.f_old[i];
            let f_new = p.deformation.f[i];
            let p_of = |stress: &Tensor3, f: &Tensor<D>| {
                crate::dim::project::<D>(stress)
                    * f.try_inverse()
                        .map(|m| m.transpose())
                        .unwrap_or_else(Tensor::<D>::zeros)
                    * det(f)
            };
            let p_mid = (p_of(&self.scratch.interface_stress_old[idx], &f_old)
                + p_of(&p.thermo.stress[i], &f_new))
                * 0.5;
            let mismatch = (f_all - self.interface_f[idx]) - (f_new - f_old);
            let work = p.reference.volume0[i] * p_mid.dot(&mismatch);
            let m = p.reference.mass[i];
            self.particles.thermo.state[i].energy += work / m;
            self.interface_f[idx] = f_all;
        }
    }

    fn compute_forces(&mut self, dt: f64) {
        let p = &mut self.particles;
        let s = &mut self.scratch;
        // Solid velocities: the opening rate of every plane before a layer is removed.
        let mut rate_offsets = Vec::new();
        let planes = &self.planes;
        planes.sums_before_layers(
            |k| (planes.opening[k] - planes.opening_old[k]) / dt,
            &mut rate_offsets,
        );
        let layer = &p.reference.layer;
        let v = &p.motion.v;
        let x = &p.motion.x;
        let offsets = &s.offsets;
        s.xi_dot
            .par_iter_mut()
            .zip(s.xi.par_iter_mut())
            .enumerate()
            .for_each(|(i, (w, xi))| {
                let l = layer[i] as usize;
                *w = v[i];
                w[0] -= rate_offsets[l];
                *xi = x[i];
                xi[0] -= offsets[l];
            });
        let inp = ForceInputs {
            x0: &p.reference.x0,
            volume0: &p.reference.volume0,
            mass: &p.reference.mass,
            layer: &p.reference.layer,
            material: &p.reference.material,
            pk: &p.deformation.pk,
            f_dot: &p.deformation.f_dot,
            f: &p.deformation.f,
            xi: &s.xi,
            v: &p.motion.v,
            xi_dot: &s.xi_dot,
            impedance: &self.impedance,
            modulus: &self.modulus,
            damage: &self.pairs.damage,
            bonds: &self.bonds,
            planes: &self.planes,
            kernels: &self.bond_kernels,
            jumps: &self.cracks.jumps,
            h: self.h,
            hourglass: self.numerics.hourglass,
            interface_stiffness: self.numerics.interface_stiffness,
            interface_damping: self.numerics.interface_damping,
            pair_block: self.pair_block,
            block_origin: self.domain.as_ref().map_or(0, |d| d.first),
        };
        // Row loops over the real particles only: ghosts are never integrated.
        let real = self.real;
        compute_forces(
            &inp,
            &mut p.motion.acc[..real],
            &mut s.heating[..real],
            &mut s.hourglass_force[..real],
        );
    }

    /// End of a step in one pass: hourglass heat, half kick, and the stability scan of the
    /// real particles; returns the first unstable one.
    fn finish_step(&mut self, dt: f64) -> Option<usize> {
        let real = self.real;
        let owned = self.owned();
        let heating = &self.scratch.heating;
        let p = &mut self.particles;
        let f = &p.deformation.f;
        let stress = &p.thermo.stress;
        let m = &mut p.motion;
        let x = &m.x;
        // The real particles only: ghosts have no forces and are refreshed from their sources.
        let first = m.v[..real]
            .par_iter_mut()
            .zip(m.acc[..real].par_iter())
            .zip(p.thermo.state[..real].par_iter_mut())
            .enumerate()
            .map(|(i, ((v, a), st))| {
                st.energy += dt * heating[i];
                *v += a * (0.5 * dt);
                let bad = !(det(&f[i]) > 0.0)
                    || !all_finite(x[i].iter().chain(v.iter()).chain(stress[i].iter()))
                    || !st.energy.is_finite();
                if bad && owned.contains(&i) {
                    i
                } else {
                    usize::MAX
                }
            })
            .reduce(|| usize::MAX, usize::min);
        (first < real).then_some(first)
    }

    /// Forces of the initial state (called once by the builder).
    pub(crate) fn initial_forces(&mut self) {
        let n = self.particles.len();
        let x0 = self.particles.reference.x0.clone();
        let s = &mut self.scratch;
        s.xi_dot = vec![Vector::<D>::zeros(); n];
        s.xi = x0;
        s.f_old = vec![Tensor::<D>::identity(); n];
        s.hourglass_force = vec![Vector::<D>::zeros(); n];
        s.heating = vec![0.0; n];
        self.scratch.saved = self.saved_range();
        self.scratch.state_start = vec![PointState::default(); self.scratch.saved.len()];
        self.scratch.stress_start = vec![Tensor3::zeros(); self.scratch.saved.len()];
        self.scratch.interface_stress_old = vec![Tensor3::zeros(); self.interface_particles.len()];
        self.planes.layer_offsets(&mut self.scratch.offsets);
        self.compute_forces(1.0);
        let heating = &self.scratch.heating;
        for (st, q) in self.particles.thermo.state.iter_mut().zip(heating) {
            st.energy += q;
        }
    }

    /// The error of the first unstable particle (`finish_step`), if any: over several ranks
    /// the smallest global index of any rank, the same error on every rank.
    fn check_stability(&self, unstable: Option<usize>) -> Result<()> {
        let Some(d) = &self.domain else {
            return self.unstable_error(unstable);
        };
        let first = unstable.map_or(u64::MAX, |i| (d.first + i) as u64);
        let global = d.comm.min_u64(first);
        if global == u64::MAX {
            return Ok(());
        }
        let owner = d.owner_of_particle(global as usize);
        let mut message = Vec::new();
        if owner == d.rank() {
            if let Err(Error::Unstable { body, reason, .. }) =
                self.unstable_error(Some(global as usize - d.first))
            {
                message = format!("{body}\n{reason}").into_bytes();
            }
        }
        d.comm.broadcast_bytes(owner, &mut message);
        let text = String::from_utf8_lossy(&message);
        let (body, reason) = text.split_once('\n').unwrap_or((&text, ""));
        Err(Error::Unstable {
            step: self.steps,
            time: self.time,
            particle: global as usize,
            body: body.to_string(),
            reason: reason.to_string(),
        })
    }

    /// The error of the unstable local particle `unstable`, if any.
    fn unstable_error(&self, unstable: Option<usize>) -> Result<()> {
        let p = &self.particles;
        match unstable {
            None => Ok(()),
            Some(i) => {
                let j = det(&p.deformation.f[i]);
                let reason = if !(j > 0.0) {
                    format!("J = det F = {j:.4e} <= 0 (the particle has inverted)")
                } else {
                    "non-finite position, velocity, stress or energy (NaN or infinity)".into()
                };
                Err(Error::Unstable {
                    step: self.steps,
                    time: self.time,
                    particle: i,
                    body: self.bodies[p.reference.body[i] as usize].name.clone(),
                    reason,
                })
            }
        }
    }

    /// Longitudinal Cauchy stress `sigma_xx` of every particle (Pa, tension positive).
    pub fn stress_xx(&self) -> Vec<f64> {
        self.particles
            .thermo
            .stress
            .iter()
            .map(|s: &Tensor3| s[(0, 0)])
            .collect()
    }
}

/// Whether every value is finite, without a branch per value: `c * 0` is 0 for a finite `c`
/// and NaN for an infinite or NaN one, so the sum is 0 exactly when all are finite (the
/// stability scan of every particle and step).
#[inline]
fn all_finite<'a>(values: impl Iterator<Item = &'a f64>) -> bool {
    values.fold(0.0, |sum, c| sum + c * 0.0) == 0.0
}

/// The step as the crack return map sees it (`cracks::CrackHost`).
struct StepHost<'a, const D: usize> {
    sim: &'a mut Simulation<D>,
    dt: f64,
}

impl<const D: usize> CrackHost<D> for StepHost<'_, D> {
    fn pair_force(&self, k: usize, i: usize) -> Vector<D> {
        let r = &self.sim.particles.reference;
        let pk = &self.sim.particles.deformation.pk;
        let j = self.sim.bonds.neighbour[k] as usize;
        let g = self.sim.bond_kernels.bond(k, &r.x0, i, j).grad_w0;
        (pk[i] + pk[j]) * g * (r.volume0[i] * r.volume0[j])
    }

    fn bond_area(&self, k: usize, i: usize) -> Vector<D> {
        let r = &self.sim.particles.reference;
        let j = self.sim.bonds.neighbour[k] as usize;
        let g = self.sim.bond_kernels.bond(k, &r.x0, i, j).grad_w0;
        r.correction[i].transpose() * g * (r.volume0[i] * r.volume0[j])
    }

    fn volume0(&self, i: usize) -> f64 {
        self.sim.particles.reference.volume0[i]
    }

    fn tangent(&self, i: usize) -> f64 {
        // An opening unloads its stencil elastically: a plastic tangent (the bulk modulus alone)
        // would underestimate the face's stiffness, and the Newton step of a face would
        // overshoot and set coupled faces oscillating. A particle under compression adds the
        // stiffness of its bulk viscosity within the step: a face that closes onto a fragment
        // meets several times the elastic stiffness, and a Newton step from the elastic one
        // alone overshoots by that factor and diverges.
        let p = &self.sim.particles;
        let elastic = p.thermo.tangent[i].max(self.sim.modulus[i]);
        let q = p.thermo.viscous_pressure[i];
        if !(q > 0.0) {
            return elastic;
        }
        let r = &p.reference;
        let density = r.mass[i] / (r.volume0[i] * crate::dim::det(&p.deformation.f[i]));
        elastic
            + self
                .sim
                .viscosity()
                .stiffness(density, p.thermo.sound_speed[i], q, self.dt)
    }

    fn stress(&self, i: usize) -> Tensor3 {
        self.sim.particles.thermo.stress[i]
    }

    fn restress(&mut self, jumps: &Jumps<D>, particles: &[u32]) {
        self.sim.stress_rows(self.dt, jumps, Some(particles));
    }

    fn exchange_restressed(&mut self) {
        if self.sim.domain.is_some() {
            self.sim.exchange_trial();
            self.sim.refresh_ghost_trial(&(0..self.sim.real));
        }
    }

    fn bonds(&self) -> &Bonds {
        &self.sim.bonds
    }
}
