//! Dimension-generic linear algebra: `Vector<D>` and `Tensor<D>` for the kinematics, and the
//! embedding of `D x D` kinematics into the `3 x 3` constitutive state.
//!
//! Kinematics live in `D` dimensions. The material state (Cauchy stress, plastic strain) always
//! lives in 3 x 3: a deformation gradient is embedded with identity padding (the missing
//! directions are not stretched: uniaxial strain in 1D, plane strain in 2D) and a rate with zero
//! padding. Each material law is therefore written once.

use nalgebra::{Matrix3, SMatrix, SVector};

/// A vector of the kinematic space.
pub type Vector<const D: usize> = SVector<f64, D>;
/// A second-order tensor of the kinematic space.
pub type Tensor<const D: usize> = SMatrix<f64, D, D>;
/// A second-order tensor of the constitutive (always three-dimensional) space.
pub type Tensor3 = Matrix3<f64>;

/// Embeds a `D x D` tensor into 3 x 3, putting `pad` on the missing diagonal entries
/// (1 for a deformation gradient or a rotation, 0 for a rate).
pub fn embed<const D: usize>(a: &Tensor<D>, pad: f64) -> Tensor3 {
    let mut m = Tensor3::identity() * pad;
    for r in 0..D {
        for c in 0..D {
            m[(r, c)] = a[(r, c)];
        }
    }
    m
}

/// The leading `D x D` block of a 3 x 3 tensor.
pub fn project<const D: usize>(m: &Tensor3) -> Tensor<D> {
    Tensor::<D>::from_fn(|r, c| m[(r, c)])
}

/// A `D` vector padded with zeros to three components (for output).
pub fn pad3<const D: usize>(v: &Vector<D>) -> [f64; 3] {
    let mut out = [0.0; 3];
    for k in 0..D {
        out[k] = v[k];
    }
    out
}

/// Determinant of a `D x D` tensor, written out per `D` (nalgebra's own needs trait bounds that
/// a generic `D` cannot state). The terms are nalgebra's, in its order, so the result equals
/// the determinant of the identity-padded 3 x 3 embedding to the bit.
#[inline]
pub fn det<const D: usize>(a: &Tensor<D>) -> f64 {
    match D {
        1 => a[(0, 0)],
        2 => a[(0, 0)] * a[(1, 1)] - a[(1, 0)] * a[(0, 1)],
        _ => {
            let minor_12_23 = a[(1, 1)] * a[(2, 2)] - a[(2, 1)] * a[(1, 2)];
            let minor_11_23 = a[(1, 0)] * a[(2, 2)] - a[(2, 0)] * a[(1, 2)];
            let minor_11_22 = a[(1, 0)] * a[(2, 1)] - a[(2, 0)] * a[(1, 1)];
            a[(0, 0)] * minor_12_23 - a[(0, 1)] * minor_11_23 + a[(0, 2)] * minor_11_22
        }
    }
}

/// `det A` and `A^-1` of a `D x D` tensor (the zero tensor where `det A = 0`), from the
/// cofactors: `det A` along the first row (the bits of [`det`]), `A^-1 = cof(A)^T (1 / det A)`
/// with one division.
#[inline]
pub fn det_and_inverse<const D: usize>(a: &Tensor<D>) -> (f64, Tensor<D>) {
    let cof = cofactor(a);
    let d = det_from_cofactors(a, &cof);
    if d == 0.0 {
        return (d, Tensor::<D>::zeros());
    }
    (d, cof.transpose() * (1.0 / d))
}

/// Inverse of a `D x D` tensor, or the Moore-Penrose pseudo-inverse (by SVD) where it is
/// singular or badly conditioned. Used for the correction matrix, which is rank-deficient for
/// particles with too few neighbours in some direction (docs/physics.md 1.2).
pub fn inverse_or_pseudo<const D: usize>(a: &Tensor<D>) -> Tensor<D> {
    let scale = a.norm();
    if scale > 0.0 {
        let d = det(a);
        if d.abs() > 1e-10 * scale.powi(D as i32) {
            if let Some(inv) = a.try_inverse() {
                return inv;
            }
        }
    }
    // pinv(diag(A, 0)) = diag(pinv(A), 0): use the 3 x 3 SVD.
    embed(a, 0.0)
        .pseudo_inverse(1e-10 * scale.max(f64::MIN_POSITIVE))
        .map(|p| project::<D>(&p))
        .unwrap_or_else(|_| Tensor::<D>::zeros())
}

