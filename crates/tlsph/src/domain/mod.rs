//! Domain decomposition over processes (docs/parallel.md): the reference configuration cut
//! into slabs of lattice layers, one per rank, each rank owning the particles of its slab and
//! holding read-only copies of its neighbours' particles within a halo of layers.
//!
//! The library knows processes only through [`Communicator`]; the program implements it over
//! MPI (`tlsph-cli` with the `mpi` feature). Every rank runs the same step on its local
//! particles (halo below, owned, halo above, in global order), and the step's reads of a
//! neighbour's state are filled by halo exchanges (`exchange.rs`). What is global becomes a
//! collective: the time step a minimum, the sums of energy, momentum and the x-t history a
//! fold handed from rank to rank in global particle order (`Domain::fold`), a gauge the value
//! of the rank that owns its layer; the small system of the cell faces' return map is gathered
//! to every rank (`Communicator::all_gather_f64`) and solved on each alike. So every rank computes exactly what one process computes
//! for its particles, in the same order, and the results are the same to the bit for any
//! number of ranks and threads.

mod exchange;
mod slabs;
mod timed;

pub(crate) use exchange::{exchange, Carried};
pub use slabs::slabs;
pub(crate) use slabs::Slab;
pub use timed::Timed;

use std::ops::Range;
use std::sync::Arc;

/// What a rank needs from the others. All calls are collective over the ranks (each rank
/// makes the same calls in the same order), except where a method says otherwise.
pub trait Communicator: Send + Sync {
    /// This rank, `0..size()`.
    fn rank(&self) -> usize;
    /// Number of ranks.
    fn size(&self) -> usize;
    /// The smallest `x` over the ranks.
    fn min_f64(&self, x: f64) -> f64;
    /// The smallest `x` over the ranks.
    fn min_u64(&self, x: u64) -> u64;
    /// The largest `x` over the ranks.
    fn max_u64(&self, x: u64) -> u64;
    /// The sum of `x` over the ranks (exact: integers).
    fn sum_u64(&self, x: u64) -> u64;
    /// Sends `to_lower` to rank `rank - 1` and `to_upper` to rank `rank + 1` (where they
    /// exist) and receives what they send this rank into `from_lower` and `from_upper`, whose
    /// lengths the caller sets to the lengths the neighbours send.
    fn exchange(
        &self,
        to_lower: &[f64],
        to_upper: &[f64],
        from_lower: &mut [f64],
        from_upper: &mut [f64],
    );
    /// The concatenation, in rank order, of every rank's `mine` (any lengths), on every rank.
    fn all_gather_f64(&self, mine: &[f64]) -> Vec<f64>;
    /// Receives `carry` from rank `rank - 1` (not called on rank 0); point to point.
    fn receive_from_lower(&self, carry: &mut [f64]);
    /// Sends `carry` to rank `rank + 1` (not called on the last rank); point to point.
    fn send_to_upper(&self, carry: &[f64]);
    /// Overwrites `data` on every rank with `root`'s `data` (the same length on every rank).
    fn broadcast_f64(&self, root: usize, data: &mut [f64]);
    /// Overwrites `data` on every rank with `root`'s `data` (any length).
    fn broadcast_bytes(&self, root: usize, data: &mut Vec<u8>);
    /// Sends `data` to rank `to`; point to point.
    fn send_bytes(&self, to: usize, data: &[u8]);
    /// What rank `from` sends this rank with [`Communicator::send_bytes`]; point to point.
    fn receive_bytes(&self, from: usize) -> Vec<u8>;
}

/// The slab of one rank and its place in the global particle order.
#[derive(Clone)]
pub struct Domain {
    /// The ranks.
    pub comm: Arc<dyn Communicator>,
    /// Rank `r` owns the layers `cuts[r]..cuts[r + 1]`.
    pub cuts: Vec<usize>,
    /// Global index of the first owned particle of each rank.
    pub starts: Vec<usize>,
    /// Layers of halo on each side of a slab.
    pub halo_layers: usize,
    /// Global index of the first local particle (real particles are numbered in layer order,
    /// so the local ones are one contiguous global range).
    pub first: usize,
    /// Local indices of the owned particles.
    pub owned: Range<usize>,
    /// The halo below the slab (copies of rank `rank - 1`'s particles) and above it.
    pub halo_lower: Range<usize>,
    /// See `halo_lower`.
    pub halo_upper: Range<usize>,
    /// The owned particles the rank below and the rank above hold as their halo.
    pub send_lower: Range<usize>,
    /// See `send_lower`.
    pub send_upper: Range<usize>,
    /// Real particles over all ranks.
    pub global_real: usize,
    /// First and last layer of each body, over all ranks.
    pub body_layers: Vec<Option<(usize, usize)>>,
    /// Time this rank spent in the calls of `comm` (exchanges, reductions, waiting for the
    /// others), shared with the [`Timed`] wrapper `comm` is.
    pub communication: Arc<std::sync::atomic::AtomicU64>,
}

impl std::fmt::Debug for Domain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Domain")
            .field("rank", &self.comm.rank())
            .field("size", &self.comm.size())
            .field("cuts", &self.cuts)
            .field("first", &self.first)
            .field("owned", &self.owned)
            .finish()
    }
}

impl Domain {
    /// Seconds this rank has spent communicating (and waiting for the other ranks) so far.
    pub fn communication_seconds(&self) -> f64 {
        self.communication
            .load(std::sync::atomic::Ordering::Relaxed) as f64
            * 1e-9
    }

    /// This rank.
    pub fn rank(&self) -> usize {
        self.comm.rank()
    }

    /// Number of ranks.
    pub fn size(&self) -> usize {
        self.comm.size()
    }

    /// The rank that owns layer `layer`.
    pub fn owner_of_layer(&self, layer: usize) -> usize {
        let last = self.cuts.len() - 2;
        self.cuts[1..].partition_point(|&c| c <= layer).min(last)
    }

    /// Whether this rank owns layer `layer`.
    pub fn owns_layer(&self, layer: usize) -> bool {
        self.owner_of_layer(layer) == self.rank()
    }

    /// The rank that owns the particle with global index `global`.
    pub fn owner_of_particle(&self, global: usize) -> usize {
        self.starts
            .partition_point(|&s| s <= global)
            .saturating_sub(1)
    }

    /// A fold over the ranks in rank order: rank 0 starts from `init`, each rank folds its
    /// owned particles into the carry with `fold` and hands it on; every rank returns the
    /// last rank's carry. A sum folded this way is summed in global particle order, the same
    /// to the bit as one process's sequential sum.
    pub fn fold(&self, init: &[f64], fold: impl FnOnce(&mut [f64])) -> Vec<f64> {
        let mut carry = init.to_vec();
        let (rank, size) = (self.rank(), self.size());
        if rank > 0 {
            self.comm.receive_from_lower(&mut carry);
        }
        fold(&mut carry);
        if rank + 1 < size {
            self.comm.send_to_upper(&carry);
        }
        self.comm.broadcast_f64(size - 1, &mut carry);
        carry
    }

    /// `values[k]` from the rank for which `mine[k]` is true, on every rank: NaN where no rank
    /// claims it (at most one rank may).
    pub fn pick(&self, values: &[f64], mine: &[bool]) -> Vec<f64> {
        self.fold(&vec![f64::NAN; values.len()], |carry| {
            for ((c, &v), &m) in carry.iter_mut().zip(values).zip(mine) {
                if m {
                    *c = v;
                }
            }
        })
    }
}
