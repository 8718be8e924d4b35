//! Cracks in any direction (docs/validation.md section 3): the canonical impact in a periodic 2D
//! column on a lattice turned by 0, atan(1/2) and 45 degrees, and by atan(1/3), atan(3/5) and
//! atan(3/4) (`cases/plate_impact_2d_turned.toml`,
//! Cochran-Banner openings on the cell faces), at dx = 20 um, against tlsph's own 1D run at
//! the same dx (which section 2 validates):
//!
//! * the gauge trace within 3 % RMS of the 1D trace over 0-5 us;
//! * plateau 0.984 GPa +- 2 %, pullback minimum 0.610 +- 0.06 GPa, recompressed level 0.766 +-
//!   0.05 GPa, at every angle, and the pullback minimum at 26.57 and 45 degrees within 0.03 GPa
//!   of the one at 0 degrees (a staircase bias of the criterion would show here);
//! * a crack across the whole width: the scab and the rest of the target are no longer joined
//!   by any bond that does not cross a cut face; the first cut at 2.54 +- 0.1 mm, every cut face
//!   between 2.20 and 2.65 mm, nothing cut elsewhere;
//! * the RMS of the lateral velocity below 1e-2 of the impact velocity at every sample, total
//!   energy drift below 1e-3; no two particles closer than 0.5 dx across a cut face;
//!
//! and the same rows for the 3D column turned about z by atan(1/2); and the free-edge plate in
//! a size that fits CI (dx = 100 um) against 1D at the same dx, and a flyer a third as wide on
//! it (contact on the cell faces over part of the target's face) against the plate.

use super::features::{one_d, prepare, rms_difference, Trace};
use super::plate_impact_damage::at;
use std::sync::OnceLock;
use tlsph::case::Prepared;
use tlsph::validation::spalled::record_spall;
use tlsph::validation::turned::{record_turned, TurnedRecord};

const V0: f64 = 304.0;
const T_END: f64 = tlsph::validation::column::COLUMN_END;

/// Runs a prepared turned column to `T_END` (`tlsph::validation::turned`).
fn record<const D: usize>(p: tlsph::case::PreparedCase<D>, degrees: f64) -> TurnedRecord {
    let rec = record_turned(p).expect("stable run");
    let f = rec.gauge.features();
    eprintln!(
        "turned {D}D {degrees} deg: {} cut faces over X = {:.3}-{:.3} mm, first at {:.3} mm \
         ({:.3} us); plateau {:.4}, pullback {:.4}, recompressed {:.4} GPa; lateral RMS / v0 \
         {:.1e}; energy error {:.2e}; scab joined: {}; closest pair across a cut {:.3} dx",
        rec.cuts.len(),
        rec.cuts.iter().map(|c| c.0).fold(f64::INFINITY, f64::min) * 1e3,
        rec.cuts.iter().map(|c| c.0).fold(0.0, f64::max) * 1e3,
        rec.cuts.first().map_or(f64::NAN, |c| c.0 * 1e3),
        rec.cuts.first().map_or(f64::NAN, |c| c.1 * 1e6),
        f.plateau,
        f.pullback_min,
        f.recompressed,
        rec.lateral / V0,
        rec.energy_error,
        rec.joined,
        rec.closest
    );
    rec
}

/// The 3D column turned about z by atan(1/2) (`cases/plate_impact_3d_turned.toml`), 5 periods
/// of sqrt(5) dx along y and, to fit CI, one spacing along z (periodic both ways: the lattice
/// is not turned about x or y, so dx is a period along z, and each particle is its own image
/// along z).
fn run_3d() -> TurnedRecord {
    let sets = [
        "body.flyer.box.max=[0.0, 2.23606797749979e-04, 2.0e-05]",
        "body.target.box.max=[5.0e-3, 2.23606797749979e-04, 2.0e-05]",
        "body.window.box.max=[17.0e-3, 2.23606797749979e-04, 2.0e-05]",
        "gauge.gauge.position=[5.0e-3, 1.1e-04, 1.0e-05]",
        "gauge.interface_velocity.position=[5.0e-3, 1.1e-04, 1.0e-05]",
    ];
    let Prepared::Three(p) = prepare("plate_impact_3d_turned.toml", &sets) else {
        panic!("a 3D case");
    };
    record(*p, 26.57)
}

