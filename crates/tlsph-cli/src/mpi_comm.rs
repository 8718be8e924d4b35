//! `tlsph::domain::Communicator` over MPI (the `mpi` feature; docs/parallel.md).
//!
//! The communicator is `MPI_COMM_WORLD`, fetched by each call, so the type holds no MPI handle
//! and can be shared with the library's threads (every call is made from the main thread).

use mpi::datatype::PartitionMut;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;

/// Tag of the halo exchanges.
const HALO: i32 = 1;
/// Tag of the folds handed from rank to rank.
const FOLD: i32 = 2;
/// Tag of the byte messages (the rows of `final.csv`).
const BYTES: i32 = 3;

/// The world communicator.
pub struct World;

fn world() -> SimpleCommunicator {
    SimpleCommunicator::world()
}

impl tlsph::domain::Communicator for World {
    fn rank(&self) -> usize {
        world().rank() as usize
    }

    fn size(&self) -> usize {
        world().size() as usize
    }

    fn min_f64(&self, x: f64) -> f64 {
        let mut out = x;
        world().all_reduce_into(&x, &mut out, mpi::collective::SystemOperation::min());
        out
    }

    fn min_u64(&self, x: u64) -> u64 {
        let mut out = x;
        world().all_reduce_into(&x, &mut out, mpi::collective::SystemOperation::min());
        out
    }

    fn max_u64(&self, x: u64) -> u64 {
        let mut out = x;
        world().all_reduce_into(&x, &mut out, mpi::collective::SystemOperation::max());
        out
    }

    fn sum_u64(&self, x: u64) -> u64 {
        let mut out = x;
        world().all_reduce_into(&x, &mut out, mpi::collective::SystemOperation::sum());
        out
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

    fn gather_bytes(&self, data: &[u8]) -> Option<Vec<u8>> {
        let w = world();
        let root = w.process_at_rank(0);
        let len = data.len() as Count;
        if w.rank() == 0 {
            let mut counts = vec![0 as Count; w.size() as usize];
            root.gather_into_root(&len, &mut counts[..]);
            let displs: Vec<Count> = counts
                .iter()
                .scan(0, |acc, &c| {
                    let at = *acc;
                    *acc += c;
                    Some(at)
                })
                .collect();
            let total: Count = counts.iter().sum();
            let mut out = vec![0u8; total as usize];
            {
                let mut partition = PartitionMut::new(&mut out[..], counts, &displs[..]);
                root.gather_varcount_into_root(data, &mut partition);
            }
            Some(out)
        } else {
            root.gather_into(&len);
            root.gather_varcount_into(data);
            None
        }
    }

    fn send_bytes(&self, to: usize, data: &[u8]) {
        let w = world();
        let p = w.process_at_rank(to as i32);
        p.send_with_tag(&(data.len() as u64), BYTES);
        p.send_with_tag(data, BYTES);
    }

    fn receive_bytes(&self, from: usize) -> Vec<u8> {
        let w = world();
        let p = w.process_at_rank(from as i32);
        let mut len = 0u64;
        p.receive_into_with_tag(&mut len, BYTES);
        let mut data = vec![0u8; len as usize];
        p.receive_into_with_tag(&mut data[..], BYTES);
        data
    }
}

/// Ends every rank at once with `code` (a rank that stops alone would leave the others waiting
/// in a collective).
pub fn abort(code: i32) -> ! {
    world().abort(code)
}
