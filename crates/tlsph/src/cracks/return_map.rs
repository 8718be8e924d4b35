//! The return map of the faces for one step: initiation, the coupled complementarity problem
//! of the step's law (see the module docs of `cracks`), cuts, rates and the opening work.

use super::anderson::Anderson;
use super::band::{Candidate, CrackPlane};
use super::clusters::Clusters;
use super::law::Law;
use super::ranks::{self, Record};
use super::{bound, principal, Cracks, Crossing, FaceKind, MIN_PROJECTION};
use crate::bond_state::{RowView, Slot};
use crate::dim::{Tensor, Vector};
use crate::host::StepHost;
use rayon::prelude::*;

/// The depth of the Anderson mixing of the faces' Newton iteration (`anderson`).
const ANDERSON_DEPTH: usize = 5;

/// The largest change of an opening in an accelerated iteration, in multiples of the plain
/// Newton step's largest change (the residual); beyond it the plain step is taken, so that a
/// nearly singular history of the mixing cannot throw an opening far off (found where a cut
/// face, 0.1 mm open, jumped to 0.67 m in one iteration and the particle beside it inverted).
const SAFEGUARD: f64 = 10.0;

/// The linearised problem of a Newton iteration is solved to this fraction of the previous
/// iteration's residual (an inexact Newton iteration), and to a tenth of the tolerance once that
/// is smaller.
const INNER_RATIO: f64 = 0.01;

/// What `examine` finds of a face that may open: the direction its traction is read along, the
/// traction, and whether the face takes that direction now.
type Examined<const D: usize> = (Vector<D>, f64, bool);

impl<const D: usize> Cracks<D> {
    /// `G_f / (A_f n_f . N_f)` along the direction `n` (Pa), and the projected area.
    fn traction_along(&self, f: usize, n: &Vector<D>, host: &StepHost<'_, D>) -> (f64, f64) {
        let mut g = 0.0;
        for x in self.crossings(f) {
            let force = host.pair_force(self.bond_of(x), x.owner() as usize);
            g += self.coef_of(x) * n.component_mul(&x.mirror::<D>()).dot(&force);
        }
        let projected = self.area * n.dot(&self.normal(f));
        (0.5 * g / projected, projected)
    }

    /// The traction `G_f` of face `f` along its direction as weights of the particles' nominal
    /// stresses, `G_f = sum_p P_p : W_fp`: each crossing's pair force `(P_i + P_j) g_k` (with
    /// `g_k = V0_i V0_j grad_w0`, `StepHost::pair_gradient`) gives `w_k (x) g_k` to both of
    /// its particles, `w_k = c_kf M_kf n_f` (ghosts by their own index, whose stress is their
    /// source's). The weights do not change within a step, and a particle is read once.
    fn traction_weights(&self, f: usize, host: &StepHost<'_, D>) -> Vec<(u32, Tensor<D>)> {
        let n = self.openings.get(f).direction;
        let mut out: Vec<(u32, Tensor<D>)> = Vec::with_capacity(2 * self.crossings(f).len());
        let mut add = |p: usize, w: Tensor<D>| match out.iter_mut().find(|e| e.0 as usize == p) {
            Some(e) => e.1 += w,
            None => out.push((p as u32, w)),
        };
        for x in self.crossings(f) {
            let (j, g) = host.pair_gradient(self.bond_of(x), x.owner() as usize);
            let w = n.component_mul(&x.mirror::<D>()) * self.coef_of(x);
            let outer = w * g.transpose();
            add(x.owner() as usize, outer);
            add(j, outer);
        }
        out.shrink_to_fit();
        out
    }

