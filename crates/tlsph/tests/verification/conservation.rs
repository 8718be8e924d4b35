//! T7: conservation of momentum (pair antisymmetry) and of total energy, D = 1, 2, 3.

use crate::support::{copper_elastic, Rng};
use tlsph::dim::Vector;
use tlsph::{BodySetup, Numerics, Setup, Simulation};

/// What one conservation run measured.
struct Run {
    /// Largest `|sum_i m_i a_i| / sum_i |m_i a_i|` over the steps.
    force_sum: f64,
    /// Largest `|P - P_0| / sum_i m_i |v_i|_0` over the steps.
    momentum: f64,
    /// `|E_N - E_0| / E_0`, with `E = kinetic + internal`.
    energy_drift: f64,
    /// Largest `|E_n - E_0| / E_0` over the steps.
    energy_max: f64,
    /// Largest viscous pressure seen [Pa].
    q_max: f64,
    /// Kinetic energy left at the end, relative to the start.
    kinetic_left: f64,
}

/// A free elastic Cu block with random velocities (+-1 m/s per component), run for `steps`
/// stable steps.
fn run<const D: usize>(numerics: Numerics, steps: usize, seed: u64) -> Run {
    let n = match D {
        1 => 100,
        2 => 14,
        _ => 7,
    };
    let dx = 1.0e-5;
    let half = 0.5 * n as f64 * dx;
    let mut sim = Simulation::new(Setup::<D> {
        spacing: dx,
        materials: vec![copper_elastic()],
        material_names: vec!["cu".into()],
        bodies: vec![BodySetup {
            name: "block".into(),
            material: 0,
            lo: Vector::<D>::repeat(-half),
            hi: Vector::<D>::repeat(half),
            velocity: Vector::<D>::zeros(),
        }],
        interfaces: vec![],
        numerics,
    })
    .unwrap();
    let mut rng = Rng::new(seed);
    for v in sim.particles.motion.v.iter_mut() {
        *v = rng.vector::<D>(1.0);
    }
    let energy = |s: &Simulation<D>| s.kinetic_energy() + s.internal_energy();
    let e0 = energy(&sim);
    let k0 = sim.kinetic_energy();
    let p0 = sim.momentum();
    let m = &sim.particles.reference.mass;
    let scale_p: f64 = (0..sim.len())
        .map(|i| m[i] * sim.particles.motion.v[i].norm())
        .sum();
    let mut out = Run {
        force_sum: 0.0,
        momentum: 0.0,
        energy_drift: 0.0,
        energy_max: 0.0,
        q_max: 0.0,
        kinetic_left: 0.0,
    };
    for _ in 0..steps {
        sim.step().unwrap();
        let p = &sim.particles;
        let (mut sum, mut abs) = (Vector::<D>::zeros(), 0.0);
        for i in 0..sim.len() {
            let f = p.motion.acc[i] * p.reference.mass[i];
            sum += f;
            abs += f.norm();
        }
        out.force_sum = out.force_sum.max(sum.norm() / abs);
        out.momentum = out.momentum.max((sim.momentum() - p0).norm() / scale_p);
        out.energy_max = out.energy_max.max((energy(&sim) - e0).abs() / e0);
        let q = p.thermo.viscous_pressure.iter().fold(0.0f64, |a, b| a.max(*b));
        out.q_max = out.q_max.max(q);
    }
    out.energy_drift = (energy(&sim) - e0).abs() / e0;
    out.kinetic_left = sim.kinetic_energy() / k0;
    out
}

/// T7 for one dimension: the pair forces sum to zero to round-off at every step
/// (`|sum f| <= 1e-12 sum |f|`, and momentum kept to 1e-12), and the total energy
/// (kinetic + internal) drifts by less than 1e-4 of the initial energy over 1000 steps, both
/// with the bulk viscosity off and on (its work is heat inside the energy equation, so it is
/// conserved in the same way). Hourglass control on (its power goes to heat).
fn conservation<const D: usize>() {
    let off = Numerics {
        viscosity_linear: 0.0,
        viscosity_quadratic: 0.0,
        ..Numerics::default()
    };
    for (name, numerics) in [("AV off", off), ("AV on", Numerics::default())] {
        let r = run::<D>(numerics, 1000, 7 + D as u64);
        eprintln!(
            "T7 D={D} {name}: max |sum f|/sum|f| = {:.2e}, momentum {:.2e}, energy drift {:.2e} \
             (max {:.2e}), q_max = {:.3e} Pa, kinetic left {:.3}",
            r.force_sum, r.momentum, r.energy_drift, r.energy_max, r.q_max, r.kinetic_left
        );
        assert!(r.force_sum < 1e-12, "T7 D={D} {name}: sum of forces {:e}", r.force_sum);
        assert!(r.momentum < 1e-12, "T7 D={D} {name}: momentum change {:e}", r.momentum);
        assert!(r.energy_drift < 1e-4, "T7 D={D} {name}: energy drift {:e}", r.energy_drift);
        if name == "AV on" {
            assert!(r.q_max > 0.0, "the bulk viscosity never acted: the test is void");
        }
    }
}

/// T7 in 1D (see [`conservation`]).
#[test]
fn conservation_1d() {
    conservation::<1>();
}

/// T7 in 2D (see [`conservation`]).
#[test]
fn conservation_2d() {
    conservation::<2>();
}

/// T7 in 3D (see [`conservation`]).
#[test]
fn conservation_3d() {
    conservation::<3>();
}
