//! The seed's Cochran-Banner bond damage, applied literally (`variant = "seed_literal"`,
//! docs/physics.md 3.2-3.5). It is kept for comparison: in 1D it does not cut clean spall planes
//! and gives a pullback of the wrong shape (docs/physics.md 3.6); the default variant is the
//! opening of the cell faces (`cracks`).
//!
//! Per pair `ij` of a damageable body (both particles of one material with this variant, the
//! pair not crossing a contact face):
//!
//! ```text
//! |A_ij| = V0_i V0_j |W'(R_ij)|                                     (Pairs::area, TL form)
//! trigger:  sigma_ij = n . (sigma_i + sigma_j)/2 . n  >  sigma_s (1 - D^_ij),  n = x_ij/|x_ij|
//! dV_ij = dt/2 (V_i tr(eps_dot_i) + V_j tr(eps_dot_j)),   V = J V0,  tr(eps_dot) = tr(F_dot F^-1)
//! D_ij += dV_ij / |A_ij|            when the trigger holds and dV_ij > 0 (D_ij is a length)
//! D^_ij = min(D_ij / D_c, 1)        (docs/physics.md 3.4; D_c = 0: D^ = 1 at the first increment)
//! pair force (stress and hourglass) x (1 - D^_ij)
//! ```
//!
//! The trigger is the bond-normal stress (docs/physics.md 3.5, first option) with the threshold
//! degradation of 3.5; `D_ij` never decreases.
//!
//! **Where the factor acts.** As in the seed, `(1 - D^)` multiplies the pair terms of the
//! momentum equation only (`forces`); the correction matrix and `F` keep every bond that has
//! not failed at full weight. Putting `(1 - D^)` into the correction and `F` sums as well would
//! renormalise uniform damage away (docs/physics.md 3.6). A bond that has *failed* (`D^ = 1`, by
//! its own damage or by a neighbour criterion) leaves the kinematic stencil of both particles, with
//! their kinematic correction recomputed over the remaining bonds (a one-sided, still linearly
//! exact stencil): kept in `F`, its separation would put the growing crack opening into the stress
//! of the particles beside the crack, and the halves could never separate. A particle that has lost
//! every kinematic bond keeps its `F`. A failed bond carries no force at all, not even in
//! compression (no contact between separated particles: a scab that came back could pass through
//! the target; it does not happen in the canonical case, whose scab flies off).
//!
//! **Energy.** With kinematics at full weight and the force at `(1 - D^)`, the stress work
//! `P : F_dot` no longer equals the power of the pair forces; the difference,
//! `D^ f_ij . (v_i - v_j)` per pair, is booked into heat (half to each particle, `forces`), so
//! partly damaged bonds do not create or destroy energy. When a bond fails, `F` of its
//! particles jumps (the stencil changes) and the energy of that jump is not booked.
//!
//! **Neighbour criteria** (docs/physics.md 3.3, [`NeighbourCriterion`]) act on the bonds along x
//! (no lateral offset): the first-neighbour bond of `i` in `+x` is `(i, i + 1)`, the second
//! `(i, i + 2)`. Rule 1 removes `(a, a + 2)` when `(a, a + 1)` or `(a + 1, a + 2)` failed by its
//! own damage; rule 2 removes `(a, a + 1)` when `(a, a + 2)` or `(a - 1, a + 1)` did. Rules fire
//! only on bonds that failed by their own damage, never on bonds that a rule removed, so `either`
//! cannot chain through the body. Every pair loop writes only its own pair.

use crate::bond_state::{RowView, Stencil};
use crate::bonds::{Bonds, Pairs};
use crate::dim::{det, inverse_or_pseudo, Tensor, Vector};
use crate::error::Result;
use crate::host::StepHost;
use crate::material::{BondLaw, NeighbourCriterion};
use crate::opening::{BrokenBond, OpeningModel, Outputs};
use crate::state::StateVisitor;
use nalgebra::Vector3;
use rayon::prelude::*;

/// No entry.
const NONE: u32 = u32::MAX;