/// Cofactor matrix `cof(A) = det(A) A^-T` of a `D x D` tensor (`D` = 1, 2, 3), written out.
#[inline]
pub fn cofactor<const D: usize>(a: &Tensor<D>) -> Tensor<D> {
    match D {
        1 => Tensor::<D>::identity(),
        2 => Tensor::<D>::from_fn(|r, c| {
            let sign = if r == c { 1.0 } else { -1.0 };
            sign * a[(1 - r, 1 - c)]
        }),
        _ => Tensor::<D>::from_fn(|r, c| {
            let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
            let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
            a[(r1, c1)] * a[(r2, c2)] - a[(r1, c2)] * a[(r2, c1)]
        }),
    }
}

/// `det A` along the first row from the cofactors `cof` of `A`: the products and the order of
/// [`det`] (a cofactor is the negated minor where the sign is odd, exactly), so the same bits.
#[inline]
fn det_from_cofactors<const D: usize>(a: &Tensor<D>, cof: &Tensor<D>) -> f64 {
    (0..D).map(|c| a[(0, c)] * cof[(0, c)]).sum::<f64>()
}

/// `d^(-1/3)` for `d > 0`, without `powf`: Newton's iteration `y <- y (4 - d y^3) / 3` from
/// the exponent-halving start `bits(y0) = 0x553e_f0ff_289d_d796 - bits(d)/3` (within 3.5 % of
/// the root), four steps to within 1e-15 (relative) for `d` in \[1e-12, 1e12\], `cbrt`
/// outside.
#[inline]
fn inverse_cube_root(d: f64) -> f64 {
    if (1e-12..=1e12).contains(&d) {
        let mut y = f64::from_bits(0x553e_f0ff_289d_d796 - d.to_bits() / 3);
        for _ in 0..4 {
            y *= (4.0 - d * y * y * y) * (1.0 / 3.0);
        }
        y
    } else {
        1.0 / d.cbrt()
    }
}

/// Rotation `R` of the polar decomposition `F = R U`: in 3D by the scaled Newton iteration
/// `R <- (g R + R^-T / g) / 2` with `g = |det R|^(-1/3)` (Higham 1986),
/// `R^-T = cof(R) / det R`; in 2D in closed form (below); in 1D the sign of `F`. Returns the
/// identity when `F` is singular (the caller's stability check catches `J <= 0`).
///
/// The scaling (`g`, an inverse cube root in 3D) only accelerates: any `g > 0` that tends to 1
/// as `R` becomes orthogonal leaves the fixed point. It gains much only for a matrix far from
/// orthogonal in volume; within 5 % of a unit determinant the stretch left is mostly
/// deviatoric, which no scalar removes, so there the iteration runs unscaled (`g = 1`, without
/// the root). The rotation differs from the always-scaled one in the last bits.
///
/// The iteration converges quadratically: once an update changes `R` by less than `1e-8`
/// (Frobenius norm; its square is compared with `1e-16`, which spares a square root on the
/// iteration's chain), the error left is of the order of its square, below the round-off of
/// the `1e-14` to which the iteration is taken, so it stops there.
///
/// In 2D the rotation has a closed form and no iteration is run. With `F = R U`,
/// `cof(F) = det(F) F^-T = det(F) R U^-1`, and by Cayley-Hamilton `U + det(U) U^-1 = tr(U) I`
/// for a 2 x 2 `U`. So, with `s` the sign of `det F`,
///
/// ```text
/// F + s cof(F) = tr(U) R,    R = (F + s cof(F)) / sqrt(|det(F + s cof(F))|)
/// ```
///
/// (`|det(tr(U) R)| = tr(U)^2`): one square root and one division. The closed form gives the
/// iteration's limit; the iteration stopped within its round-off of it, so 2D rotations
/// differ from the iterated ones in the last bits.
pub fn polar_rotation<const D: usize>(f: &Tensor<D>) -> Tensor<D> {
    let [r] = polar_rotations([f]);
    r
}

