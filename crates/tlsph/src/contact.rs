//! The return map of the openable lattice planes: contact between bodies and Cochran-Banner
//! spall planes.
//!
//! A plane of kind `Contact` carries no tension. After the trial stress update, each such
//! plane with traction `T > 0` or opening `delta > 0` gets a Newton correction
//! `delta <- max(0, delta + T / K)`, with `K = -dT/d delta` from the tangents of the particles
//! whose bonds cross the plane, and those particles are updated again from the start of the
//! step with the new opening. This repeats until no opening changes (at most
//! `Numerics::opening_iterations` sweeps). The result: compression passes through the ordinary
//! bonds with a full kernel on both sides (no one-sided face particles, no penalty spring, so
//! no stress halving and no contact ringing), tension opens the plane, an open plane closes
//! first under compression.
//!
//! The traction across plane `k` is the sum of the pair stress forces of the bonds that cross
//! it, per unit area of the plane:
//! `T_k = e_x . sum_{i left, j right} (P_i K_i^T + P_j K_j^T) A0_ij / A_k`.
//!
//! Energy: an opening `d delta` under the traction does work `1/2 (T_n + T_{n+1}) d delta A_k`
//! that the solid strain does not see; it goes to heat in the particles of the plane's stencil,
//! in proportion to their weight in `T_k`, so total energy is conserved.

use crate::dim::{Tensor, Vector};
use crate::planes::PlaneKind;
use crate::simulation::Simulation;

impl<const D: usize> Simulation<D> {
    /// Particles whose bonds can cross plane `k`.
    pub(crate) fn plane_stencil(&self, k: usize) -> std::ops::Range<usize> {
        let reach = self.layer_reach.max(1);
        let lo = (k + 1).saturating_sub(reach);
        let hi = (k + reach).min(self.lattice.layers - 1);
        self.layer_start[lo]..self.layer_start[hi + 1]
    }

    /// Visits every bond `i -> j` that crosses plane `k` from left (`layer_i <= k`) to right,
    /// optionally only bonds with an end in `body`.
    fn for_crossing_bonds(
        &self,
        k: usize,
        body: Option<u16>,
        mut visit: impl FnMut(usize, usize, usize),
    ) {
        let r = &self.particles.reference;
        let stencil = self.plane_stencil(k);
        for i in stencil {
            if r.layer[i] as usize > k {
                break;
            }
            for b in self.bonds.row(i) {
                let j = self.bonds.neighbour[b] as usize;
                if (r.layer[j] as usize) > k
                    && body.is_none_or(|bd| r.body[i] == bd || r.body[j] == bd)
                {
                    visit(b, i, j);
                }
            }
        }
    }

    /// Normal traction across plane `k` from the `P K^T` values `pk`, per unit area
    /// `area` (Pa, tension positive).
    pub(crate) fn traction_from(
        &self,
        k: usize,
        pk: &[Tensor<D>],
        body: Option<u16>,
        area: f64,
    ) -> f64 {
        let r = &self.particles.reference;
        let mut sum = 0.0;
        self.for_crossing_bonds(k, body, |b, i, j| {
            let g = self.bond_kernels.bond(b, &r.x0, i, j).grad_w0;
            let f: Vector<D> = (pk[i] + pk[j]) * g * (r.volume0[i] * r.volume0[j]);
            sum += f[0];
        });
        sum / area
    }

    /// Weight `V0_i b_i` of every stencil particle in the traction of plane `k`, with
    /// `b_i = sum_{j across} V0_j |(K_i^T grad_w0_ij)_x|`, and the stencil range.
    fn plane_weights(&self, k: usize) -> (std::ops::Range<usize>, Vec<f64>) {
        let r = &self.particles.reference;
        let stencil = self.plane_stencil(k);
        let mut w = vec![0.0; stencil.len()];
        for i in stencil.clone() {
            let li = r.layer[i] as usize;
            let mut b = 0.0;
            for bond in self.bonds.row(i) {
                let j = self.bonds.neighbour[bond] as usize;
                let lj = r.layer[j] as usize;
                if (li <= k) != (lj <= k) {
                    let g = self.bond_kernels.bond(bond, &r.x0, i, j).grad_w0;
                    let gc = r.correction[i].transpose() * g;
                    b += r.volume0[j] * gc[0].abs();
                }
            }
            w[i - stencil.start] = r.volume0[i] * b;
        }
        (stencil, w)
    }