/// State of the bond damage of the damageable pairs.
#[derive(Debug, Clone, Default)]
pub struct BondDamage {
    /// Damage `D^_ij` in \[0, 1\] of every pair (of `Pairs`); the pair force carries
    /// `(1 - D^_ij)`. Zero outside the damageable pairs.
    pub pair_damage: Vec<f64>,
    /// Pair index (into `Pairs`) of each entry.
    pub pair: Vec<u32>,
    /// Law of each entry.
    pub law: Vec<BondLaw>,
    /// Accumulated damage `D_ij` (m).
    pub accumulated: Vec<f64>,
    /// Failed by its own damage (`D^` reached 1).
    pub failed: Vec<bool>,
    /// Removed: failed, or by a neighbour criterion.
    pub removed: Vec<bool>,
    /// Time each entry was removed (s), NaN while it holds.
    pub removed_time: Vec<f64>,
    /// Entries whose own failure removes this entry by rule 1 (second-neighbour pairs).
    pub rule1: Vec<[u32; 2]>,
    /// Entries whose own failure removes this entry by rule 2 (first-neighbour pairs).
    pub rule2: Vec<[u32; 2]>,
    /// Kinematic stencil of every particle.
    pub stencil: Vec<Stencil>,
    /// Entries of the pairs that cross each lattice plane (empty for planes outside
    /// damageable bodies).
    pub plane_entries: Vec<Vec<u32>>,
    /// Time at which every bond crossing a plane had been removed (s), NaN before.
    pub plane_cut_time: Vec<f64>,
}

impl BondDamage {
    /// Damage state for the pairs of which `law_of(i, j)` gives a law. `planes` is the number
    /// of lattice planes.
    pub fn new<const D: usize>(
        x0: &[Vector<D>],
        layer: &[u32],
        spacing: f64,
        bonds: &Bonds,
        pairs: &Pairs,
        planes: usize,
        law_of: impl Fn(usize, usize) -> Option<BondLaw>,
    ) -> Self {
        let mut s = BondDamage::default();
        let mut entry_of_pair = vec![NONE; pairs.i.len()];
        for p in 0..pairs.i.len() {
            let (i, j) = (pairs.i[p] as usize, pairs.j[p] as usize);
            if let Some(law) = law_of(i, j) {
                entry_of_pair[p] = s.pair.len() as u32;
                s.pair.push(p as u32);
                s.law.push(law);
            }
        }
        let n = s.pair.len();
        s.pair_damage = vec![0.0; pairs.i.len()];
        s.accumulated = vec![0.0; n];
        s.failed = vec![false; n];
        s.removed = vec![false; n];
        s.removed_time = vec![f64::NAN; n];
        s.stencil = vec![Stencil::Full; x0.len()];
        s.plane_entries = vec![Vec::new(); planes];
        s.plane_cut_time = vec![f64::NAN; planes];
        if n == 0 {
            return s;
        }
        let tol = 1e-6 * spacing;
        // The particle at X_a + m dx e_x, if a bonds to it.
        let along_x = |a: usize, m: i32| -> Option<usize> {
            let mut target = x0[a];
            target[0] += f64::from(m) * spacing;
            bonds
                .row(a)
                .map(|k| bonds.neighbour[k] as usize)
                .find(|&j| (x0[j] - target).norm() < tol)
        };
        let entry = |a: usize, b: usize| -> u32 {
            bonds
                .row(a)
                .find(|&k| bonds.neighbour[k] as usize == b)
                .map_or(NONE, |k| entry_of_pair[bonds.pair[k] as usize])
        };
        s.rule1 = vec![[NONE; 2]; n];
        s.rule2 = vec![[NONE; 2]; n];
        for e in 0..n {
            let p = s.pair[e] as usize;
            let (i, j) = (pairs.i[p] as usize, pairs.j[p] as usize);
            let (a, b) = if x0[i][0] < x0[j][0] { (i, j) } else { (j, i) };
            let lo = layer[a].min(layer[b]) as usize;
            let hi = layer[a].max(layer[b]) as usize;
            for k in lo..hi {
                s.plane_entries[k].push(e as u32);
            }
            if along_x(a, 2) == Some(b) {
                if let Some(m) = along_x(a, 1) {
                    s.rule1[e] = [entry(a, m), entry(m, b)];
                }
            } else if along_x(a, 1) == Some(b) {
                let second = along_x(a, 2).map_or(NONE, |c| entry(a, c));
                let before = along_x(b, -2).map_or(NONE, |c| entry(c, b));
                s.rule2[e] = [second, before];
            }
        }
        s
    }

    /// Whether there are damageable pairs.
    pub fn is_active(&self) -> bool {
        !self.pair.is_empty()
    }

