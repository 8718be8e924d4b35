//! The Kalthoff-Winkler test (`cases/kalthoff_winkler.toml`, docs/kalthoff-winkler.md) at its
//! documented dx = 0.5 mm, to 50 us (the crack's first 25 mm): the half model with its notch
//! without contact, its edge between the notches driven at 16.5 m/s. The rows of
//! docs/validation.md section 4 that one spacing can show: the first face is cut at the notch's
//! tip (within 2 dx) between 20 and 30 us, on the side away from the load; the crack runs, and
//! its first 5-25 mm (the fit of `crack_tips.csv`'s summary) lie at 60-72 degrees to the notch;
//! its tip stays below the Rayleigh speed; the energy balance closes against the work of the
//! driven edge to 1e-3 of it.

use super::features::prepare;
use tlsph::case::Prepared;
use tlsph::cracks::Cracks;
use tlsph::output::crack_tips::crack_tips;

#[test]
fn the_crack_kinks_from_the_notch_tip_at_the_experiments_angle() {
    let Prepared::Two(p) = prepare("kalthoff_winkler.toml", &["time.end=50e-6"]) else {
        panic!("expected a 2D case");
    };
    let mut p = *p;
    let dx = 0.5e-3;
    let e0 = p.sim.kinetic_energy() + p.sim.internal_energy();
    p.sim.run_until(p.end_time, |_| true).expect("stable run");
    let work = p.sim.boundary_work();
    let balance = p.sim.kinetic_energy() + p.sim.internal_energy() - e0 - work;
    let c = p.sim.damage().model::<Cracks<2>>().expect("faces");
    let words = c.cut_face_words(&p.sim.particles().reference.x0);
    let notches = c.notches();
    let (_, summary) = crack_tips(
        notches,
        &p.crack_angle_windows,
        &words,
        dx,
        0.5e-6,
        p.end_time,
    );
    let crack = &summary[0];
    let first = crack.first_cut_time.expect("a face is cut");
    let distance = crack.first_cut_distance.expect("a face is cut");
    // The Rayleigh speed of E = 190 GPa, nu = 0.3, rho = 8000 kg/m^3 (Viktorov's
    // approximation c_R = c_s (0.862 + 1.14 nu) / (1 + nu)): 2.80 km/s.
    let (e, nu, rho): (f64, f64, f64) = (190.0e9, 0.3, 8000.0);
    let c_s = (e / (2.0 * (1.0 + nu)) / rho).sqrt();
    let c_r = c_s * (0.862 + 1.14 * nu) / (1.0 + nu);
    eprintln!(
        "Kalthoff-Winkler dx = 0.5 mm to 50 us: work {work:.4e} J/m, balance {:.2e} of it; \
         {} faces, the first cut at {:.2} us, {:.2} mm from the notch tip; length {:.1} mm, \
         tip at ({:.2}, {:.2}) mm, angle {:?} degrees, top speed {:.0} m/s (c_R {c_r:.0} m/s)",
        balance / work,
        crack.faces,
        first * 1e6,
        distance * 1e3,
        crack.length * 1e3,
        crack.tip[0] * 1e3,
        crack.tip[1] * 1e3,
        crack.angle,
        crack.max_speed,
    );
    assert!(work > 0.0);
    assert!(
        (balance / work).abs() < 1e-3,
        "balance {balance:e} J/m of {work:e}"
    );
    assert!(
        distance <= 2.0 * dx,
        "first cut {distance:e} m from the tip"
    );
    assert!(
        (20.0e-6..30.0e-6).contains(&first),
        "first cut at {first:e} s"
    );
    assert!(
        crack.tip[1] > notches[0].tip()[1],
        "the crack runs on the side of the notch away from the load"
    );
    assert!(
        crack.length >= 25.0e-3,
        "the crack ran {:e} m",
        crack.length
    );
    let angle = crack.angle.expect("an angle fitted over 5-25 mm");
    assert!((60.0..=72.0).contains(&angle), "angle {angle} degrees");
    assert!(crack.max_speed < c_r, "top speed {} m/s", crack.max_speed);
}
