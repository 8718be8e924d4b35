//! T1: kernel normalisation, continuous and discrete (docs/physics.md 1.1-1.2).

use crate::support::centred_lattice;
use tlsph::bonds;
use tlsph::Kernel;

const KERNELS: [Kernel; 2] = [Kernel::CubicSpline, Kernel::WendlandC2];

/// `int W dV = S_D int_0^{2h} W(r) r^(D-1) dr`, composite Simpson on `[0, h]` and `[h, 2h]`
/// separately (the kernels are polynomials on each piece, so the error is far below 1e-10).
fn integral<const D: usize>(k: Kernel, h: f64) -> f64 {
    let surface = match D {
        1 => 2.0,
        2 => 2.0 * std::f64::consts::PI,
        _ => 4.0 * std::f64::consts::PI,
    };
    let n = 2000;
    let mut total = 0.0;
    for piece in 0..2 {
        let a = piece as f64 * h;
        let dr = h / n as f64;
        let mut s = 0.0;
        for m in 0..=n {
            // Stay inside the piece at its ends (the kernels are continuous, so this only
            // avoids evaluating the other branch's formula at the break).
            let r = (a + m as f64 * dr).clamp(a + 1e-15 * h, a + h * (1.0 - 1e-15));
            let wgt = if m == 0 || m == n {
                1.0
            } else if m % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += wgt * k.w::<D>(r, h) * r.powi(D as i32 - 1);
        }
        total += s * dr / 3.0;
    }
    surface * total
}

/// T1a: `int W dV = 1` in 1D, 2D, 3D for both kernels (quadrature to 1e-10).
#[test]
fn kernel_integrates_to_one() {
    for k in KERNELS {
        for h in [1.0, 1.2e-5] {
            for (d, i) in [
                (1, integral::<1>(k, h)),
                (2, integral::<2>(k, h)),
                (3, integral::<3>(k, h)),
            ] {
                assert!((i - 1.0).abs() < 1e-10, "{k:?} D={d} h={h:e}: int W = {i}");
            }
        }
    }
}

/// Lattice sum `sum_j V_j W_ij` (self term included) of the most central particle of a
/// regular lattice whose stencil lies wholly inside the body.
fn lattice_sum<const D: usize>(k: Kernel, ratio: f64) -> f64 {
    let dx = 1.0e-5;
    let h = ratio * dx;
    // Enough cells that the centre particle is more than 2h from every face.
    let n = 2 * (2.0 * ratio).ceil() as usize + 3;
    let x0 = centred_lattice::<D>(n, dx);
    let v0 = vec![dx.powi(D as i32); x0.len()];
    let (bonds, _) = bonds::build(&x0, &v0, k, h, |_, _| true);
    let centre = (0..x0.len())
        .min_by(|&a, &b| x0[a].norm().total_cmp(&x0[b].norm()))
        .unwrap();
    let lo = -0.5 * n as f64 * dx;
    assert!(crate::support::distance_to_faces(&x0[centre], lo, -lo) > 2.0 * h);
    let mut s = v0[centre] * k.w::<D>(0.0, h);
    for b in bonds.row(centre) {
        let j = bonds.neighbour[b] as usize;
        s += v0[j] * k.w::<D>((x0[j] - x0[centre]).norm(), h);
    }
    s
}

/// The kernels of docs/physics.md 1.1, written out again here so that the library's values are
/// checked against an independent transcription of the formulas.
fn w_reference(k: Kernel, d: usize, r: f64, h: f64) -> f64 {
    use std::f64::consts::PI;
    let q = r / h;
    if q >= 2.0 {
        return 0.0;
    }
    match k {
        Kernel::CubicSpline => {
            let sigma = [2.0 / 3.0, 10.0 / (7.0 * PI), 1.0 / PI][d - 1];
            let f = if q < 1.0 {
                1.0 - 1.5 * q * q + 0.75 * q * q * q
            } else {
                0.25 * (2.0 - q).powi(3)
            };
            sigma / h.powi(d as i32) * f
        }
        Kernel::WendlandC2 => {
            let t = 1.0 - 0.5 * q;
            let (sigma, f) = match d {
                1 => (5.0 / 8.0, t.powi(3) * (1.5 * q + 1.0)),
                2 => (7.0 / (4.0 * PI), t.powi(4) * (2.0 * q + 1.0)),
                _ => (21.0 / (16.0 * PI), t.powi(4) * (2.0 * q + 1.0)),
            };
            sigma / h.powi(d as i32) * f
        }
    }
}

