//! The rotation of a particle's polar decomposition, carried from step to step in three numbers
//! (modified Rodrigues parameters), and the mid-step rotation as the half rotation between two
//! steps' rotations.
//!
//! The point update (`material::update`) rotates the rate of deformation into the unrotated
//! frame with the rotation at mid-step and the new deviator back with the rotation `R_n+1` of
//! `F_n+1 = R_n+1 U_n+1`. Rather than a second polar decomposition, of `(F_n + F_n+1)/2`, the
//! mid-step rotation is the half rotation between `R_n` and `R_n+1`, the geodesic midpoint on
//! the rotation group:
//!
//! ```text
//! R_mid = R_n (R_n^T R_n+1)^(1/2),   q_mid = (q_n + q_n+1) / |q_n + q_n+1|   (q_n . q_n+1 >= 0)
//! ```
//!
//! with `q` the unit quaternions of the rotations (the quaternion form of the spherical linear
//! interpolation at one half; K. Shoemake, "Animating rotation with quaternion curves",
//! SIGGRAPH 1985). Both it and the polar rotation of the mean `F` equal the rotation at
//! `t_n + dt/2` to second order in `dt`; they are not the same number. For a rigid rotation the
//! rate of deformation of the step is zero whatever the mid-step rotation, so a stress is still
//! carried exactly by `R_n+1`.
//!
//! The carried rotation is the modified Rodrigues parameters `p = v / (1 + w)` of its unit
//! quaternion `(w, v)` taken with `w >= 0` (M. D. Shuster, "A survey of attitude
//! representations", J. Astronautical Sciences 41 (1993) 439, section 8): 24 bytes where a
//! 3 x 3 rotation is 72, with `|p| <= 1`, and back `w = (1 - p.p)/(1 + p.p)`,
//! `v = 2 p/(1 + p.p)` without a square root, both ways well conditioned at every angle (a
//! quaternion's vector part alone would give `w` by a square root that loses half the digits
//! near a half turn). 24 bytes keep the point state within 128, which the compiler copies
//! without a call to `memcpy` (with 32 it did not, a few percent of the point update). The
//! quaternion of a rotation matrix is Shepperd's (S. W. Shepperd, "Quaternion from rotation matrix", J. Guidance and Control 1
//! (1978) 223): the largest of the four squared components is taken from the diagonal, the
//! other three from the off-diagonal sums and differences, so no component is found by a
//! difference of nearly equal numbers. A `D x D` rotation is embedded into 3 x 3 with identity
//! padding; the quaternion of a 2D rotation then has exact zeros off the z axis, and its half
//! rotation is exactly embedded again (the 2D update equals its 3D embedding to the bit).
//!
//! A rotation may be not known (before the first step, or after a step whose `F_n+1` was
//! inverted, where the polar factor is not a rotation; stored as parameters with `|p| > 1`,
//! which no rotation has here); the mid-step rotation is then the polar rotation of the mean
//! `F`.

use crate::dim::{det, embed, project, Tensor, Tensor3};

/// A rotation as its modified Rodrigues parameters `p = v / (1 + w)` (`w >= 0`), or not known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotation(pub [f64; 3]);

impl Default for Rotation {
    /// Not known.
    fn default() -> Self {
        Rotation::UNKNOWN
    }
}

/// A unit quaternion `(w, x, y, z)`, `w = cos(theta/2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quaternion(pub [f64; 4]);

impl Rotation {
    /// The rotation not known (`|p| > 1`).
    pub const UNKNOWN: Rotation = Rotation([2.0, 0.0, 0.0]);

    /// Whether a rotation is stored.
    #[inline]
    pub fn is_known(&self) -> bool {
        let p = &self.0;
        p[0] * p[0] + p[1] * p[1] + p[2] * p[2] <= 1.0 + 1e-12
    }