/// The rotations of the polar decompositions of `N` matrices ([`polar_rotation`] of each; in
/// 2D each in closed form), the 3D iterations run side by side. Each matrix follows its own
/// iteration and stops at its own test, so every result is the one [`polar_rotation`] gives to
/// the bit; side by side, the long dependent chains of one iteration (the inverse root, the
/// division, the norm) overlap with the other's on the core, where one after the other they
/// wait on their latencies.
#[inline]
pub fn polar_rotations<const D: usize, const N: usize>(f: [&Tensor<D>; N]) -> [Tensor<D>; N] {
    if D == 1 {
        // `F = R U` with `U = |F|`: the iteration's first step lands on the sign exactly.
        return f.map(|f| {
            let f = f[(0, 0)];
            if f != 0.0 && f.is_finite() {
                Tensor::<D>::identity() * f.signum()
            } else {
                Tensor::<D>::identity()
            }
        });
    }
    if D == 2 {
        return f.map(|f| {
            let cof = cofactor(f);
            let det_f = det_from_cofactors(f, &cof);
            if !(det_f != 0.0 && det_f.is_finite()) {
                return Tensor::<D>::identity();
            }
            let m = f + cof * det_f.signum();
            m * (1.0 / det(&m).abs().sqrt())
        });
    }
    let mut r = f.map(|f| *f);
    let mut done = [false; N];
    for _ in 0..30 {
        for k in 0..N {
            if done[k] {
                continue;
            }
            let cof = cofactor(&r[k]);
            let det_r = det_from_cofactors(&r[k], &cof);
            let d = det_r.abs();
            if !(d > 0.0 && d.is_finite()) {
                r[k] = Tensor::<D>::identity();
                done[k] = true;
                continue;
            }
            let g = if (d - 1.0).abs() <= 0.05 {
                1.0
            } else {
                inverse_cube_root(d)
            };
            let next = (r[k] * g + cof * (1.0 / (det_r * g))) * 0.5;
            let change = (next - r[k]).norm_squared();
            r[k] = next;
            done[k] = change < 1e-16;
        }
        if done.iter().all(|&d| d) {
            break;
        }
    }
    r
}

/// Symmetric part `(a + a^T) / 2`.
pub fn sym(a: &Tensor3) -> Tensor3 {
    (a + a.transpose()) * 0.5
}

