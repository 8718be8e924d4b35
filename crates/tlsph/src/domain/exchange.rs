//! The halo exchanges of a step: the owned particles near each end of a slab are copied into
//! the halo slots of the neighbouring ranks, at the points where the step reads a neighbour's
//! state (docs/parallel.md): the motion after the drift, the state of the stress stage after
//! it. The values travel as `f64` and arrive unchanged, so a halo particle holds exactly
//! what its owner holds.

use super::Domain;
use crate::dim::{Tensor, Tensor3, Vector};
use crate::material::PointState;
use crate::particles::Particles;
use std::ops::Range;

/// Writes the values of particle `i` with `put`, or reads them with `take`, field by field:
/// one description of what a halo particle carries serves both directions.
trait Fields<const D: usize> {
    fn vector(&mut self, v: &mut Vector<D>);
    fn tensor(&mut self, t: &mut Tensor<D>);
    fn tensor3(&mut self, t: &mut Tensor3);
    fn scalar(&mut self, s: &mut f64);
    fn flag(&mut self, b: &mut bool) {
        let mut s = if *b { 1.0 } else { 0.0 };
        self.scalar(&mut s);
        *b = s != 0.0;
    }
    fn state(&mut self, u: &mut PointState) {
        self.tensor3(&mut u.deviator);
        self.scalar(&mut u.pressure);
        self.scalar(&mut u.energy);
        self.scalar(&mut u.plastic_strain);
        self.flag(&mut u.failed);
    }
}

/// Packs into a buffer.
struct Put<'a>(&'a mut Vec<f64>);
/// Unpacks from a buffer.
struct Take<'a>(std::slice::Iter<'a, f64>);

impl Take<'_> {
    fn next(&mut self) -> f64 {
        // The buffer's length is the sender's, set from the same layers: never short.
        self.0.next().copied().unwrap_or(f64::NAN)
    }
}

impl<const D: usize> Fields<D> for Put<'_> {
    fn vector(&mut self, v: &mut Vector<D>) {
        self.0.extend(v.iter());
    }
    fn tensor(&mut self, t: &mut Tensor<D>) {
        self.0.extend(t.iter());
    }
    fn tensor3(&mut self, t: &mut Tensor3) {
        self.0.extend(t.iter());
    }
    fn scalar(&mut self, s: &mut f64) {
        self.0.push(*s);
    }
}

impl<const D: usize> Fields<D> for Take<'_> {
    fn vector(&mut self, v: &mut Vector<D>) {
        v.iter_mut().for_each(|c| *c = self.next());
    }
    fn tensor(&mut self, t: &mut Tensor<D>) {
        t.iter_mut().for_each(|c| *c = self.next());
    }
    fn tensor3(&mut self, t: &mut Tensor3) {
        t.iter_mut().for_each(|c| *c = self.next());
    }
    fn scalar(&mut self, s: &mut f64) {
        *s = self.next();
    }
}

/// What an exchange carries.
#[derive(Clone, Copy)]
pub(crate) enum Carried {
    /// Positions and velocities.
    Motion,
    /// Everything the stress stage writes (with the volumetric rate of each particle).
    Trial,
    /// The correction matrices (once, at set-up).
    Correction,
}

impl Carried {
    fn per_particle<const D: usize>(self) -> usize {
        match self {
            Carried::Motion => 2 * D,
            Carried::Trial => 3 * D * D + 13 + 9 + 4,
            Carried::Correction => D * D,
        }
    }
}

/// The particle arrays an exchange reads and writes: the particles and the volumetric rate
/// of the stress stage.
struct Exchanged<'a, const D: usize> {
    particles: &'a mut Particles<D>,
    volumetric_rate: &'a mut [f64],
}

impl<const D: usize> Exchanged<'_, D> {
    fn visit(&mut self, what: Carried, i: usize, f: &mut impl Fields<D>) {
        let p = &mut *self.particles;
        match what {
            Carried::Motion => {
                f.vector(&mut p.motion.x[i]);
                f.vector(&mut p.motion.v[i]);
            }
            Carried::Trial => {
                let d = &mut p.deformation;
                let t = &mut p.thermo;
                f.tensor(&mut d.f[i]);
                f.tensor(&mut d.f_dot[i]);
                f.tensor(&mut d.pk[i]);
                f.state(&mut t.state[i]);
                f.tensor3(&mut t.stress[i]);
                f.scalar(&mut t.viscous_pressure[i]);
                f.scalar(&mut t.sound_speed[i]);
                f.scalar(&mut t.tangent[i]);
                f.scalar(&mut self.volumetric_rate[i]);
            }
            Carried::Correction => f.tensor(&mut p.reference.correction[i]),
        }
    }

    fn pack(&mut self, what: Carried, range: Range<usize>) -> Vec<f64> {
        let mut buf = Vec::with_capacity(range.len() * what.per_particle::<D>());
        for i in range {
            self.visit(what, i, &mut Put(&mut buf));
        }
        buf
    }

    fn unpack(&mut self, what: Carried, range: Range<usize>, buf: &[f64]) {
        let mut take = Take(buf.iter());
        for i in range {
            self.visit(what, i, &mut take);
        }
    }
}

/// The halo's `what` from its owners: the owned particles near each end of the slab to the
/// neighbouring ranks, theirs into the halo slots (collective).
pub(crate) fn exchange<const D: usize>(
    domain: &Domain,
    what: Carried,
    particles: &mut Particles<D>,
    volumetric_rate: &mut [f64],
) {
    let d = domain;
    let mut x = Exchanged {
        particles,
        volumetric_rate,
    };
    let n = what.per_particle::<D>();
    let to_lower = x.pack(what, d.send_lower.clone());
    let to_upper = x.pack(what, d.send_upper.clone());
    let mut from_lower = vec![0.0; d.halo_lower.len() * n];
    let mut from_upper = vec![0.0; d.halo_upper.len() * n];
    d.comm
        .exchange(&to_lower, &to_upper, &mut from_lower, &mut from_upper);
    x.unpack(what, d.halo_lower.clone(), &from_lower);
    x.unpack(what, d.halo_upper.clone(), &from_upper);
}
