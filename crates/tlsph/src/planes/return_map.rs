//! The return map of the openable lattice planes: contact between bodies and Cochran-Banner
//! spall planes.
//!
//! A cohesive plane carries tension up to `sigma_s (1 - delta/D_c)`, a cut one none. After the
//! trial stress update, each plane with traction above its limit or an opening `delta > 0` gets
//! a Newton correction `delta <- max(0, delta + (T - T_lim) / K)`, with `K = -dT/d delta` from
//! the tangents of the particles whose bonds cross the plane, and those particles are updated
//! again from the start of the step with the new opening. This repeats until no opening changes
//! (at most `Numerics::opening_iterations` sweeps). Compression passes through the ordinary
//! bonds with a full kernel on both sides, tension opens the plane, an open plane closes first
//! under compression.
//!
//! The traction across plane `k` is the sum of the pair stress forces of the bonds that cross
//! it, per unit area of the plane:
//! `T_k = e_x . sum_{i left, j right} (P_i K_i^T + P_j K_j^T) A0_ij / A_k`.
//!
//! Energy: an opening `d delta` under the traction does work `1/2 (T_n + T_{n+1}) d delta A_k`
//! that the solid strain does not see; it goes to heat in the particles of the plane's stencil,
//! in proportion to their weight in `T_k`, so total energy is conserved.

use super::{PlaneKind, Planes};
use crate::bond_state::RowView;
use crate::domain::Domain;
use crate::host::StepHost;
use std::ops::Range;

impl Planes {
    /// Weight `V0_i b_i` of every stencil particle in the traction of plane `k`, with
    /// `b_i = sum_{j across} V0_j |(K_i^T grad_w0_ij)_x|`, and the stencil range.
    fn plane_weights<const D: usize>(host: &StepHost<'_, D>, k: usize) -> (Range<usize>, Vec<f64>) {
        let t = host.topology();
        let r = &host.particles().reference;
        let (bonds, kernels) = (t.bonds(), t.kernels());
        let stencil = t.plane_stencil(k);
        let mut w = vec![0.0; stencil.len()];
        for i in stencil.clone() {
            let li = r.layer[i] as usize;
            let mut b = 0.0;
            for bond in bonds.row(i) {
                let j = bonds.neighbour[bond] as usize;
                let lj = r.layer[j] as usize;
                if (li <= k) != (lj <= k) {
                    let g = kernels.bond(bond, &r.x0, i, j).grad_w0;
                    let gc = r.correction[i].transpose() * g;
                    b += r.volume0[j] * gc[0].abs();
                }
            }
            w[i - stencil.start] = r.volume0[i] * b;
        }
        (stencil, w)
    }

    /// Stiffness `-dT_k/d delta_k` from the trial tangents (Pa/m).
    fn plane_stiffness<const D: usize>(&self, host: &StepHost<'_, D>, k: usize) -> f64 {
        let p = host.particles();
        let (stencil, w) = Self::plane_weights(host, k);
        let area = self.area[k];
        stencil
            .zip(w)
            .map(|(i, wi)| wi * wi / p.reference.volume0[i] * p.thermo.tangent[i] / area)
            .sum()
    }