    /// Stiffness `-dT_k/d delta_k` from the trial tangents (Pa/m).
    fn plane_stiffness(&self, k: usize) -> f64 {
        let r = &self.particles.reference;
        let (stencil, w) = self.plane_weights(k);
        let area = self.planes.area[k];
        stencil
            .zip(w)
            .map(|(i, wi)| wi * wi / r.volume0[i] * self.particles.thermo.tangent[i] / area)
            .sum()
    }

    /// Return map of the openable planes (see the module docs). Planes are swept in colours
    /// (`k mod 2 reach`) so that planes sharing stencil particles are corrected one after the
    /// other (Gauss-Seidel); a plane's first correction in a step uses the tangent stiffness,
    /// later ones the secant through the last two iterates, but never a secant below the
    /// tangent. Between two iterates of a plane its neighbours within the stencil have been
    /// corrected too, so the change of its residual is not its own response alone; where
    /// neighbouring planes are cut in the same step (critical opening 0) that change can
    /// nearly cancel, and a secant close to 0 sent an opening to 0.13 m in one step (`J <= 0`
    /// at dx = 10 um, 5.91 us). The tangent, with the bulk modulus alone where the deviator is
    /// plastic, is the softest response of the stencil, so a smaller secant is not a
    /// stiffness of the plane.
    pub(crate) fn resolve_openings(&mut self, dt: f64) {
        if self.planes.active.is_empty() {
            return;
        }
        let tol = 1e-10 * self.lattice.spacing;
        let colours = 2 * self.layer_reach.max(1);
        let n_active = self.planes.active.len();
        let mut previous: Vec<Option<(f64, f64)>> = vec![None; n_active];
        let domain = self.domain.clone();
        let mut in_colour = vec![false; colours];
        for &k in &self.planes.active {
            in_colour[k % colours] = true;
        }
        for _ in 0..self.numerics.opening_iterations {
            let mut any = false;
            for colour in 0..colours {
                if !in_colour[colour] {
                    continue;
                }
                let mut changed = Vec::new();
                for idx in 0..n_active {
                    let k = self.planes.active[idx];
                    if k % colours != colour {
                        continue;
                    }
                    // Over several ranks the owner of the plane's layer corrects it.
                    if domain.as_ref().is_some_and(|d| !d.owns_layer(k)) {
                        continue;
                    }
                    if let Some(nd) = self.corrected_opening(k, &mut previous[idx]) {
                        if (nd - self.planes.opening[k]).abs() > tol {
                            self.planes.opening[k] = nd;
                            changed.push(idx);
                        }
                    }
                }
                if let Some(d) = &domain {
                    changed = self.share_openings(d, &changed);
                }
                if changed.is_empty() {
                    continue;
                }
                any = true;
                let owned = self.owned();
                for &idx in &changed {
                    let stencil = self.plane_stencil(self.planes.active[idx]);
                    // Also where the rank owns none of the stencil: the call takes the new
                    // openings into the layer offsets the force stage reads.
                    let mine = stencil.start.max(owned.start)..stencil.end.min(owned.end);
                    self.compute_stress(dt, Some(mine.start..mine.end.max(mine.start)));
                }
                if let Some(d) = &domain {
                    // The halo's restressed particles from their owners, where a changed
                    // stencil reaches into a halo (every rank knows every change, so all take
                    // the same branch).
                    let reach = self.layer_reach.max(1);
                    let last = self.lattice.layers - 1;
                    let halo = d.halo_layers;
                    let near = changed.iter().any(|&idx| {
                        let k = self.planes.active[idx];
                        let (lo, hi) = ((k + 1).saturating_sub(reach), (k + reach).min(last));
                        d.cuts[1..d.cuts.len() - 1]
                            .iter()
                            .any(|&c| lo < c + halo && hi + halo >= c)
                    });
                    if near {
                        self.exchange_trial();
                        self.refresh_ghost_trial(&(0..self.real));
                    }
                }
            }
            if !any {
                break;
            }
        }
        self.mark_cut_planes();
    }