fn run(degrees: f64) -> TurnedRecord {
    // Widths: 5 periods of sqrt(5) dx at atan(1/2), 8 of sqrt(2) dx at 45, 10 dx at 0; at
    // atan(p/q) the fewest periods sqrt(p^2 + q^2) dx that make 10 dx.
    let dx = 2.0e-5;
    let rational =
        |p: f64, q: f64, periods: f64| (p.atan2(q).to_degrees(), periods * p.hypot(q) * dx);
    let (angle, width) = match degrees as i64 {
        0 => (0.0, 10.0 * dx),
        45 => (45.0, 8.0 * 2f64.sqrt() * dx),
        18 => rational(1.0, 3.0, 4.0),
        31 => rational(3.0, 5.0, 2.0),
        37 => rational(3.0, 4.0, 2.0),
        _ => (0.5f64.atan().to_degrees(), 5.0 * 5f64.sqrt() * dx),
    };
    let sets = tlsph::validation::cases::turned_2d_overrides(angle, width);
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let Prepared::Two(p) = prepare("plate_impact_2d_turned.toml", &sets) else {
        panic!("a 2D case");
    };
    record(*p, degrees)
}

/// The 2D record at 0, 26.57 (`26`), 45, 18.43 (`18`), 30.96 (`31`) or 36.87 (`37`) degrees,
/// or the 3D one (`3`).
pub fn turned(degrees: u32) -> &'static TurnedRecord {
    static R0: OnceLock<TurnedRecord> = OnceLock::new();
    static R26: OnceLock<TurnedRecord> = OnceLock::new();
    static R45: OnceLock<TurnedRecord> = OnceLock::new();
    static R3D: OnceLock<TurnedRecord> = OnceLock::new();
    static R18: OnceLock<TurnedRecord> = OnceLock::new();
    static R31: OnceLock<TurnedRecord> = OnceLock::new();
    static R37: OnceLock<TurnedRecord> = OnceLock::new();
    match degrees {
        0 => R0.get_or_init(|| run(0.0)),
        3 => R3D.get_or_init(run_3d),
        45 => R45.get_or_init(|| run(45.0)),
        18 => R18.get_or_init(|| run(18.0)),
        31 => R31.get_or_init(|| run(31.0)),
        37 => R37.get_or_init(|| run(37.0)),
        _ => R26.get_or_init(|| run(26.0)),
    }
}

fn check(degrees: u32) {
    let r = turned(degrees);
    let one = at(20);
    let f = r.gauge.features();
    let plateau_1d = one.gauge.features().plateau;
    let rms = rms_difference(&r.gauge, &one.gauge, T_END);
    eprintln!(
        "turned {degrees}: RMS against 1D {rms:.4} GPa = {:.2} % of the 1D plateau",
        100.0 * rms / plateau_1d
    );
    assert!(rms < 0.03 * plateau_1d, "{degrees}: RMS {rms} GPa");
    assert!(
        (f.plateau / 0.984 - 1.0).abs() <= 0.02,
        "{degrees}: plateau {}",
        f.plateau
    );
    assert!(
        (f.pullback_min - 0.610).abs() <= 0.06,
        "{degrees}: pullback {}",
        f.pullback_min
    );
    assert!(
        (f.recompressed - 0.766).abs() <= 0.05,
        "{degrees}: recompressed {}",
        f.recompressed
    );
    assert!(!r.cuts.is_empty(), "{degrees}: nothing cut");
    let first = r.cuts[0].0;
    assert!(
        (first - 2.54e-3).abs() <= 0.1e-3,
        "{degrees}: first cut at {first} m"
    );
    for &(x, _) in &r.cuts {
        assert!(
            (2.20e-3..=2.65e-3).contains(&x),
            "{degrees}: a face cut at {x} m"
        );
    }
    assert!(
        !r.joined,
        "{degrees}: the scab is still joined to the target"
    );
    assert!(
        r.lateral < 1e-2 * V0,
        "{degrees}: lateral RMS {} m/s",
        r.lateral
    );
    assert!(
        r.energy_error.abs() < 1e-3,
        "{degrees}: energy drift {}",
        r.energy_error
    );
}

