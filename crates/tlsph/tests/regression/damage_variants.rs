//! The canonical 1D plate impact with the seed's literal bond damage (all four neighbour
//! criteria) at dx = 10 um, and with particle failure at dx = 20 um (sigma_s = 1.4 GPa, D_c = 5 um
//! as in `cases/plate_impact_1d.toml`).
//!
//! The literal variant does not reproduce the reference (docs/physics.md 3.6, docs/spall-study.md);
//! what is asserted is that it runs to the end of the case with every criterion (no
//! instability, finite gauge, energy conserved to the 0.5 % of docs/validation.md section 2),
//! that what breaks lies inside the target, and that the rules
//! behave as docs/physics.md 3.6 describes (`second_fails_first` and `either` fragment the target
//! over a wide zone). Particle failure is asserted on its first failure, which for a stress
//! cut-off lies where the release waves first put the target in tension above sigma_s.

use super::features::{one_d, prepare, Trace};
use tlsph::damage::bond::BondDamage;
use tlsph::Gauge;

fn gauge() -> Gauge<1> {
    tlsph::validation::shocked::window_gauge()
}

/// Runs the literal variant with `criterion` at dx = 10 um; returns the gauge trace, the number
/// of removed bonds, the reference X range of their midpoints (m) and the relative energy error.
///
/// Not at 20 um: there the detached particles of `none` and `first_fails_second` pass through
/// each other (the literal law takes the whole force of a failed bond away, compression
/// included), the energy error reaches 24 % (42 % at 25 um), and whether a particle inverts
/// depends on round-off (docs/spall-study.md).
fn literal(criterion: &str) -> (Trace, usize, (f64, f64), f64) {
    let set = format!("material.copper.damage.neighbour_criterion={criterion}");
    let mut p = one_d(prepare(
        "plate_impact_1d_seed_literal.toml",
        &["discretisation.spacing=1e-5", &set],
    ));
    let e0 = p.sim.kinetic_energy() + p.sim.internal_energy();
    let g = gauge();
    let mut trace = Trace::default();
    let mut next = 0.0;
    while p.sim.time() < p.end_time {
        if let Err(e) = p.sim.step() {
            panic!("criterion {criterion}: {e}");
        }
        if p.sim.time() >= next {
            trace.t.push(p.sim.time());
            trace.gpa.push(-p.sim.gauge_value(&g) * 1e-9);
            next += 5e-9;
        }
    }
    let s = &p.sim;
    let bd = s.damage().model::<BondDamage>().expect("bond damage");
    let x0 = &s.particles().reference.x0;
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    let mut removed = 0;
    for e in 0..bd.pair.len() {
        if bd.removed[e] {
            removed += 1;
            let q = bd.pair[e] as usize;
            let mid = 0.5
                * (x0[s.topology().pairs().i[q] as usize][0]
                    + x0[s.topology().pairs().j[q] as usize][0]);
            range = (range.0.min(mid), range.1.max(mid));
        }
    }
    let f = trace.features();
    let energy_error = (s.kinetic_energy() + s.internal_energy() - e0) / e0;
    eprintln!(
        "seed_literal {criterion}: removed {removed} bonds over X = {:.3}..{:.3} mm, cut planes \
         {:?}, pullback min {:.4} GPa at {:.3} us, recompressed {:.4} GPa, energy error {:.2e}",
        range.0 * 1e3,
        range.1 * 1e3,
        s.damage()
            .cut_planes(s.topology())
            .iter()
            .map(|c| (c.1 * 1e6).round() / 1e3)
            .collect::<Vec<_>>(),
        f.pullback_min,
        f.pullback_min_us,
        f.recompressed,
        energy_error
    );
    (trace, removed, range, energy_error)
}

#[test]
fn seed_literal_runs_every_criterion_to_the_end() {
    let mut widths = Vec::new();
    for c in ["none", "first_fails_second", "second_fails_first", "either"] {
        let (trace, removed, (lo, hi), energy_error) = literal(c);
        assert!(
            trace.gpa.iter().all(|v| v.is_finite()),
            "criterion {c}: non-finite gauge"
        );
        assert!(removed > 0, "criterion {c}: nothing broke");
        assert!(
            energy_error.abs() < 5e-3,
            "criterion {c}: energy error {energy_error:e}"
        );
        assert!(
            lo > 0.0 && hi < 5.0e-3,
            "criterion {c}: bonds broke outside the target ({lo:e}..{hi:e} m)"
        );
        widths.push(hi - lo);
    }
    // docs/physics.md 3.6: rule 2 (and `either`) over-cut, fragmenting the target over a wide
    // zone (0.5-0.8 mm in the prototype); here at least 0.2 mm.
    assert!(
        widths[2] > 0.2e-3 && widths[3] > 0.2e-3,
        "damage zones {widths:?} m"
    );
}

#[test]
fn particle_failure_first_fails_at_the_spall_plane() {
    let mut p = one_d(prepare(
        "plate_impact_1d_particle_failure.toml",
        &["discretisation.spacing=2e-5"],
    ));
    let mut first: Option<(f64, f64)> = None;
    while p.sim.time() < p.end_time {
        p.sim.step().expect("stable run");
        let s = &p.sim;
        if first.is_none() {
            first = (0..s.len())
                .find(|&i| s.particles().thermo.state[i].failed)
                .map(|i| (s.particles().reference.x0[i][0], s.time()));
        }
    }
    let (x, t) = first.expect("a particle failed");
    let failed: Vec<f64> = (0..p.sim.len())
        .filter(|&i| p.sim.particles().thermo.state[i].failed)
        .map(|i| p.sim.particles().reference.x0[i][0])
        .collect();
    eprintln!(
        "particle failure: first at X = {:.3} mm, t = {:.3} us; {} failed over X = {:.3}..{:.3} \
         mm",
        x * 1e3,
        t * 1e6,
        failed.len(),
        failed[0] * 1e3,
        failed[failed.len() - 1] * 1e3
    );
    // docs/validation.md section 2: the reference's first damage at X = 2.548 mm, t = 1.81 us;
    // the spall plane at 2.54 +- 0.1 mm.
    assert!(
        (x - 2.54e-3).abs() <= 0.1e-3,
        "first failure at X = {x:e} m"
    );
    assert!(failed.iter().all(|&x| x > 0.0 && x < 5.0e-3));
}
