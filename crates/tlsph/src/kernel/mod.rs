//! Smoothing kernels `W(r, h)` with compact support `2h`, normalised in 1D, 2D and 3D.
//!
//! Both kernels take `q = r / h`. The normalisation constant depends on the dimension `D` and is
//! chosen so that the integral of `W` over the whole space is 1 (docs/physics.md 1.1; checked by
//! the tests to 1e-10).

mod cubic_spline;
mod wendland_c2;

use serde::{Deserialize, Serialize};

/// Kernel family. The reference kernel gradient `grad_w0` is evaluated with it once per bond and
/// per step from the frozen reference positions, so no kernel values are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Kernel {
    /// Cubic B-spline (M4), Monaghan & Lattanzio 1985, in the form of PySPH.
    #[default]
    CubicSpline,
    /// Wendland C2 (Wendland 1995), with the same `2h` support.
    WendlandC2,
}

impl Kernel {
    /// Support radius as a multiple of `h` (both kernels: 2).
    pub const SUPPORT: f64 = 2.0;

    /// Kernel value `W(r, h)` in dimension `D` (m^-D).
    pub fn w<const D: usize>(self, r: f64, h: f64) -> f64 {
        let q = r / h;
        match self {
            Kernel::CubicSpline => cubic_spline::sigma(D) / h.powi(D as i32) * cubic_spline::f(q),
            Kernel::WendlandC2 => wendland_c2::sigma(D) / h.powi(D as i32) * wendland_c2::f(D, q),
        }
    }

    /// Radial derivative `dW/dr` in dimension `D` (m^-(D+1)); zero at `r = 0`.
    pub fn dw_dr<const D: usize>(self, r: f64, h: f64) -> f64 {
        let q = r / h;
        match self {
            Kernel::CubicSpline => {
                cubic_spline::sigma(D) / h.powi(D as i32 + 1) * cubic_spline::df(q)
            }
            Kernel::WendlandC2 => {
                wendland_c2::sigma(D) / h.powi(D as i32 + 1) * wendland_c2::df(D, q)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integral<const D: usize>(k: Kernel, h: f64) -> f64 {
        // Radial quadrature: the surface of the unit sphere in D dimensions times r^(D-1).
        let surface = match D {
            1 => 2.0,
            2 => 2.0 * std::f64::consts::PI,
            _ => 4.0 * std::f64::consts::PI,
        };
        let n = 200_000;
        let dr = 2.0 * h / n as f64;
        // Simpson's rule on [0, 2h]; the kernels are piecewise polynomials of degree <= 5
        // with breakpoints on the grid, so this is accurate to round-off.
        let mut sum = 0.0;
        for k_ in 0..=n {
            let r = k_ as f64 * dr;
            let wgt = if k_ == 0 || k_ == n {
                1.0
            } else if k_ % 2 == 1 {
                4.0
            } else {
                2.0
            };
            sum += wgt * k.w::<D>(r, h) * r.powi(D as i32 - 1);
        }
        surface * sum * dr / 3.0
    }

    #[test]
    fn kernels_integrate_to_one_in_every_dimension() {
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            for h in [1.0, 2.5e-5] {
                let i1 = integral::<1>(k, h);
                let i2 = integral::<2>(k, h);
                let i3 = integral::<3>(k, h);
                for (d, i) in [(1, i1), (2, i2), (3, i3)] {
                    assert!((i - 1.0).abs() < 1e-10, "{k:?} D={d} h={h}: {i}");
                }
            }
        }
    }

    fn check_derivative<const D: usize>(k: Kernel) {
        let h = 1.3;
        for step in 1..400 {
            let r = step as f64 * 0.0065;
            if (r / h - 1.0).abs() < 1e-3 || (r / h - 2.0).abs() < 1e-3 {
                continue;
            }
            let e = 1e-6;
            let fd = (k.w::<D>(r + e, h) - k.w::<D>(r - e, h)) / (2.0 * e);
            let an = k.dw_dr::<D>(r, h);
            assert!((fd - an).abs() < 1e-7, "{k:?} D={D} r={r}: {fd} vs {an}");
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            check_derivative::<1>(k);
            check_derivative::<2>(k);
            check_derivative::<3>(k);
        }
    }

    #[test]
    fn compact_support() {
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            assert_eq!(k.w::<3>(2.0, 1.0), 0.0);
            assert_eq!(k.dw_dr::<2>(2.5, 1.0), 0.0);
            assert!(k.w::<1>(1.99, 1.0) > 0.0);
        }
    }
}
