//! T5: the odd-even (hourglass, zero-energy) mode of a 1D lattice and its control.
//!
//! The control implemented in `tlsph::hourglass` is **viscous**: it acts on the non-affine part
//! of the pair *velocities*, `f_i = -alpha Z V0_i V0_j W_ij / h (1/2 (F_dot_i + F_dot_j) X_ij -
//! v_ij)`, proportional to `alpha` and the longitudinal impedance `Z = rho0 c_L`. A stiffness form
//! (force opposite to the displacement `u_i`, proportional to `alpha E eps`) was rejected:
//! docs/physics.md 3.6 reports that it carries static load at a displacement kink such as the
//! bonded Cu/PMMA interface and pulled the gauge plateau down by 4-6 %. So here (docs/validation.md
//! T5) the force must oppose a *velocity* mode `v_i = w (-1)^i`, be proportional to
//! `alpha Z w`, and a static displacement mode must stay force-free (a true zero-energy mode).

use crate::support::{copper_elastic, impedance, setup1};
use tlsph::bond_state::{CutLayers, Jumps, RowView};
use tlsph::bonds;
use tlsph::dim::{det, Vector};
use tlsph::forces::{compute_forces, ForceInputs};
use tlsph::kinematics::{compute_correction, deformation_gradient, deformation_rate};
use tlsph::{Kernel, Numerics, Simulation};

const DX: f64 = 1.0e-5;
const KERNEL: Kernel = Kernel::CubicSpline;

/// Particles `i` whose neighbours `i +- 1`, `i +- 2` all have a full, symmetric stencil
/// (h = 1.2 dx: the stencil reaches two neighbours), so that the closed forms hold exactly.
fn deep_interior(n: usize) -> std::ops::Range<usize> {
    4..n - 4
}

/// T5a: `u_i = eps (-1)^i` gives `F_i = I` (to 1e-12) at every particle with a symmetric
/// stencil: the corrected stencil cannot see the mode. In a simulation step the interior then
/// carries zero stress and zero force (the mode has zero energy, and the viscous control adds
/// no stiffness against a static displacement mode).
#[test]
fn odd_even_displacement_is_invisible() {
    let n = 40;
    let h = 1.2 * DX;
    let x0 = crate::support::centred_lattice::<1>(n, DX);
    let v0 = vec![DX; n];
    let (b, _) = bonds::build(&x0, &v0, KERNEL, h, |_, _| true);
    let k = compute_correction(&x0, &v0, &b, KERNEL, h);
    let eps = 0.05 * DX;
    let x: Vec<Vector<1>> = (0..n)
        .map(|i| x0[i] + Vector::<1>::new(eps * if i % 2 == 0 { 1.0 } else { -1.0 }))
        .collect();
    for i in 2..n - 2 {
        let f = deformation_gradient(i, |j| x[j], &x0, &v0, &k, &b, KERNEL, h);
        assert!(
            (f[(0, 0)] - 1.0).abs() < 1e-12,
            "particle {i}: F = {}",
            f[(0, 0)]
        );
    }
    // The end particles do see it (the mode is only invisible where the stencil is symmetric).
    let f0 = deformation_gradient(0, |j| x[j], &x0, &v0, &k, &b, KERNEL, h);
    assert!((f0[(0, 0)] - 1.0).abs() > 1e-3);

    // The same in a simulation (hourglass control on): one step from the displaced state.
    let l = 0.5 * n as f64 * DX;
    let body = crate::support::body1("bar", 0, -l, l, 0.0);
    let mut sim = Simulation::new(setup1(
        DX,
        vec![copper_elastic()],
        vec![body],
        &[],
        Numerics::default(),
    ))
    .unwrap();
    for i in 0..n {
        let s = if i % 2 == 0 { 1.0 } else { -1.0 };
        sim.particles_mut().motion.x[i] =
            sim.particles().reference.x0[i] + Vector::<1>::new(eps * s);
    }
    sim.step_by(1e-10).unwrap();
    let scale = 1e-12 * 138.6e9 * DX / DX; // 1e-12 sigma V / dx with sigma ~ K
    for i in deep_interior(n) {
        let p = &sim.particles();
        assert!((det(&p.deformation.f[i]) - 1.0).abs() < 1e-12);
        assert!(
            p.thermo.stress[i].amax() < 1e-12 * 138.6e9,
            "particle {i} is stressed"
        );
        let force = p.motion.acc[i][0] * p.reference.mass[i];
        assert!(
            force.abs() < scale,
            "particle {i}: force {force:e} on a zero-energy mode"
        );
    }
}

