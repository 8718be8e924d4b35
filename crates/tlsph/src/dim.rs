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

/// Determinant of a `D x D` tensor (through the identity-padded 3 x 3 embedding, which has the
/// same determinant; nalgebra's own needs trait bounds that a generic `D` cannot state).
#[inline]
pub fn det<const D: usize>(a: &Tensor<D>) -> f64 {
    embed(a, 1.0).determinant()
}

/// Inverse of a `D x D` tensor, or the Moore-Penrose pseudo-inverse (by SVD) where it is
/// singular or badly conditioned. Used for the correction matrix, which is rank-deficient for
/// particles with too few neighbours in some direction (physics.md 1.2).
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

/// Rotation `R` of the polar decomposition `F = R U` (scaled Newton iteration,
/// `R <- (g R + R^-T / g) / 2`, Higham 1986), in `D` dimensions. Returns the identity when
/// `F` is singular (the caller's stability check catches `J <= 0`).
pub fn polar_rotation<const D: usize>(f: &Tensor<D>) -> Tensor<D> {
    let mut r = *f;
    for _ in 0..30 {
        let Some(inv) = r.try_inverse() else {
            return Tensor::<D>::identity();
        };
        let inv_t = inv.transpose();
        let d = det(&r).abs();
        if !(d > 0.0) {
            return Tensor::<D>::identity();
        }
        let g = d.powf(-1.0 / D as f64);
        let next = (r * g + inv_t / g) * 0.5;
        let change = (next - r).norm();
        r = next;
        if change < 1e-14 {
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
    }

    #[test]
    fn pseudo_inverse_of_singular() {
        let a = Tensor::<2>::new(2.0, 0.0, 0.0, 0.0);
        let p = inverse_or_pseudo(&a);
        assert!((p[(0, 0)] - 0.5).abs() < 1e-14 && p[(1, 1)].abs() < 1e-14);
    }
}
