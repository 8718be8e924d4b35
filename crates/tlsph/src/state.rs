//! The evolving state of a run as named arrays: every buffer that a step reads from the step
//! before. Each component lists its own (`visit_state`), and `Simulation::visit_state` walks
//! the components in one order; the checkpoint (`checkpoint`) writes that list out and reads it
//! back, so a stopped run continues bit for bit. A buffer a component adds to its state needs
//! one line in its list (and an element type a [`Field`] impl).

use crate::bond_state::{Slot, Stencil};
use crate::error::Result;
use crate::material::PointState;
use nalgebra::SMatrix;

/// The array of a checkpoint that says where its particles sit in the global order: the global
/// index of local particle 0 and the owned local range.
pub const LAYOUT: &str = "domain.layout";

/// The array of a checkpoint with the global indices of the interface particles, in the order
/// of their `interface_f`.
pub const INTERFACE_IDS: &str = "domain.interface_ids";

/// One element of a state array, as 64-bit words.
pub trait Field: Sized {
    /// 64-bit words per element.
    const WORDS: usize;
    /// Appends the element's words to `out`.
    fn put(&self, out: &mut Vec<u64>);
    /// The element of `words` (at least [`Field::WORDS`] of them).
    fn get(words: &[u64]) -> Self;
}

impl Field for f64 {
    const WORDS: usize = 1;
    fn put(&self, out: &mut Vec<u64>) {
        out.push(self.to_bits());
    }
    fn get(w: &[u64]) -> Self {
        f64::from_bits(w[0])
    }
}

impl Field for u64 {
    const WORDS: usize = 1;
    fn put(&self, out: &mut Vec<u64>) {
        out.push(*self);
    }
    fn get(w: &[u64]) -> Self {
        w[0]
    }
}

impl Field for bool {
    const WORDS: usize = 1;
    fn put(&self, out: &mut Vec<u64>) {
        out.push(u64::from(*self));
    }
    fn get(w: &[u64]) -> Self {
        w[0] != 0
    }
}

impl<const R: usize, const C: usize> Field for SMatrix<f64, R, C> {
    const WORDS: usize = R * C;
    fn put(&self, out: &mut Vec<u64>) {
        out.extend(self.iter().map(|v| v.to_bits()));
    }
    fn get(w: &[u64]) -> Self {
        SMatrix::from_iterator(w.iter().map(|&b| f64::from_bits(b)))
    }
}

impl Field for PointState {
    const WORDS: usize = 13;
    fn put(&self, out: &mut Vec<u64>) {
        self.deviator.put(out);
        for v in [self.pressure, self.energy, self.plastic_strain] {
            v.put(out);
        }
        self.failed.put(out);
    }
    fn get(w: &[u64]) -> Self {
        PointState {
            deviator: Field::get(&w[..9]),
            pressure: f64::get(&w[9..]),
            energy: f64::get(&w[10..]),
            plastic_strain: f64::get(&w[11..]),
            failed: bool::get(&w[12..]),
        }
    }
}

impl Field for Stencil {
    const WORDS: usize = 1;
    fn put(&self, out: &mut Vec<u64>) {
        out.push(match self {
            Stencil::Full => 0,
            Stencil::Detached => 1,
            Stencil::Isolated => 2,
        });
    }
    fn get(w: &[u64]) -> Self {
        match w[0] {
            0 => Stencil::Full,
            1 => Stencil::Detached,
            _ => Stencil::Isolated,
        }
    }
}

impl Field for u32 {
    const WORDS: usize = 1;
    fn put(&self, out: &mut Vec<u64>) {
        out.push(u64::from(*self));
    }
    fn get(w: &[u64]) -> Self {
        w[0] as u32
    }
}

impl<const D: usize> Field for Slot<D> {
    const WORDS: usize = 2 * D + 1;
    fn put(&self, out: &mut Vec<u64>) {
        self.jump.put(out);
        self.rate.put(out);
        self.cut.put(out);
    }
    fn get(w: &[u64]) -> Self {
        Slot {
            jump: Field::get(&w[..D]),
            rate: Field::get(&w[D..2 * D]),
            cut: bool::get(&w[2 * D..]),
        }
    }
}

/// A state array as a visitor sees it: its elements as 64-bit words.
pub trait Array {
    /// Words per element.
    fn words(&self) -> usize;
    /// Number of elements.
    fn len(&self) -> usize;
    /// Whether the array is empty.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Appends every element's words to `out`.
    fn put(&self, out: &mut Vec<u64>);
    /// Replaces the array by the elements of `words` (a whole number of elements).
    fn set(&mut self, words: &[u64]);
    /// Replaces element `i` by the element of `words`.
    fn set_element(&mut self, i: usize, words: &[u64]);
}

impl<T: Field> Array for Vec<T> {
    fn words(&self) -> usize {
        T::WORDS
    }
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    fn put(&self, out: &mut Vec<u64>) {
        out.reserve(<[T]>::len(self) * T::WORDS);
        self.iter().for_each(|e| e.put(out));
    }
    fn set(&mut self, words: &[u64]) {
        *self = words.chunks_exact(T::WORDS).map(T::get).collect();
    }
    fn set_element(&mut self, i: usize, words: &[u64]) {
        self[i] = T::get(words);
    }
}

/// What walks the state list: the checkpoint's writer copies each array out, its reader into
/// place.
pub trait StateVisitor {
    /// Visits the array `name`.
    fn array(&mut self, name: &str, v: &mut dyn Array) -> Result<()>;
}
