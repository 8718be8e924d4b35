//! The record of a periodic 2D or 3D column on a turned lattice
//! (`cases/plate_impact_2d_turned.toml`, `cases/plate_impact_3d_turned.toml`): cracks in any
//! direction on the cell faces (docs/validation.md section 3, docs/cracks.md).

use super::column::COLUMN_END;
use super::features::Trace;
use super::shocked::SAMPLE_INTERVAL;
use crate::case::PreparedCase;
use crate::error::{Error, Result};
use crate::Simulation;

/// Reference X (m) below which the target is "before the spall zone" for
/// [`TurnedRecord::joined`].
pub const BEFORE_SPALL_ZONE: f64 = 2.1e-3;
/// Reference X (m) above which the target is "behind the spall zone" (the scab).
pub const BEHIND_SPALL_ZONE: f64 = 2.7e-3;

/// What a turned-column run yields.
#[derive(Debug, Clone)]
pub struct TurnedRecord {
    /// The case's gauge named `gauge`, compression positive.
    pub gauge: Trace,
    /// Cut faces: reference centre X (m) and time of the cut (s), in the order cut.
    pub cuts: Vec<(f64, f64)>,
    /// Largest RMS lateral velocity over the samples (m/s).
    pub lateral: f64,
    /// Relative drift of kinetic + internal energy over the run.
    pub energy_error: f64,
    /// Whether the target particles behind the spall zone (X > 2.7 mm) and those before it
    /// (X < 2.1 mm) are joined by a path of bonds that cross no cut face.
    pub joined: bool,
    /// Smallest current distance over the samples of two particles whose bond crosses a cut
    /// face, over dx (fragments must not pass through each other).
    pub closest: f64,
}

/// Smallest current distance of two particles whose bond crosses a cut face (m).
pub fn closest_across_cuts<const D: usize>(s: &Simulation<D>) -> f64 {
    let cut = s
        .damage()
        .faces()
        .map(|c| c.damage_cut_bonds())
        .unwrap_or_default();
    let x = &s.particles().motion.x;
    let mut closest = f64::INFINITY;
    for i in 0..s.len() {
        for k in s.topology().bonds().row(i) {
            if cut.contains(&(k as u32)) {
                let j = s.topology().bonds().neighbour[k] as usize;
                closest = closest.min((x[j] - x[i]).norm());
            }
        }
    }
    closest
}

/// Whether the particles of `body` with reference X below `lo` and above `hi` are joined by
/// bonds that cross no cut face (a ghost stands for its source).
fn joined_across<const D: usize>(s: &Simulation<D>, body: u16, lo: f64, hi: f64) -> bool {
    let r = &s.particles().reference;
    let n = s.len();
    let cut = s
        .damage()
        .faces()
        .map(|c| c.damage_cut_bonds())
        .unwrap_or_default();
    let real = |j: usize| {
        if j < n {
            j
        } else {
            s.halo().ghosts().source[j - n] as usize
        }
    };
    let mut seen = vec![false; n];
    let mut stack: Vec<usize> = (0..n)
        .filter(|&i| r.body[i] == body && r.x0[i][0] < lo)
        .collect();
    for &i in &stack {
        seen[i] = true;
    }
    while let Some(i) = stack.pop() {
        if r.x0[i][0] > hi {
            return true;
        }
        for k in s.topology().bonds().row(i) {
            let j = real(s.topology().bonds().neighbour[k] as usize);
            if r.body[j] == body && !seen[j] && !cut.contains(&(k as u32)) {
                seen[j] = true;
                stack.push(j);
            }
        }
    }
    false
}

/// Runs a prepared turned column to [`COLUMN_END`] and records it.
///
/// # Errors
///
/// The case has no gauge named `gauge` or no body named `target`; an unstable step.
pub fn record_turned<const D: usize>(mut p: PreparedCase<D>) -> Result<TurnedRecord> {
    let gauge = p
        .gauges
        .iter()
        .find(|g| g.name == "gauge")
        .ok_or_else(|| Error::invalid("gauge", "the column needs a stress gauge named `gauge`"))?
        .clone();
    let target = p
        .sim
        .model()
        .bodies()
        .iter()
        .position(|b| b.name == "target")
        .ok_or_else(|| Error::invalid("body", "the column needs a body named `target`"))?
        as u16;
    let e0 = p.sim.kinetic_energy() + p.sim.internal_energy();
    let mut trace = Trace::default();
    let mut next = 0.0;
    let mut lateral = 0.0f64;
    let mut closest = f64::INFINITY;
    while p.sim.time() < COLUMN_END {
        p.sim.step()?;
        let s = &p.sim;
        if s.time() >= next {
            trace.t.push(s.time());
            trace.gpa.push(-s.gauge_value(&gauge) * 1e-9);
            let v = &s.particles().motion.v[..s.len()];
            let sum: f64 = v
                .iter()
                .map(|v| (1..D).map(|a| v[a] * v[a]).sum::<f64>())
                .sum();
            lateral = lateral.max((sum / s.len() as f64).sqrt());
            if s.damage().faces().is_some_and(|c| c.cut.iter().any(|&c| c)) {
                closest = closest.min(closest_across_cuts(s) / s.topology().lattice().spacing);
            }
            next += SAMPLE_INTERVAL;
        }
    }
    let s = &p.sim;
    let x0 = &s.particles().reference.x0;
    let mut cuts: Vec<(f64, f64)> = s.damage().faces().map_or_else(Vec::new, |c| {
        (0..c.len())
            .filter(|&f| c.cut[f])
            .map(|f| {
                let [a, b] = c.sides[f];
                (0.5 * (x0[a as usize][0] + x0[b as usize][0]), c.cut_time(f))
            })
            .collect()
    });
    cuts.sort_by(|a, b| a.1.total_cmp(&b.1));
    let e = s.kinetic_energy() + s.internal_energy();
    Ok(TurnedRecord {
        gauge: trace,
        cuts,
        lateral,
        energy_error: (e - e0) / e0,
        joined: joined_across(s, target, BEFORE_SPALL_ZONE, BEHIND_SPALL_ZONE),
        closest,
    })
}