/// Hourglass force per particle (N per unit area in 1D) for the velocity mode `v_i = w (-1)^i`
/// of a free 1D Cu bar of `n` particles, from `tlsph::forces::compute_forces` with zero stress.
fn mode_forces(n: usize, alpha: f64, w: f64) -> (Vec<f64>, Vec<f64>) {
    let h = 1.2 * DX;
    let cu = copper_elastic();
    let x0 = crate::support::centred_lattice::<1>(n, DX);
    let v0 = vec![DX; n];
    let mass = vec![cu.density * DX; n];
    let (b, pairs) = bonds::build(&x0, &v0, KERNEL, h, |_, _| true);
    let k = compute_correction(&x0, &v0, &b, KERNEL, h);
    let v: Vec<Vector<1>> = (0..n)
        .map(|i| Vector::<1>::new(w * if i % 2 == 0 { 1.0 } else { -1.0 }))
        .collect();
    let f_dot: Vec<_> = (0..n)
        .map(|i| deformation_rate(i, &v, &x0, &v0, &k, &b, KERNEL, h))
        .collect();
    let layer: Vec<u32> = (0..n as u32).collect();
    let offsets = vec![0.0; n];
    let (cuts, jumps) = (CutLayers::default(), Jumps::default());
    let pair_damage = vec![0.0; pairs.i.len()];
    let identity = vec![tlsph::dim::Tensor::<1>::identity(); n];
    let inp = ForceInputs {
        x0: &x0,
        volume0: &v0,
        mass: &mass,
        layer: &layer,
        material: &vec![0; n],
        pk: &vec![Default::default(); n],
        f_dot: &f_dot,
        f: &identity,
        xi: &x0,
        v: &v,
        xi_dot: &v,
        impedance: &vec![cu.impedance0(); n],
        modulus: &vec![cu.density * cu.longitudinal_speed0().powi(2); n],
        bonds: &b,
        kernels: &bonds::BondKernels::Computed { kernel: KERNEL, h },
        view: RowView {
            offsets: &offsets,
            rate_offsets: &offsets,
            cuts: &cuts,
            jumps: &jumps,
            stencil: &[],
            pair_damage: &pair_damage,
        },
        h,
        hourglass: alpha,
        interface_stiffness: 1.0,
        interface_damping: 1.0,
        pair_block: tlsph::forces::pair_block(&b, n),
        block_origin: 0,
    };
    let mut acc = vec![Vector::<1>::zeros(); n];
    let mut heat = vec![0.0; n];
    compute_forces(
        &inp,
        &mut acc,
        &mut heat,
        &mut vec![Vector::<1>::zeros(); n],
    );
    let force = (0..n).map(|i| acc[i][0] * mass[i]).collect();
    let vel = v.iter().map(|v| v[0]).collect();
    (force, vel)
}

/// T5b: for `v_i = w (-1)^i` the hourglass force opposes the velocity and equals the closed
/// form `f_i = -4 alpha Z V0^2 W(dx) / h * w (-1)^i` (only the first neighbours contribute:
/// `F_dot = 0` in the interior and the second neighbours move together) to 1e-12, it is
/// linear in `alpha` and `w`, and the total power `sum f_i v_i` is negative (dissipative).
#[test]
fn hourglass_force_opposes_velocity_mode() {
    let n = 40;
    let h = 1.2 * DX;
    let z = impedance(&copper_elastic());
    for (alpha, w) in [(1.0, 1.0), (2.0, 1.0), (1.0, 3.0), (0.5, 0.2)] {
        let (f, v) = mode_forces(n, alpha, w);
        let wdx = Kernel::CubicSpline.w::<1>(DX, h);
        let magnitude = 4.0 * alpha * z * DX * DX * wdx / h * w;
        for i in deep_interior(n) {
            let expected = -magnitude * v[i].signum();
            assert!(
                (f[i] - expected).abs() < 1e-12 * magnitude,
                "alpha={alpha} w={w} particle {i}: f = {:e}, closed form {expected:e}",
                f[i]
            );
        }
        let power: f64 = f.iter().zip(&v).map(|(f, v)| f * v).sum();
        assert!(power < 0.0, "hourglass power {power:e} must be dissipative");
        // Every particle, boundaries included, is pushed against its own velocity.
        for i in 0..n {
            assert!(
                f[i] * v[i] < 0.0,
                "alpha={alpha}: particle {i} is pushed along the mode"
            );
        }
    }
    let (f1, _) = mode_forces(n, 1.0, 1.0);
    let (f0, _) = mode_forces(n, 0.0, 1.0);
    assert!(
        f0.iter().all(|f| *f == 0.0),
        "alpha = 0 must switch the control off"
    );
    assert!(f1.iter().any(|f| *f != 0.0));
}