    /// Over several ranks: the openings that each owner changed (`changed`, indices into
    /// `planes.active`) on every rank, and all changed indices in ascending order.
    fn share_openings(&mut self, d: &crate::domain::Domain, changed: &[usize]) -> Vec<usize> {
        let n = self.planes.active.len();
        let mut mine = vec![false; n];
        let mut values = vec![f64::NAN; n];
        for &idx in changed {
            mine[idx] = true;
            values[idx] = self.planes.opening[self.planes.active[idx]];
        }
        let all = d.pick(&values, &mine);
        let mut out = Vec::new();
        for (idx, v) in all.into_iter().enumerate() {
            if !v.is_nan() {
                self.planes.opening[self.planes.active[idx]] = v;
                out.push(idx);
            }
        }
        out
    }

    /// One Newton/secant correction of the opening of plane `k` from the trial traction, or
    /// `None` when the plane stays as it is. `previous` holds the last (opening, residual) of
    /// this step's iteration on the same branch.
    fn corrected_opening(&self, k: usize, previous: &mut Option<(f64, f64)>) -> Option<f64> {
        let area = self.planes.area[k];
        let t = self.traction_from(k, &self.particles.deformation.pk, None, area);
        let d = self.planes.opening[k];
        let limit = self.planes.tension_limit(k);
        let softening = match self.planes.kind[k] {
            PlaneKind::Cohesive {
                spall_strength,
                critical_opening,
            } if !self.planes.cut[k] && critical_opening > 0.0 => spall_strength / critical_opening,
            _ => 0.0,
        };
        // Opening branch: tension above the limit. Closure branch: compression on an open
        // plane. Otherwise the plane is elastic (never closes in tension).
        let (residual, slope_offset) = if t > limit {
            (t - limit, softening)
        } else if d > 0.0 && (t < 0.0 || limit == 0.0) {
            (t, 0.0)
        } else {
            *previous = None;
            return None;
        };
        let secant = previous.and_then(|(d0, r0)| {
            let s = -(residual - r0) / (d - d0);
            (d != d0 && s.is_finite() && s > 0.0).then_some(s)
        });
        let tangent = self.plane_stiffness(k) - slope_offset;
        let slope = secant.map_or(tangent, |s| s.max(tangent));
        *previous = Some((d, residual));
        if !(slope > 0.0) {
            // The softening outruns the elastic unloading: the plane snaps open.
            return match self.planes.kind[k] {
                PlaneKind::Cohesive {
                    critical_opening, ..
                } => Some(d.max(critical_opening)),
                _ => None,
            };
        }
        Some((d + residual / slope).max(0.0))
    }

    /// Cohesive planes whose opening reached `D_c` are cut from now on.
    fn mark_cut_planes(&mut self) {
        for idx in 0..self.planes.active.len() {
            let k = self.planes.active[idx];
            if let PlaneKind::Cohesive {
                critical_opening, ..
            } = self.planes.kind[k]
            {
                let d = self.planes.opening[k];
                if !self.planes.cut[k] && d > 0.0 && d >= critical_opening {
                    self.planes.mark_cut(k, self.time);
                }
            }
        }
    }

    /// Heat of the opening work of the last step; stores the new tractions.
    pub(crate) fn add_opening_work(&mut self, _dt: f64) {
        for idx in 0..self.planes.active.len() {
            let k = self.planes.active[idx];
            let area = self.planes.area[k];
            let t_new = self.traction_from(k, &self.particles.deformation.pk, None, area);
            let dd = self.planes.opening[k] - self.planes.opening_old[k];
            let work = 0.5 * (self.planes.traction[k] + t_new) * dd * area;
            self.planes.traction[k] = t_new;
            if work != 0.0 {
                let (stencil, w) = self.plane_weights(k);
                let total: f64 = w.iter().sum();
                if total > 0.0 {
                    for (i, wi) in stencil.zip(w) {
                        let m = self.particles.reference.mass[i];
                        self.particles.thermo.state[i].energy += work * wi / total / m;
                    }
                }
            }
        }
    }
}
