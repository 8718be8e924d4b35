//! The record of the canonical 1D plate impact with Cochran-Banner damage
//! (`cases/plate_impact_1d.toml`, sigma_s = 1.4 GPa, D_c = 5 um): the gauge trace with its
//! pullback, the cut lattice planes and the bonds broken elsewhere (docs/validation.md
//! section 2).

use super::features::Trace;
use super::shocked::{window_gauge, SAMPLE_INTERVAL};
use crate::case::PreparedCase;
use crate::error::Result;
use crate::opening::OpeningModel;

/// What a 1D damage run yields.
#[derive(Debug, Clone)]
pub struct SpallRecord {
    /// Particle spacing (m).
    pub dx: f64,
    /// The stress gauge in the PMMA at the Cu/PMMA interface (X = 5 mm).
    pub gauge: Trace,
    /// Cut planes: reference position (m) and time of the cut (s), in the order they were cut.
    pub cuts: Vec<(f64, f64)>,
    /// Bonds broken at the end.
    pub broken_bonds: usize,
    /// Bonds that cross one of the cut planes (so `broken_bonds - this` broke elsewhere).
    pub bonds_across_cuts: usize,
    /// Relative drift of kinetic + internal energy over the run.
    pub energy_error: f64,
}

/// Runs the canonical case with damage (the window, body 2, from X = 5 mm) to its end time
/// and records it.
///
/// # Errors
///
/// An unstable step.
pub fn record_spall(mut p: PreparedCase<1>) -> Result<SpallRecord> {
    let gauge = window_gauge();
    let e0 = p.sim.kinetic_energy() + p.sim.internal_energy();
    let mut trace = Trace::default();
    let mut next = 0.0;
    while p.sim.time() < p.end_time {
        p.sim.step()?;
        if p.sim.time() >= next {
            trace.t.push(p.sim.time());
            trace.gpa.push(-p.sim.gauge_value(&gauge) * 1e-9);
            next += SAMPLE_INTERVAL;
        }
    }
    let sim = &p.sim;
    let mut cuts = sim.cut_x_planes();
    cuts.sort_by(|a, b| a.1.total_cmp(&b.1));
    // The bonds across a plane or a face cut by damage (not those the seed's bond damage broke).
    let state = sim.probe().outputs();
    let damage = sim.damage();
    let across: Vec<_> = [
        damage
            .planes()
            .and_then(|m| OpeningModel::<1>::broken_bonds(m, &state)),
        damage.faces().and_then(|m| m.broken_bonds(&state)),
    ]
    .into_iter()
    .flatten()
    .collect();
    let bonds_across_cuts = sim
        .probe()
        .undirected_bonds()
        .filter(|&(i, j, b)| across.iter().any(|t| t(i, j, b)))
        .count();
    let e = sim.kinetic_energy() + sim.internal_energy();
    Ok(SpallRecord {
        dx: sim.topology().lattice().spacing,
        gauge: trace,
        cuts,
        broken_bonds: sim.broken_bonds(),
        bonds_across_cuts,
        energy_error: (e - e0) / e0,
    })
}