/// Alternating part `<(-1)^i (v_i - (v_{i-1} + v_{i+1})/2) / 2>` of the velocities of the
/// particles in `range` (equals `w` for `v_i = w (-1)^i`).
fn alternating_amplitude(sim: &Simulation<1>, range: std::ops::Range<usize>) -> f64 {
    let v = &sim.particles().motion.v;
    let len = range.len() as f64;
    range
        .map(|i| {
            let s = if i % 2 == 0 { 1.0 } else { -1.0 };
            s * (v[i][0] - 0.5 * (v[i - 1][0] + v[i + 1][0])) / 2.0
        })
        .sum::<f64>()
        / len
}

/// Runs a free Cu bar with the velocity mode `v_i = w (-1)^i` for `steps` steps of
/// `dt = 0.2 dx / c_L` (ten transit times `dx/c_L` for 50 steps) and returns the alternating
/// amplitude in the middle of the bar relative to `w`.
fn mode_run(alpha: f64, steps: usize) -> f64 {
    let n = 400;
    let w = 1.0;
    let l = 0.5 * n as f64 * DX;
    let numerics = Numerics {
        hourglass: alpha,
        ..Numerics::default()
    };
    let body = crate::support::body1("bar", 0, -l, l, 0.0);
    let mut sim = Simulation::new(setup1(
        DX,
        vec![copper_elastic()],
        vec![body],
        &[],
        numerics,
    ))
    .unwrap();
    for i in 0..n {
        sim.particles_mut().motion.v[i][0] = w * if i % 2 == 0 { 1.0 } else { -1.0 };
    }
    let dt = 0.2 * DX / crate::support::c_l(&copper_elastic());
    assert!(dt < sim.stable_dt());
    for _ in 0..steps {
        sim.step_by(dt).unwrap();
    }
    alternating_amplitude(&sim, n / 2 - 20..n / 2 + 20) / w
}

/// T5c: with the control on (alpha = 1) the free odd-even velocity mode decays within ten
/// transit times `dx/c_L` to below 1e-3 of its amplitude, following the closed form of the
/// velocity-Verlet update of `m v_dot = -k m v`, `k = 4 alpha c_L dx W(dx) / h`:
/// `v_N = w (1 - k dt)^(N-1) (1 - k dt / 2)` (the first step starts from the initial forces,
/// which carry no hourglass part), to 1e-9 relative. With alpha = 0 the mode does not decay
/// at all (amplitude kept to 1e-9, the round-off of positions ~1e-3 m carrying a ~1e-6 m mode
/// through 50 steps; a decay would be of order one): nothing but the control acts on it.
#[test]
fn odd_even_velocity_mode_decays_only_with_control() {
    let steps = 50;
    let c = crate::support::c_l(&copper_elastic());
    let h = 1.2 * DX;
    let dt = 0.2 * DX / c;
    let k = 4.0 * c * DX * Kernel::CubicSpline.w::<1>(DX, h) / h;
    let expected = (1.0 - k * dt).powi(steps as i32 - 1) * (1.0 - 0.5 * k * dt);
    let with = mode_run(1.0, steps);
    let without = mode_run(0.0, steps);
    eprintln!("T5 mode amplitude after {steps} steps: {with:.6e} (closed form {expected:.6e}); without control {without:.15}");
    assert!(with < 1e-3, "the mode did not decay: {with}");
    assert!(
        (with - expected).abs() < 1e-9 * expected,
        "decay {with:e} vs closed form {expected:e}"
    );
    assert!(
        (without - 1.0).abs() < 1e-9,
        "without control the mode changed: {without}"
    );
}