    /// `D^ = min(D / D_c, 1)` of entry `e` (1 once removed).
    pub fn normalised(&self, e: usize) -> f64 {
        if self.removed[e] {
            1.0
        } else {
            normalised(self.accumulated[e], self.law[e].critical_opening)
        }
    }

    /// Damage of plane `k`: the mean `D^` of the damageable pairs crossing it (1 = every bond
    /// across removed), 0 for planes outside damageable bodies.
    pub fn plane_damage(&self, k: usize) -> f64 {
        let entries = &self.plane_entries[k];
        if entries.is_empty() {
            return 0.0;
        }
        entries
            .iter()
            .map(|&e| self.normalised(e as usize))
            .sum::<f64>()
            / entries.len() as f64
    }

    /// Removes entry `e` by hand (as if it had failed by its own damage), e.g. to test the
    /// criteria; takes effect at the next step's commit.
    pub fn fail(&mut self, e: usize) {
        self.accumulated[e] = self.accumulated[e].max(self.law[e].critical_opening);
        self.failed[e] = true;
    }
}

fn normalised(d: f64, critical: f64) -> f64 {
    if critical > 0.0 {
        (d / critical).min(1.0)
    } else if d > 0.0 {
        1.0
    } else {
        0.0
    }
}

/// Whether a rule with the given partners fires.
fn fires(partners: &[u32; 2], failed: &[bool]) -> bool {
    partners.iter().any(|&q| q != NONE && failed[q as usize])
}

impl BondDamage {
    /// Advances the bond damage over the step just committed and writes `D^` into
    /// [`BondDamage::pair_damage`] (see the module docs). Particles of newly failed bonds get a
    /// kinematic correction over their remaining bonds.
    pub fn update<const D: usize>(&mut self, host: &mut StepHost<'_, D>) {
        if !self.is_active() {
            return;
        }
        let dt = host.dt();
        let p = host.particles();
        let pairs = host.topology().pairs();
        let rate = host.volumetric_rate();
        let bd = &mut *self;
        // Phase 1: own damage of every entry (writes only its own entry).
        bd.accumulated
            .par_iter_mut()
            .zip(bd.failed.par_iter_mut())
            .enumerate()
            .for_each(|(e, (acc, failed))| {
                if *failed {
                    return;
                }
                let q = bd.pair[e] as usize;
                let law = &bd.law[e];
                let (i, j) = (pairs.i[q] as usize, pairs.j[q] as usize);
                let dx = p.motion.x[j] - p.motion.x[i];
                let r = dx.norm();
                if r == 0.0 {
                    return;
                }
                let mut n = Vector3::zeros();
                for a in 0..D {
                    n[a] = dx[a] / r;
                }
                let sigma = (p.thermo.stress[i] + p.thermo.stress[j]) * 0.5;
                let normal = n.dot(&(sigma * n));
                let hat = normalised(*acc, law.critical_opening);
                if normal <= law.spall_strength * (1.0 - hat) {
                    return;
                }
                let volume = |k: usize| p.reference.volume0[k] * det(&p.deformation.f[k]);
                let dv = 0.5 * dt * (volume(i) * rate[i] + volume(j) * rate[j]);
                if dv > 0.0 {
                    *acc += dv / pairs.area[q];
                    if normalised(*acc, law.critical_opening) >= 1.0 {
                        *failed = true;
                    }
                }
            });
        // Phase 2: removal by own failure or by a criterion (writes only its own entry).
        let failed = &bd.failed;
        let (rule1, rule2, law) = (&bd.rule1, &bd.rule2, &bd.law);
        let newly: Vec<u32> = bd
            .removed
            .par_iter_mut()
            .enumerate()
            .filter_map(|(e, removed)| {
                if *removed {
                    return None;
                }
                let c: NeighbourCriterion = law[e].criterion;
                let by_rule = (c.first_fails_second() && fires(&rule1[e], failed))
                    || (c.second_fails_first() && fires(&rule2[e], failed));
                (failed[e] || by_rule).then(|| {
                    *removed = true;
                    e as u32
                })
            })
            .collect();
        let time = host.time();
        for &e in &newly {
            self.removed_time[e as usize] = time;
        }
        // `D^` of every entry into the pair damage the forces read.
        for e in 0..self.pair.len() {
            self.pair_damage[self.pair[e] as usize] = self.normalised(e);
        }
        if newly.is_empty() {
            return;
        }
        let pairs = host.topology().pairs();
        let mut touched: Vec<usize> = newly
            .iter()
            .flat_map(|&e| {
                let q = self.pair[e as usize] as usize;
                [pairs.i[q] as usize, pairs.j[q] as usize]
            })
            .collect();
        touched.sort_unstable();
        touched.dedup();
        for i in touched {
            self.detach(host, i);
        }
        for k in 0..self.plane_entries.len() {
            let entries = &self.plane_entries[k];
            if self.plane_cut_time[k].is_nan()
                && !entries.is_empty()
                && entries.iter().all(|&e| self.removed[e as usize])
            {
                self.plane_cut_time[k] = time;
            }
        }
    }

