//! The opening state of the faces that have left their rest: held only for them.
//!
//! Most faces of a run never open: a face's direction, crack plane, openings, damage openings,
//! increment, traction and cut time keep their rest values (zero, and NaN for the traction and
//! the cut time) until the face first nears its strength. [`Openings`] holds the state of the
//! faces whose state was ever written, in the order they were first written, and an index from
//! each face to it; a face without one reads the rest state. So the state is what a dense array
//! per quantity would hold, to the bit (docs/cracks.md, "The faces' opening state held where a
//! face leaves its rest"), at 4 bytes a face and 96 bytes (3D) a held face instead of 96 bytes a
//! face. The states that are back at rest to the bit are dropped when the crossings are
//! released (`Cracks::release_crossings`).

use crate::dim::Vector;

/// The index of a face without a held state.
const NONE: u32 = u32::MAX;

/// What only a face that has left its rest uses.
#[derive(Debug, Clone, Copy)]
pub struct FaceOpening<const D: usize> {
    /// Opening direction `n_f` (zero while a cohesive face has not started to open).
    pub direction: Vector<D>,
    /// The offset `o_f` of the face's crack plane `(x - c_f) . n_f = o_f` (m), set when it
    /// starts to open (`band`).
    pub plane_offset: f64,
    /// The crack it belongs to (the key of the crack's first face).
    pub crack: u64,
    /// Opening `delta_f` (m).
    pub opening: f64,
    /// Opening at the start of the step (m).
    pub opening_old: f64,
    /// The damage opening `omega_f <= delta_f` (m): the face's own share of its opening, which
    /// its Cochran-Banner law softens with and which cuts it at `D_c`.
    pub damage_opening: f64,
    /// `omega_f` at the start of the step (m).
    pub damage_opening_old: f64,
    /// How much the face opened in the last step (m; 0 where it did not).
    pub increment: f64,
    /// Traction `T_f` at the end of the last step where it was evaluated (Pa), NaN before.
    pub traction: f64,
    /// Time the face was cut (s), NaN while intact.
    pub cut_time: f64,
}

impl<const D: usize> Default for FaceOpening<D> {
    /// The rest state.
    fn default() -> Self {
        Self {
            direction: Vector::<D>::zeros(),
            plane_offset: 0.0,
            crack: 0,
            opening: 0.0,
            opening_old: 0.0,
            damage_opening: 0.0,
            damage_opening_old: 0.0,
            increment: 0.0,
            traction: f64::NAN,
            cut_time: f64::NAN,
        }
    }
}

impl<const D: usize> FaceOpening<D> {
    /// Whether every value is the rest state's, to the bit.
    fn at_rest(&self) -> bool {
        let rest = Self::default();
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        self.direction
            .iter()
            .zip(rest.direction.iter())
            .all(|(&a, &b)| same(a, b))
            && self.crack == rest.crack
            && [
                (self.plane_offset, rest.plane_offset),
                (self.opening, rest.opening),
                (self.opening_old, rest.opening_old),
                (self.damage_opening, rest.damage_opening),
                (self.damage_opening_old, rest.damage_opening_old),
                (self.increment, rest.increment),
                (self.traction, rest.traction),
                (self.cut_time, rest.cut_time),
            ]
            .iter()
            .all(|&(a, b)| same(a, b))
    }
}

/// The opening state of the faces (cell faces and embedded cracks) that have left their rest.
#[derive(Debug, Clone)]
pub struct Openings<const D: usize> {
    /// Where each face's state is held ([`NONE`] at rest).
    index: Vec<u32>,
    /// The face of each held state.
    face: Vec<u32>,
    /// The held states.
    held: Vec<FaceOpening<D>>,
    /// The rest state, read for the faces without one.
    rest: FaceOpening<D>,
}

impl<const D: usize> Default for Openings<D> {
    fn default() -> Self {
        Self::new(0)
    }
}

impl<const D: usize> Openings<D> {
    /// `faces` faces at rest.
    pub fn new(faces: usize) -> Self {
        Self {
            index: vec![NONE; faces],
            face: Vec::new(),
            held: Vec::new(),
            rest: FaceOpening::default(),
        }
    }

    /// The state of face `f`.
    #[inline]
    pub fn get(&self, f: usize) -> &FaceOpening<D> {
        match self.index[f] {
            NONE => &self.rest,
            k => &self.held[k as usize],
        }
    }

    /// The state of face `f`, to write (held from now on).
    #[inline]
    pub fn get_mut(&mut self, f: usize) -> &mut FaceOpening<D> {
        if self.index[f] == NONE {
            self.index[f] = self.held.len() as u32;
            self.face.push(f as u32);
            self.held.push(self.rest);
        }
        &mut self.held[self.index[f] as usize]
    }

    /// Every held state.
    pub fn held_mut(&mut self) -> impl Iterator<Item = &mut FaceOpening<D>> {
        self.held.iter_mut()
    }

    /// The number of held states (for the tests).
    #[cfg(test)]
    pub fn held(&self) -> usize {
        self.held.len()
    }

    /// Drops the states that are back at rest to the bit, the others kept in their order.
    pub fn release(&mut self) {
        let mut kept = 0;
        for k in 0..self.held.len() {
            let f = self.face[k] as usize;
            if self.held[k].at_rest() {
                self.index[f] = NONE;
            } else {
                self.held[kept] = self.held[k];
                self.face[kept] = f as u32;
                self.index[f] = kept as u32;
                kept += 1;
            }
        }
        self.held.truncate(kept);
        self.face.truncate(kept);
        self.held.shrink_to(kept + kept / 4);
        self.face.shrink_to(kept + kept / 4);
    }

    /// One quantity of every face, as a dense array (the checkpoint's).
    pub fn dense<T>(&self, value: impl Fn(&FaceOpening<D>) -> T) -> Vec<T> {
        (0..self.index.len()).map(|f| value(self.get(f))).collect()
    }

    /// Sets one quantity of every face from a dense array (a checkpoint's): a face at rest is
    /// held only where its value is not the rest state's.
    pub fn set_dense<T: Copy>(&mut self, values: &[T], set: impl Fn(&mut FaceOpening<D>, T)) {
        for (f, &v) in values.iter().enumerate() {
            if self.index[f] == NONE {
                let mut state = self.rest;
                set(&mut state, v);
                if state.at_rest() {
                    continue;
                }
            }
            set(self.get_mut(f), v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A face is held from its first write, reads the rest state before, and is dropped only
    /// once every value is back at rest to the bit (a negative zero is not at rest).
    #[test]
    fn held_from_the_first_write_and_released_at_rest() {
        let mut o = Openings::<3>::new(4);
        assert!(o.get(2).traction.is_nan() && o.get(2).opening == 0.0);
        o.get_mut(2).opening = 1e-6;
        o.get_mut(0).opening = -0.0;
        o.get_mut(3).traction = 5.0;
        assert_eq!(o.held(), 3);
        o.get_mut(2).opening = 0.0;
        o.release();
        assert_eq!(o.held(), 2);
        assert_eq!(o.get(0).opening.to_bits(), (-0.0f64).to_bits());
        assert_eq!(o.get(3).traction, 5.0);
        assert_eq!(o.get(2).opening, 0.0);
        let dense = o.dense(|s| s.traction);
        let mut back = Openings::<3>::new(4);
        back.set_dense(&dense, |s, t| s.traction = t);
        assert_eq!(back.held(), 1);
        assert_eq!(back.get(3).traction, 5.0);
    }
}
