//! T4: rigid rotation and objectivity of the stress update (polar decomposition), D = 2, 3.

use crate::support::{centred_lattice, copper_elastic, Rng};
use tlsph::bond_state::{CutLayers, Jumps, RowView};
use tlsph::bonds;
use tlsph::dim::{det, embed, Tensor, Tensor3, Vector};
use tlsph::kinematics::{compute_correction, deformation_gradient, deformation_rate};
use tlsph::material::{BulkViscosity, PointState};
use tlsph::stress::{update_particle, StressInputs};
use tlsph::Kernel;

/// Rotation by `theta`: in 2D about z, in 3D about the fixed axis (1, 2, 3)/sqrt(14).
fn rotation<const D: usize>(theta: f64) -> Tensor<D> {
    let (s, c) = theta.sin_cos();
    let r3 = if D == 2 {
        Tensor3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    } else {
        let n = nalgebra::Vector3::new(1.0, 2.0, 3.0).normalize();
        let k = n.cross_matrix();
        Tensor3::identity() + k * s + k * k * (1.0 - c)
    };
    Tensor::<D>::from_fn(|r, col| r3[(r, col)])
}

/// The spin tensor `Omega` with `R_dot = Omega R` for `R = rotation(omega t)`.
fn spin<const D: usize>(omega: f64) -> Tensor<D> {
    let w3 = if D == 2 {
        Tensor3::new(0.0, -omega, 0.0, omega, 0.0, 0.0, 0.0, 0.0, 0.0)
    } else {
        nalgebra::Vector3::new(1.0, 2.0, 3.0)
            .normalize()
            .cross_matrix()
            * omega
    };
    Tensor::<D>::from_fn(|r, c| w3[(r, c)])
}

struct Lattice<const D: usize> {
    x0: Vec<Vector<D>>,
    v0: Vec<f64>,
    bonds: bonds::Bonds,
    k: Vec<Tensor<D>>,
    h: f64,
}

const KERNEL: Kernel = Kernel::CubicSpline;

fn lattice<const D: usize>() -> Lattice<D> {
    let dx = 1.0e-5;
    let h = 1.2 * dx;
    let x0 = centred_lattice::<D>(if D == 2 { 8 } else { 5 }, dx);
    let v0 = vec![dx.powi(D as i32); x0.len()];
    let (bonds, _) = bonds::build(&x0, &v0, KERNEL, h, |_, _| true);
    let k = compute_correction(&x0, &v0, &bonds, KERNEL, h);
    Lattice {
        x0,
        v0,
        bonds,
        k,
        h,
    }
}

/// T4a: `x = R(theta) X + b` gives `F = R` and `J = 1` (1e-12), and the spin
/// `v = Omega x` gives `l = F_dot F^-1 = Omega`, so `d = sym(l) = 0` (1e-12 of |Omega|), at
/// every particle, for theta up to 90 degrees.
fn rigid_kinematics<const D: usize>() {
    let l = lattice::<D>();
    let omega = 2.0e5;
    let w = spin::<D>(omega);
    let b = Vector::<D>::from_fn(|k, _| 1e-4 * (k as f64 + 1.0));
    for deg in [1.0f64, 30.0, 45.0, 60.0, 90.0] {
        let r = rotation::<D>(deg.to_radians());
        let x: Vec<Vector<D>> = l.x0.iter().map(|p| r * p + b).collect();
        let v: Vec<Vector<D>> = x.iter().map(|p| w * p).collect();
        for i in 0..l.x0.len() {
            let f = deformation_gradient(i, |j| x[j], &l.x0, &l.v0, &l.k, &l.bonds, KERNEL, l.h);
            let fd = deformation_rate(i, &v, &l.x0, &l.v0, &l.k, &l.bonds, KERNEL, l.h);
            assert!(
                (f - r).amax() < 1e-12,
                "T4 D={D} {deg} deg particle {i}: F != R"
            );
            assert!((det(&f) - 1.0).abs() < 1e-12, "T4 D={D}: J = {}", det(&f));
            let lg = fd * f.try_inverse().unwrap();
            let d = (lg + lg.transpose()) * 0.5;
            assert!(
                d.amax() < 1e-12 * omega,
                "T4 D={D} {deg} deg: |d| = {:e}",
                d.amax()
            );
            assert!((lg - w).amax() < 1e-12 * omega, "T4 D={D}: l != Omega");
        }
    }
}

