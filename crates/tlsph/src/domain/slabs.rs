//! The cut of the layers into slabs, balanced by bonds, and the part of the particles a rank
//! keeps.

use super::{Communicator, Domain};
use crate::bonds::neighbour_counts;
use crate::dim::Vector;
use crate::error::{Error, Result};
use crate::kernel::Kernel;
use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// A rank's slab, as set-up cuts it.
pub(crate) struct Slab {
    /// The global indices of the particles the rank keeps (halo below, owned, halo above).
    pub keep: Range<usize>,
    /// The rank's domain, in the local indices of the kept particles.
    pub domain: Domain,
}

impl Slab {
    /// Cuts the real particles `x0`, sorted by `layer` (layer `k` is
    /// `layer_start[k]..layer_start[k + 1]`), into slabs balanced by their bonds (the bonds
    /// of the particles of a layer: a count of the neighbour search, with `connected` on the
    /// bodies) and keeps this rank's with its halo of `2 reach + 1` layers (`reach` the most
    /// layers a bond spans): every bond of an owned particle ends on a kept particle, and a
    /// rank that owns a particle of an openable plane's stencil (the layers within `reach` of
    /// the plane) or a gauge's layer holds the whole stencil with all the bonds that cross the
    /// plane.
    pub fn cut<const D: usize>(
        comm: Arc<dyn Communicator>,
        x0: &[Vector<D>],
        layer: &[u32],
        layer_start: &[usize],
        body_of: &[u16],
        bodies: usize,
        h: f64,
        connected: impl Fn(u16, u16) -> bool + Sync,
    ) -> Result<Self> {
        let layers = layer_start.len() - 1;
        let radius = Kernel::SUPPORT * h;
        let reach = AtomicUsize::new(0);
        let counts = neighbour_counts(x0, radius, &|i, j| {
            let bonded = connected(body_of[i], body_of[j]);
            if bonded {
                reach.fetch_max(layer[i].abs_diff(layer[j]) as usize, Ordering::Relaxed);
            }
            bonded
        });
        let halo = 2 * reach.into_inner().max(1) + 1;
        let mut weights = vec![0u64; layers];
        for (i, &c) in counts.iter().enumerate() {
            weights[layer[i] as usize] += u64::from(c);
        }
        let (rank, size) = (comm.rank(), comm.size());
        let cuts = slabs(&weights, size, halo)?;
        let kept = cuts[rank].saturating_sub(halo)..(cuts[rank + 1] + halo).min(layers);
        let keep = layer_start[kept.start]..layer_start[kept.end];
        let local = |layer: usize| layer_start[layer.clamp(kept.start, kept.end)] - keep.start;
        let (lo, hi) = (cuts[rank], cuts[rank + 1]);
        let owned = local(lo)..local(hi);
        let send_lower = if rank > 0 {
            owned.start..local(lo + halo)
        } else {
            owned.start..owned.start
        };
        let send_upper = if rank + 1 < size {
            local(hi - halo)..owned.end
        } else {
            owned.end..owned.end
        };
        let mut body_layers = vec![None; bodies];
        for (i, &b) in body_of.iter().enumerate() {
            let l = layer[i] as usize;
            let e: &mut Option<(usize, usize)> = &mut body_layers[b as usize];
            *e = Some(e.map_or((l, l), |(a, z)| (a.min(l), z.max(l))));
        }
        let communication = Arc::new(std::sync::atomic::AtomicU64::new(0));
        let comm: Arc<dyn Communicator> = Arc::new(super::Timed::new(comm, communication.clone()));
        let domain = Domain {
            comm,
            communication,
            starts: cuts[..size].iter().map(|&c| layer_start[c]).collect(),
            cuts,
            halo_layers: halo,
            first: keep.start,
            halo_lower: 0..owned.start,
            halo_upper: owned.end..keep.len(),
            owned,
            send_lower,
            send_upper,
            global_real: x0.len(),
            body_layers,
        };
        Ok(Slab { keep, domain })
    }
}

/// Cuts `weights.len()` layers into `ranks` contiguous slabs of at least `min_layers` layers
/// each, balanced by weight (the bonds of each layer): rank `r` owns the layers
/// `cuts[r]..cuts[r + 1]`. Cut `r` is the first layer boundary at which the running weight
/// reaches `r / ranks` of the total, moved as little as needed to leave every slab
/// `min_layers` layers (the halo a rank needs comes from its two neighbours alone).
pub fn slabs(weights: &[u64], ranks: usize, min_layers: usize) -> Result<Vec<usize>> {
    let layers = weights.len();
    let min_layers = min_layers.max(1);
    if ranks == 0 || layers < ranks * min_layers {
        return Err(Error::invalid(
            "ranks",
            format!(
                "{ranks} ranks need at least {} lattice layers along x ({min_layers} per slab, \
                 the halo of a slab), and the case has {layers}: run on at most {} ranks",
                ranks * min_layers,
                layers / min_layers
            ),
        ));
    }
    let total: u64 = weights.iter().sum();
    let mut prefix = Vec::with_capacity(layers + 1);
    prefix.push(0u64);
    for w in weights {
        prefix.push(prefix.last().copied().unwrap_or(0) + w);
    }
    let mut cuts = vec![0usize; ranks + 1];
    cuts[ranks] = layers;
    for r in 1..ranks {
        // `target = r total / ranks` in integers (exact, no rounding of the target).
        let target = (total as u128 * r as u128).div_ceil(ranks as u128) as u64;
        let at = prefix.partition_point(|&p| p < target);
        let lo = cuts[r - 1] + min_layers;
        let hi = layers - (ranks - r) * min_layers;
        cuts[r] = at.clamp(lo, hi);
    }
    Ok(cuts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_layers_are_cut_evenly() {
        assert_eq!(slabs(&[10; 12], 3, 2).unwrap(), vec![0, 4, 8, 12]);
        assert_eq!(slabs(&[10; 12], 1, 2).unwrap(), vec![0, 12]);
    }

    #[test]
    fn heavy_layers_get_narrow_slabs() {
        // Layers 0-3 weigh 3 each (12), layers 4-11 weigh 1 (8): half the weight is 10.
        let w = [3, 3, 3, 3, 1, 1, 1, 1, 1, 1, 1, 1];
        let cuts = slabs(&w, 2, 1).unwrap();
        assert_eq!(cuts, vec![0, 4, 12]);
    }

    #[test]
    fn every_slab_keeps_its_halo() {
        // All the weight in the first layer: the cuts are pushed to leave 3 layers each.
        let mut w = vec![0u64; 10];
        w[0] = 100;
        assert_eq!(slabs(&w, 3, 3).unwrap(), vec![0, 3, 6, 10]);
    }

    #[test]
    fn too_many_ranks_are_refused() {
        let e = slabs(&[1; 5], 3, 2).unwrap_err().to_string();
        assert!(e.contains("at most 2 ranks"), "{e}");
    }
}
