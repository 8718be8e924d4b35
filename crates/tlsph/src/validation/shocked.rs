//! The record of the canonical 1D plate impact without damage
//! (`cases/plate_impact_1d_nodamage.toml`): the shocked state of the copper target (the EPP
//! Hugoniot state, tests T13-T14 of docs/validation.md), the elastic precursor, the gauge in
//! the PMMA at the Cu/PMMA interface, the odd-even mode, energy and broken bonds.

use super::features::{odd_even, Trace};
use crate::case::PreparedCase;
use crate::dim::{det, Vector};
use crate::error::Result;
use crate::{Gauge, Quantity};

/// Sampling interval of the gauge traces (s).
pub const SAMPLE_INTERVAL: f64 = 5e-9;

/// Stress that marks the shock front in the copper (Pa): half way up the 5.69 GPa jump.
const SHOCK_LEVEL: f64 = 2.85e9;
/// Stress that marks the elastic precursor's front (Pa), half its 0.2 GPa level.
const PRECURSOR_LEVEL: f64 = 0.1e9;

/// What one run of the canonical case without damage yields.
#[derive(Debug, Clone)]
pub struct ShockRecord {
    /// The stress gauge in the PMMA at the Cu/PMMA interface (X = 5 mm).
    pub gauge: Trace,
    /// The velocity gauge at the same place, at the same times (m/s).
    pub gauge_velocity: Vec<f64>,
    /// sigma_xx behind the shock in the target at 0.8 us (compression positive) (Pa).
    pub cu_stress: f64,
    /// Density ratio rho/rho0 there.
    pub cu_density_ratio: f64,
    /// Specific internal energy there (J/kg).
    pub cu_energy: f64,
    /// Flyer/target interface particle velocity at 0.5 us (m/s).
    pub interface_velocity: f64,
    /// Shock positions (m) at 0.4 and 0.8 us.
    pub shock_x: [f64; 2],
    /// Precursor positions (m) at 0.4 and 0.8 us.
    pub precursor_x: [f64; 2],
    /// Precursor level ahead of the shock at 0.8 us (Pa).
    pub precursor_level: f64,
    /// sigma_xx of the two particles on either side of the flyer/target contact at
    /// 0.5 us (compression positive) (Pa).
    pub contact_face_stress: [f64; 2],
    /// The mean of sigma_xx over 0.2-0.5 mm either side of the contact at 0.5 us (Pa).
    pub contact_bulk_stress: f64,
    /// Odd-even mode in the copper behind the shock at 0.8 us (fraction of dx).
    pub odd_even_cu: f64,
    /// Odd-even mode in the PMMA behind its shock at 2 us (fraction of dx).
    pub odd_even_pmma: f64,
    /// Relative drift of kinetic + internal energy over the run.
    pub energy_error: f64,
    /// Bonds broken at the end.
    pub broken_bonds: usize,
}

impl ShockRecord {
    /// Lagrangian shock speed in the copper from the fronts at 0.4 and 0.8 us (m/s).
    pub fn shock_speed(&self) -> f64 {
        (self.shock_x[1] - self.shock_x[0]) / 0.4e-6
    }

    /// Speed of the elastic precursor from its fronts at 0.4 and 0.8 us (m/s).
    pub fn precursor_speed(&self) -> f64 {
        (self.precursor_x[1] - self.precursor_x[0]) / 0.4e-6
    }
}

/// The reference position of the last target particle at or above `level` of compression
/// (m).
fn front(p: &PreparedCase<1>, level: f64) -> f64 {
    let s = &p.sim;
    let x0 = &s.particles().reference.x0;
    let mut best = f64::NAN;
    for i in 0..s.len() {
        let body = &s.model().bodies()[s.particles().reference.body[i] as usize].name;
        if body == "target" && -s.particles().thermo.stress[i][(0, 0)] >= level {
            best = x0[i][0];
        }
    }
    best
}

fn mean_over(p: &PreparedCase<1>, lo: f64, hi: f64, f: impl Fn(usize) -> f64) -> f64 {
    let x0 = &p.sim.particles().reference.x0;
    let idx: Vec<usize> = (0..p.sim.len())
        .filter(|&i| x0[i][0] >= lo && x0[i][0] <= hi)
        .collect();
    idx.iter().map(|&i| f(i)).sum::<f64>() / idx.len() as f64
}

/// The canonical gauge: the stress across the target/window plane (X = 5 mm) of body 2, the
/// window.
pub fn window_gauge() -> Gauge<1> {
    Gauge {
        name: "g".into(),
        position: Vector::<1>::new(5.0e-3),
        body: 2,
        quantity: Quantity::StressXx,
        region: None,
    }
}

