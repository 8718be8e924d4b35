//! `tlsph::domain::Communicator` over MPI (the `mpi` feature; docs/parallel.md).
//!
//! The communicator is `MPI_COMM_WORLD`, fetched by each call, so the type holds no MPI handle
//! and can be shared with the library's threads. The run loop makes every call from the one
//! worker thread it runs on (MPI initialised with `Threading::Serialized`).

use mpi::collective::SystemOperation;
use mpi::datatype::{Equivalence, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

/// Tag of the halo exchanges.
const HALO: i32 = 1;
/// Tag of the folds handed from rank to rank.
const FOLD: i32 = 2;
/// Tag of the byte messages (the rows of `final.csv`).
const BYTES: i32 = 3;
/// The longest piece of a byte message (MPI counts are `i32`).
const BYTES_PER_MESSAGE: usize = 1 << 30;

/// The world communicator.
pub struct World;

fn world() -> SimpleCommunicator {
    SimpleCommunicator::world()
}

/// `x` reduced by `op` over the ranks, on every rank.
fn all_reduce<T: Equivalence + Copy>(x: T, op: SystemOperation) -> T {
    let mut out = x;
    world().all_reduce_into(&x, &mut out, op);
    out
}

impl tlsph::domain::Communicator for World {
    fn rank(&self) -> usize {
        world().rank() as usize
    }

    fn size(&self) -> usize {
        world().size() as usize
    }

    fn min_f64(&self, x: f64) -> f64 {
        all_reduce(x, SystemOperation::min())
    }

    fn min_u64(&self, x: u64) -> u64 {
        all_reduce(x, SystemOperation::min())
    }

    fn max_u64(&self, x: u64) -> u64 {
        all_reduce(x, SystemOperation::max())
    }

    fn sum_u64(&self, x: u64) -> u64 {
        all_reduce(x, SystemOperation::sum())
    }

    fn exchange(
        &self,
        to_lower: &[f64],
        to_upper: &[f64],
        from_lower: &mut [f64],
        from_upper: &mut [f64],
    ) {
        let w = world();
        let (rank, size) = (w.rank(), w.size());
        mpi::request::scope(|scope| {
            let mut sent = Vec::new();
            if rank > 0 {
                let p = w.process_at_rank(rank - 1);
                sent.push(p.immediate_send_with_tag(scope, to_lower, HALO));
            }
            if rank + 1 < size {
                let p = w.process_at_rank(rank + 1);
                sent.push(p.immediate_send_with_tag(scope, to_upper, HALO));
            }
            if rank > 0 {
                w.process_at_rank(rank - 1)
                    .receive_into_with_tag(from_lower, HALO);
            }
            if rank + 1 < size {
                w.process_at_rank(rank + 1)
                    .receive_into_with_tag(from_upper, HALO);
            }
            for r in sent {
                r.wait();
            }
        });
    }

    fn all_gather_f64(&self, mine: &[f64]) -> Vec<f64> {
        let w = world();
        // MPI counts are 32-bit; what is gathered (a step's active faces, a snapshot's crack
        // cells) is far below that.
        let len = i32::try_from(mine.len()).expect("an all-gather of fewer than 2^31 values");
        let mut counts = vec![0i32; w.size() as usize];
        w.all_gather_into(&len, &mut counts[..]);
        let displs: Vec<i32> = counts
            .iter()
            .scan(0i32, |at, &c| {
                let d = *at;
                *at += c;
                Some(d)
            })
            .collect();
        let mut all = vec![0.0; counts.iter().map(|&c| c as usize).sum()];
        let mut partition = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
        w.all_gather_varcount_into(mine, &mut partition);
        all
    }

    fn receive_from_lower(&self, carry: &mut [f64]) {
        let w = world();
        w.process_at_rank(w.rank() - 1)
            .receive_into_with_tag(carry, FOLD);
    }

    fn send_to_upper(&self, carry: &[f64]) {
        let w = world();
        w.process_at_rank(w.rank() + 1).send_with_tag(carry, FOLD);
    }

    fn broadcast_f64(&self, root: usize, data: &mut [f64]) {
        world().process_at_rank(root as i32).broadcast_into(data);
    }

    fn broadcast_bytes(&self, root: usize, data: &mut Vec<u8>) {
        let w = world();
        let p = w.process_at_rank(root as i32);
        let mut len = data.len() as u64;
        p.broadcast_into(&mut len);
        data.resize(len as usize, 0);
        p.broadcast_into(&mut data[..]);
    }

    fn send_bytes(&self, to: usize, data: &[u8]) {
        let w = world();
        let p = w.process_at_rank(to as i32);
        p.send_with_tag(&(data.len() as u64), BYTES);
        // MPI counts are 32-bit: a long message goes in pieces.
        for piece in data.chunks(BYTES_PER_MESSAGE) {
            p.send_with_tag(piece, BYTES);
        }
    }

    fn receive_bytes(&self, from: usize) -> Vec<u8> {
        let w = world();
        let p = w.process_at_rank(from as i32);
        let mut len = 0u64;
        p.receive_into_with_tag(&mut len, BYTES);
        let mut data = vec![0u8; len as usize];
        for piece in data.chunks_mut(BYTES_PER_MESSAGE) {
            p.receive_into_with_tag(piece, BYTES);
        }
        data
    }
}

/// Ends every rank at once with `code` (a rank that stops alone would leave the others waiting
/// in a collective).
pub fn abort(code: i32) -> ! {
    world().abort(code)
}