    /// The parameters of the rotation of the unit quaternion `q`, or not known where `q` is
    /// not known.
    #[inline]
    pub fn of_quaternion(q: &Option<Quaternion>) -> Rotation {
        match q {
            Some(Quaternion([w, x, y, z])) => {
                let s = if *w < 0.0 { -1.0 } else { 1.0 };
                let k = s / (1.0 + s * w);
                Rotation([k * x, k * y, k * z])
            }
            None => Rotation::UNKNOWN,
        }
    }

    /// The unit quaternion of a known rotation, `((1 - p.p), 2 p) / (1 + p.p)`.
    #[inline]
    pub fn quaternion(&self) -> Quaternion {
        let [x, y, z] = self.0;
        let s = x * x + y * y + z * z;
        let k = 1.0 / (1.0 + s);
        Quaternion([(1.0 - s) * k, 2.0 * x * k, 2.0 * y * k, 2.0 * z * k])
    }

    /// The rotation `M R M` of a mirror image, `M = diag(signs)` (+1 beyond the kinematic
    /// axes): the parameters, like the quaternion's axis, go to `det(M) M p`.
    pub fn mirrored(&self, signs: [f64; 3]) -> Rotation {
        if !self.is_known() {
            return *self;
        }
        let d = signs[0] * signs[1] * signs[2];
        Rotation(std::array::from_fn(|k| d * signs[k] * self.0[k]))
    }
}

impl Quaternion {
    #[inline]
    fn dot(&self, other: &Quaternion) -> f64 {
        let (a, b) = (&self.0, &other.0);
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
    }

    /// The quaternion of a `D x D` rotation `r` (embedded into 3 x 3), Shepperd's; `None`
    /// where `r` is not a proper rotation (`det r <= 0`, or not finite).
    #[inline]
    pub fn of_rotation<const D: usize>(r: &Tensor<D>) -> Option<Quaternion> {
        if !(det(r) > 0.0) {
            return None;
        }
        let m = embed(r, 1.0);
        let (m00, m11, m22) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
        let trace = m00 + m11 + m22;
        let q = if trace >= m00 && trace >= m11 && trace >= m22 {
            let w = 0.5 * (1.0 + trace).sqrt();
            let s = 0.25 / w;
            [
                w,
                (m[(2, 1)] - m[(1, 2)]) * s,
                (m[(0, 2)] - m[(2, 0)]) * s,
                (m[(1, 0)] - m[(0, 1)]) * s,
            ]
        } else if m00 >= m11 && m00 >= m22 {
            let x = 0.5 * (1.0 + m00 - m11 - m22).sqrt();
            let s = 0.25 / x;
            [
                (m[(2, 1)] - m[(1, 2)]) * s,
                x,
                (m[(0, 1)] + m[(1, 0)]) * s,
                (m[(0, 2)] + m[(2, 0)]) * s,
            ]
        } else if m11 >= m22 {
            let y = 0.5 * (1.0 - m00 + m11 - m22).sqrt();
            let s = 0.25 / y;
            [
                (m[(0, 2)] - m[(2, 0)]) * s,
                (m[(0, 1)] + m[(1, 0)]) * s,
                y,
                (m[(1, 2)] + m[(2, 1)]) * s,
            ]
        } else {
            let z = 0.5 * (1.0 - m00 - m11 + m22).sqrt();
            let s = 0.25 / z;
            [
                (m[(1, 0)] - m[(0, 1)]) * s,
                (m[(0, 2)] + m[(2, 0)]) * s,
                (m[(1, 2)] + m[(2, 1)]) * s,
                z,
            ]
        };
        Some(Quaternion(q))
    }

