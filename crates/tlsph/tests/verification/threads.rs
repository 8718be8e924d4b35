//! Thread-count determinism (ARCHITECTURE.md, "Determinism"): row loops write only their own
//! particle, pair loops only their own pair, and reductions do not depend on how the work is split,
//! so a run on 1 thread and on 2 threads gives the same bits.
//!
//! The run: a small 3D column (PMMA backing 3 + Cu flyer 3 + Cu target 12 layers, 5 x 5
//! across between symmetry planes, 450 particles, 138 steps) with a bonded Cu/PMMA interface (one-sided kinematics and
//! the gap control), a contact (flyer/target, on the cell faces) and Cochran-Banner spall planes in the
//! target with a low spall strength, so that the release waves open some of them (damage up to
//! 0.6); every particle's position, velocity, stress and energy, every plane's opening and the
//! total energy are compared bit for bit.
//!
//! The same for cracks on the cell faces of a turned lattice, and for prescribed-velocity
//! boundaries (with their work).

use tlsph::case::{self, Prepared};
use tlsph::Simulation;

const CASE: &str = r#"
title = "thread-count determinism column"
dimension = 3
[time]
end = 1.5e-7
[discretisation]
spacing = 2.0e-5
smoothing_ratio = 1.2
kernel = "cubic_spline"
[material.copper]
density = 8930.0
eos = { model = "mie_gruneisen", c0 = 3940.0, s = 1.49, gamma0 = 2.0 }
strength = { model = "von_mises", shear_modulus = 47.7e9, yield_stress = 0.12e9 }
[material.copper_spall]
density = 8930.0
eos = { model = "mie_gruneisen", c0 = 3940.0, s = 1.49, gamma0 = 2.0 }
strength = { model = "von_mises", shear_modulus = 47.7e9, yield_stress = 0.12e9 }
damage = { model = "cochran_banner", spall_strength = 0.1e9, critical_opening = 2.0e-6, variant = "opening" }
[material.pmma]
density = 1186.0
eos = { model = "mie_gruneisen", c0 = 2598.0, s = 1.516, gamma0 = 0.97 }
strength = { model = "hydrodynamic" }
[[body]]
name = "window"
material = "pmma"
box = { min = [-1.2e-4, 0.0, 0.0], max = [-6.0e-5, 1.0e-4, 1.0e-4] }
velocity = [400.0, 0.0, 0.0]
[[body]]
name = "flyer"
material = "copper"
box = { min = [-6.0e-5, 0.0, 0.0], max = [0.0, 1.0e-4, 1.0e-4] }
velocity = [400.0, 0.0, 0.0]
[[body]]
name = "target"
material = "copper_spall"
box = { min = [0.0, 0.0, 0.0], max = [2.4e-4, 1.0e-4, 1.0e-4] }
[[interface]]
bodies = ["window", "flyer"]
kind = "bonded"
[[interface]]
bodies = ["flyer", "target"]
kind = "contact"
[[boundary]]
kind = "symmetry"
normal = [0.0, 1.0, 0.0]
point = [0.0, 0.0, 0.0]
[[boundary]]
kind = "symmetry"
normal = [0.0, 1.0, 0.0]
point = [0.0, 1.0e-4, 0.0]
[[boundary]]
kind = "symmetry"
normal = [0.0, 0.0, 1.0]
point = [0.0, 0.0, 0.0]
[[boundary]]
kind = "symmetry"
normal = [0.0, 0.0, 1.0]
point = [0.0, 0.0, 1.0e-4]
[output]
directory = "out/threads"
history_interval = 1.0e-8
snapshot_interval = 0.0
"#;

/// Runs `prepared` (a case built inside `threads` worker threads) to its end; returns the state
/// and the largest `damage` seen during the run.
fn run_in<const D: usize>(
    threads: usize,
    build: impl FnOnce() -> tlsph::case::PreparedCase<D> + Send,
    damage: impl Fn(&Simulation<D>) -> f64 + Send + Sync,
) -> (Simulation<D>, f64)
where
    Simulation<D>: Send,
{
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    pool.install(|| {
        let mut p = build();
        let end = p.end_time;
        let mut largest: f64 = 0.0;
        p.sim
            .run_until(end, |s| {
                largest = largest.max(damage(s));
                true
            })
            .expect("stable run");
        (p.sim, largest)
    })
}

