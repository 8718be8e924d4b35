//! The return map of the faces for one step: initiation, the coupled complementarity problem
//! of the step's law (see the module docs of `cracks`), cuts, rates and the opening work.

use super::anderson::Anderson;
use super::band::Candidate;
use super::{bound, principal, CrackHost, Cracks, Crossing, FaceKind, MIN_PROJECTION};
use crate::dim::Vector;
use std::collections::HashMap;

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

impl<const D: usize> Cracks<D> {
    /// `G_f / (A_f n_f . N_f)` along the direction `n` (Pa), and the projected area.
    fn traction_along(&self, f: usize, n: &Vector<D>, host: &impl CrackHost<D>) -> (f64, f64) {
        let mut g = 0.0;
        for x in self.crossings(f) {
            let force = host.pair_force(x.bond as usize, x.owner as usize);
            g += x.coef * n.component_mul(&x.mirror::<D>()).dot(&force);
        }
        let projected = self.area * n.dot(&self.normal[f]);
        (0.5 * g / projected, projected)
    }

    /// The owners of face `f`'s crossings, ascending and unique.
    fn stencil(&self, f: usize, out: &mut Vec<u32>) {
        out.clear();
        for x in self.crossings(f) {
            if out.last() != Some(&x.owner) {
                out.push(x.owner);
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    /// The damage opening `omega_f` of face `f` at the opening `d` (module docs, "The comb's
    /// share"): `omega^n + (d - delta^n)/m_f` while it opens, within `[0, d]`, and
    /// `omega^n d / delta^n` while it closes; the opening itself where the face has stood for
    /// itself alone.
    fn damage_opening_at(&self, f: usize, d: f64) -> f64 {
        let (w0, d0, m) = (
            self.damage_opening_old[f],
            self.opening_old[f],
            self.share[f],
        );
        if m == 1.0 && w0 == d0 {
            d
        } else if d < d0 {
            w0 * d.max(0.0) / d0
        } else {
            (w0 + (d - d0) / m).clamp(0.0, d)
        }
    }

    /// The opening at which face `f`'s damage opening reaches `D_c` in this step.
    fn cut_opening(&self, f: usize, dc: f64) -> f64 {
        let (w0, d0, m) = (
            self.damage_opening_old[f],
            self.opening_old[f],
            self.share[f],
        );
        if m == 1.0 && w0 == d0 {
            dc
        } else {
            d0 + (dc - w0) * m
        }
    }

    /// The opening of face `f` after one projected Newton correction from the traction `t`,
    /// the opening `d` and the stiffness `a` (Pa/m).
    fn corrected(&self, f: usize, t: f64, d: f64, a: f64) -> f64 {
        let d0 = self.opening_old[f];
        let closing = |d: f64| (d + t / a).max(0.0);
        if self.is_cut(f) {
            return if t > 0.0 || d > 0.0 { closing(d) } else { d };
        }
        let FaceKind::Cohesive {
            spall_strength: s,
            critical_opening: dc,
        } = self.kind[f]
        else {
            return d;
        };
        let soft = s / (dc * self.share[f]);
        let limit = s * (1.0 - self.damage_opening_at(f, d) / dc);
        let reg = self.regularisation * s / dc;
        if d >= d0 {
            let r = t - limit - reg * (d - d0);
            if r > 0.0 || d > d0 {
                let slope = a + reg - soft;
                if !(slope > 0.0) {
                    // The softening outruns the unloading of the solid: the face snaps open.
                    return d.max(self.cut_opening(f, dc));
                }
                (d + r / slope).max(d0)
            } else if t < 0.0 && d > 0.0 {
                closing(d)
            } else {
                d
            }
        } else if t < 0.0 {
            closing(d)
        } else {
            (d + t / a).min(d0)
        }
    }

    /// The return map of the faces for one step (see the module docs): initiation of cohesive
    /// faces, Gauss-Seidel sweeps in face order with the particles of a changed face updated
    /// again, then the cuts, the jump rates and the cut flags. `time` is the time at the end of
    /// the step.
    pub fn resolve(
        &mut self,
        dt: f64,
        time: f64,
        sweeps: usize,
        tol: f64,
        host: &mut impl CrackHost<D>,
    ) {
        if self.is_empty() {
            return;
        }
        // Faces to solve: open, cut or contact faces in tension, cohesive faces above their
        // limit (a face starts to open along the principal direction of its particles).
        let mut active: Vec<u32> = Vec::new();
        let mut candidates: Vec<Candidate> = Vec::new();
        // Of each candidate: whether it was dormant, and its trial traction.
        let mut trial: Vec<(bool, f64)> = Vec::new();
        // The cohesive faces that are open or cut, for the band (`band`).
        let mut open: Vec<u32> = Vec::new();
        for f in 0..self.len() {
            let d = self.opening[f];
            if !self.embedded[f]
                && matches!(self.kind[f], FaceKind::Cohesive { .. })
                && (d > 0.0 || self.cut[f])
            {
                open.push(f as u32);
            }
            let dormant = self.direction[f] == Vector::<D>::zeros();
            let [p, q] = self.sides[f];
            if d == 0.0 {
                let b = bound(&host.stress(p as usize)).max(bound(&host.stress(q as usize)));
                // A closed cohesive face opens only above sigma_s: a dormant one when the
                // largest principal stress of its particles passes it (the bound is above that
                // stress), one with a direction when its traction does (the traction of the
                // pairs is the particles' stress up to the kernel's round-off, hence the margin).
                let threshold = match self.kind[f] {
                    FaceKind::Cohesive { spall_strength, .. } if !self.cut[f] => {
                        if self.direction[f] == Vector::<D>::zeros() {
                            spall_strength
                        } else {
                            0.9 * spall_strength
                        }
                    }
                    _ => 0.0,
                };
                if b < threshold {
                    continue;
                }
            }
            if self.direction[f] == Vector::<D>::zeros() {
                let FaceKind::Cohesive { spall_strength, .. } = self.kind[f] else {
                    continue;
                };
                let mean = (host.stress(p as usize) + host.stress(q as usize)) * 0.5;
                let (s1, n) = principal::<D>(&mean);
                if s1 < spall_strength {
                    continue;
                }
                if self.embedded[f] {
                    self.embed(f, n, host.bonds());
                    self.direction[f] = n;
                    active.push(f as u32);
                    self.traction[f] = self.traction_along(f, &n, host).0;
                    continue;
                }
                let n = n * n.dot(&self.normal[f]).signum();
                if n.dot(&self.normal[f]) < MIN_PROJECTION {
                    continue;
                }
                let (t, _) = self.traction_along(f, &n, host);
                if t <= spall_strength {
                    continue;
                }
                self.direction[f] = n;
            }
            let n = self.direction[f];
            let (t, _) = self.traction_along(f, &n, host);
            let limit = match self.kind[f] {
                FaceKind::Cohesive {
                    spall_strength,
                    critical_opening,
                } if !self.cut[f] => {
                    if critical_opening > 0.0 {
                        spall_strength * (1.0 - self.damage_opening[f] / critical_opening)
                    } else {
                        spall_strength
                    }
                }
                _ => 0.0,
            };
            if d > 0.0 || t > limit {
                let fresh = d == 0.0
                    && !self.cut[f]
                    && !self.embedded[f]
                    && matches!(self.kind[f], FaceKind::Cohesive { .. });
                if fresh {
                    candidates.push(Candidate {
                        excess: t - limit,
                        face: f as u32,
                    });
                    trial.push((dormant, t));
                    continue;
                }
                if !self.evaluated[f] && d == self.opening_old[f] {
                    // The work of this step starts from the trial traction.
                    self.traction[f] = t;
                }
                active.push(f as u32);
            }
        }
        // One opening per band (`band`): of the faces that start in this step, those that no
        // open or cut cohesive face (or one taken before them) blocks, so the rule depends on
        // no order.
        if !candidates.is_empty() {
            let accepted = self
                .band
                .select(&candidates, &open, &self.direction, &self.normal);
            for (c, &(dormant, t)) in candidates.iter().zip(&trial) {
                let f = c.face as usize;
                if accepted.binary_search(&c.face).is_err() {
                    if dormant {
                        self.direction[f] = Vector::<D>::zeros();
                    }
                    continue;
                }
                self.ensure_slots(f);
                if !self.evaluated[f] && self.opening[f] == self.opening_old[f] {
                    // The work of this step starts from the trial traction.
                    self.traction[f] = t;
                }
                active.push(f as u32);
            }
        }
        active.sort_unstable();
        self.shares(&active);
        // An instant cut-off (D_c = 0): a face above sigma_s is cut at once.
        self.cut_where(&active, time, |_, dc| dc <= 0.0);
        self.step_tangent.clear();
        // The Newton iteration of the faces, accelerated by Anderson mixing (`anderson`): the
        // same fixed point, reached in fewer iterations where the particles' stiffness model is
        // stiffer than their response (plastic flow, the bulk viscosity).
        let mut mixing = Anderson::new(ANDERSON_DEPTH);
        let coupling = self.coupling(&active, host);
        let mut previous = f64::INFINITY;
        for _ in 0..sweeps {
            let current: Vec<f64> = active.iter().map(|&f| self.opening[f as usize]).collect();
            let inner = if previous.is_finite() {
                (INNER_RATIO * previous).max(0.1 * tol)
            } else {
                0.1 * tol
            };
            let target = self.newton_target(&active, &coupling, inner, host);
            let residual = target
                .iter()
                .zip(&current)
                .fold(0.0f64, |m, (g, x)| m.max((g - x).abs()));
            if residual <= tol {
                self.apply_openings(&active, &target, host);
                break;
            }
            previous = residual;
            let mut next = mixing.next(&current, &target);
            let mixed = next
                .iter()
                .zip(&current)
                .fold(0.0f64, |m, (y, x)| m.max((y - x).abs()));
            if !(mixed <= SAFEGUARD * residual) {
                // The mixing extrapolates far beyond the plain Newton step (its history nearly
                // singular): take the plain step, and start the mixing again from it.
                mixing = Anderson::new(ANDERSON_DEPTH);
                next.clone_from(&target);
            }
            for (a, &f) in active.iter().enumerate() {
                next[a] = self.accelerated(f as usize, next[a], target[a]);
            }
            self.apply_openings(&active, &next, host);
        }
        // Damage openings, cuts, rates, the faces whose traction is current.
        for &f in &active {
            let f = f as usize;
            self.damage_opening[f] = self.damage_opening_at(f, self.opening[f]);
        }
        self.cut_where(&active, time, |w, dc| w > 0.0 && w >= dc);
        for s in &mut self.jumps.slots {
            s.rate = Vector::<D>::zeros();
        }
        for f in 0..self.len() {
            let d = self.opening[f] - self.opening_old[f];
            if d != 0.0 {
                self.scatter(f, d / dt, true);
            }
        }
        self.evaluated.iter_mut().for_each(|e| *e = false);
        for &f in &active {
            self.evaluated[f as usize] = true;
        }
    }

    /// The number of lattice faces `m_f` each of the `active` faces stands for in this step
    /// (`Band::shares`, from the openings of the last step among the intact cohesive faces; 1
    /// for the embedded cracks and the cut and contact faces).
    fn shares(&mut self, active: &[u32]) {
        for &f in active {
            self.share[f as usize] = 1.0;
        }
        let faces: Vec<u32> = active
            .iter()
            .copied()
            .filter(|&f| !self.embedded[f as usize] && !self.is_cut(f as usize))
            .collect();
        if faces.is_empty() {
            return;
        }
        let increment: Vec<f64> = (0..self.len())
            .map(|g| {
                if self.embedded[g] || self.is_cut(g) {
                    0.0
                } else {
                    self.increment[g]
                }
            })
            .collect();
        let shares = self.band.shares(&faces, &increment, &self.direction);
        for (&f, m) in faces.iter().zip(shares) {
            self.share[f as usize] = m;
        }
    }

    /// The coupling of the `active` faces through the particles their bonds share: the weight
    /// vectors `b_if = sum c V0_i V0_j K_i^T g` of each face's owners give, per owner, the
    /// terms `b_if . b_ig (n_f . n_g)` of `K_fg`, scaled by the owner's stiffness in each
    /// Newton iteration. The faces, their directions and the bonds' areas do not change within
    /// a step, so this is built once per step.
    fn coupling(&self, active: &[u32], host: &impl CrackHost<D>) -> Coupling {
        let n = active.len();
        let mut projected = vec![0.0; n];
        let mut owners: Vec<(u32, u32, Vector<D>)> = Vec::new();
        for (a, &f) in active.iter().enumerate() {
            let f = f as usize;
            projected[a] = self.area * self.direction[f].dot(&self.normal[f]);
            let list = self.crossings(f);
            let mut k = 0;
            while k < list.len() {
                let owner = list[k].owner;
                let mut b = Vector::<D>::zeros();
                while k < list.len() && list[k].owner == owner {
                    let x = list[k];
                    b += host.bond_area(x.bond as usize, owner as usize) * x.coef;
                    k += 1;
                }
                owners.push((owner, a as u32, b));
            }
        }
        // Grouped by owner (a counting sort by a dense index of the owners).
        let mut index: HashMap<u32, u32> = HashMap::with_capacity(owners.len());
        let mut dense: Vec<u32> = Vec::new();
        for &(o, _, _) in &owners {
            let next = index.len() as u32;
            index.entry(o).or_insert_with(|| {
                dense.push(o);
                next
            });
        }
        let mut start = vec![0usize; index.len() + 1];
        for &(o, _, _) in &owners {
            start[index[&o] as usize + 1] += 1;
        }
        for g in 0..index.len() {
            start[g + 1] += start[g];
        }
        let mut fill = start.clone();
        let mut grouped = vec![(0u32, 0u32, Vector::<D>::zeros()); owners.len()];
        for &e in &owners {
            let g = index[&e.0] as usize;
            grouped[fill[g]] = e;
            fill[g] += 1;
        }
        // The pattern, row by row (sparse: faces that share an owner); `column[b]` is where
        // face b sits in the row being assembled.
        let mut pattern: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut terms: Vec<Term> = Vec::new();
        let mut column = vec![u32::MAX; n];
        for g in 0..index.len() {
            let group = &grouped[start[g]..start[g + 1]];
            for x in group {
                let row = &mut pattern[x.1 as usize];
                for (c, &e) in row.iter().enumerate() {
                    column[e as usize] = c as u32;
                }
                for y in group {
                    let (fa, fb) = (active[x.1 as usize] as usize, active[y.1 as usize] as usize);
                    let (pos, first) = match column[y.1 as usize] {
                        u32::MAX => {
                            column[y.1 as usize] = row.len() as u32;
                            row.push(y.1);
                            (row.len() as u32 - 1, true)
                        }
                        c => (c, false),
                    };
                    terms.push(Term {
                        row: x.1,
                        pos,
                        group: g as u32,
                        dot: x.2.dot(&y.2),
                        along: self.direction[fa].dot(&self.direction[fb]),
                        first,
                    });
                }
                for &e in row.iter() {
                    column[e as usize] = u32::MAX;
                }
            }
        }
        Coupling {
            projected,
            owners: dense,
            pattern,
            terms,
        }
    }

    /// The openings of all `active` faces after one Newton correction together: the tractions
    /// at the current openings and the coupling `K_fg = -dT_f/d delta_g` through the particles
    /// the faces share (from the elastic stiffness of each particle, `CrackHost::tangent`) give
    /// a linear complementarity problem of the step's law, which is solved by projected
    /// Gauss-Seidel on the matrix (no stress update per face). Solving the coupled problem to
    /// convergence, rather than sweeping the faces with a stress update each, is what makes the
    /// result the step's one solution: near-null patterns of openings (alternating ones,
    /// docs/physics.md 3.8 2(ii)) converge in Gauss-Seidel by about `(kappa - 1) sigma_s / (D_c K)` per
    /// sweep, which takes hundreds of sweeps.
    fn newton_target(
        &mut self,
        active: &[u32],
        coupling: &Coupling,
        tol: f64,
        host: &mut impl CrackHost<D>,
    ) -> Vec<f64> {
        let n = active.len();
        let Coupling {
            projected,
            owners,
            pattern,
            terms,
        } = coupling;
        // Tractions at the current openings, and the stiffness of each owner.
        let t0: Vec<f64> = active
            .iter()
            .map(|&f| {
                self.traction_along(f as usize, &self.direction[f as usize], host)
                    .0
            })
            .collect();
        // The stiffness of a particle only grows within a step: its tangent switches with its
        // state (the bulk viscosity's while it is compressed), and Newton steps from the two
        // tangents in turn would cycle (docs/cracks.md, the free-edge plate).
        let m: Vec<f64> = owners
            .iter()
            .map(|&o| {
                let m = host.tangent(o as usize) / host.volume0(o as usize);
                *self
                    .step_tangent
                    .entry(o)
                    .and_modify(|v| *v = v.max(m))
                    .or_insert(m)
            })
            .collect();
        let mut rows: Vec<Vec<(u32, f64)>> = pattern
            .iter()
            .map(|r| r.iter().map(|&b| (b, 0.0)).collect())
            .collect();
        for t in terms {
            let v = t.dot * m[t.group as usize] * t.along / projected[t.row as usize];
            let e = &mut rows[t.row as usize][t.pos as usize].1;
            if t.first {
                *e = v;
            } else {
                *e += v;
            }
        }
        let diagonal: Vec<f64> = (0..n)
            .map(|a| {
                rows[a]
                    .iter()
                    .find(|e| e.0 as usize == a)
                    .map_or(0.0, |e| e.1)
            })
            .collect();
        // Projected Gauss-Seidel on the linearised law.
        let start: Vec<f64> = active.iter().map(|&f| self.opening[f as usize]).collect();
        let mut d = start.clone();
        for _ in 0..10_000 {
            let mut change: f64 = 0.0;
            for a in 0..n {
                if !(diagonal[a] > 0.0) {
                    continue;
                }
                let mut t = t0[a];
                for &(b, v) in &rows[a] {
                    t -= v * (d[b as usize] - start[b as usize]);
                }
                let nd = self.corrected(active[a] as usize, t, d[a], diagonal[a]);
                change = change.max((nd - d[a]).abs());
                d[a] = nd;
            }
            if change <= tol {
                break;
            }
        }
        d
    }

    /// Sets the openings of the `active` faces to `d` and updates the particles of the changed
    /// faces once.
    fn apply_openings(&mut self, active: &[u32], d: &[f64], host: &mut impl CrackHost<D>) {
        let mut stencil: Vec<u32> = Vec::new();
        let mut part = Vec::new();
        for (a, &f) in active.iter().enumerate() {
            let f = f as usize;
            let dd = d[a] - self.opening[f];
            if dd != 0.0 {
                self.opening[f] = d[a];
                self.scatter(f, dd, false);
                self.stencil(f, &mut part);
                stencil.extend_from_slice(&part);
            }
        }
        if !stencil.is_empty() {
            stencil.sort_unstable();
            stencil.dedup();
            host.restress(&self.jumps, &stencil);
        }
    }

    /// The accelerated opening `x` of face `f` kept where the law allows it, `g` its Newton
    /// target: never negative, and for an intact cohesive face never past its cut opening by
    /// extrapolation (the opening at which its damage opening reaches `D_c`: it goes at most
    /// half of the way from the target to it, and a target at or past it, a face that snaps
    /// open, is taken as it is), so that the acceleration cuts no face that the law would not.
    fn accelerated(&self, f: usize, x: f64, g: f64) -> f64 {
        let x = x.max(0.0);
        match self.kind[f] {
            FaceKind::Cohesive {
                critical_opening, ..
            } if !self.is_cut(f) => {
                let cut = self.cut_opening(f, critical_opening);
                if g >= cut {
                    g
                } else {
                    x.min(g + 0.5 * (cut - g))
                }
            }
            _ => x,
        }
    }

    /// Cuts the intact cohesive faces of `active` for which `cut(omega, D_c)` holds, at `time`,
    /// and refreshes the cut flags of the bonds if any was cut.
    fn cut_where(&mut self, active: &[u32], time: f64, cut: impl Fn(f64, f64) -> bool) {
        let mut newly_cut = false;
        for &f in active {
            let f = f as usize;
            if let FaceKind::Cohesive {
                critical_opening, ..
            } = self.kind[f]
            {
                if !self.cut[f] && cut(self.damage_opening[f], critical_opening) {
                    self.cut[f] = true;
                    self.cut_time[f] = time;
                    newly_cut = true;
                }
            }
        }
        if newly_cut {
            self.refresh_cut_flags();
        }
    }

    /// The opening work of the step, `1/2 (G^n + G^(n+1)) d delta` of every face whose opening
    /// changed, added to `heat` (J) of the particles whose bonds cross it in proportion to
    /// their weight in `G`; stores the new tractions.
    pub fn opening_work(&mut self, host: &impl CrackHost<D>, heat: &mut [f64]) {
        for f in 0..self.len() {
            if !self.evaluated[f] {
                continue;
            }
            let n = self.direction[f];
            let (t_new, projected) = self.traction_along(f, &n, host);
            let dd = self.opening[f] - self.opening_old[f];
            let t_old = if self.traction[f].is_nan() {
                t_new
            } else {
                self.traction[f]
            };
            self.traction[f] = t_new;
            let work = 0.5 * (t_old + t_new) * projected * dd;
            if work == 0.0 {
                continue;
            }
            let list = self.crossings(f);
            let weight =
                |x: &Crossing| (host.bond_area(x.bond as usize, x.owner as usize) * x.coef).norm();
            let total: f64 = list.iter().map(weight).sum();
            if total > 0.0 {
                for x in list {
                    heat[x.owner as usize] += work * weight(x) / total;
                }
            }
        }
    }
}

/// The coupling of a step's active faces (`Cracks::coupling`): what does not change between
/// its Newton iterations.
struct Coupling {
    /// The projected area `A_f n_f . N_f` of each active face (m^(D-1)).
    projected: Vec<f64>,
    /// The owners (particles whose bonds cross an active face), in the order of their terms.
    owners: Vec<u32>,
    /// The columns (active faces) of each row's entries.
    pattern: Vec<Vec<u32>>,
    /// The terms of the entries, in the order they are summed.
    terms: Vec<Term>,
}

/// One owner's term `b_f . b_g (n_f . n_g)` of an entry `K_fg` (before its stiffness and the
/// row's projected area).
struct Term {
    row: u32,
    pos: u32,
    group: u32,
    dot: f64,
    along: f64,
    /// The first term of its entry (which it sets rather than adds to).
    first: bool,
}