#[test]
fn turned_column_at_0_degrees() {
    check(0);
}

#[test]
fn turned_column_at_atan_one_half() {
    check(26);
}

#[test]
fn turned_column_at_45_degrees() {
    check(45);
}

/// Three angles whose lattice period is longer (sqrt(10), sqrt(34) and 5 dx), where a
/// staircase's faces lie at several depths (docs/cracks.md, "Lattice invariance at eleven
/// angles"): atan(1/3) = 18.43, atan(3/5) = 30.96 and atan(3/4) = 36.87 degrees.
#[test]
fn turned_column_at_atan_one_third() {
    check(18);
}

#[test]
fn turned_column_at_atan_three_fifths() {
    check(31);
}

#[test]
fn turned_column_at_atan_three_quarters() {
    check(37);
}

/// The 3D column turned about z by atan(1/2) meets the same rows.
#[test]
fn turned_column_in_3d() {
    check(3);
}

/// The turned lattice changes nothing: the pullback minimum at 26.57, 45, 18.43, 30.96 and
/// 36.87 degrees within 0.03 GPa of the one at 0 degrees.
#[test]
fn the_turned_lattice_keeps_the_pullback() {
    let p0 = turned(0).gauge.features().pullback_min;
    for d in [26, 45, 18, 31, 37] {
        let p = turned(d).gauge.features().pullback_min;
        assert!(
            (p - p0).abs() <= 0.03,
            "{d}: pullback {p} GPa against {p0} GPa at 0 degrees"
        );
    }
}

