//! The canonical 1D plate impact without damage (`cases/plate_impact_1d_nodamage.toml`,
//! dx = 10 um) against docs/validation.md section 2 and tests T13-T14.

use super::features::{odd_even, one_d, prepare, Features, Trace};
use std::sync::OnceLock;
use tlsph::case::PreparedCase;
use tlsph::{Gauge, Quantity};

/// What one run of the canonical case yields.
#[derive(Debug, Clone)]
pub struct Record {
    pub gauge: Trace,
    pub gauge_velocity: Vec<f64>,
    /// sigma_xx behind the shock in the target at 0.8 us (compression positive) [Pa].
    pub cu_stress: f64,
    /// Density ratio and specific energy there.
    pub cu_density_ratio: f64,
    pub cu_energy: f64,
    /// Flyer/target interface particle velocity at 0.5 us [m/s].
    pub interface_velocity: f64,
    /// Shock and precursor positions [m] at 0.4 and 0.8 us.
    pub shock_x: [f64; 2],
    pub precursor_x: [f64; 2],
    /// Precursor level ahead of the shock at 0.8 us [Pa].
    pub precursor_level: f64,
    /// sigma_xx of the two particles on either side of the flyer/target contact plane and the
    /// mean over 0.2-0.5 mm either side of it, at 0.5 us (compression positive) (Pa).
    pub contact_face_stress: [f64; 2],
    pub contact_bulk_stress: f64,
    pub odd_even_cu: f64,
    pub odd_even_pmma: f64,
    pub energy_error: f64,
    pub broken_bonds: usize,
}

fn front(p: &PreparedCase<1>, level: f64) -> f64 {
    let s = &p.sim;
    let x0 = &s.particles.reference.x0;
    let mut best = f64::NAN;
    for i in 0..s.len() {
        let body = &s.bodies[s.particles.reference.body[i] as usize].name;
        if body == "target" && -s.particles.thermo.stress[i][(0, 0)] >= level {
            best = x0[i][0];
        }
    }
    best
}

fn mean_over(p: &PreparedCase<1>, lo: f64, hi: f64, f: impl Fn(usize) -> f64) -> f64 {
    let x0 = &p.sim.particles.reference.x0;
    let idx: Vec<usize> = (0..p.sim.len())
        .filter(|&i| x0[i][0] >= lo && x0[i][0] <= hi)
        .collect();
    idx.iter().map(|&i| f(i)).sum::<f64>() / idx.len() as f64
}