    /// The traction across plane `k` from the trial stress (Pa, tension positive).
    fn trial_traction<const D: usize>(&self, host: &StepHost<'_, D>, k: usize) -> f64 {
        let p = host.particles();
        host.topology()
            .plane_traction(&p.reference, k, &p.deformation.pk, None, self.area[k])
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
    ///
    /// The particles of a plane whose opening changed are updated again with the view of the
    /// other models (`others`) and this model's new offsets.
    pub(super) fn resolve<const D: usize>(
        &mut self,
        host: &mut StepHost<'_, D>,
        others: &RowView<'_, D>,
    ) {
        if self.active.is_empty() {
            return;
        }
        let topology = host.topology();
        let tol = 1e-10 * topology.spacing();
        let reach = topology.layer_reach().max(1);
        let last = topology.layers() - 1;
        let colours = 2 * reach;
        let n_active = self.active.len();
        let mut previous: Vec<Option<(f64, f64)>> = vec![None; n_active];
        let domain = host.halo().domain().cloned();
        let mut in_colour = vec![false; colours];
        for &k in &self.active {
            in_colour[k % colours] = true;
        }
        let sweeps = host.model().numerics().opening_iterations;
        for _ in 0..sweeps {
            let mut any = false;
            for colour in 0..colours {
                if !in_colour[colour] {
                    continue;
                }
                let mut changed = Vec::new();
                for idx in 0..n_active {
                    let k = self.active[idx];
                    if k % colours != colour {
                        continue;
                    }
                    // Over several ranks the owner of the plane's layer corrects it.
                    if domain.as_ref().is_some_and(|d| !d.owns_layer(k)) {
                        continue;
                    }
                    if let Some(nd) = self.corrected_opening(host, k, &mut previous[idx]) {
                        if (nd - self.opening[k]).abs() > tol {
                            self.opening[k] = nd;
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
                self.refresh_offsets();
                let owned = host.halo().owned();
                let mut view = *others;
                view.offsets = &self.offsets;
                view.rate_offsets = &self.rate_offsets;
                view.cuts = &self.cuts;
                for &idx in &changed {
                    let stencil = host.topology().plane_stencil(self.active[idx]);
                    // Also where the rank owns none of the stencil (an empty list).
                    let mine = stencil.start.max(owned.start)..stencil.end.min(owned.end);
                    let list: Vec<u32> = mine.map(|i| i as u32).collect();
                    host.restress(&view, &list);
                }
                if let Some(d) = &domain {
                    // The halo's restressed particles from their owners, where a changed
                    // stencil reaches into a halo (every rank knows every change, so all take
                    // the same branch).
                    let halo = d.halo_layers;
                    let near = changed.iter().any(|&idx| {
                        let k = self.active[idx];
                        let (lo, hi) = ((k + 1).saturating_sub(reach), (k + reach).min(last));
                        d.cuts[1..d.cuts.len() - 1]
                            .iter()
                            .any(|&c| lo < c + halo && hi + halo >= c)
                    });
                    if near {
                        host.exchange_restressed();
                    }
                }
            }
            if !any {
                break;
            }
        }
        self.mark_cut_planes(host.time());
    }

    /// Over several ranks: the openings that each owner changed (`changed`, indices into
    /// `active`) on every rank, and all changed indices in ascending order.
    fn share_openings(&mut self, d: &Domain, changed: &[usize]) -> Vec<usize> {
        let n = self.active.len();
        let mut mine = vec![false; n];
        let mut values = vec![f64::NAN; n];
        for &idx in changed {
            mine[idx] = true;
            values[idx] = self.opening[self.active[idx]];
        }
        let all = d.pick(&values, &mine);
        let mut out = Vec::new();
        for (idx, v) in all.into_iter().enumerate() {
            if !v.is_nan() {
                self.opening[self.active[idx]] = v;
                out.push(idx);
            }
        }
        out
    }

    /// One Newton/secant correction of the opening of plane `k` from the trial traction, or
    /// `None` when the plane stays as it is. `previous` holds the last (opening, residual) of
    /// this step's iteration on the same branch.
    fn corrected_opening<const D: usize>(
        &self,
        host: &StepHost<'_, D>,
        k: usize,
        previous: &mut Option<(f64, f64)>,
    ) -> Option<f64> {
        let t = self.trial_traction(host, k);
        let d = self.opening[k];
        let limit = self.tension_limit(k);
        let softening = match self.kind[k] {
            PlaneKind::Cohesive {
                spall_strength,
                critical_opening,
            } if !self.cut[k] && critical_opening > 0.0 => spall_strength / critical_opening,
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
        let tangent = self.plane_stiffness(host, k) - slope_offset;
        let slope = secant.map_or(tangent, |s| s.max(tangent));
        *previous = Some((d, residual));
        if !(slope > 0.0) {
            // The softening outruns the elastic unloading: the plane snaps open.
            return match self.kind[k] {
                PlaneKind::Cohesive {
                    critical_opening, ..
                } => Some(d.max(critical_opening)),
                _ => None,
            };
        }
        Some((d + residual / slope).max(0.0))
    }

    /// Cohesive planes whose opening reached `D_c` are cut from `time` (s) on.
    fn mark_cut_planes(&mut self, time: f64) {
        for idx in 0..self.active.len() {
            let k = self.active[idx];
            if let PlaneKind::Cohesive {
                critical_opening, ..
            } = self.kind[k]
            {
                let d = self.opening[k];
                if !self.cut[k] && d > 0.0 && d >= critical_opening {
                    self.mark_cut(k, time);
                }
            }
        }
    }

    /// Heat of the opening work of the step; stores the new tractions.
    pub(super) fn add_opening_work<const D: usize>(&mut self, host: &mut StepHost<'_, D>) {
        for idx in 0..self.active.len() {
            let k = self.active[idx];
            let area = self.area[k];
            let t_new = self.trial_traction(host, k);
            let dd = self.opening[k] - self.opening_old[k];
            let work = 0.5 * (self.traction[k] + t_new) * dd * area;
            self.traction[k] = t_new;
            if work != 0.0 {
                let (stencil, w) = Self::plane_weights(host, k);
                let total: f64 = w.iter().sum();
                if total > 0.0 {
                    let p = host.particles_mut();
                    for (i, wi) in stencil.zip(w) {
                        let m = p.reference.mass[i];
                        p.thermo.state[i].energy += work * wi / total / m;
                    }
                }
            }
        }
    }
}