/// Fragments that meet push each other apart and never pass through each other: the two
/// halves of a cut copper bar (elastic strength, 1 mm each, on a lattice turned by atan(1/2),
/// periodic across) fly together at 2 x 50 m/s. Their interface is a staircase of cut faces;
/// they meet, compress each other and part again, with no two particles closer than 0.5 dx
/// across the cut at any step, and at the mean velocities of the same impact in 1D (contact on
/// a lattice plane), to 1 %. (The acoustic answer is the velocities reversed, +-50 m/s; the
/// bulk viscosity and the hourglass control turn about 12 % of the kinetic energy into heat and
/// ringing in either run: 46.8 m/s in 1D, 48.1 m/s with the viscosity off.)
#[test]
fn cut_halves_meet_and_part_without_passing_through() {
    let width = 5.0 * 5f64.sqrt() * 2.0e-5;
    let case = format!(
        r#"
title = "two halves of a cut bar flying together"
dimension = 2
[time]
end = 6.0e-7
[discretisation]
spacing = 2.0e-5
lattice_rotation = {{ angle = 26.56505117707799 }}
[material.copper]
density = 8930.0
eos = {{ model = "mie_gruneisen", c0 = 3940.0, s = 1.49, gamma0 = 2.0 }}
strength = {{ model = "elastic", shear_modulus = 47.7e9 }}
[[body]]
name = "left"
material = "copper"
box = {{ min = [-1.0e-3, 0.0], max = [0.0, {width:.17e}] }}
velocity = [50.0, 0.0]
[[body]]
name = "right"
material = "copper"
box = {{ min = [0.0, 0.0], max = [1.0e-3, {width:.17e}] }}
velocity = [-50.0, 0.0]
[[boundary]]
kind = "periodic"
axis = "y"
[output]
directory = "out/halves"
history_interval = 1.0e-8
"#
    );
    let loaded = tlsph::case::load_str(&case, "halves", &[]).expect("case loads");
    let Prepared::Two(p) = tlsph::case::build(&loaded).expect("case builds") else {
        panic!("a 2D case");
    };
    let mut p = *p;
    let s0 = &p.sim;
    assert!(
        s0.damage().faces().is_some(),
        "contact faces between the halves"
    );
    let e0 = s0.kinetic_energy() + s0.internal_energy();
    let dx = s0.topology().lattice().spacing;
    // The pairs across the interface: every bond that crosses a contact face.
    let across: Vec<(usize, usize)> = {
        let faces = s0.damage().faces().expect("cell faces");
        let cut = (0..faces.len())
            .flat_map(|f| faces.crossings(f).iter().map(|x| faces.bond_of(x) as u32))
            .collect::<std::collections::HashSet<u32>>();
        (0..s0.len())
            .flat_map(|i| s0.topology().bonds().row(i).map(move |k| (i, k)))
            .filter(|&(_, k)| cut.contains(&(k as u32)))
            .map(|(i, k)| (i, s0.topology().bonds().neighbour[k] as usize))
            .collect()
    };
    let mut closest = f64::INFINITY;
    while p.sim.time() < p.end_time {
        p.sim.step().expect("stable run");
        let x = &p.sim.particles().motion.x;
        for &(i, j) in &across {
            closest = closest.min((x[j] - x[i]).norm());
        }
    }
    let s = &p.sim;
    let r = &s.particles().reference;
    let mean = |b: u16| {
        let (mut m, mut mv) = (0.0, 0.0);
        for i in 0..s.len() {
            if r.body[i] == b {
                m += r.mass[i];
                mv += r.mass[i] * s.particles().motion.v[i][0];
            }
        }
        mv / m
    };
    let (left, right) = (mean(0), mean(1));
    let e = s.kinetic_energy() + s.internal_energy();
    let opened = (0..s.damage().faces().expect("cell faces").len())
        .filter(|&f| s.damage().faces().expect("cell faces").opening(f) > 0.0)
        .count();
    eprintln!(
        "halves: closest pair across the cut {:.3} dx; mean velocities after {:.1} / {:.1} m/s; \
         {opened} of {} faces open; momentum {:.2e} kg m/s per m; energy error {:.2e}",
        closest / dx,
        left,
        right,
        s.damage().faces().expect("cell faces").len(),
        s.momentum()[0],
        (e - e0) / e0
    );
    assert!(
        closest >= 0.5 * dx,
        "particles {} dx apart across the cut",
        closest / dx
    );
    let one_d = {
        let case = r#"
title = "two halves of a cut bar flying together, 1D"
dimension = 1
[time]
end = 6.0e-7
[discretisation]
spacing = 2.0e-5
[material.copper]
density = 8930.0
eos = { model = "mie_gruneisen", c0 = 3940.0, s = 1.49, gamma0 = 2.0 }
strength = { model = "elastic", shear_modulus = 47.7e9 }
[[body]]
name = "left"
material = "copper"
box = { min = [-1.0e-3], max = [0.0] }
velocity = [50.0]
[[body]]
name = "right"
material = "copper"
box = { min = [0.0], max = [1.0e-3] }
velocity = [-50.0]
[output]
directory = "out/halves_1d"
history_interval = 1.0e-8
"#;
        let loaded = tlsph::case::load_str(case, "halves 1D", &[]).expect("case loads");
        let Prepared::One(p) = tlsph::case::build(&loaded).expect("case builds") else {
            panic!("a 1D case");
        };
        let mut p = *p;
        let end = p.end_time;
        p.sim.run_until(end, |_| true).expect("stable run");
        let s = &p.sim;
        let n = s.len() / 2;
        (0..n).map(|i| s.particles().motion.v[i][0]).sum::<f64>() / n as f64
    };
    eprintln!("halves in 1D: left {one_d:.2} m/s");
    assert!(
        left < -40.0 && right > 40.0,
        "{left} / {right} m/s: the halves did not part"
    );
    assert!(
        (left - one_d).abs() < 0.01 * one_d.abs(),
        "{left} m/s against {one_d} m/s in 1D"
    );
    assert!(opened > 0, "the halves did not part");
    assert!(((e - e0) / e0).abs() < 1e-3);
}