pub fn run(overrides: &[&str]) -> Record {
    let mut p = one_d(prepare("plate_impact_1d_nodamage.toml", overrides));
    let gauge = Gauge {
        name: "g".into(),
        position: tlsph::dim::Vector::<1>::new(5.0e-3),
        body: 2,
        quantity: Quantity::StressXx,
        region: None,
    };
    let gauge_v = Gauge {
        quantity: Quantity::VelocityX,
        ..gauge.clone()
    };
    let e0 = p.sim.kinetic_energy() + p.sim.internal_energy();
    let mut rec = Record {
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
    while p.sim.time < p.end_time {
        p.sim.step().expect("stable run");
        let t = p.sim.time;
        if t >= next_sample {
            rec.gauge.t.push(t);
            rec.gauge.gpa.push(-p.sim.gauge_value(&gauge) * 1e-9);
            rec.gauge_velocity.push(p.sim.gauge_value(&gauge_v));
            next_sample += 5e-9;
        }
        if next_mark < marks.len() && t >= marks[next_mark] {
            let sim = &p.sim;
            match next_mark {
                0 => {
                    rec.shock_x[0] = front(&p, 2.85e9);
                    rec.precursor_x[0] = front(&p, 0.1e9);
                }
                1 => {
                    rec.interface_velocity =
                        mean_over(&p, -0.3e-3, 0.3e-3, |i| sim.particles.motion.v[i][0]);
                    let sxx = |i: usize| -sim.particles.thermo.stress[i][(0, 0)];
                    let x0 = &sim.particles.reference.x0;
                    let face = (0..sim.len()).find(|&i| x0[i][0] > 0.0).unwrap_or(0);
                    rec.contact_face_stress = [sxx(face - 1), sxx(face)];
                    rec.contact_bulk_stress = 0.5
                        * (mean_over(&p, -0.5e-3, -0.2e-3, sxx)
                            + mean_over(&p, 0.2e-3, 0.5e-3, sxx));
                }
                2 => {
                    rec.shock_x[1] = front(&p, 2.85e9);
                    rec.precursor_x[1] = front(&p, 0.1e9);
                    rec.cu_stress = mean_over(&p, 0.5e-3, 2.5e-3, |i| {
                        -sim.particles.thermo.stress[i][(0, 0)]
                    });
                    rec.cu_density_ratio = mean_over(&p, 0.5e-3, 2.5e-3, |i| {
                        1.0 / tlsph::dim::det(&sim.particles.deformation.f[i])
                    });
                    rec.cu_energy =
                        mean_over(&p, 0.5e-3, 2.5e-3, |i| sim.particles.thermo.state[i].energy);
                    // Between the shock foot (the front is spread over ~0.2 mm) and the
                    // precursor front.
                    let (xs, xp) = (rec.shock_x[1], rec.precursor_x[1]);
                    rec.precursor_level = mean_over(&p, xs + 0.25e-3, xp - 0.1e-3, |i| {
                        -sim.particles.thermo.stress[i][(0, 0)]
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
    rec
}

fn canonical() -> &'static Record {
    static R: OnceLock<Record> = OnceLock::new();
    R.get_or_init(|| {
        let r = run(&[]);
        // Printed with `--nocapture`, for the notes.
        eprintln!(
            "canonical 1D no-damage: sigma_xx {:.4} GPa, u_interface {:.2} m/s, Us {:.1} m/s, \
             rho/rho0 {:.5}, e {:.0} J/kg, precursor {:.3} GPa at {:.0} m/s, odd-even Cu {:.4} \
             PMMA {:.4} dx, energy error {:.2e}, broken {}; gauge {:?}",
            r.cu_stress * 1e-9,
            r.interface_velocity,
            (r.shock_x[1] - r.shock_x[0]) / 0.4e-6,
            r.cu_density_ratio,
            r.cu_energy,
            r.precursor_level * 1e-9,
            (r.precursor_x[1] - r.precursor_x[0]) / 0.4e-6,
            r.odd_even_cu,
            r.odd_even_pmma,
            r.energy_error,
            r.broken_bonds,
            r.gauge.features()
        );
        r
    })
}

fn features() -> Features {
    canonical().gauge.features()
}

fn within(name: &str, got: f64, target: f64, rel: f64) {
    assert!(
        (got - target).abs() <= rel * target.abs(),
        "{name}: got {got}, target {target} +- {}%",
        rel * 100.0
    );
}

#[test]
fn copper_stress_behind_the_shock_is_the_epp_hugoniot_state() {
    within("sigma_xx [Pa]", canonical().cu_stress, 5.693e9, 0.015);
}

#[test]
fn t13_rankine_hugoniot_state() {
    let r = canonical();
    within(
        "interface velocity [m/s]",
        r.interface_velocity,
        152.0,
        0.01,
    );
    let us = (r.shock_x[1] - r.shock_x[0]) / 0.4e-6;
    within("shock speed [m/s]", us, 4166.0, 0.01);
    assert!(
        (r.cu_density_ratio - 1.038).abs() < 0.001,
        "rho/rho0 = {}",
        r.cu_density_ratio
    );
    within("energy jump [J/kg]", r.cu_energy, 0.5 * 152.0 * 152.0, 0.02);
}

#[test]
fn elastic_precursor_is_visible_and_fast() {
    let r = canonical();
    assert!(
        r.precursor_level > 0.19e9 * 0.8 && r.precursor_level < 0.25e9 * 1.2,
        "precursor {} Pa",
        r.precursor_level
    );
    let c = (r.precursor_x[1] - r.precursor_x[0]) / 0.4e-6;
    within("precursor speed [m/s]", c, 4760.0, 0.2);
}

#[test]
fn t14_gauge_plateau_is_the_pmma_transmitted_stress() {
    let f = features();
    within("gauge plateau [GPa]", f.plateau, 0.984, 0.02);
    within(
        "gauge plateau vs impedance match [GPa]",
        f.plateau,
        0.988,
        0.02,
    );
    let r = canonical();
    let (t, v) = (&r.gauge.t, &r.gauge_velocity);
    let plateau_v: Vec<f64> = (0..t.len())
        .filter(|&i| t[i] * 1e6 > f.arrival_us + 0.25 && t[i] * 1e6 < f.arrival_us + 0.6)
        .map(|i| v[i])
        .collect();
    let mean = plateau_v.iter().sum::<f64>() / plateau_v.len() as f64;
    within("Cu/PMMA interface velocity [m/s]", mean, 276.2, 0.015);
}

#[test]
fn gauge_arrival_and_release_timing() {
    let f = features();
    assert!(
        (f.arrival_us - 1.211).abs() <= 0.03,
        "arrival {} us",
        f.arrival_us
    );
    assert!(
        (f.release_us - 2.108).abs() <= 0.06,
        "release onset {} us",
        f.release_us
    );
}

#[test]
fn no_ringing_after_the_shock() {
    // After arrival + 0.1 us and before the release, the raw trace stays within 5 % of the
    // plateau.
    let f = features();
    let r = canonical();
    for (t, g) in r.gauge.t.iter().zip(&r.gauge.gpa) {
        let us = t * 1e6;
        if us > f.arrival_us + 0.1 && us < f.release_us - 0.05 {
            assert!(
                (g - f.plateau).abs() < 0.05 * f.plateau,
                "ringing at {us} us: {g} GPa vs plateau {}",
                f.plateau
            );
        }
    }
}

/// Issue 13 item 6: from the first sample at which the raw gauge trace reaches 97 % of the
/// plateau to arrival + 0.1 us, it stays within 3 % of the plateau (no dip after the rise).
/// With the one-sided stencil at the bonded Cu/PMMA interface the trace rose to 0.978 GPa,
/// fell to 0.887 GPa (-10 %) at 1.230 us and was back within 3 % only at 1.27 us
/// (docs/interfaces.md).
#[test]
fn no_dip_after_the_arrival() {
    let (dev, at) = canonical().gauge.early_deviation(0.03);
    assert!(
        dev < 0.03,
        "early gauge trace {:.1} % off the plateau at {at} us",
        100.0 * dev
    );
}

#[test]
fn without_damage_nothing_breaks_and_the_gauge_falls_towards_zero() {
    let r = canonical();
    assert_eq!(r.broken_bonds, 0);
    let s = r.gauge.smoothed();
    let low = r
        .gauge
        .t
        .iter()
        .zip(&s)
        .filter(|(t, _)| **t > 2.5e-6 && **t < 3.3e-6)
        .map(|(_, v)| *v)
        .fold(f64::MAX, f64::min);
    assert!(low < 0.05, "gauge after release bottoms at {low} GPa");
}

#[test]
fn total_energy_is_conserved() {
    let e = canonical().energy_error;
    assert!(e.abs() < 0.005, "energy drift {e}");
}

/// The control removes the odd-even mode and leaves the gauge alone. The reference for "the
/// run without control" is a 30x weaker control (alpha = 0.03, which leaves the Cu alternation
/// at the 5-10 % of an uncontrolled run): with alpha = 0 exactly the mode grows without bound,
/// and the one-sided stencil of the particles at the bonded Cu/PMMA interface (which, unlike
/// the bulk stencil, does see the mode) then pulls the gauge plateau 1 % down and makes it
/// wobble. Across alpha = 0.03 ... 3 the plateau moves by 0.1 %.
#[test]
fn odd_even_mode_is_suppressed_without_moving_the_plateau() {
    let r = canonical();
    assert!(r.odd_even_cu < 0.02, "Cu alternation {} dx", r.odd_even_cu);
    assert!(
        r.odd_even_pmma < 0.02,
        "PMMA alternation {} dx",
        r.odd_even_pmma
    );
    let off = run(&["numerics.hourglass=0.0"]);
    assert!(
        off.odd_even_cu > 0.05,
        "without control the mode should be visible: {}",
        off.odd_even_cu
    );
    let weak = run(&["numerics.hourglass=0.03"]);
    assert!(
        weak.odd_even_cu > 0.05,
        "alpha = 0.03 leaves {} dx",
        weak.odd_even_cu
    );
    let (on, weak) = (r.gauge.features(), weak.gauge.features());
    within("plateau, alpha 1 vs 0.03", on.plateau, weak.plateau, 0.01);
    within(
        "release onset, alpha 1 vs 0.03",
        on.release_us,
        weak.release_us,
        0.01,
    );
}

#[test]
fn no_stress_halving_at_the_contact_face() {
    let r = canonical();
    for s in r.contact_face_stress {
        within("face particle stress [Pa]", s, r.contact_bulk_stress, 0.03);
    }
}

/// RMS difference of two gauge traces over 0-5 us (the second interpolated onto the first's
/// times) [GPa].
fn rms(a: &Trace, b: &Trace) -> f64 {
    let mut sum = 0.0;
    let mut n = 0;
    let mut k = 0;
    for (t, va) in a.t.iter().zip(&a.gpa) {
        if *t > 5e-6 {
            break;
        }
        while k + 1 < b.t.len() && b.t[k + 1] < *t {
            k += 1;
        }
        if k + 1 >= b.t.len() {
            break;
        }
        let w = (t - b.t[k]) / (b.t[k + 1] - b.t[k]);
        let vb = (1.0 - w) * b.gpa[k] + w * b.gpa[k + 1];
        sum += (va - vb).powi(2);
        n += 1;
    }
    (sum / n.max(1) as f64).sqrt()
}

/// docs/validation.md section 2, convergence: halving dx (h/dx fixed) brings the gauge trace
/// closer, RMS(10 um vs 5 um) < RMS(20 um vs 10 um).
#[test]
fn gauge_trace_converges_as_dx_is_halved() {
    let coarse = run(&["discretisation.spacing=2e-5"]);
    let fine = run(&["discretisation.spacing=5e-6"]);
    let mid = &canonical().gauge;
    let (d1, d2) = (rms(&coarse.gauge, mid), rms(mid, &fine.gauge));
    eprintln!("RMS 20 vs 10 um: {d1:.4} GPa; 10 vs 5 um: {d2:.4} GPa");
    assert!(d2 < d1, "not converging: {d1} then {d2} GPa");
}