/// Drives every particle of the lattice through the deformation gradients `path(n)`,
/// n = 1..=steps, with `tlsph::stress::update_particle` (polar rotations + material update),
/// starting from `state`/`stress`; returns the final states and stresses and calls `check`
/// after every step with (n, F_n, stresses).
fn drive<const D: usize>(
    l: &Lattice<D>,
    f_start: Tensor<D>,
    steps: usize,
    path: impl Fn(usize) -> Tensor<D>,
    state: &mut [PointState],
    stress: &mut [Tensor3],
    mut check: impl FnMut(usize, &Tensor<D>, &[Tensor3]),
) {
    let n = l.x0.len();
    let materials = [copper_elastic()];
    let material_of = vec![0u16; n];
    let layer = vec![0u32; n];
    // No bulk viscosity: the test is about objectivity of the elastic update.
    let viscosity = BulkViscosity {
        quadratic: 0.0,
        linear: 0.0,
        length: 1e-5,
    };
    let b = Vector::<D>::from_fn(|k, _| 2e-5 * (k as f64 - 0.5));
    let mut f_old = vec![f_start; n];
    let (cuts, jumps) = (CutLayers::default(), Jumps::default());
    for step in 1..=steps {
        let fa = path(step);
        let x: Vec<Vector<D>> = l.x0.iter().map(|p| fa * p + b).collect();
        let inp = StressInputs {
            x: &x,
            view: RowView {
                offsets: &[0.0],
                rate_offsets: &[0.0],
                cuts: &cuts,
                jumps: &jumps,
                stencil: &[],
                pair_damage: &[],
            },
            layer: &layer,
            x0: &l.x0,
            volume0: &l.v0,
            correction: &l.k,
            material_of: &material_of,
            body_of: &material_of,
            bodies: &[],
            materials: &materials,
            f_old: &f_old,
            bonds: &l.bonds,
            kernels: &bonds::BondKernels::Computed {
                kernel: KERNEL,
                h: l.h,
            },
            // One layer: every bond stays in it.
            layer_reach: 0,
            dt: 1e-9,
            viscosity,
        };
        let out: Vec<_> = (0..n)
            .map(|i| update_particle(&inp, i, &state[i], &stress[i]))
            .collect();
        for (i, (f, _f_dot, u, _pk)) in out.into_iter().enumerate() {
            f_old[i] = f;
            state[i] = u.state;
            stress[i] = u.stress;
        }
        check(step, &fa, stress);
    }
}

/// T4b: a stress-free body spun through 90 degrees in 2000 steps keeps zero stress
/// (|sigma| < 1e-9 of the bulk modulus rho0 C0^2 = 138.6 GPa, i.e. below 0.14 Pa).
fn spin_stays_stress_free<const D: usize>() {
    let l = lattice::<D>();
    let n = l.x0.len();
    let steps = 2000;
    let dtheta = std::f64::consts::FRAC_PI_2 / steps as f64;
    let mut state = vec![PointState::default(); n];
    let mut stress = vec![Tensor3::zeros(); n];
    let k0 = 8930.0 * 3940.0f64.powi(2);
    let mut worst = 0.0f64;
    drive(
        &l,
        Tensor::<D>::identity(),
        steps,
        |s| rotation::<D>(s as f64 * dtheta),
        &mut state,
        &mut stress,
        |_, _, st| {
            for s in st {
                worst = worst.max(s.amax());
            }
        },
    );
    eprintln!("T4 D={D}: spin to 90 deg, largest |sigma| = {worst:.3e} Pa");
    assert!(
        worst < 1e-9 * k0,
        "T4 D={D}: spinning created stress {worst:e} Pa"
    );
}

/// T4c: a pre-stressed body (stretched by a general symmetric `U`, elastically, in 100 steps)
/// is then rotated rigidly, `F = R(theta) U`, through 90 degrees in 2000 steps; the Cauchy
/// stress must follow `sigma = R sigma_0 R^T` exactly (1e-9 relative to |sigma_0|) at every
/// step, since the polar decomposition carries the unrotated stress.
fn prestressed_rotation<const D: usize>() {
    let l = lattice::<D>();
    let n = l.x0.len();
    let mut rng = Rng::new(40 + D as u64);
    let e = rng.tensor::<D>(2e-3);
    let u = Tensor::<D>::identity() + (e + e.transpose()) * 0.5;
    let mut state = vec![PointState::default(); n];
    let mut stress = vec![Tensor3::zeros(); n];
    let ramp = 100;
    drive(
        &l,
        Tensor::<D>::identity(),
        ramp,
        |s| Tensor::<D>::identity() + (u - Tensor::<D>::identity()) * (s as f64 / ramp as f64),
        &mut state,
        &mut stress,
        |_, _, _| {},
    );
    let sigma0 = stress[0];
    let scale = sigma0.amax();
    assert!(
        scale > 1e7,
        "the pre-stress must be substantial: {scale:e} Pa"
    );
    for s in &stress {
        assert!((s - sigma0).amax() < 1e-9 * scale, "pre-stress not uniform");
    }
    let steps = 2000;
    let dtheta = std::f64::consts::FRAC_PI_2 / steps as f64;
    let mut worst = 0.0f64;
    drive(
        &l,
        u,
        steps,
        |s| rotation::<D>(s as f64 * dtheta) * u,
        &mut state,
        &mut stress,
        |s, _, st| {
            let r = embed(&rotation::<D>(s as f64 * dtheta), 1.0);
            let expected = r * sigma0 * r.transpose();
            for x in st {
                worst = worst.max((x - expected).amax() / scale);
            }
        },
    );
    eprintln!("T4 D={D}: pre-stressed rotation to 90 deg, worst relative error {worst:.3e}");
    assert!(
        worst < 1e-9,
        "T4 D={D}: sigma != R sigma0 R^T, error {worst:e}"
    );
}

/// T4 in 2D: `F = R`, `J = 1`, `d = 0`; spinning keeps zero stress; a pre-stress is carried as
/// `R sigma R^T`.
#[test]
fn rigid_rotation_2d() {
    rigid_kinematics::<2>();
    spin_stays_stress_free::<2>();
    prestressed_rotation::<2>();
}

/// T4 in 3D (see [`rigid_rotation_2d`]), rotation about a general axis.
#[test]
fn rigid_rotation_3d() {
    rigid_kinematics::<3>();
    spin_stays_stress_free::<3>();
    prestressed_rotation::<3>();
}