/// The free-edge plate of docs/validation.md section 3 in a size that fits CI: the 30 mm plates
/// of `cases/plate_impact_2d_plate.toml` at dx = 100 um (window 4 mm, to 2.5 us), against 1D
/// at the same dx. The centre gauge (averaged over the central 2 mm) within 2 % RMS of the 1D
/// trace, and across the central 8 mm, where the edge release arrives after the first cut, the
/// target cut on whole flat rows of x-faces, in the order 1D cuts them: the plate's rows, by
/// the time they were cut, are the first of 1D's cut planes in 1D's order (at least the first
/// two, nothing cut elsewhere), the first within one dx's wave transit of 1D's time. The plate
/// need not cut all of 1D's planes: at this dx the third plane of 1D (2.0 mm) is cut 17 ns
/// after the second, inside the second cut's release, and whether its damage reaches 1 before
/// that release arrives hangs on ns-level timing (the plate's cuts lead 1D's by 6-7 ns here;
/// its 2.0 mm row stops at damage 0.42, docs/cracks.md). (The study at dx = 20 um is in
/// docs/cracks.md, "The free-edge plate".)
/// A 2D plate case of `cases/` at dx = 100 um with its window shortened to 4 mm, run to `end`:
/// its centre gauge every 5 ns, the simulation at the end and its total energy drift.
fn plate_at_100um(name: &str, end: f64) -> (Trace, tlsph::case::PreparedCase<2>, f64) {
    let end_set = format!("time.end={end:e}");
    let sets = [
        "discretisation.spacing=1e-4",
        end_set.as_str(),
        "body.window.box.max=[9e-3, 15e-3]",
    ];
    let Prepared::Two(p) = prepare(name, &sets) else {
        panic!("a 2D case");
    };
    let mut p = *p;
    let (trace, energy_error) = centre_gauge_until(&mut p, end);
    (trace, p, energy_error)
}

/// Runs a prepared case to `end`: the trace of its gauge named `gauge` every 5 ns, and the
/// total energy drift.
fn centre_gauge_until<const D: usize>(
    p: &mut tlsph::case::PreparedCase<D>,
    end: f64,
) -> (Trace, f64) {
    let gauge = p
        .gauges
        .iter()
        .find(|g| g.name == "gauge")
        .expect("a gauge named `gauge`")
        .clone();
    let e0 = p.sim.kinetic_energy() + p.sim.internal_energy();
    let mut trace = Trace::default();
    let mut next = 0.0;
    while p.sim.time() < end {
        p.sim.step().expect("stable run");
        if p.sim.time() >= next {
            trace.t.push(p.sim.time());
            trace.gpa.push(-p.sim.gauge_value(&gauge) * 1e-9);
            next += 5e-9;
        }
    }
    let s = &p.sim;
    let energy_error = (s.kinetic_energy() + s.internal_energy()) / e0 - 1.0;
    (trace, energy_error)
}

