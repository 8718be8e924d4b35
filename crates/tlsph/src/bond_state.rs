//! The state of the bonds that the stress and force rows read, whatever model of what opens
//! between particles (`damage`) keeps it: the crack jumps of the bonds that cross an open
//! face ([`Jumps`]), the layers no cut plane separates ([`CutLayers`]), the kinematic stencil
//! of each particle ([`Stencil`]) and the damage of each pair. [`RowView`] is the borrowed
//! view of all of it that the rows take, so that the hot loops never see a model.

use crate::dim::Vector;

/// What the stress and force rows read of the bonds' state (`damage::Damage::view`): every
/// slice is either empty (nothing of that kind in the run) or indexed as its doc says.
#[derive(Debug, Clone, Copy)]
pub struct RowView<'a, const D: usize> {
    /// Offset `o` of each lattice layer along x (m): the openings of the planes before it
    /// (`len = layers`; zeros without openable planes).
    pub offsets: &'a [f64],
    /// The rate of `o` over the last step (m/s; `len = layers`).
    pub rate_offsets: &'a [f64],
    /// Which layers a cut plane separates.
    pub cuts: &'a CutLayers,
    /// The crack jumps of the bonds.
    pub jumps: &'a Jumps<D>,
    /// Kinematic stencil of each particle with respect to failed bonds (empty: all full).
    pub stencil: &'a [Stencil],
    /// Damage `D^` of each pair (empty without pairs; a pair at 1 has failed).
    pub pair_damage: &'a [f64],
}

/// How a particle's kinematic stencil stands with respect to failed bonds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stencil {
    /// No failed bond: all kinematic bonds.
    #[default]
    Full,
    /// Some bond failed: leave out the bonds of pairs with damage 1.
    Detached,
    /// Every kinematic bond failed: `F` is frozen.
    Isolated,
}

/// For each lattice layer, the layers that no cut plane separates from it
/// ([`CutLayers::uncut_span`]), so that whether a bond crosses a cut plane is one comparison.
/// `Default` is a run without planes, where nothing is cut.
#[derive(Debug, Clone, Default)]
pub struct CutLayers {
    spans: Vec<UncutSpan>,
}

/// The layers `lo..=lo + width` that no cut plane separates from a given layer: a bond from
/// that layer crosses a cut plane exactly when its other end lies outside
/// ([`CutLayers::uncut_span`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UncutSpan {
    lo: u32,
    width: u32,
}

impl UncutSpan {
    /// Whether a bond to layer `b` crosses a cut plane.
    #[inline(always)]
    pub fn crosses(&self, b: u32) -> bool {
        b.wrapping_sub(self.lo) > self.width
    }
}

impl CutLayers {
    /// The runs of layers between the cut planes of `planes` planes (plane `l` between layers
    /// `l` and `l + 1`), each layer's span the run it lies in.
    pub fn new(planes: usize, is_cut: impl Fn(usize) -> bool) -> Self {
        let mut spans = Vec::new();
        let layers = planes + 1;
        let mut lo = 0;
        for l in 0..layers {
            // Plane `l` lies between layers `l` and `l + 1`: a run ends before a cut plane.
            if l + 1 == layers || is_cut(l) {
                let span = UncutSpan {
                    lo: lo as u32,
                    width: (l - lo) as u32,
                };
                spans.extend(std::iter::repeat_n(span, l + 1 - lo));
                lo = l + 1;
            }
        }
        CutLayers { spans }
    }

    /// Whether any plane between layers `a` and `b` (in either order) is cut.
    #[inline]
    pub fn crosses_cut(&self, a: u32, b: u32) -> bool {
        self.uncut_span(a).crosses(b)
    }

