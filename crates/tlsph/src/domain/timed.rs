//! A [`Communicator`] that keeps the time spent in its calls: the communication share of a
//! step (docs/parallel.md, "Scaling"), waiting for the slowest rank included.

use super::Communicator;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// `inner`, with the nanoseconds of every call added to `nanos`.
pub struct Timed {
    inner: Arc<dyn Communicator>,
    nanos: Arc<AtomicU64>,
}

impl Timed {
    /// Wraps `inner`; the time goes to `nanos`.
    pub fn new(inner: Arc<dyn Communicator>, nanos: Arc<AtomicU64>) -> Self {
        Timed { inner, nanos }
    }

    fn time<T>(&self, call: impl FnOnce(&dyn Communicator) -> T) -> T {
        let start = Instant::now();
        let out = call(self.inner.as_ref());
        let spent = start.elapsed().as_nanos() as u64;
        self.nanos.fetch_add(spent, Ordering::Relaxed);
        out
    }
}

impl Communicator for Timed {
    fn rank(&self) -> usize {
        self.inner.rank()
    }
    fn size(&self) -> usize {
        self.inner.size()
    }
    fn min_f64(&self, x: f64) -> f64 {
        self.time(|c| c.min_f64(x))
    }
    fn min_u64(&self, x: u64) -> u64 {
        self.time(|c| c.min_u64(x))
    }
    fn max_u64(&self, x: u64) -> u64 {
        self.time(|c| c.max_u64(x))
    }
    fn sum_u64(&self, x: u64) -> u64 {
        self.time(|c| c.sum_u64(x))
    }
    fn exchange(
        &self,
        to_lower: &[f64],
        to_upper: &[f64],
        from_lower: &mut [f64],
        from_upper: &mut [f64],
    ) {
        self.time(|c| c.exchange(to_lower, to_upper, from_lower, from_upper))
    }
    fn all_gather_f64(&self, mine: &[f64]) -> Vec<f64> {
        self.time(|c| c.all_gather_f64(mine))
    }
    fn receive_from_lower(&self, carry: &mut [f64]) {
        self.time(|c| c.receive_from_lower(carry))
    }
    fn send_to_upper(&self, carry: &[f64]) {
        self.time(|c| c.send_to_upper(carry))
    }
    fn broadcast_f64(&self, root: usize, data: &mut [f64]) {
        self.time(|c| c.broadcast_f64(root, data))
    }
    fn broadcast_bytes(&self, root: usize, data: &mut Vec<u8>) {
        self.time(|c| c.broadcast_bytes(root, data))
    }
    fn send_bytes(&self, to: usize, data: &[u8]) {
        self.time(|c| c.send_bytes(to, data))
    }
    fn receive_bytes(&self, from: usize) -> Vec<u8> {
        self.time(|c| c.receive_bytes(from))
    }
}