/// The state at the end and the largest plane damage seen during the run.
fn run(threads: usize) -> (Simulation<3>, f64) {
    let build = || {
        let loaded = case::load_str(CASE, "threads", &[]).expect("case loads");
        let Prepared::Three(p) = case::build(&loaded).expect("case builds") else {
            panic!("expected a 3D case");
        };
        *p
    };
    run_in(threads, build, |s| {
        s.damage()
            .planes()
            .expect("lattice planes")
            .active
            .iter()
            .map(|&k| s.damage().planes().expect("lattice planes").damage(k))
            .fold(0.0, f64::max)
    })
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Every particle's position, velocity, stress and energy, bit for bit.
fn same_particles<const D: usize>(a: &Simulation<D>, b: &Simulation<D>) {
    let (pa, pb) = (&a.particles(), &b.particles());
    for i in 0..a.len() {
        assert_eq!(
            bits(pa.motion.x[i].as_slice()),
            bits(pb.motion.x[i].as_slice()),
            "x of {i}"
        );
        assert_eq!(
            bits(pa.motion.v[i].as_slice()),
            bits(pb.motion.v[i].as_slice()),
            "v of {i}"
        );
        assert_eq!(
            bits(pa.thermo.stress[i].as_slice()),
            bits(pb.thermo.stress[i].as_slice()),
            "stress of {i}"
        );
        assert_eq!(
            pa.thermo.state[i].energy.to_bits(),
            pb.thermo.state[i].energy.to_bits(),
            "energy of {i}"
        );
    }
}

#[test]
fn one_and_two_threads_give_identical_bits() {
    let (a, damage_a) = run(1);
    let (b, damage_b) = run(2);
    assert_eq!(a.steps(), b.steps());
    assert!(a.steps() >= 100, "{} steps", a.steps());
    // The run must exercise the spall planes: some plane in the target opened.
    assert!(damage_a > 0.1, "largest plane damage {damage_a}");
    assert_eq!(damage_a.to_bits(), damage_b.to_bits());
    same_particles(&a, &b);
    assert_eq!(
        bits(&a.damage().planes().expect("lattice planes").opening),
        bits(&b.damage().planes().expect("lattice planes").opening)
    );
    assert_eq!(
        (a.kinetic_energy() + a.internal_energy()).to_bits(),
        (b.kinetic_energy() + b.internal_energy()).to_bits()
    );
}

/// The same for cracks in any direction: a small 2D periodic column on a lattice turned by
/// atan(1/2) (contact on the cell faces between flyer and target, Cochran-Banner openings on
/// the faces of the target with a low spall strength, a bonded PMMA window): positions,
/// velocities, stresses, energies and every face's opening, bit for bit.
const TURNED: &str = r#"
title = "thread-count determinism, turned lattice"
dimension = 2
[time]
end = 2.0e-7
[discretisation]
spacing = 2.0e-5
lattice_rotation = { angle = 26.56505117707799 }
[material.copper]
density = 8930.0
eos = { model = "mie_gruneisen", c0 = 3940.0, s = 1.49, gamma0 = 2.0 }
strength = { model = "von_mises", shear_modulus = 47.7e9, yield_stress = 0.12e9 }
damage = { model = "cochran_banner", spall_strength = 0.3e9, critical_opening = 2.0e-6, variant = "facets" }
[material.pmma]
density = 1186.0
eos = { model = "mie_gruneisen", c0 = 2598.0, s = 1.516, gamma0 = 0.97 }
strength = { model = "hydrodynamic" }
[[body]]
name = "flyer"
material = "copper"
box = { min = [-1.2e-4, 0.0], max = [0.0, 8.94427190999916e-05] }
velocity = [400.0, 0.0]
[[body]]
name = "target"
material = "copper"
box = { min = [0.0, 0.0], max = [2.4e-4, 8.94427190999916e-05] }
[[body]]
name = "window"
material = "pmma"
box = { min = [2.4e-4, 0.0], max = [3.6e-4, 8.94427190999916e-05] }
[[interface]]
bodies = ["target", "window"]
kind = "bonded"
[[boundary]]
kind = "periodic"
axis = "y"
[output]
directory = "out/threads_turned"
history_interval = 1.0e-8
snapshot_interval = 0.0
"#;

/// The 2D case `loaded`, built.
fn two_d(loaded: &case::LoadedCase) -> tlsph::case::PreparedCase<2> {
    let Prepared::Two(p) = case::build(loaded).expect("case builds") else {
        panic!("expected a 2D case");
    };
    *p
}

fn run_turned(threads: usize) -> (Simulation<2>, f64) {
    let build = || two_d(&case::load_str(TURNED, "threads", &[]).expect("case loads"));
    run_in(threads, build, |s| {
        (0..s.damage().faces().expect("cell faces").len())
            .map(|f| s.damage().faces().expect("cell faces").damage(f))
            .fold(0.0, f64::max)
    })
}

#[test]
fn cracks_on_one_and_two_threads_give_identical_bits() {
    let (a, damage_a) = run_turned(1);
    let (b, damage_b) = run_turned(2);
    assert_eq!(a.steps(), b.steps());
    assert!(damage_a > 0.1, "largest face damage {damage_a}");
    assert_eq!(damage_a.to_bits(), damage_b.to_bits());
    same_particles(&a, &b);
    assert_eq!(
        bits(&a.damage().faces().expect("cell faces").all_openings()),
        bits(&b.damage().faces().expect("cell faces").all_openings())
    );
}

/// The same for the prescribed-velocity boundaries (docs/physics.md 1.12): a 2D plate with free
/// faces whose left column follows a history table along x (y free) and whose lower edge is held
/// at `v_y = 0` (x free); positions, velocities, stresses, energies and the boundaries' work, bit
/// for bit.
const DRIVEN: &str = r#"
title = "thread-count determinism, velocity boundaries"
dimension = 2
[time]
end = 2.0e-7
[discretisation]
spacing = 2.0e-5
[material.silica]
preset = "fused_silica"
[[body]]
name = "plate"
material = "silica"
box = { min = [0.0, 0.0], max = [1.0e-3, 4.0e-4] }
[[boundary]]
kind = "velocity"
body = "plate"
region = { min = [0.0, 0.0], max = [2.0e-5, 4.0e-4] }
history = { time = [0.0, 2.0e-8, 1.0e-7], velocity = [[0.0, "free"], [20.0, "free"], [10.0, "free"]] }
[[boundary]]
kind = "velocity"
body = "plate"
region = { min = [4.0e-5, 0.0], max = [1.0e-3, 2.0e-5] }
velocity = ["free", 0.0]
[output]
directory = "out/threads_driven"
history_interval = 1.0e-8
"#;

fn run_driven(threads: usize) -> (Simulation<2>, f64) {
    let build = || two_d(&case::load_str(DRIVEN, "threads", &[]).expect("case loads"));
    run_in(threads, build, |s| s.boundary_work())
}

#[test]
fn velocity_boundaries_on_one_and_two_threads_give_identical_bits() {
    let (a, work_a) = run_driven(1);
    let (b, work_b) = run_driven(2);
    assert_eq!(a.steps(), b.steps());
    assert_eq!(a.velocity_boundaries().particles().len(), 20 + 48);
    assert!(work_a > 0.0, "the boundaries did no work");
    assert_eq!(work_a.to_bits(), work_b.to_bits());
    assert_eq!(a.boundary_work().to_bits(), b.boundary_work().to_bits());
    same_particles(&a, &b);
}

/// The same for a crack that runs from a notch (`cases/kalthoff_winkler.toml` at dx = 1 mm to
/// 45 us: a notch without contact, a driven edge, and the faces cut one at a time as the crack
/// kinks away from the notch's tip, docs/kalthoff-winkler.md): the particles, the faces'
/// openings and cut times, and the driven edge's work, bit for bit.
fn run_notched(threads: usize) -> (Simulation<2>, f64) {
    let build = || {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../cases/kalthoff_winkler.toml");
        let overrides = [
            "discretisation.spacing=1e-3".to_string(),
            "time.end=45e-6".to_string(),
        ];
        two_d(&case::load(&path, &overrides).expect("case loads"))
    };
    run_in(threads, build, |s| s.boundary_work())
}

#[test]
fn a_crack_from_a_notch_on_one_and_two_threads_gives_identical_bits() {
    let (a, work_a) = run_notched(1);
    let (b, work_b) = run_notched(2);
    assert_eq!(a.steps(), b.steps());
    assert_eq!(work_a.to_bits(), work_b.to_bits());
    same_particles(&a, &b);
    let (fa, fb) = (
        a.damage().faces().expect("cell faces"),
        b.damage().faces().expect("cell faces"),
    );
    let grown = fa.all_cut_times().iter().filter(|t| **t > 0.0).count();
    assert!(grown >= 5, "{grown} faces cut beyond the notch");
    assert_eq!(bits(&fa.all_openings()), bits(&fb.all_openings()));
    assert_eq!(bits(&fa.all_cut_times()), bits(&fb.all_cut_times()));
}