/// Runs the canonical case without damage (flyer -2.5..0 mm, target 0..5 mm, window from 5
/// mm, bodies in that order) to its end time and records it.
///
/// # Errors
///
/// An unstable step.
pub fn record_shock(mut p: PreparedCase<1>) -> Result<ShockRecord> {
    let gauge = window_gauge();
    let gauge_v = Gauge {
        quantity: Quantity::VelocityX,
        ..gauge.clone()
    };
    let e0 = p.sim.kinetic_energy() + p.sim.internal_energy();
    let mut rec = ShockRecord {
        gauge: Trace::default(),
        gauge_velocity: Vec::new(),
        cu_stress: 0.0,
        cu_density_ratio: 0.0,
        cu_energy: 0.0,
        interface_velocity: 0.0,
        shock_x: [0.0; 2],
        precursor_x: [0.0; 2],
        precursor_level: 0.0,
        contact_face_stress: [0.0; 2],
        contact_bulk_stress: 0.0,
        odd_even_cu: 0.0,
        odd_even_pmma: 0.0,
        energy_error: 0.0,
        broken_bonds: 0,
    };
    let marks = [0.4e-6, 0.5e-6, 0.8e-6, 2.0e-6];
    let mut next_mark = 0;
    let mut next_sample = 0.0;
    while p.sim.time() < p.end_time {
        p.sim.step()?;
        let t = p.sim.time();
        if t >= next_sample {
            rec.gauge.t.push(t);
            rec.gauge.gpa.push(-p.sim.gauge_value(&gauge) * 1e-9);
            rec.gauge_velocity.push(p.sim.gauge_value(&gauge_v));
            next_sample += SAMPLE_INTERVAL;
        }
        if next_mark < marks.len() && t >= marks[next_mark] {
            let sim = &p.sim;
            match next_mark {
                0 => {
                    rec.shock_x[0] = front(&p, SHOCK_LEVEL);
                    rec.precursor_x[0] = front(&p, PRECURSOR_LEVEL);
                }
                1 => {
                    rec.interface_velocity =
                        mean_over(&p, -0.3e-3, 0.3e-3, |i| sim.particles().motion.v[i][0]);
                    let sxx = |i: usize| -sim.particles().thermo.stress[i][(0, 0)];
                    let x0 = &sim.particles().reference.x0;
                    let face = (0..sim.len()).find(|&i| x0[i][0] > 0.0).unwrap_or(1).max(1);
                    rec.contact_face_stress = [sxx(face - 1), sxx(face)];
                    rec.contact_bulk_stress = 0.5
                        * (mean_over(&p, -0.5e-3, -0.2e-3, sxx)
                            + mean_over(&p, 0.2e-3, 0.5e-3, sxx));
                }
                2 => {
                    rec.shock_x[1] = front(&p, SHOCK_LEVEL);
                    rec.precursor_x[1] = front(&p, PRECURSOR_LEVEL);
                    rec.cu_stress = mean_over(&p, 0.5e-3, 2.5e-3, |i| {
                        -sim.particles().thermo.stress[i][(0, 0)]
                    });
                    rec.cu_density_ratio = mean_over(&p, 0.5e-3, 2.5e-3, |i| {
                        1.0 / det(&sim.particles().deformation.f[i])
                    });
                    rec.cu_energy = mean_over(&p, 0.5e-3, 2.5e-3, |i| {
                        sim.particles().thermo.state[i].energy
                    });
                    // Between the shock foot (the front is spread over ~0.2 mm) and the
                    // precursor front.
                    let (xs, xp) = (rec.shock_x[1], rec.precursor_x[1]);
                    rec.precursor_level = mean_over(&p, xs + 0.25e-3, xp - 0.1e-3, |i| {
                        -sim.particles().thermo.stress[i][(0, 0)]
                    });
                    rec.odd_even_cu = odd_even(&p, -1.2e-3, 3.1e-3);
                }
                _ => {
                    // PMMA behind its shock (at 7.4 mm), from the bonded interface on (the
                    // gaps counted have all four particles in the window).
                    rec.odd_even_pmma = odd_even(&p, 5.0e-3, 7.2e-3);
                }
            }
            next_mark += 1;
        }
    }
    let e = p.sim.kinetic_energy() + p.sim.internal_energy();
    rec.energy_error = (e - e0) / e0;
    rec.broken_bonds = p.sim.broken_bonds();
    Ok(rec)
}