    /// The layers that no cut plane separates from layer `a`, for a loop over the bonds of one
    /// particle (`crosses_cut(a, b)` is `uncut_span(a).crosses(b)`).
    #[inline]
    pub fn uncut_span(&self, a: u32) -> UncutSpan {
        match self.spans.get(a as usize) {
            Some(&span) => span,
            // Beyond the layers, or without planes (`Default`, where nothing is cut): the span
            // of all layers beyond them.
            None => UncutSpan {
                lo: self.spans.len() as u32,
                width: u32::MAX - self.spans.len() as u32,
            },
        }
    }
}

/// The jump of one bond: its crack jump `J_k`, the rate of it over the last step, and whether it
/// crosses a cut face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slot<const D: usize> {
    /// `J_k` (m).
    pub jump: Vector<D>,
    /// `(J_k^(n+1) - J_k^n) / dt` (m/s).
    pub rate: Vector<D>,
    /// Whether the bond crosses a cut face (contact faces included).
    pub cut: bool,
}

impl<const D: usize> Default for Slot<D> {
    fn default() -> Self {
        Slot {
            jump: Vector::<D>::zeros(),
            rate: Vector::<D>::zeros(),
            cut: false,
        }
    }
}

/// The jumps of the bonds that cross an open, cut or contact face. A bond's slot is added when
/// the first face it crosses starts to open (`cracks::Cracks::ensure_slots`), and found through
/// its particle's row of slot indices: `start[i]` is where the indices of particle `i`'s bonds
/// begin in `index` (`u32::MAX` for a particle none of whose bonds has a slot), and
/// `index[start[i] + k]` the slot of its `k`-th bond (`u32::MAX` for a bond without). A row
/// without slots has no jump, and the bond loops take the plain path for it; in a row with
/// them, a bond without a slot has none either: a crack costs 4 bytes a bond of the particles
/// beside it and a slot only for the bonds it crosses.
#[derive(Debug, Clone, Default)]
pub struct Jumps<const D: usize> {
    /// Where the slot indices of each particle's bonds begin in `index`, `u32::MAX` for
    /// particles without.
    pub(crate) start: Vec<u32>,
    /// The slot of each bond of the rows that have slots, `u32::MAX` for a bond without.
    pub(crate) index: Vec<u32>,
    /// The slots.
    pub slots: Vec<Slot<D>>,
}

impl<const D: usize> Jumps<D> {
    /// The slots of the `len` bonds of particle `i`, if it has any.
    #[inline]
    pub fn row(&self, i: usize, len: usize) -> Option<RowSlots<'_, D>> {
        let s = *self.start.get(i)?;
        (s != u32::MAX).then(|| RowSlots {
            index: &self.index[s as usize..s as usize + len],
            slots: &self.slots,
        })
    }

    /// Whether particle `i` has slots.
    #[inline]
    pub fn has(&self, i: usize) -> bool {
        self.start.get(i).is_some_and(|&s| s != u32::MAX)
    }
}

/// The slots of one row of bonds (`Jumps::row`).
#[derive(Debug, Clone, Copy)]
pub struct RowSlots<'a, const D: usize> {
    /// The slot of each bond of the row, `u32::MAX` for a bond without.
    index: &'a [u32],
    /// Every slot.
    slots: &'a [Slot<D>],
}

/// The slots of one bond row as the bond loops read them: `()` for a row without slots, so that
/// the loops are monomorphised without the test (a run without cracks pays nothing), or the
/// row's slots.
pub trait RowJumps<const D: usize> {
    /// The slot of the row's `k`-th bond, if it has one.
    fn slot(&self, k: usize) -> Option<&Slot<D>>;
}

impl<const D: usize> RowJumps<D> for () {
    #[inline(always)]
    fn slot(&self, _: usize) -> Option<&Slot<D>> {
        None
    }
}

impl<const D: usize> RowJumps<D> for RowSlots<'_, D> {
    #[inline(always)]
    fn slot(&self, k: usize) -> Option<&Slot<D>> {
        let s = self.index[k];
        (s != u32::MAX).then(|| &self.slots[s as usize])
    }
}
