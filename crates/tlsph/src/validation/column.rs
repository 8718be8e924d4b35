//! The record of a 2D or 3D column of the canonical impact with symmetry planes or periodic
//! lateral axes (`cases/plate_impact_2d.toml`, `cases/plate_impact_3d.toml`), which must
//! reproduce the 1D gauge trace (docs/validation.md, the last paragraph of section 2).

use super::features::Trace;
use super::shocked::SAMPLE_INTERVAL;
use crate::case::PreparedCase;
use crate::error::{Error, Result};

/// End of the compared window (s).
pub const COLUMN_END: f64 = 5.0e-6;

/// What a 2D/3D column run yields.
#[derive(Debug, Clone)]
pub struct ColumnRecord {
    /// The case's gauge named `gauge` (the traction across its plane), compression positive.
    pub gauge: Trace,
    /// Cut planes: reference position (m) and time of the cut (s), in the order they were cut.
    pub cuts: Vec<(f64, f64)>,
    /// Largest |v_y|, |v_z| of any particle at any step (m/s).
    pub lateral: f64,
    /// Relative drift of kinetic + internal energy over the run.
    pub energy_error: f64,
}

/// Runs a column to [`COLUMN_END`] and records it.
///
/// # Errors
///
/// The case has no gauge named `gauge`; an unstable step.
pub fn record_column<const D: usize>(mut p: PreparedCase<D>) -> Result<ColumnRecord> {
    let gauge = p
        .gauges
        .iter()
        .find(|g| g.name == "gauge")
        .ok_or_else(|| Error::invalid("gauge", "the column needs a stress gauge named `gauge`"))?
        .clone();
    let e0 = p.sim.kinetic_energy() + p.sim.internal_energy();
    let mut trace = Trace::default();
    let mut next = 0.0;
    let mut lateral = 0.0f64;
    while p.sim.time() < COLUMN_END {
        p.sim.step()?;
        let s = &p.sim;
        for v in &s.particles().motion.v[..s.len()] {
            for a in 1..D {
                lateral = lateral.max(v[a].abs());
            }
        }
        if s.time() >= next {
            trace.t.push(s.time());
            trace.gpa.push(-s.gauge_value(&gauge) * 1e-9);
            next += SAMPLE_INTERVAL;
        }
    }
    let s = &p.sim;
    let mut cuts = s.cut_x_planes();
    cuts.sort_by(|a, b| a.1.total_cmp(&b.1));
    let e = s.kinetic_energy() + s.internal_energy();
    Ok(ColumnRecord {
        gauge: trace,
        cuts,
        lateral,
        energy_error: (e - e0) / e0,
    })
}