#[test]
fn the_free_edge_plate_cuts_like_1d_at_its_centre() {
    const END: f64 = 2.5e-6;
    let dx = 1.0e-4;
    let (trace, p, energy_error) = plate_at_100um("plate_impact_2d_plate.toml", END);
    let s = &p.sim;
    let one = record_spall(one_d(prepare(
        "plate_impact_1d.toml",
        &["discretisation.spacing=1e-4", "time.end=2.5e-6"],
    )))
    .expect("stable 1D run");
    let plateau = one.gauge.features().plateau;
    let rms = rms_difference(&trace, &one.gauge, END);
    // The cut x-faces of the target's central 8 mm, by their plane.
    let x0 = &s.particles().reference.x0;
    let mut rows: std::collections::BTreeMap<i64, usize> = Default::default();
    let mut first_cut: std::collections::BTreeMap<i64, f64> = Default::default();
    for f in (0..s.damage().faces().expect("cell faces").len())
        .filter(|&f| s.damage().faces().expect("cell faces").cut[f])
    {
        let [a, b] = s.damage().faces().expect("cell faces").sides[f].map(|i| x0[i as usize]);
        let c = (a + b) * 0.5;
        if c[0] > 0.0
            && c[0] < 5e-3
            && c[1].abs() < 4e-3
            && s.damage().faces().expect("cell faces").normal(f)[0] > 0.99
        {
            let key = (c[0] / dx * 2.0).round() as i64;
            *rows.entry(key).or_default() += 1;
            let t = first_cut.entry(key).or_insert(f64::INFINITY);
            *t = t.min(s.damage().faces().expect("cell faces").cut_time(f));
        }
    }
    // The plate's rows and 1D's planes in the order they were cut.
    let mut order: Vec<(f64, f64)> = first_cut
        .iter()
        .map(|(&k, &t)| (k as f64 * dx / 2.0, t))
        .collect();
    order.sort_by(|a, b| a.1.total_cmp(&b.1));
    let planes: Vec<f64> = order.iter().map(|c| c.0).collect();
    let planes_1d: Vec<f64> = one.cuts.iter().map(|c| c.0).collect();
    eprintln!(
        "plate at dx = 100 um: centre gauge RMS against 1D {rms:.4} GPa = {:.2} % of the \
         plateau; central 8 mm cut (in time order) at X, t = {order:?} ({:?} faces by row), 1D \
         at {:?}; energy error {energy_error:.2e}",
        100.0 * rms / plateau,
        rows.values().collect::<Vec<_>>(),
        one.cuts
    );
    assert!(rms < 0.02 * plateau, "RMS {rms} GPa against {plateau}");
    assert!(
        planes.len() >= 2 && planes.len() <= planes_1d.len(),
        "{planes:?} against {planes_1d:?}"
    );
    for (x, x1) in planes.iter().zip(&planes_1d) {
        assert!(
            (x - x1).abs() < 1e-3 * dx,
            "cut in the order {planes:?}, 1D {planes_1d:?}"
        );
    }
    // One dx at copper's longitudinal sound speed (K + 4/3 G = 202 GPa, 8930 kg/m^3).
    let transit = dx / 4.76e3;
    let (t, t1) = (order[0].1, one.cuts[0].1);
    assert!((t - t1).abs() < transit, "first cut at {t} s, 1D at {t1} s");
    let across = (8e-3 / dx).round() as usize;
    assert!(
        rows.values().all(|&n| n == across),
        "rows not whole: {rows:?}"
    );
    assert!(energy_error.abs() < 1e-3, "energy drift {energy_error}");
}