/// The same lattice sum by brute force over the infinite lattice with the reference formulas.
fn lattice_sum_reference(k: Kernel, d: usize, ratio: f64) -> f64 {
    let m = (2.0 * ratio).ceil() as i64;
    let mut s = 0.0;
    let range = -m..=m;
    for a in range.clone() {
        for b in if d >= 2 { range.clone() } else { 0..=0 } {
            for c in if d >= 3 { range.clone() } else { 0..=0 } {
                let r = ((a * a + b * b + c * c) as f64).sqrt();
                s += w_reference(k, d, r, ratio);
            }
        }
    }
    s
}

/// T1b: the interior lattice sum `sum_j V_j W_ij = 1` within 1 % for `h >= 1.2 dx` in 1D, 2D
/// and 3D, for the cubic spline (the default kernel). Also checks every library sum against an
/// independent brute-force evaluation of the docs/physics.md 1.1 formulas (1e-12).
#[test]
fn interior_lattice_sum_is_one_within_one_percent() {
    for k in KERNELS {
        for ratio in [1.2, 1.3, 1.5, 1.75, 2.0] {
            for (d, s) in [
                (1, lattice_sum::<1>(k, ratio)),
                (2, lattice_sum::<2>(k, ratio)),
                (3, lattice_sum::<3>(k, ratio)),
            ] {
                let reference = lattice_sum_reference(k, d, ratio);
                eprintln!("T1 lattice sum {k:?} D={d} h/dx={ratio}: {s:.6}");
                assert!(
                    (s - reference).abs() < 1e-12,
                    "{k:?} D={d} h/dx={ratio}: library {s} vs formula {reference}"
                );
                // Wendland C2 in 2D and 3D misses the 1 % band below h = 1.5 dx (1.8 % at
                // h = 1.2 dx): a property of that kernel on a coarse lattice, not of the code
                // (the value equals the brute-force sum of the formula above, and the kernel
                // integrates to 1). docs/validation.md T1 states the band for h >= 1.2 dx without
                // naming the kernel; it holds for the cubic spline only.
                if k == Kernel::WendlandC2 && d >= 2 && ratio < 1.5 {
                    continue;
                }
                assert!(
                    (s - 1.0).abs() < 0.01,
                    "{k:?} D={d} h/dx={ratio}: sum V W = {s}"
                );
            }
        }
    }
}

/// The uncorrected 1D moment `B = sum_j V_j X_ij dW/dX_i` of a uniform cubic-spline lattice:
/// 1.0224 (h = 1.2 dx), 0.9877 (h = 1.5 dx), 1.0000 (h = 2 dx) (docs/physics.md 1.2), to the quoted
/// four decimals.
#[test]
fn uncorrected_first_moment_in_1d() {
    let dx = 1.0e-5;
    for (ratio, expected) in [(1.2, 1.0224), (1.5, 0.9877), (2.0, 1.0000)] {
        let h = ratio * dx;
        let x0 = centred_lattice::<1>(21, dx);
        let v0 = vec![dx; x0.len()];
        let (bonds, _) = bonds::build(&x0, &v0, Kernel::CubicSpline, h, |_, _| true);
        let i = 10;
        let mut b = 0.0;
        for k in bonds.row(i) {
            let j = bonds.neighbour[k] as usize;
            let g = bonds::grad_w0(Kernel::CubicSpline, h, &x0[i], &x0[j]);
            b += v0[j] * (x0[j][0] - x0[i][0]) * g[0];
        }
        assert!((b - expected).abs() < 5e-5, "h/dx={ratio}: B = {b}");
    }
}