    /// The owners of face `f`'s crossings, ascending and unique.
    fn stencil(&self, f: usize, out: &mut Vec<u32>) {
        out.clear();
        for x in self.crossings(f) {
            if out.last() != Some(&x.owner()) {
                out.push(x.owner());
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    /// The return map of the faces for one step (see the module docs): initiation of cohesive
    /// faces, the coupled Newton iteration in face order with the particles of a changed face
    /// updated again (with the view of the other models, `others`), then the cuts, the jump
    /// rates and the cut flags. Over several ranks it is collective, and every rank solves the
    /// whole step's problem (`ranks`).
    pub fn resolve(&mut self, host: &mut StepHost<'_, D>, others: &RowView<'_, D>) {
        if self.is_empty() {
            return;
        }
        let dt = host.dt();
        // The time at the end of the step.
        let time = host.time() + dt;
        let sweeps = host.model().numerics().opening_iterations;
        // Openings converged to 1e-9 dx (D_c is a fraction of dx): far below anything a face's
        // law or a gauge can see, and the same solution whatever the order of the faces.
        let tol = 1e-9 * host.topology().spacing();
        let (records, dormant) = self.find_active(host);
        let mut records_all = ranks::gather_records(self.ranks.as_ref(), records);
        self.share_combs(&mut records_all);
        let accepted = self.choose(&records_all);
        let plane_of = |key: u64| {
            accepted
                .binary_search_by_key(&key, |e| e.0)
                .ok()
                .map(|at| accepted[at].1)
        };
        let mut records: Vec<Record<D>> = records_all
            .into_iter()
            .filter(|r| !r.candidate || plane_of(r.key).is_some())
            .collect();
        // The candidates the band refuses close again; the others take their state from the
        // faces' owners.
        for f in dormant {
            if plane_of(self.key[f as usize]).is_none() {
                self.openings.get_mut(f as usize).direction = Vector::<D>::zeros();
            }
        }
        let local: Vec<Option<u32>> = records
            .iter()
            .map(|r| self.local_of(r.key).map(|f| f as u32))
            .collect();
        // Over several ranks, the faces this rank holds of another's active ones.
        let unbuilt: Vec<usize> = local
            .iter()
            .flatten()
            .map(|&f| f as usize)
            .filter(|&f| !self.is_built(f))
            .collect();
        if !unbuilt.is_empty() {
            let g = Self::geometry(host.particles(), host.halo(), host.topology());
            self.build_crossings(&g, &unbuilt);
        }
        for (r, f) in records.iter().zip(&local) {
            let Some(f) = f.map(|f| f as usize) else {
                continue;
            };
            let state = self.openings.get_mut(f);
            state.direction = r.direction;
            state.traction = r.traction;
            if let Some(plane) = plane_of(r.key).filter(|_| r.candidate) {
                state.plane_offset = plane.offset;
                state.crack = plane.crack;
                self.ensure_slots(f);
            }
        }
        // An instant cut-off (D_c = 0): a face above sigma_s is cut at once.
        let damage: Vec<f64> = records.iter().map(|r| r.law.damage_old).collect();
        self.cut_where(&mut records, &local, &damage, time, |_, dc| dc <= 0.0);
        // The faces this rank holds, and which of them it owns (the rows it computes).
        let held: Vec<u32> = local.iter().flatten().copied().collect();
        let owned = self.owned_faces();
        let rows = held
            .iter()
            .position(|&f| owned.contains(&(f as usize)))
            .map_or(0..0, |a| {
                a..a + held[a..]
                    .iter()
                    .take_while(|&&f| owned.contains(&(f as usize)))
                    .count()
            });
        let column: Vec<u32> = (0..records.len())
            .filter(|&a| local[a].is_some())
            .map(|a| a as u32)
            .collect();
        let system = System {
            rows,
            column: &column,
        };
        let clusters = self.clusters(&local);
        // Over several ranks, the clusters with a face whose particles another rank holds too
        // are solved alike by every rank, from the rows of every rank; the others by the rank
        // that owns their faces alone (no other rank holds them).
        let over_ranks: Vec<bool> = clusters
            .members
            .iter()
            .map(|m| m.iter().any(|&a| records[a as usize].boundary))
            .collect();
        let owns = |a: u32| local[a as usize].is_some_and(|f| owned.contains(&(f as usize)));
        let mut coupling = self.coupling(&held, &column, &clusters, host);
        let parts = self.jump_parts(&held);
        // The Newton iteration of each cluster of faces (`clusters`), accelerated by Anderson
        // mixing (`anderson`): the same fixed point, reached in fewer iterations where the
        // particles' stiffness model is stiffer than their response (plastic flow, the bulk
        // viscosity). A cluster stops when its own residual is within the tolerance.
        let mut solves: Vec<ClusterSolve> = (0..clusters.len())
            .map(|c| ClusterSolve {
                mixing: Anderson::new(ANDERSON_DEPTH),
                previous: f64::INFINITY,
                done: !over_ranks[c] && !owns(clusters.members[c][0]),
                iterations: 0,
            })
            .collect();
        // Each cluster counted by the rank that owns its first face.
        let counted: Vec<bool> = clusters.members.iter().map(|m| owns(m[0])).collect();
        let mut current: Vec<f64> = records.iter().map(|r| r.opening).collect();
        for _ in 0..sweeps {
            let live: Vec<u32> = (0..clusters.len() as u32)
                .filter(|&c| !solves[c as usize].done)
                .collect();
            if live.is_empty() {
                break;
            }
            let inner: Vec<f64> = live
                .iter()
                .map(|&c| {
                    let previous = solves[c as usize].previous;
                    if previous.is_finite() {
                        (INNER_RATIO * previous).max(0.1 * tol)
                    } else {
                        0.1 * tol
                    }
                })
                .collect();
            let target = self.newton_target(
                &records,
                &system,
                &mut coupling,
                &clusters,
                &live,
                &over_ranks,
                &current,
                &inner,
                host,
            );
            let mut next = current.clone();
            let steps: Vec<Vec<f64>> = solves
                .par_iter_mut()
                .enumerate()
                .filter(|(_, solve)| !solve.done)
                .map(|(c, solve)| {
                    let members = &clusters.members[c];
                    let x: Vec<f64> = members.iter().map(|&a| current[a as usize]).collect();
                    let g: Vec<f64> = members.iter().map(|&a| target[a as usize]).collect();
                    solve.step(&x, &g, tol, |k, y, t| {
                        records[members[k] as usize].law.accelerated(y, t)
                    })
                })
                .collect();
            for (&c, step) in live.iter().zip(steps) {
                for (&a, v) in clusters.members[c as usize].iter().zip(step) {
                    next[a as usize] = v;
                }
            }
            self.apply_openings(
                &records,
                &local,
                (&held, &coupling.stencils, &parts),
                &current,
                &next,
                host,
                others,
            );
            current = applied(&current, &next);
        }
        for (c, solve) in solves.iter().enumerate().filter(|&(c, _)| counted[c]) {
            let s = &mut self.solves;
            s.clusters += 1;
            s.clusters_over_ranks += u64::from(over_ranks[c]);
            s.newton_iterations += solve.iterations;
            s.capped += u64::from(!solve.done);
        }
        // Damage openings, cuts, rates, the faces whose traction is current.
        let damage: Vec<f64> = records
            .iter()
            .zip(&current)
            .map(|(r, &d)| r.law.damage_opening_at(d))
            .collect();
        for (f, &w) in local.iter().zip(&damage) {
            if let Some(f) = f {
                self.openings.get_mut(*f as usize).damage_opening = w;
            }
        }
        self.cut_where(&mut records, &local, &damage, time, |w, dc| {
            w > 0.0 && w >= dc
        });
        let reset = |s: &mut Slot<D>| s.rate = Vector::<D>::zeros();
        if self.jumps.slots.len() < PARALLEL_SLOTS {
            self.jumps.slots.iter_mut().for_each(reset);
        } else {
            self.jumps.slots.par_iter_mut().for_each(reset);
        }
        // Only the held active faces open or close in a step.
        let rates: Vec<f64> = held
            .iter()
            .map(|&f| {
                let d = self.openings.get(f as usize).opening
                    - self.openings.get(f as usize).opening_old;
                if d != 0.0 {
                    d / dt
                } else {
                    0.0
                }
            })
            .collect();
        self.add_jumps(&parts, &held, &rates, true);
        self.evaluated.iter_mut().for_each(|e| *e = false);
        for &f in &held {
            self.evaluated[f as usize] = true;
        }
        self.last_active = local;
        self.release_crossings();
    }

    /// The faces this rank owns that are active in this step, and the candidates that may start
    /// to open (in face order), as records; and the candidates that had no direction before it
    /// (which close again if the band refuses them). Open, cut or contact faces in tension and
    /// cohesive faces above their limit are active; a face starts to open along the principal
    /// direction of its particles.
    fn find_active(&mut self, host: &StepHost<'_, D>) -> (Vec<Record<D>>, Vec<u32>) {
        let mut records: Vec<Record<D>> = Vec::new();
        let mut dormant_candidates: Vec<u32> = Vec::new();
        // The tests of the faces, on every thread (the embedded cracks after, in order: their
        // crossings are found as they open). A face whose crossings are not found yet is
        // tested by its particles' stress alone; where that passes, its crossings are found
        // and it is tested again (docs/cracks.md, "The crossings built when a face nears its
        // strength").
        let owned = self.owned_faces();
        // A face without crossings that nears its strength, marked in the tests' results.
        let nearing = Some((Vector::<D>::zeros(), f64::INFINITY, false));
        // Only the faces that pass the first test are listed (in face order): the others stay
        // shut.
        let mut examined: Vec<(usize, Option<Examined<D>>)> = owned
            .clone()
            .into_par_iter()
            .with_min_len(256)
            .filter_map(|f| {
                if self.embedded[f] {
                    return Some((f, Some((Vector::<D>::zeros(), f64::NAN, false))));
                }
                match self.trial_direction(f, host)? {
                    (n, directed) if self.is_built(f) => {
                        Some((f, self.examine_along(f, n, directed, host)))
                    }
                    _ => Some((f, nearing)),
                }
            })
            .collect();
        for &(f, _) in &examined {
            self.neared[f] = true;
        }
        let found: Vec<usize> = examined
            .iter()
            .filter(|&&(f, e)| !self.embedded[f] && e == nearing)
            .map(|e| e.0)
            .collect();
        if !found.is_empty() {
            let g = Self::geometry(host.particles(), host.halo(), host.topology());
            self.build_crossings(&g, &found);
            let mut again = found
                .par_iter()
                .map(|&f| self.examine(f, host))
                .collect::<Vec<_>>()
                .into_iter();
            for e in examined
                .iter_mut()
                .filter(|e| e.1 == nearing && !self.embedded[e.0])
            {
                e.1 = again
                    .next()
                    .expect("a second test of each face found nearing");
            }
        }
        for (f, found) in examined {
            let Some((n, t, directed)) = found else {
                continue;
            };
            let d = self.openings.get(f).opening;
            let dormant = self.openings.get(f).direction == Vector::<D>::zeros();
            let (t, embedded) = if self.embedded[f] {
                match self.examine_embedded(f, host) {
                    Some(found) => found,
                    None => continue,
                }
            } else {
                if directed {
                    self.openings.get_mut(f).direction = n;
                }
                (t, false)
            };
            let limit = match self.kind(f) {
                FaceKind::Cohesive {
                    spall_strength,
                    critical_opening,
                } if !self.cut[f] => {
                    if critical_opening > 0.0 {
                        spall_strength
                            * (1.0 - self.openings.get(f).damage_opening / critical_opening)
                    } else {
                        spall_strength
                    }
                }
                _ => 0.0,
            };
            if !(embedded || d > 0.0 || t > limit) {
                continue;
            }
            let fresh = !embedded
                && d == 0.0
                && !self.cut[f]
                && !self.embedded[f]
                && matches!(self.kind(f), FaceKind::Cohesive { .. });
            // The work of this step starts from the trial traction (a candidate's once the band
            // takes it, `resolve`).
            let from_trial =
                !embedded && !self.evaluated[f] && d == self.openings.get(f).opening_old;
            if from_trial && !fresh {
                self.openings.get_mut(f).traction = t;
            }
            let traction = if from_trial && fresh {
                t
            } else {
                self.openings.get(f).traction
            };
            if fresh && dormant {
                dormant_candidates.push(f as u32);
            }
            records.push(Record {
                key: self.key[f],
                law: self.law(f, 1.0),
                opening: d,
                traction,
                direction: self.openings.get(f).direction,
                boundary: self.ranks.as_ref().is_some_and(|r| r.boundary[f]),
                candidate: fresh,
                comb: !(self.embedded[f] || self.is_cut(f)),
                excess: t - limit,
                centre: self.band.centre(f),
                normal: self.normal(f),
            });
        }
        (records, dormant_candidates)
    }

    /// The tests of `find_active` for a face of the lattice `f`: `None` where it stays shut,
    /// else its direction, its traction along it and whether it takes that direction now.
    /// Open, cut or contact faces in tension and cohesive faces above their limit go on to
    /// the law's test in `find_active`; a face starts to open along the principal direction of
    /// its particles.
    fn examine(&self, f: usize, host: &StepHost<'_, D>) -> Option<(Vector<D>, f64, bool)> {
        let (n, directed) = self.trial_direction(f, host)?;
        self.examine_along(f, n, directed, host)
    }

    /// The test of `examine` after its first (`trial_direction`): the traction of face `f`
    /// along `n`, and whether a dormant cohesive face takes `n` now (`directed`).
    fn examine_along(
        &self,
        f: usize,
        n: Vector<D>,
        directed: bool,
        host: &StepHost<'_, D>,
    ) -> Option<(Vector<D>, f64, bool)> {
        let (t, _) = self.traction_along(f, &n, host);
        match self.kind(f) {
            FaceKind::Cohesive { spall_strength, .. } if directed => {
                (t > spall_strength).then_some((n, t, true))
            }
            _ => Some((n, t, false)),
        }
    }

    /// The tests of `examine` that come before it reads the crossings of face `f`, from the
    /// stresses of its particles alone: `None` where it stays shut, else the direction its
    /// traction is read along and whether the face would take it now (a dormant cohesive face:
    /// the principal direction of its particles' mean stress, whose principal value reaches
    /// sigma_s and which is not nearly parallel to the face). So a face needs its crossings in
    /// a step exactly where this is `Some` (docs/cracks.md, "The crossings built when a face
    /// nears its strength").
    fn trial_direction(&self, f: usize, host: &StepHost<'_, D>) -> Option<(Vector<D>, bool)> {
        if self.openings.get(f).opening == 0.0 && !self.reaches_threshold(f, host) {
            return None;
        }
        let n = self.openings.get(f).direction;
        if n != Vector::<D>::zeros() {
            return Some((n, false));
        }
        let FaceKind::Cohesive { spall_strength, .. } = self.kind(f) else {
            return None;
        };
        let [p, q] = self.sides[f];
        let mean = (host.stress(p as usize) + host.stress(q as usize)) * 0.5;
        let (s1, m) = principal::<D>(&mean);
        if s1 < spall_strength {
            return None;
        }
        let m = m * m.dot(&self.normal(f)).signum();
        if m.dot(&self.normal(f)) < MIN_PROJECTION {
            return None;
        }
        Some((m, true))
    }

    /// Whether a closed face `f` may open in this step: a cohesive one only above sigma_s, a
    /// dormant one when the largest principal stress of its particles passes it (the bound is
    /// above that stress), one with a direction when its traction does (the traction of the
    /// pairs is the particles' stress up to the kernel's round-off, hence the margin); a cut or
    /// contact face whenever its particles have a tensile bound.
    fn reaches_threshold(&self, f: usize, host: &StepHost<'_, D>) -> bool {
        let [p, q] = self.sides[f];
        let b = bound(&host.stress(p as usize)).max(bound(&host.stress(q as usize)));
        let threshold = match self.kind(f) {
            FaceKind::Cohesive { spall_strength, .. } if !self.cut[f] => {
                if self.openings.get(f).direction == Vector::<D>::zeros() {
                    spall_strength
                } else {
                    0.9 * spall_strength
                }
            }
            _ => 0.0,
        };
        b >= threshold
    }

    /// The tests of `find_active` for an embedded crack `f` (the comparison design): `None`
    /// where it stays shut, else its traction and whether it started to open now (its
    /// crossings found and its direction set).
    fn examine_embedded(&mut self, f: usize, host: &StepHost<'_, D>) -> Option<(f64, bool)> {
        let d = self.openings.get(f).opening;
        if d == 0.0 && !self.reaches_threshold(f, host) {
            return None;
        }
        if self.openings.get(f).direction != Vector::<D>::zeros() {
            let n = self.openings.get(f).direction;
            return Some((self.traction_along(f, &n, host).0, false));
        }
        let FaceKind::Cohesive { spall_strength, .. } = self.kind(f) else {
            return None;
        };
        let [p, q] = self.sides[f];
        let mean = (host.stress(p as usize) + host.stress(q as usize)) * 0.5;
        let (s1, n) = principal::<D>(&mean);
        if s1 < spall_strength {
            return None;
        }
        self.embed(f, n, host.bonds());
        self.openings.get_mut(f).direction = n;
        self.openings.get_mut(f).traction = self.traction_along(f, &n, host).0;
        Some((self.openings.get(f).traction, true))
    }

    /// The opening of face `g` in the last step for the comb's share (`Band::shares`): 0 for
    /// the embedded cracks and the cut and contact faces.
    fn comb_increment(&self, g: usize) -> f64 {
        if self.embedded[g] || self.is_cut(g) {
            0.0
        } else {
            self.openings.get(g).increment
        }
    }

    /// The comb's share `m_f` of the intact cohesive faces among `records` (all ranks'), from
    /// the faces that opened in the last step (`Band::shares`): gathered from their owners, so
    /// that every rank finds a face's comb neighbours wherever they lie. Collective over ranks
    /// where any record needs it.
    fn share_combs(&self, records: &mut [Record<D>]) {
        if !records.iter().any(|r| r.comb) {
            return;
        }
        let mut mine = Vec::new();
        for f in self.owned_faces() {
            let increment = self.comb_increment(f);
            if increment > 0.0 {
                mine.push(self.key[f] as f64);
                mine.extend(self.band.centre(f).iter());
                mine.push(increment);
            }
        }
        let opened = ranks::gather(self.ranks.as_ref(), mine);
        // The faces that opened and the faces to share, together in face order: (key, centre,
        // increment, the record it shares).
        let mut faces: Vec<(u64, Vector<D>, f64, Option<usize>)> = opened
            .chunks_exact(2 + D)
            .map(|w| {
                let centre = Vector::<D>::from_fn(|a, _| w[1 + a]);
                (w[0] as u64, centre, w[1 + D], None)
            })
            .collect();
        let mut at = 0;
        for (r, rec) in records.iter().enumerate().filter(|(_, r)| r.comb) {
            while at < faces.len() && faces[at].0 < rec.key {
                at += 1;
            }
            if at < faces.len() && faces[at].0 == rec.key {
                faces[at].3 = Some(r);
            } else {
                faces.insert(at, (rec.key, rec.centre, 0.0, Some(r)));
            }
        }
        let band = self.band.with_centres(faces.iter().map(|e| e.1).collect());
        let increment: Vec<f64> = faces.iter().map(|e| e.2).collect();
        let direction: Vec<Vector<D>> = faces
            .iter()
            .map(|e| {
                e.3.map_or_else(Vector::<D>::zeros, |r| records[r].direction)
            })
            .collect();
        let query: Vec<u32> = (0..faces.len() as u32)
            .filter(|&i| faces[i as usize].3.is_some())
            .collect();
        for (&i, m) in query
            .iter()
            .zip(band.shares(&query, &increment, &direction))
        {
            if let Some(r) = faces[i as usize].3 {
                records[r].law.share = m;
            }
        }
    }

    /// The law of face `f` in this step, standing for `share` lattice faces.
    fn law(&self, f: usize, share: f64) -> Law {
        Law {
            kind: self.kind(f),
            cut: self.cut[f],
            opening_old: self.openings.get(f).opening_old,
            damage_old: self.openings.get(f).damage_opening_old,
            share,
            regularisation: self.regularisation,
        }
    }

    /// One opening per band (`band`): of the candidates among `records` (all ranks'), the keys
    /// of those that no open or cut cohesive face (or one taken before them) blocks, ascending,
    /// so the rule depends on no order, each with its crack plane. Collective over ranks where
    /// any rank has a candidate.
    fn choose(&self, records: &[Record<D>]) -> Vec<(u64, CrackPlane)> {
        if !records.iter().any(|r| r.candidate) {
            return Vec::new();
        }
        // The open and cut cohesive faces, from their owners.
        let mut mine = Vec::new();
        for f in self.owned_faces() {
            if !self.embedded[f]
                && matches!(self.kind(f), FaceKind::Cohesive { .. })
                && (self.openings.get(f).opening > 0.0 || self.cut[f])
            {
                mine.push(self.key[f] as f64);
                mine.extend(self.band.centre(f).iter());
                mine.extend(self.normal(f).iter());
                mine.extend(self.openings.get(f).direction.iter());
                mine.push(self.openings.get(f).plane_offset);
                mine.push(self.openings.get(f).crack as f64);
            }
        }
        let words = 3 + 3 * D;
        let open = ranks::gather(self.ranks.as_ref(), mine);
        // Candidates and open faces together, in face order.
        // (key, centre, normal, direction, the excess of a candidate, the crack plane)
        let mut faces: Vec<(
            u64,
            Vector<D>,
            Vector<D>,
            Vector<D>,
            Option<f64>,
            CrackPlane,
        )> = open
            .chunks_exact(words)
            .map(|w| {
                let v = |at: usize| Vector::<D>::from_fn(|a, _| w[at + a]);
                let plane = CrackPlane {
                    offset: w[1 + 3 * D],
                    crack: w[2 + 3 * D] as u64,
                };
                (w[0] as u64, v(1), v(1 + D), v(1 + 2 * D), None, plane)
            })
            .collect();
        faces.extend(records.iter().filter(|r| r.candidate).map(|r| {
            let plane = CrackPlane {
                offset: 0.0,
                crack: r.key,
            };
            (
                r.key,
                r.centre,
                r.normal,
                r.direction,
                Some(r.excess),
                plane,
            )
        }));
        faces.sort_by_key(|e| e.0);
        let band = self.band.with_centres(faces.iter().map(|e| e.1).collect());
        let normal: Vec<Vector<D>> = faces.iter().map(|e| e.2).collect();
        let direction: Vec<Vector<D>> = faces.iter().map(|e| e.3).collect();
        let mut candidates = Vec::new();
        let mut open = Vec::new();
        for (i, e) in faces.iter().enumerate() {
            match e.4 {
                Some(excess) => candidates.push(Candidate {
                    excess,
                    face: i as u32,
                }),
                None => open.push(i as u32),
            }
        }
        let plane: Vec<CrackPlane> = faces.iter().map(|e| e.5).collect();
        band.select(&candidates, &open, &direction, &normal, &plane)
            .into_iter()
            .map(|(i, o)| (faces[i as usize].0, o))
            .collect()
    }

    /// The clusters of the step's active faces (`clusters`), from the stencils of their
    /// owners by global particle index (gathered over ranks, so that every rank finds the
    /// same). Collective over ranks.
    fn clusters(&self, local: &[Option<u32>]) -> Clusters {
        let owned = self.owned_faces();
        let first = self.ranks.as_ref().map_or(0, |r| r.first) as u64;
        let mut mine = Vec::new();
        let mut part = Vec::new();
        for &f in local.iter().flatten() {
            let f = f as usize;
            if owned.contains(&f) {
                self.stencil(f, &mut part);
                mine.push(part.len() as f64);
                mine.extend(part.iter().map(|&o| (first + o as u64) as f64));
            }
        }
        let all = ranks::gather(self.ranks.as_ref(), mine);
        let mut stencils: Vec<Vec<u64>> = Vec::with_capacity(local.len());
        let mut at = 0;
        while at < all.len() {
            let len = all[at] as usize;
            stencils.push(
                all[at + 1..at + 1 + len]
                    .iter()
                    .map(|&v| v as u64)
                    .collect(),
            );
            at += 1 + len;
        }
        Clusters::from_stencils(local.len(), |a| &stencils[a])
    }

    /// The coupling of the `active` faces (at the records `column`, of the clusters
    /// `clusters`) through the particles their bonds share: the weight vectors
    /// `b_if = sum c V0_i V0_j K_i^T g` of each face's owners give, per owner, the two terms
    /// of `K_fg` in an isotropic solid (`Term`), scaled by the owner's moduli in each Newton
    /// iteration. The faces, their directions and the bonds' areas do not change within a
    /// step, so this is built once per step.
    fn coupling(
        &self,
        active: &[u32],
        column: &[u32],
        clusters: &Clusters,
        host: &StepHost<'_, D>,
    ) -> Coupling<D> {
        let n = active.len();
        // Each face on its own, on the threads: its projected area, its traction weights, the
        // weight vector of each of its owners (in the order of its crossings) and its stencil.
        type Face<const D: usize> = (f64, Vec<(u32, Tensor<D>)>, Vec<(u32, Vector<D>)>, Vec<u32>);
        let faces: Vec<Face<D>> = active
            .par_iter()
            .map(|&f| {
                let f = f as usize;
                let list = self.crossings(f);
                let mut of_face = Vec::with_capacity(list.len());
                let mut k = 0;
                while k < list.len() {
                    let owner = list[k].owner();
                    let mut b = Vector::<D>::zeros();
                    while k < list.len() && list[k].owner() == owner {
                        let x = list[k];
                        b += host.bond_area(self.bond_of(&x), owner as usize) * self.coef_of(&x);
                        k += 1;
                    }
                    of_face.push((owner, b));
                }
                let mut stencil = Vec::new();
                self.stencil(f, &mut stencil);
                (
                    self.area * self.openings.get(f).direction.dot(&self.normal(f)),
                    self.traction_weights(f, host),
                    of_face,
                    stencil,
                )
            })
            .collect();
        let mut projected = Vec::with_capacity(n);
        let mut weights = Vec::with_capacity(n);
        let mut stencils = Vec::with_capacity(n);
        let mut owners: Vec<(u32, u32, Vector<D>)> = Vec::new();
        for (a, (area, w, of_face, stencil)) in faces.into_iter().enumerate() {
            projected.push(area);
            weights.push(w);
            stencils.push(stencil);
            owners.extend(of_face.into_iter().map(|(o, b)| (o, a as u32, b)));
        }
        // Grouped by owner (a counting sort by a dense index of the owners, numbered in the
        // order they first appear).
        let slots = owners.iter().map(|e| e.0 as usize + 1).max().unwrap_or(0);
        let mut index = vec![u32::MAX; slots];
        let mut dense: Vec<u32> = Vec::new();
        for &(o, _, _) in &owners {
            if index[o as usize] == u32::MAX {
                index[o as usize] = dense.len() as u32;
                dense.push(o);
            }
        }
        let mut start = vec![0usize; dense.len() + 1];
        for &(o, _, _) in &owners {
            start[index[o as usize] as usize + 1] += 1;
        }
        for g in 0..dense.len() {
            start[g + 1] += start[g];
        }
        let mut fill = start.clone();
        let mut grouped = vec![(0u32, 0u32, Vector::<D>::zeros()); owners.len()];
        for &e in &owners {
            let g = index[e.0 as usize] as usize;
            grouped[fill[g]] = e;
            fill[g] += 1;
        }
        // The pattern, row by row (sparse: faces that share an owner), each column in the order
        // it first appears as a row visits its owners ascending (`of_row`, each owner by its
        // entry in `grouped`) and their faces; `placed[b]` marks a face already in the row
        // being assembled. The terms themselves are not kept: `Coupling::entries_of` forms
        // them again in this order, the order their entries are summed in.
        let group_cluster: Vec<u32> = (0..dense.len())
            .map(|g| clusters.of[column[grouped[start[g]].1 as usize] as usize])
            .collect();
        let mut of_row: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
        for g in 0..dense.len() {
            for k in start[g]..start[g + 1] {
                of_row[grouped[k].1 as usize].push((g as u32, k as u32));
            }
        }
        for groups in &mut of_row {
            groups.shrink_to_fit();
        }
        let pattern: Vec<Vec<u32>> = of_row
            .par_iter()
            .map_init(
                || vec![false; n],
                |placed, groups| {
                    let mut row: Vec<u32> = Vec::new();
                    for &(g, _) in groups {
                        for y in &grouped[start[g as usize]..start[g as usize + 1]] {
                            if !placed[y.1 as usize] {
                                placed[y.1 as usize] = true;
                                row.push(y.1);
                            }
                        }
                    }
                    for &e in &row {
                        placed[e as usize] = false;
                    }
                    row.shrink_to_fit();
                    row
                },
            )
            .collect();
        Coupling {
            projected,
            weights,
            stencils,
            tangent: vec![f64::NAN; dense.len()],
            shear_modulus: dense
                .iter()
                .map(|&o| host.shear_modulus(o as usize) / host.volume0(o as usize))
                .collect(),
            owners: dense,
            group_cluster,
            direction: active
                .iter()
                .map(|&f| self.openings.get(f as usize).direction)
                .collect(),
            pattern,
            of_row,
            group_faces: grouped.iter().map(|e| e.1).collect(),
            group_weight: grouped.iter().map(|e| e.2).collect(),
            group_start: start,
            entries: vec![Vec::new(); n],
        }
    }

    /// The openings of the active faces of the clusters `live` (`records`, at the openings
    /// `current`; the others keep theirs) after one Newton correction of each cluster: the
    /// tractions at the current openings and the coupling `K_fg = -dT_f/d delta_g` through the
    /// particles the faces share (from the elastic moduli of each particle: its uniaxial
    /// stiffness `StepHost::tangent` and its shear modulus) give a linear complementarity
    /// problem of the step's law per cluster, which is solved by projected Gauss-Seidel on its
    /// matrix (no stress update per face), to the tolerance `tol` of each live cluster.
    /// Solving the coupled problem to convergence, rather than sweeping the faces with a stress
    /// update each, is what makes the result the step's one solution: near-null patterns of
    /// openings (alternating ones, docs/physics.md 3.8 2(ii)) converge in Gauss-Seidel by about
    /// `(kappa - 1) sigma_s / (D_c K)` per sweep, which takes hundreds of sweeps. Each rank
    /// computes the rows of the faces it owns, and solves its live clusters (`live`: its own
    /// and those `over_ranks`, whose rows it gathers from every rank), each on one thread.
    #[allow(clippy::too_many_arguments)]
    fn newton_target(
        &self,
        records: &[Record<D>],
        system: &System,
        coupling: &mut Coupling<D>,
        clusters: &Clusters,
        live: &[u32],
        over_ranks: &[bool],
        current: &[f64],
        tol: &[f64],
        host: &StepHost<'_, D>,
    ) -> Vec<f64> {
        let n = records.len();
        let mut is_live = vec![false; clusters.len()];
        for &c in live {
            is_live[c as usize] = true;
        }
        // The stiffness of a particle only grows within a step: its tangent switches with its
        // state (the bulk viscosity's while it is compressed), and Newton steps from the two
        // tangents in turn would cycle (docs/cracks.md, the free-edge plate). Only the rows of
        // an owner whose stiffness grew are `stale`; the others keep the entries of the last
        // iteration, the same numbers.
        let mut stale = vec![false; coupling.pattern.len()];
        for (g, &o) in coupling.owners.iter().enumerate() {
            if is_live[coupling.group_cluster[g] as usize] {
                let m = host.tangent(o as usize) / host.volume0(o as usize);
                let v = &mut coupling.tangent[g];
                let grown = if v.is_nan() { m } else { v.max(m) };
                if grown.to_bits() != v.to_bits() {
                    *v = grown;
                    for &h in
                        &coupling.group_faces[coupling.group_start[g]..coupling.group_start[g + 1]]
                    {
                        stale[h as usize] = true;
                    }
                }
            }
        }
        // The rows of the owned faces of the live clusters.
        let rows: Vec<usize> = system
            .rows
            .clone()
            .filter(|&h| is_live[clusters.of[system.column[h] as usize] as usize])
            .collect();
        let fresh: Vec<(usize, Vec<f64>)> = rows
            .par_iter()
            .filter(|&&h| stale[h])
            .map_init(
                || vec![0; coupling.pattern.len()],
                |place, &h| (h, coupling.entries_of(h, system, place)),
            )
            .collect();
        for (h, e) in fresh {
            coupling.entries[h] = e;
        }
        let Coupling {
            projected,
            weights,
            entries: cached,
            ..
        } = &*coupling;
        // Each row's traction at the current openings.
        let traction: Vec<f64> = rows
            .par_iter()
            .map(|&h| {
                let g: f64 = weights[h]
                    .iter()
                    .map(|(p, w)| host.nominal_stress(*p as usize).dot(w))
                    .sum();
                0.5 * g / projected[h]
            })
            .collect();
        // The rows of the clusters over several ranks are gathered from every rank (while one
        // of them is live, which every rank knows alike), as they are sent:
        // `[T_f, entries, (column, K_fg)...]`; the others are this rank's own.
        let shared = |h: usize| over_ranks[clusters.of[system.column[h] as usize] as usize];
        let mut own: Vec<(f64, &[f64])> = Vec::new();
        let mut sent = Vec::new();
        for (&h, &t) in rows.iter().zip(&traction) {
            if shared(h) {
                sent.extend([t, (cached[h].len() / 2) as f64]);
                sent.extend_from_slice(&cached[h]);
            } else {
                own.push((t, &cached[h]));
            }
        }
        let gathered = if live.iter().any(|&c| over_ranks[c as usize]) {
            ranks::gather(self.ranks.as_ref(), sent)
        } else {
            Vec::new()
        };
        // The rows of the live clusters' faces, in face order: the matrix as rows of
        // (column, entry).
        let mut t0 = vec![0.0; n];
        let mut span = vec![(0usize, 0usize); n];
        let words = own.iter().map(|r| r.1.len()).sum::<usize>() + gathered.len();
        let mut entries: Vec<(u32, f64)> = Vec::with_capacity(words / 2);
        let mut own = own.into_iter();
        let mut at = 0;
        for a in (0..n).filter(|&a| is_live[clusters.of[a] as usize]) {
            let (t, row) = if over_ranks[clusters.of[a] as usize] {
                let len = 2 + 2 * gathered[at + 1] as usize;
                at += len;
                (gathered[at - len], &gathered[at - len + 2..at])
            } else {
                own.next()
                    .expect("a row of each face of this rank's own live clusters")
            };
            t0[a] = t;
            let from = entries.len();
            entries.extend(row.chunks_exact(2).map(|e| (e[0] as u32, e[1])));
            span[a] = (from, entries.len());
        }
        // Projected Gauss-Seidel on the linearised law, cluster by cluster.
        let solved: Vec<Vec<f64>> = live
            .par_iter()
            .zip(tol)
            .map(|(&c, &tol)| {
                let members = &clusters.members[c as usize];
                let row = |a: u32| &entries[span[a as usize].0..span[a as usize].1];
                let diagonal: Vec<f64> = members
                    .iter()
                    .map(|&a| row(a).iter().find(|e| e.0 == a).map_or(0.0, |e| e.1))
                    .collect();
                let start: Vec<f64> = members.iter().map(|&a| current[a as usize]).collect();
                let mut d = start.clone();
                for _ in 0..10_000 {
                    let mut change: f64 = 0.0;
                    for (k, &a) in members.iter().enumerate() {
                        if !(diagonal[k] > 0.0) {
                            continue;
                        }
                        let mut t = t0[a as usize];
                        for &(b, v) in row(a) {
                            let l = clusters.at[b as usize] as usize;
                            t -= v * (d[l] - start[l]);
                        }
                        let nd = records[a as usize].law.corrected(t, d[k], diagonal[k]);
                        change = change.max((nd - d[k]).abs());
                        d[k] = nd;
                    }
                    if change <= tol {
                        break;
                    }
                }
                d
            })
            .collect();
        let mut target = current.to_vec();
        for (&c, d) in live.iter().zip(solved) {
            for (&a, v) in clusters.members[c as usize].iter().zip(d) {
                target[a as usize] = v;
            }
        }
        target
    }

    /// Sets the openings of the active faces (`records`, at `current`; `stencils` the owners of
    /// the crossings of the faces this rank holds) to `d`, updates this rank's particles of the
    /// changed faces once (with the view of the other models,
    /// `others`), and refreshes the halo where a changed face reaches it.
    fn apply_openings(
        &mut self,
        records: &[Record<D>],
        local: &[Option<u32>],
        (held, stencils, parts): (&[u32], &[Vec<u32>], &JumpParts),
        current: &[f64],
        d: &[f64],
        host: &mut StepHost<'_, D>,
        others: &RowView<'_, D>,
    ) {
        let particles = self.owned_particles();
        let mut stencil: Vec<u32> = Vec::new();
        let mut seen = vec![false; particles.len()];
        let mut exchange = false;
        let mut change = vec![0.0; held.len()];
        let mut h = 0;
        for (a, r) in records.iter().enumerate() {
            exchange |= r.boundary && d[a] != current[a];
            let Some(f) = local[a].map(|f| f as usize) else {
                continue;
            };
            let dd = d[a] - self.openings.get(f).opening;
            if dd != 0.0 {
                self.openings.get_mut(f).opening = d[a];
                change[h] = dd;
                for &i in &stencils[h] {
                    if particles.contains(&(i as usize)) {
                        let s = &mut seen[i as usize - particles.start];
                        if !*s {
                            *s = true;
                            stencil.push(i);
                        }
                    }
                }
            }
            h += 1;
        }
        self.add_jumps(parts, held, &change, false);
        if !stencil.is_empty() {
            stencil.sort_unstable();
            let view = RowView {
                jumps: &self.jumps,
                ..*others
            };
            host.restress(&view, &stencil);
        }
        if exchange {
            host.exchange_restressed();
        }
    }

    /// The crossings of the faces `held` by the slot each adds its jump to, in ranges of
    /// slots (`JumpParts`).
    fn jump_parts(&self, held: &[u32]) -> JumpParts {
        let len = self.jumps.slots.len();
        let parts = if len < PARALLEL_SLOTS {
            1
        } else {
            4 * rayon::current_num_threads()
        };
        let width = len.div_ceil(parts).max(1);
        let ranges = len.div_ceil(width);
        let mut entries = vec![Vec::new(); ranges];
        let mut starts = vec![Vec::with_capacity(held.len() + 1); ranges];
        for &f in held {
            for (e, s) in entries.iter().zip(&mut starts) {
                s.push(e.len() as u32);
            }
            for c in self.span(f as usize) {
                let s = self.slot_of(&self.crossings[c]);
                entries[s / width].push([c as u32, (s % width) as u32]);
            }
        }
        for (e, s) in entries.iter().zip(&mut starts) {
            s.push(e.len() as u32);
        }
        JumpParts {
            width,
            entries,
            starts,
        }
    }

    /// Adds `d delta_h n_h` of each held face `held[h]` (`change[h]`, zero where it did not
    /// change) to the jumps of the bonds that cross it (or to their rates), on the threads by
    /// ranges of slots (`parts`): each slot takes its faces' terms in face order, as a loop
    /// over the faces adds them.
    fn add_jumps(&mut self, parts: &JumpParts, held: &[u32], change: &[f64], rate: bool) {
        let Cracks {
            jumps,
            crossings,
            openings,
            weights,
            ..
        } = self;
        // The faces that changed: the others add nothing.
        let changed: Vec<usize> = (0..held.len()).filter(|&h| change[h] != 0.0).collect();
        type Range<'a> = (&'a Vec<[u32; 2]>, &'a Vec<u32>);
        let fill = |(slots, (entries, starts)): (&mut [Slot<D>], Range)| {
            for &h in &changed {
                let d = change[h];
                let n = openings.get(held[h] as usize).direction;
                for &[c, s] in &entries[starts[h] as usize..starts[h + 1] as usize] {
                    let x = crossings[c as usize];
                    let v = n.component_mul(&x.mirror::<D>()) * (weights.value(x.weight) * d);
                    let slot = &mut slots[s as usize];
                    if rate {
                        slot.rate += v;
                    } else {
                        slot.jump += v;
                    }
                }
            }
        };
        let ranges = parts.entries.iter().zip(&parts.starts);
        if parts.entries.len() > 1 {
            jumps
                .slots
                .par_chunks_mut(parts.width)
                .zip(ranges.collect::<Vec<_>>())
                .for_each(fill);
        } else {
            jumps
                .slots
                .chunks_mut(parts.width)
                .zip(ranges)
                .for_each(fill);
        }
    }

    /// Cuts the intact cohesive faces of `records` for which `cut(omega, D_c)` holds (`damage`
    /// their damage openings), at `time`, and refreshes the cut flags of the bonds if a face
    /// this rank holds was cut.
    fn cut_where(
        &mut self,
        records: &mut [Record<D>],
        local: &[Option<u32>],
        damage: &[f64],
        time: f64,
        cut: impl Fn(f64, f64) -> bool,
    ) {
        let mut newly_cut = false;
        for (a, r) in records.iter_mut().enumerate() {
            if let FaceKind::Cohesive {
                critical_opening, ..
            } = r.law.kind
            {
                if !r.law.cut && cut(damage[a], critical_opening) {
                    r.law.cut = true;
                    if let Some(f) = local[a].map(|f| f as usize) {
                        self.cut[f] = true;
                        self.openings.get_mut(f).cut_time = time;
                        newly_cut = true;
                    }
                }
            }
        }
        if newly_cut {
            self.refresh_cut_flags();
        }
    }

    /// The opening work of the step, `1/2 (G^n + G^(n+1)) d delta` of every face whose opening
    /// changed, added to `heat` (J) of the particles whose bonds cross it in proportion to
    /// their weight in `G` (over several ranks: of this rank's particles, from the new
    /// tractions and the sums of the weights of the faces' owners); stores the new tractions.
    /// Collective over ranks.
    pub fn opening_work(&mut self, host: &StepHost<'_, D>, heat: &mut [f64]) {
        let (rows, weights) = (&self.rows, &self.weights);
        let weight = |x: &Crossing| {
            let bond = (rows[x.owner() as usize] + x.row_bond()) as usize;
            (host.bond_area(bond, x.owner() as usize) * weights.value(x.weight)).norm()
        };
        // The owner's new traction, and the sum of the weights where the face did work.
        let mut mine = Vec::new();
        for f in self.owned_faces() {
            if self.evaluated[f] {
                let (t_new, projected) =
                    self.traction_along(f, &self.openings.get(f).direction, host);
                let t_old = if self.openings.get(f).traction.is_nan() {
                    t_new
                } else {
                    self.openings.get(f).traction
                };
                let work = 0.5
                    * (t_old + t_new)
                    * projected
                    * (self.openings.get(f).opening - self.openings.get(f).opening_old);
                let total: f64 = if work == 0.0 {
                    0.0
                } else {
                    self.crossings(f).iter().map(weight).sum()
                };
                mine.extend([t_new, total]);
            }
        }
        let all = ranks::gather(self.ranks.as_ref(), mine);
        let particles = self.owned_particles();
        for (a, f) in self.last_active.iter().enumerate() {
            let Some(f) = f.map(|f| f as usize) else {
                continue;
            };
            let (t_new, total) = (all[2 * a], all[2 * a + 1]);
            let projected = self.area * self.openings.get(f).direction.dot(&self.normal(f));
            let dd = self.openings.get(f).opening - self.openings.get(f).opening_old;
            let t_old = if self.openings.get(f).traction.is_nan() {
                t_new
            } else {
                self.openings.get(f).traction
            };
            self.openings.get_mut(f).traction = t_new;
            let work = 0.5 * (t_old + t_new) * projected * dd;
            if work == 0.0 || !(total > 0.0) {
                continue;
            }
            for x in self.crossings(f) {
                if particles.contains(&(x.owner() as usize)) {
                    heat[x.owner() as usize] += work * weight(x) / total;
                }
            }
        }
    }
}

/// The openings after `apply_openings` from `current` to `d`: an opening changes only where
/// the difference is not zero (so `-0` does not replace `+0`), as the faces hold them.
fn applied(current: &[f64], d: &[f64]) -> Vec<f64> {
    current
        .iter()
        .zip(d)
        .map(|(&c, &n)| if n - c != 0.0 { n } else { c })
        .collect()
}

/// Below this many jump slots the jumps are added and their rates cleared on one thread (the
/// 1D cases: a parallel loop over a few hundred slots in each of 20,000 steps cost them 2 %).
const PARALLEL_SLOTS: usize = 1 << 14;

/// The crossings of a step's held active faces by the slots their jumps add to: of each range
/// of `width` slots, `[crossing, slot within the range]` in face order, so that the threads
/// fill the ranges at once and each slot sums its terms in the order of one thread; `starts`
/// gives where each held face's entries begin in each range (and where the last ones end).
struct JumpParts {
    width: usize,
    entries: Vec<Vec<[u32; 2]>>,
    starts: Vec<Vec<u32>>,
}

/// Where a rank's faces sit in the step's system of all active faces.
struct System<'a> {
    /// The positions in `held` of the faces it owns, whose rows it computes.
    rows: std::ops::Range<usize>,
    /// The position of each held face among all active faces.
    column: &'a [u32],
}

/// The coupling of a step's active faces (`Cracks::coupling`): what does not change between
/// its Newton iterations, and the stiffness of each owner so far.
struct Coupling<const D: usize> {
    /// The projected area `A_f n_f . N_f` of each active face (m^(D-1)).
    projected: Vec<f64>,
    /// The weights of each active face's traction (`Cracks::traction_weights`).
    weights: Vec<Vec<(u32, Tensor<D>)>>,
    /// The owners of each active face's crossings, ascending (`Cracks::stencil`).
    stencils: Vec<Vec<u32>>,
    /// The owners (particles whose bonds cross an active face), in the order of their terms.
    owners: Vec<u32>,
    /// The cluster of each owner's faces.
    group_cluster: Vec<u32>,
    /// The largest stiffness `tangent / V0` of each owner in the Newton iterations of the step
    /// (Pa/m^D; NaN before the first).
    tangent: Vec<f64>,
    /// The shear modulus `G / V0` of each owner (Pa/m^D).
    shear_modulus: Vec<f64>,
    /// The direction `n_f` of each active face.
    direction: Vec<Vector<D>>,
    /// The columns (active faces) of each row's entries, in the order they first appear in
    /// its terms.
    pattern: Vec<Vec<u32>>,
    /// The owners of each row, ascending, as `(owner, the row's entry in group_faces)`: the
    /// terms of row `f` are those of its owners `g` with each face of `g`, in this order.
    of_row: Vec<Vec<(u32, u32)>>,
    /// The rows (active faces) with a term of each owner, and the owner's weight vector `b_f`
    /// of each: those of owner `g` are `group_faces[group_start[g]..group_start[g + 1]]`.
    group_start: Vec<usize>,
    group_faces: Vec<u32>,
    group_weight: Vec<Vector<D>>,
    /// Each row's entries `(column, K_fg)...` at the owners' stiffness so far (empty before the
    /// first iteration).
    entries: Vec<Vec<f64>>,
}

impl<const D: usize> Coupling<D> {
    /// The entries `(column, K_fg)...` of row `h` at the owners' current stiffness, each the
    /// sum of its terms in their order (`of_row`); `place` is a scratch of one slot per active
    /// face. The pattern lists the columns in the order they first appear in that order, so a
    /// term is the first of its entry (which it sets rather than adds to) where its column is
    /// the next not yet set.
    fn entries_of(&self, h: usize, system: &System, place: &mut [u32]) -> Vec<f64> {
        let mut row = Vec::with_capacity(2 * self.pattern[h].len());
        for (pos, &b) in self.pattern[h].iter().enumerate() {
            row.extend([system.column[b as usize] as f64, f64::NAN]);
            place[b as usize] = pos as u32;
        }
        let mut set = 0;
        for &(g, k) in &self.of_row[h] {
            let g = g as usize;
            let bf = &self.group_weight[k as usize];
            let (uniaxial, shear) = (self.tangent[g], self.shear_modulus[g]);
            for e in self.group_start[g]..self.group_start[g + 1] {
                let b = self.group_faces[e] as usize;
                let term = Term::new(
                    &self.direction[h],
                    &self.direction[b],
                    bf,
                    &self.group_weight[e],
                );
                let v = term.entry::<D>(uniaxial, shear) / self.projected[h];
                let pos = place[b] as usize;
                let entry = &mut row[2 * pos + 1];
                if pos < set {
                    *entry += v;
                } else {
                    *entry = v;
                    set += 1;
                }
            }
        }
        row
    }
}

/// One owner's term of an entry `K_fg` (before its moduli and the row's projected area).
///
/// An opening `delta_g` along `n_g` changes the owner's deformation gradient by
/// `-delta_g n_g (x) b_g / V0`, and the face's traction `T_f` reads its stress through
/// `n_f (x) b_f`. In an isotropic solid of Lame modulus `lambda` and shear modulus `G`
/// (`lambda + 2 G` the uniaxial stiffness `StepHost::tangent`) the owner's share of `K_fg` is
/// `(lambda (n_f . b_f)(n_g . b_g) + G ((n_f . n_g)(b_f . b_g) + (n_f . b_g)(n_g . b_f))) / V0`:
/// for bonds along the opening it is the uniaxial stiffness, for bonds across it the shear
/// modulus alone. (Until 2026-12-24 the coupling took the uniaxial stiffness for every bond,
/// `(lambda + 2 G)(n_f . n_g)(b_f . b_g)`, stiffer than the solid on every oblique bond;
/// docs/cracks.md, "The coupling of an isotropic solid".) In 1D the two forms are one, and the
/// uniaxial one is kept as it was computed, so that 1D runs did not change.
struct Term {
    /// In 2D and 3D `(n_f . b_f)(n_g . b_g)` and `(n_f . n_g)(b_f . b_g) + (n_f . b_g)(n_g .
    /// b_f)`; in 1D `b_f . b_g` and `n_f . n_g` (`Term::factors`).
    factors: [f64; 2],
}

impl Term {
    /// The term of faces `f` and `g` (directions `nf`, `ng`) at an owner whose weight vectors
    /// are `bf` and `bg`.
    fn new<const D: usize>(nf: &Vector<D>, ng: &Vector<D>, bf: &Vector<D>, bg: &Vector<D>) -> Self {
        Term {
            factors: Self::factors(nf, ng, bf, bg),
        }
    }

    /// The factors of the term of faces `f` and `g` (directions `nf`, `ng`) at an owner whose
    /// weight vectors are `bf` and `bg`.
    fn factors<const D: usize>(
        nf: &Vector<D>,
        ng: &Vector<D>,
        bf: &Vector<D>,
        bg: &Vector<D>,
    ) -> [f64; 2] {
        if D == 1 {
            [bf.dot(bg), nf.dot(ng)]
        } else {
            [
                nf.dot(bf) * ng.dot(bg),
                nf.dot(ng) * bf.dot(bg) + nf.dot(bg) * ng.dot(bf),
            ]
        }
    }

    /// The term at the owner's uniaxial stiffness `uniaxial = lambda + 2 G` and shear modulus
    /// `shear` (both per reference volume).
    fn entry<const D: usize>(&self, uniaxial: f64, shear: f64) -> f64 {
        let [a, b] = self.factors;
        if D == 1 {
            a * uniaxial * b
        } else {
            (uniaxial - 2.0 * shear) * a + shear * b
        }
    }
}

/// The state of one cluster's Newton iteration within a step.
struct ClusterSolve {
    mixing: Anderson,
    /// The residual of the last iteration (infinite before the first).
    previous: f64,
    /// Whether the cluster has converged (or is another rank's to solve).
    done: bool,
    /// The Newton targets computed for it.
    iterations: u64,
}

impl ClusterSolve {
    /// The cluster's next openings from its current ones `x` and their Newton target `g`: the
    /// Anderson mixing's iterate (the plain step where it extrapolates too far), passed through
    /// the law's acceleration `accelerated(k, mixed, target)` of each face `k`, except that a
    /// face whose correction `|g_k - x_k|` is within `tol` keeps its opening, so that its
    /// particles are restressed only where another face of theirs moves (docs/cracks.md, "A
    /// face within the tolerance keeps its opening"). Once every face's is (the cluster is
    /// done), the cluster ends on the openings its particles were last restressed at.
    fn step(
        &mut self,
        x: &[f64],
        g: &[f64],
        tol: f64,
        accelerated: impl Fn(usize, f64, f64) -> f64,
    ) -> Vec<f64> {
        self.iterations += 1;
        let residual = g
            .iter()
            .zip(x)
            .fold(0.0f64, |m, (g, x)| m.max((g - x).abs()));
        if residual <= tol {
            self.done = true;
            return x.to_vec();
        }
        self.previous = residual;
        let mut next = self.mixing.next(x, g);
        let mixed = next
            .iter()
            .zip(x)
            .fold(0.0f64, |m, (y, x)| m.max((y - x).abs()));
        if !(mixed <= SAFEGUARD * residual) {
            // The mixing extrapolates far beyond the plain Newton step (its history nearly
            // singular): take the plain step, and start the mixing again from it.
            self.mixing = Anderson::new(ANDERSON_DEPTH);
            next.copy_from_slice(g);
        }
        for (k, v) in next.iter_mut().enumerate() {
            *v = if (g[k] - x[k]).abs() > tol {
                accelerated(k, *v, g[k])
            } else {
                x[k]
            };
        }
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    /// An owner's term of `K_fg` is the traction change of Hooke's law: the opening
    /// `delta_g` along `n_g` changes the strain by `-delta_g sym(n_g (x) b_g)`, the stress by
    /// `lambda tr(eps) I + 2 G eps`, and `T_f` reads it through `n_f (x) b_f`.
    #[test]
    fn a_term_is_the_traction_change_of_hookes_law() {
        let (lame, shear) = (105.0e9, 47.7e9);
        let nf = Vector::<3>::new(0.8, 0.6, 0.0);
        let ng = Vector::<3>::new(0.0, 0.6, 0.8);
        let bf = Vector::<3>::new(1.0, -2.0, 0.5);
        let bg = Vector::<3>::new(-0.3, 0.7, 1.9);
        let grad = ng * bg.transpose();
        let eps = 0.5 * (grad + grad.transpose());
        let sigma = Matrix3::identity() * (lame * eps.trace()) + eps * (2.0 * shear);
        let hooke = (nf * bf.transpose()).dot(&sigma);
        let term = Term::new(&nf, &ng, &bf, &bg);
        let entry = term.entry::<3>(lame + 2.0 * shear, shear);
        assert!(
            (entry - hooke).abs() <= 1e-12 * hooke.abs(),
            "{entry} vs {hooke}"
        );
        // Bonds along the opening see the uniaxial stiffness, bonds across it the shear modulus.
        let x = Vector::<3>::x();
        let along = Term::new(&x, &x, &x, &x);
        assert!((along.entry::<3>(lame + 2.0 * shear, shear) - (lame + 2.0 * shear)).abs() < 1.0);
        let y = Vector::<3>::y();
        let across = Term::new(&x, &x, &y, &y);
        assert!((across.entry::<3>(lame + 2.0 * shear, shear) - shear).abs() < 1.0);
        // In 1D the term is the uniaxial stiffness times b_f b_g.
        let one = Vector::<1>::new(1.0);
        let b1 = Vector::<1>::new(-2.5);
        let uniaxial = Term::new(&one, &one, &b1, &b1);
        assert_eq!(uniaxial.entry::<1>(3.0, 1.0), 6.25 * 3.0);
    }
}