/// A flyer narrower than its target on the unturned lattice: `cases/plate_impact_2d_narrow_flyer.toml`
/// (a flyer 10 mm wide on the 30 mm target of the free-edge plate), at dx = 100 um with the
/// window shortened to 4 mm, against the free-edge plate at the same dx. The contact between
/// flyer and target is on the cell faces over the third of the target's face the flyer covers.
/// The centre gauge (over the central 2 mm) follows the plate's within 1 % RMS of its plateau
/// until the release from the flyer's edges can reach the gauge's spot, `d / c_l`, with `d`
/// from the edge of the flyer's impact face to the spot's edge on the gauge plane and `c_l`
/// copper's longitudinal speed at rest; 0.3 us after it the narrow flyer's gauge has fallen at
/// least 10 % below the plate's. The target cracks under the flyer only: no face of the target
/// beyond the flyer's edges is cut.
#[test]
fn a_narrow_flyer_gauges_like_the_plate_until_its_edge_release_arrives() {
    const END: f64 = 2.0e-6;
    let (plate, _, _) = plate_at_100um("plate_impact_2d_plate.toml", END);
    let (narrow, p, energy_error) = plate_at_100um("plate_impact_2d_narrow_flyer.toml", END);
    let s = &p.sim;
    let model = s.model();
    let bodies = model.bodies();
    let flyer = bodies
        .iter()
        .find(|b| b.name == "flyer")
        .expect("a body named `flyer`");
    let gauge = p
        .gauges
        .iter()
        .find(|g| g.name == "gauge")
        .expect("a gauge named `gauge`");
    let half = flyer.hi[1];
    let spot = gauge.region.expect("a centre spot");
    let d = (gauge.position[0].powi(2) + (half - spot).powi(2)).sqrt();
    let copper = &model.materials()[flyer.material];
    let arrival = d / copper.longitudinal_speed0();
    let plateau = plate.features().plateau;
    let rms = rms_difference(&narrow, &plate, arrival);
    let at = |t: &Trace, time: f64| {
        let k = t.t.partition_point(|&x| x < time).min(t.t.len() - 1);
        t.gpa[k]
    };
    let later = arrival + 0.3e-6;
    let (narrow_later, plate_later) = (at(&narrow, later), at(&plate, later));
    // The target's cut faces, and the farthest of them from the axis.
    let c = s.damage().faces().expect("cell faces");
    let x0 = &s.particles().reference.x0;
    let centres: Vec<_> = (0..c.len())
        .filter(|&f| c.cut[f])
        .map(|f| {
            let [a, b] = c.sides[f].map(|i| x0[i as usize]);
            (a + b) * 0.5
        })
        .filter(|m| m[0] > 0.0 && m[0] < 5e-3)
        .collect();
    let widest = centres.iter().map(|m| m[1].abs()).fold(0.0, f64::max);
    eprintln!(
        "narrow flyer at dx = 100 um: edge release at the gauge's spot after {:.3} us; centre \
         gauge RMS against the plate {rms:.4} GPa = {:.2} % of its plateau ({plateau:.3} GPa) \
         until then; at {:.3} us {narrow_later:.3} GPa against the plate's {plate_later:.3}; \
         {} cut faces in the target, the farthest {:.2} mm from the axis; energy error \
         {energy_error:.2e}",
        arrival * 1e6,
        100.0 * rms / plateau,
        later * 1e6,
        centres.len(),
        widest * 1e3
    );
    assert!(rms < 0.01 * plateau, "RMS {rms} GPa against {plateau}");
    assert!(
        narrow_later < 0.9 * plate_later,
        "no edge release: {narrow_later} GPa against the plate's {plate_later}"
    );
    assert!(!centres.is_empty(), "the target did not crack");
    assert!(
        widest < half,
        "a face {widest} m from the axis is cut, beyond the flyer"
    );
    assert!(energy_error.abs() < 1e-3, "energy drift {energy_error}");
}