/// Deviatoric part `a - tr(a)/3 I`.
pub fn dev(a: &Tensor3) -> Tensor3 {
    a - Tensor3::identity() * (a.trace() / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polar_of_rotation_times_stretch() {
        let th: f64 = 0.7;
        let r = Tensor::<2>::new(th.cos(), -th.sin(), th.sin(), th.cos());
        let u = Tensor::<2>::new(1.1, 0.05, 0.05, 0.95);
        let got = polar_rotation(&(r * u));
        assert!((got - r).norm() < 1e-12);
        let one = polar_rotation(&Tensor::<1>::new(1.3));
        assert!((one[(0, 0)] - 1.0).abs() < 1e-14);
        // 3D: a rotation about a skew axis times a stretch, to the round-off of the iteration.
        let axis = nalgebra::Vector3::new(1.0, 2.0, -0.5).normalize();
        let r3 = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), 0.4);
        let u3 = Tensor::<3>::new(1.04, 0.01, -0.02, 0.01, 0.97, 0.005, -0.02, 0.005, 1.01);
        let got3 = polar_rotation(&(r3.matrix() * u3));
        assert!(
            (got3 - r3.matrix()).norm() < 1e-14,
            "{}",
            (got3 - r3.matrix()).norm()
        );
        // Both branches of the scaling: compressed to 0.52 and stretched to 2.6 of the volume
        // (scaled), and the isochoric shear of the stretch (unscaled).
        for s in [0.8, 1.0, 1.37] {
            let got = polar_rotation(&(r3.matrix() * u3 * s));
            assert!((got - r3.matrix()).norm() < 1e-14, "scale {s}: {got}");
        }
    }

    /// The 2D closed form against the iteration (run on the 3 x 3 embedding, whose `D x D`
    /// block is the 2D iteration): rotations and reflections (`det F < 0`), near and far from
    /// unit volume, to the iteration's round-off; singular and non-finite `F` give the
    /// identity, as the iteration does.
    #[test]
    fn the_2d_closed_form_is_the_limit_of_the_iteration() {
        for (th, u, flip) in [
            (0.7f64, [1.1, 0.05, 0.95], 1.0),
            (-2.9, [0.98, 0.002, 1.003], 1.0),
            (0.0, [1.0, 0.0, 1.0], 1.0),
            (1.3, [0.4, 0.3, 2.2], 1.0),
            (0.4, [1.02, -0.01, 0.97], -1.0),
        ] {
            let r = Tensor::<2>::new(th.cos(), -th.sin(), th.sin(), th.cos())
                * Tensor::<2>::new(flip, 0.0, 0.0, 1.0);
            let f = r * Tensor::<2>::new(u[0], u[1], u[1], u[2]);
            let closed = polar_rotation(&f);
            let iterated = project::<2>(&polar_rotation(&embed(&f, 1.0)));
            assert!((closed - r).norm() < 1e-15, "{th}: {closed}");
            assert!(
                (closed - iterated).norm() < 1e-15,
                "{th}: {closed} {iterated}"
            );
        }
        assert_eq!(
            polar_rotation(&Tensor::<2>::zeros()),
            Tensor::<2>::identity()
        );
        let nan = Tensor::<2>::new(f64::NAN, 0.0, 0.0, 1.0);
        assert_eq!(polar_rotation(&nan), Tensor::<2>::identity());
    }

    #[test]
    fn det_and_inverse_agree_with_det_and_the_inverse() {
        let a = Tensor::<3>::new(1.04, 0.31, -0.2, 0.01, 0.97, 0.005, -0.42, 0.6, 1.01);
        let (d, inv) = det_and_inverse(&a);
        assert_eq!(d.to_bits(), det(&a).to_bits());
        assert!((inv * a - Tensor::<3>::identity()).norm() < 1e-15);
        assert!((inv - a.try_inverse().unwrap()).norm() < 1e-15);
        let b = Tensor::<2>::new(1.1, 0.05, -0.3, 0.95);
        let (d2, inv2) = det_and_inverse(&b);
        assert_eq!(d2.to_bits(), det(&b).to_bits());
        assert!((inv2 * b - Tensor::<2>::identity()).norm() < 1e-15);
        let (d1, inv1) = det_and_inverse(&Tensor::<1>::new(0.8));
        assert_eq!((d1, inv1[(0, 0)]), (0.8, 1.0 / 0.8));
        let (d0, inv0) = det_and_inverse(&Tensor::<3>::zeros());
        assert_eq!((d0, inv0), (0.0, Tensor::<3>::zeros()));
    }

    #[test]
    fn inverse_cube_root_to_round_off() {
        for k in -120..=120 {
            let d = 10f64.powf(k as f64 / 10.0) * 1.2345;
            let y = inverse_cube_root(d);
            assert!((y * y * y * d - 1.0).abs() < 4e-15, "d = {d}: {y}");
        }
    }

    #[test]
    fn cofactor_is_det_times_inverse_transpose() {
        let a = Tensor::<3>::new(1.1, 0.2, -0.3, 0.05, 0.9, 0.1, 0.2, -0.1, 1.2);
        let want = a.try_inverse().unwrap().transpose() * a.determinant();
        assert!((cofactor(&a) - want).norm() < 1e-14);
        let b = Tensor::<2>::new(1.1, 0.2, -0.3, 0.9);
        let want = b.try_inverse().unwrap().transpose() * b.determinant();
        assert!((cofactor(&b) - want).norm() < 1e-14);
    }

    #[test]
    fn pseudo_inverse_of_singular() {
        let a = Tensor::<2>::new(2.0, 0.0, 0.0, 0.0);
        let p = inverse_or_pseudo(&a);
        assert!((p[(0, 0)] - 0.5).abs() < 1e-14 && p[(1, 1)].abs() < 1e-14);
    }
}
