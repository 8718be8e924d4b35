//! The worker threads of a run: how many a case gets when none are asked for (one per 1,500
//! bonds, at most the cores), and the stack each one has.

/// Bonds per worker thread when `--threads` is not given: below about that many a thread's
/// share of a step is shorter than the hand-over of the parallel loops (measured on the 1D
/// plate impact: 1,560 bonds run faster on one thread, 3,900 on two).
pub const BONDS_PER_THREAD: f64 = 1500.0;

/// The stack of a worker thread: the main thread's 8 MiB, since the whole run executes on one.
pub const WORKER_STACK: usize = 8 << 20;

/// The threads for a case of `bonds` directed bonds: one per [`BONDS_PER_THREAD`], at least
/// one, at most the cores.
pub fn threads_for(bonds: f64) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    ((bonds / BONDS_PER_THREAD) as usize).clamp(1, (cores / ranks_on_this_machine()).max(1))
}

/// How many ranks of the run share this machine's cores: what the MPI launcher says
/// (`OMPI_COMM_WORLD_LOCAL_SIZE` of Open MPI, `MPI_LOCALNRANKS` of MPICH), 1 without one.
pub fn ranks_on_this_machine() -> usize {
    ["OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS"]
        .iter()
        .find_map(|k| std::env::var(k).ok()?.parse().ok())
        .unwrap_or(1usize)
        .max(1)
}

/// A pool of `threads` worker threads of [`WORKER_STACK`] for one run (the Python module runs
/// each case on its own; `tlsph run` starts the global pool once, with the same stack).
pub fn pool(threads: usize) -> Result<rayon::ThreadPool, rayon::ThreadPoolBuildError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .stack_size(WORKER_STACK)
        .build()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_thread_per_1500_bonds_within_the_cores() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        assert_eq!(threads_for(0.0), 1);
        assert_eq!(threads_for(1499.0), 1);
        assert_eq!(threads_for(3000.0), 2.min(cores));
        assert_eq!(threads_for(1e12), (cores / ranks_on_this_machine()).max(1));
    }
}