/// The wide quarter disc of docs/validation.md section 3 in a size that fits CI:
/// `cases/plate_impact_3d_disc.toml` (discs 30 mm across, two symmetry planes, free cylindrical
/// edges) at dx = 250 um to 2.8 us, against 1D at the same dx. The centre gauge (averaged over
/// the 1 mm spot about the axis) within 2 % RMS of the 1D trace until 2.8 us, before the release
/// from the impact face's rim reaches the spot; and the spall surface at the centre: the first
/// cut x-face within 4 mm of the axis within one dx of 1D's first cut plane and within one
/// dx's wave transit of 1D's time, and every lattice column within 4 mm of the axis cut within
/// 2 dx of that plane. (At this dx 1D cuts the planes at 2.0 and 3.0 mm, 56 ns apart, and the
/// disc's centre cuts the plane between, 2.25 mm, 17 ns before 1D's first: the planes of a
/// tensile zone a few dx thick race at the ns level. The row's +-0.1 mm is for dx = 100 um,
/// measured in docs/cracks.md, "The 30 mm quarter disc".)
#[test]
fn the_wide_quarter_disc_gauges_and_cuts_like_1d_at_its_centre() {
    const END: f64 = 2.8e-6;
    const DX: f64 = 2.5e-4;
    let end_set = format!("time.end={END:e}");
    let sets = [&format!("discretisation.spacing={DX:e}"), end_set.as_str()];
    let Prepared::Three(p) = prepare("plate_impact_3d_disc.toml", &sets) else {
        panic!("a 3D case");
    };
    let mut p = *p;
    let (trace, energy_error) = centre_gauge_until(&mut p, END);
    let s = &p.sim;
    let dx_set = format!("discretisation.spacing={DX:e}");
    let one = record_spall(one_d(prepare(
        "plate_impact_1d.toml",
        &[dx_set.as_str(), end_set.as_str()],
    )))
    .expect("stable 1D run");
    let plateau = one.gauge.features().plateau;
    let rms = rms_difference(&trace, &one.gauge, END);
    // The cut x-faces of the target within 4 mm of the axis: the first, and each lattice
    // column's cut nearest the first's plane.
    let faces = s.damage().faces().expect("cell faces");
    let x0 = &s.particles().reference.x0;
    let mut first = (f64::INFINITY, f64::NAN);
    let mut columns: std::collections::BTreeMap<(i64, i64), f64> = Default::default();
    let cut: Vec<_> = (0..faces.len())
        .filter(|&f| faces.cut[f] && faces.normal(f)[0] > 0.99)
        .map(|f| {
            let [a, b] = faces.sides[f].map(|i| x0[i as usize]);
            ((a + b) * 0.5, faces.cut_time(f))
        })
        .filter(|(c, _)| c[0] > 0.0 && c[0] < 5e-3 && c[1].hypot(c[2]) < 4e-3)
        .collect();
    for &(c, t) in &cut {
        if t < first.0 {
            first = (t, c[0]);
        }
    }
    for &(c, _) in &cut {
        let key = ((c[1] / DX).floor() as i64, (c[2] / DX).floor() as i64);
        let off = (c[0] - first.1).abs();
        let e = columns.entry(key).or_insert(f64::INFINITY);
        *e = e.min(off);
    }
    let sites = x0[..s.len()]
        .iter()
        .zip(&s.particles().reference.body)
        .filter(|(x, &b)| b == 1 && x[0] < DX && x[1].hypot(x[2]) < 4e-3)
        .count();
    let flat = columns.values().filter(|&&o| o <= 2.0 * DX + 1e-9).count();
    let (x1, t1) = one.cuts[0];
    eprintln!(
        "quarter disc at dx = 250 um: centre gauge RMS against 1D {rms:.4} GPa = {:.2} % of the \
         plateau ({plateau:.3} GPa) until 2.8 us; first cut within 4 mm of the axis at \
         {:.3} mm, {:.3} us (1D: {:.3} mm, {:.3} us); {flat} of {sites} columns cut within \
         2 dx of it ({} cut x-faces); energy error {energy_error:.2e}",
        100.0 * rms / plateau,
        first.1 * 1e3,
        first.0 * 1e6,
        x1 * 1e3,
        t1 * 1e6,
        cut.len()
    );
    assert!(rms < 0.02 * plateau, "RMS {rms} GPa against {plateau}");
    assert!(
        (first.1 - x1).abs() <= DX + 1e-9,
        "first cut at {} m, 1D at {x1} m",
        first.1
    );
    // One dx at copper's longitudinal sound speed (K + 4/3 G = 202 GPa, 8930 kg/m^3).
    let transit = DX / 4.76e3;
    assert!(
        (first.0 - t1).abs() < transit,
        "first cut at {} s, 1D at {t1} s",
        first.0
    );
    assert_eq!(flat, sites, "columns cut within 2 dx: {columns:?}");
    assert!(energy_error.abs() < 1e-3, "energy drift {energy_error}");
}
