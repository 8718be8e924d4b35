//! The independent clusters of a step's active faces.
//!
//! The traction of a face is a sum of the pair forces of the bonds that cross it, each from the
//! stresses of its two particles, and both particles own a crossing of the face (every bond is
//! listed from each side); the stress of a particle depends on the jumps of its own bonds, which
//! are the faces they cross. So two faces are coupled within a step only where one particle owns
//! a crossing of both (its *stencil*, `Cracks::stencil`), and the active faces fall into
//! clusters, the connected components of that relation: the openings of one cluster change no
//! traction of another, and each cluster is a problem of its own (its Newton iteration, its
//! projected Gauss-Seidel and its Anderson mixing, `return_map`), which may be solved in any
//! order or at once on several threads.
//!
//! The clusters are found from the stencils by the global particle indices, so that every rank
//! finds the same clusters in the same order, whatever the ranks and threads. Over several
//! ranks a cluster whose faces reach no particle another rank holds is solved by the rank that
//! owns its faces alone; a cluster that reaches a shared particle is solved alike by every rank
//! (docs/parallel.md, "The cell faces over several ranks").

use serde::Serialize;
use std::collections::HashMap;

/// What the clusters' Newton iterations did in a run (`summary.json`'s `face_return_map`), the
/// same on any number of ranks and threads but for `clusters_over_ranks`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct ClusterCounts {
    /// Clusters of active faces solved, summed over the steps.
    pub clusters: u64,
    /// Of them, those with a face whose particles another rank holds too, which every rank
    /// holding them solves (0 in one process).
    pub clusters_over_ranks: u64,
    /// Newton iterations, summed over the clusters: the Newton targets computed, the last one
    /// (within the tolerance) included.
    pub newton_iterations: u64,
    /// Clusters that stopped at `numerics.opening_iterations` short of the tolerance.
    pub capped: u64,
}

/// The clusters of a step's active faces (the records of `return_map`, in their order).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Clusters {
    /// The records of each cluster, ascending; the clusters ordered by their first record.
    pub members: Vec<Vec<u32>>,
    /// The cluster of each record.
    pub of: Vec<u32>,
    /// The place of each record among its cluster's members.
    pub at: Vec<u32>,
}

impl Clusters {
    /// The clusters of `n` records whose stencils are `stencil(a)` (global particle indices):
    /// records whose stencils share a particle are in one cluster.
    pub fn from_stencils<'a>(n: usize, stencil: impl Fn(usize) -> &'a [u64]) -> Self {
        let mut parent: Vec<u32> = (0..n as u32).collect();
        let mut first_of: HashMap<u64, u32> = HashMap::new();
        for a in 0..n {
            for &p in stencil(a) {
                match first_of.get(&p) {
                    Some(&b) => union(&mut parent, a as u32, b),
                    None => {
                        first_of.insert(p, a as u32);
                    }
                }
            }
        }
        // Numbered by their first record (the smallest, as records are visited ascending).
        let mut of = vec![u32::MAX; n];
        let mut at = vec![0; n];
        let mut members: Vec<Vec<u32>> = Vec::new();
        let mut number: HashMap<u32, u32> = HashMap::new();
        for a in 0..n {
            let root = find(&mut parent, a as u32);
            let c = *number.entry(root).or_insert_with(|| {
                members.push(Vec::new());
                members.len() as u32 - 1
            });
            of[a] = c;
            at[a] = members[c as usize].len() as u32;
            members[c as usize].push(a as u32);
        }
        Clusters { members, of, at }
    }

    /// Number of clusters.
    pub fn len(&self) -> usize {
        self.members.len()
    }
}

/// The root of `a`, halving the path on the way.
fn find(parent: &mut [u32], mut a: u32) -> u32 {
    while parent[a as usize] != a {
        let up = parent[parent[a as usize] as usize];
        parent[a as usize] = up;
        a = up;
    }
    a
}

/// Joins the sets of `a` and `b` (the smaller root becomes the root).
fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        parent[hi as usize] = lo;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Faces 0-2 chained through particles 10 and 11, face 3 alone, face 4 joined to face 0
    /// through particle 7 only at the end: two clusters, in the order of their first face.
    #[test]
    fn faces_sharing_a_particle_are_one_cluster() {
        let stencils: Vec<Vec<u64>> = vec![
            vec![1, 7, 10],
            vec![10, 11],
            vec![11, 12],
            vec![20, 21],
            vec![30, 7],
        ];
        let c = Clusters::from_stencils(5, |a| &stencils[a]);
        assert_eq!(c.members, vec![vec![0, 1, 2, 4], vec![3]]);
        assert_eq!(c.of, vec![0, 0, 0, 1, 0]);
        assert_eq!(c.at, vec![0, 1, 2, 0, 3]);
        assert_eq!(c.len(), 2);
    }
}
