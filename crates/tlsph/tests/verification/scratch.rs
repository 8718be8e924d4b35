use crate::support::{copper_elastic, Rng};
use tlsph::dim::Vector;
use tlsph::{BodySetup, Numerics, Setup, Simulation};

fn mk<const D: usize>(n: usize, numerics: Numerics) -> Simulation<D> {
    let dx = 1.0e-5;
    let half = 0.5 * n as f64 * dx;
    Simulation::new(Setup::<D> {
        spacing: dx,
        materials: vec![copper_elastic()],
        material_names: vec!["cu".into()],
        bodies: vec![BodySetup { name: "b".into(), material: 0, lo: Vector::<D>::repeat(-half), hi: Vector::<D>::repeat(half), velocity: Vector::<D>::zeros() }],
        interfaces: vec![],
        numerics,
    }).unwrap()
}

#[test]
fn scratch_energy() {
    for hg in [0.0, 1.0] {
        for smooth in [false, true] {
            let numerics = Numerics { viscosity_linear: 0.0, viscosity_quadratic: 0.0, hourglass: hg, ..Numerics::default() };
            let mut sim = mk::<1>(100, numerics);
            let mut rng = Rng::new(8);
            for i in 0..sim.len() {
                sim.particles.motion.v[i] = if smooth { Vector::<1>::new((i as f64 * 0.1).sin()) } else { rng.vector::<1>(1.0) };
            }
            let e0 = sim.kinetic_energy() + sim.internal_energy();
            let mut line = String::new();
            for s in 0..1000 {
                sim.step().unwrap();
                if s % 100 == 99 || s < 5 {
                    let e = sim.kinetic_energy() + sim.internal_energy();
                    line += &format!(" {}:{:.2e}", s + 1, (e - e0) / e0);
                }
            }
            eprintln!("hg={hg} smooth={smooth}: {line}");
        }
    }
}