    /// The half rotation between `self` and `next`, as a `D x D` matrix: `q = q_n + q_n+1`
    /// (`q_n+1` negated where `q_n . q_n+1 < 0`, the shorter way round), and the rotation of
    /// `q / |q|` in the homogeneous form, one division and no square root.
    #[inline]
    pub fn half_rotation_to<const D: usize>(&self, next: &Quaternion) -> Tensor<D> {
        let sign = if self.dot(next) < 0.0 { -1.0 } else { 1.0 };
        let [w, x, y, z] = std::array::from_fn(|k| self.0[k] + sign * next.0[k]);
        let s = 2.0 / (w * w + x * x + y * y + z * z);
        let m = Tensor3::new(
            1.0 - s * (y * y + z * z),
            s * (x * y - w * z),
            s * (x * z + w * y),
            s * (x * y + w * z),
            1.0 - s * (x * x + z * z),
            s * (y * z - w * x),
            s * (x * z - w * y),
            s * (y * z + w * x),
            1.0 - s * (x * x + y * y),
        );
        project::<D>(&m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::polar_rotations;

    /// The rotation of angle `theta` about the unit axis `a` (Rodrigues).
    fn rotation(a: [f64; 3], theta: f64) -> Tensor3 {
        let k = Tensor3::new(0.0, -a[2], a[1], a[2], 0.0, -a[0], -a[1], a[0], 0.0);
        Tensor3::identity() + k * theta.sin() + k * k * (1.0 - theta.cos())
    }

    fn unit(v: [f64; 3]) -> [f64; 3] {
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|c| c / n)
    }

    /// The quaternion of a rotation is `(cos(theta/2), sin(theta/2) a)`, in each of Shepperd's
    /// four branches (angles near zero and near pi about each axis).
    #[test]
    fn quaternion_of_a_rotation_is_the_half_angle_and_axis() {
        for (a, theta) in [
            (unit([1.0, 2.0, 3.0]), 0.3),
            (unit([1.0, 0.1, 0.2]), 3.0),
            (unit([0.1, 1.0, 0.2]), 3.0),
            (unit([0.2, 0.1, 1.0]), 3.0),
            (unit([-0.5, 0.7, 0.1]), 1.9),
        ] {
            let q = Quaternion::of_rotation::<3>(&rotation(a, theta)).unwrap();
            let (c, s) = ((theta / 2.0).cos(), (theta / 2.0).sin());
            let expected = [c, s * a[0], s * a[1], s * a[2]];
            for k in 0..4 {
                assert!((q.0[k] - expected[k]).abs() < 1e-15, "{q:?} {expected:?}");
            }
        }
    }

    /// The half rotation between two rotations about one axis is the rotation by the mean angle,
    /// also across the sign ambiguity of the quaternion; the identity gives the identity exactly.
    #[test]
    fn half_rotation_is_the_rotation_by_the_mean_angle() {
        let a = unit([0.3, -1.0, 0.4]);
        for (t0, t1) in [(0.1, 0.5), (-2.0, 2.5), (3.0, -3.0)] {
            let q0 = Quaternion::of_rotation::<3>(&rotation(a, t0)).unwrap();
            let q1 = Quaternion::of_rotation::<3>(&rotation(a, t1)).unwrap();
            let mut mean = 0.5 * (t0 + t1);
            if (t1 - t0).abs() > std::f64::consts::PI {
                mean += std::f64::consts::PI;
            }
            let half = q0.half_rotation_to::<3>(&q1);
            assert!((half - rotation(a, mean)).norm() < 1e-14, "{t0} {t1}");
        }
        let id = Quaternion::of_rotation::<3>(&Tensor3::identity()).unwrap();
        assert_eq!(id.half_rotation_to::<3>(&id), Tensor3::identity());
    }

    /// For a smooth motion `F(t) = R(t) U(t)`, the half rotation between the polar rotations of
    /// `F_n` and `F_n+1` and the polar rotation of their mean differ by `O(dt^2)`: halving the
    /// step quarters the difference.
    #[test]
    fn half_rotation_and_polar_rotation_of_the_mean_agree_to_second_order() {
        let a = unit([1.0, 0.5, -0.2]);
        let f = |t: f64| {
            let u = Tensor3::new(
                1.0 + 0.2 * t,
                0.05 * t,
                0.0,
                0.05 * t,
                1.0 - 0.1 * t,
                0.03 * t,
                0.0,
                0.03 * t,
                1.0 + 0.04 * t,
            );
            rotation(a, 0.8 * t + 0.3 * t * t) * u
        };
        let difference = |dt: f64| {
            let (f0, f1) = (f(0.5), f(0.5 + dt));
            let fm = (f0 + f1) * 0.5;
            let [r0, r1, rm] = polar_rotations([&f0, &f1, &fm]);
            let q0 = Quaternion::of_rotation::<3>(&r0).unwrap();
            let q1 = Quaternion::of_rotation::<3>(&r1).unwrap();
            (q0.half_rotation_to::<3>(&q1) - rm).norm()
        };
        let (d1, d2) = (difference(0.02), difference(0.01));
        assert!(d1 > 0.0 && (d1 / d2 - 4.0).abs() < 0.2, "{d1} {d2}");
    }

    /// A 2D rotation's quaternion has exact zeros off the z axis, and its half rotation
    /// projects back exactly: the 3 x 3 form is the embedding of the 2 x 2 one.
    #[test]
    fn a_2d_half_rotation_is_exactly_embedded() {
        let r2 = |t: f64| Tensor::<2>::new(t.cos(), -t.sin(), t.sin(), t.cos());
        let q0 = Quaternion::of_rotation::<2>(&r2(0.4)).unwrap();
        let q1 = Quaternion::of_rotation::<2>(&r2(2.9)).unwrap();
        assert_eq!((q0.0[1], q0.0[2], q1.0[1], q1.0[2]), (0.0, 0.0, 0.0, 0.0));
        let h3 = q0.half_rotation_to::<3>(&q1);
        assert_eq!(embed(&q0.half_rotation_to::<2>(&q1), 1.0), h3);
    }

    /// An improper orthogonal matrix (an inverted `F`'s polar factor) gives no rotation.
    #[test]
    fn a_reflection_is_not_a_known_rotation() {
        let m = Tensor3::from_diagonal(&nalgebra::Vector3::new(-1.0, 1.0, 1.0));
        assert!(Quaternion::of_rotation::<3>(&m).is_none());
        assert!(!Rotation::of_quaternion(&None).is_known());
        assert!(!Rotation::default().is_known());
        let identity = Quaternion::of_rotation::<3>(&Tensor3::identity());
        assert!(Rotation::of_quaternion(&identity).is_known());
    }

    /// The parameters give back the quaternion (up to its sign) at every angle, a half turn
    /// included, and the identity exactly.
    #[test]
    fn rodrigues_parameters_give_back_the_quaternion() {
        let a = unit([0.3, -1.0, 0.4]);
        for theta in [1e-9, 0.5, 2.0, 3.1, std::f64::consts::PI, 3.2, 5.0, 6.2] {
            let (c, s) = ((theta / 2.0).cos(), (theta / 2.0).sin());
            let q = Quaternion([c, s * a[0], s * a[1], s * a[2]]);
            let p = Rotation::of_quaternion(&Some(q));
            assert!(p.is_known());
            let back = p.quaternion();
            let sign = if c < 0.0 { -1.0 } else { 1.0 };
            for k in 0..4 {
                assert!(
                    (back.0[k] - sign * q.0[k]).abs() < 1e-15,
                    "{theta} {back:?}"
                );
            }
        }
        let identity = Quaternion([1.0, 0.0, 0.0, 0.0]);
        assert_eq!(
            Rotation::of_quaternion(&Some(identity)).quaternion(),
            identity
        );
    }

    /// The mirror image `M R M` of a rotation has the mirrored parameters.
    #[test]
    fn the_mirrored_parameters_are_those_of_the_mirrored_rotation() {
        let r = rotation(unit([0.3, -1.0, 0.4]), 0.9);
        let of = |r: &Tensor3| Rotation::of_quaternion(&Quaternion::of_rotation::<3>(r));
        for signs in [[-1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, -1.0, -1.0]] {
            let m = Tensor3::from_diagonal(&nalgebra::Vector3::from(signs));
            let (mirrored, p) = (of(&(m * r * m)), of(&r).mirrored(signs));
            for k in 0..3 {
                assert!((p.0[k] - mirrored.0[k]).abs() < 1e-15, "{signs:?}");
            }
        }
        assert!(!Rotation::UNKNOWN.mirrored([-1.0, 1.0, 1.0]).is_known());
    }
}