    /// Recomputes the kinematic correction of particle `i` over its bonds that have not failed.
    ///
    /// The kinematic stencil is the whole neighbourhood (the bonds across a bonded material
    /// interface are mapped onto `i`'s material, `stress`), less the failed bonds, so the
    /// correction is taken over the same bonds as the sum of `F` (`stress::gradient_row_with`).
    /// Over the own-material bonds only, as the one-sided stencil had it, it would not match that
    /// sum at a particle beside a bonded interface.
    fn detach<const D: usize>(&mut self, host: &mut StepHost<'_, D>, i: usize) {
        let t = host.topology();
        let (bonds, kernels) = (t.bonds(), t.kernels());
        let r = &host.particles().reference;
        let mut b = Tensor::<D>::zeros();
        let mut kept = 0usize;
        for k in bonds.row(i) {
            let j = bonds.neighbour[k] as usize;
            if self.pair_damage[bonds.pair[k] as usize] >= 1.0 {
                continue;
            }
            kept += 1;
            let g = kernels.bond(k, &r.x0, i, j).grad_w0;
            b += (r.x0[j] - r.x0[i]) * g.transpose() * r.volume0[j];
        }
        let correction = inverse_or_pseudo(&b);
        host.particles_mut().reference.correction[i] = correction;
        self.stencil[i] = if kept == 0 {
            Stencil::Isolated
        } else {
            Stencil::Detached
        };
    }
}

impl<const D: usize> OpeningModel<D> for BondDamage {
    fn name(&self) -> &'static str {
        "bond_damage"
    }

    fn view<'a>(&'a self, view: &mut RowView<'a, D>) {
        view.stencil = &self.stencil;
        view.pair_damage = &self.pair_damage;
    }

    fn commit(&mut self, host: &mut StepHost<'_, D>) {
        self.update(host);
    }

    /// The largest `D^` of each particle's bonds.
    fn particle_damage(&self, state: &Outputs<'_, D>, out: &mut [f64]) {
        let bonds = state.topology.bonds();
        for (i, d) in out.iter_mut().enumerate() {
            let most = bonds
                .row(i)
                .map(|k| self.pair_damage[bonds.pair[k] as usize])
                .fold(0.0, f64::max);
            *d = d.max(most);
        }
    }

    fn plane_damage(&self, _state: &Outputs<'_, D>, k: usize) -> f64 {
        if self.is_active() {
            BondDamage::plane_damage(self, k)
        } else {
            0.0
        }
    }

    fn plane_cut(&self, k: usize) -> Option<f64> {
        self.plane_cut_time.get(k).copied().filter(|t| !t.is_nan())
    }

    fn broken_bonds<'a>(&'a self, state: &Outputs<'a, D>) -> Option<BrokenBond<'a>> {
        let pair = &state.topology.bonds().pair;
        Some(Box::new(move |_, _, b| {
            self.pair_damage[pair[b] as usize] >= 1.0
        }))
    }

    /// The pair damage is indexed by pair, which a restart on other ranks does not remap (a
    /// run over several ranks does not hold the seed's bond damage, `setup`).
    fn redistributable(&self) -> bool {
        false
    }

    fn visit_state(&mut self, _layout: &Outputs<'_, D>, v: &mut dyn StateVisitor) -> Result<()> {
        v.array("bond_damage.pair_damage", &mut self.pair_damage)?;
        v.array("bond_damage.accumulated", &mut self.accumulated)?;
        v.array("bond_damage.failed", &mut self.failed)?;
        v.array("bond_damage.removed", &mut self.removed)?;
        v.array("bond_damage.removed_time", &mut self.removed_time)?;
        v.array("bond_damage.stencil", &mut self.stencil)?;
        v.array("bond_damage.plane_cut_time", &mut self.plane_cut_time)
    }
}
