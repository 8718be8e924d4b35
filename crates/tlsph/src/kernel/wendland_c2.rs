//! Wendland C2 kernel with support `2h` (docs/physics.md 1.1):
//!
//! ```text
//! 1D:  W = 5/(8h)          (1 - q/2)^3 (1.5 q + 1)
//! 2D:  W = 7/(4 pi h^2)    (1 - q/2)^4 (2 q + 1)
//! 3D:  W = 21/(16 pi h^3)  (1 - q/2)^4 (2 q + 1)
//! ```
//! (Wendland 1995; the 1D member is the C2 function of the 1D family.)

use std::f64::consts::PI;

/// Normalisation `sigma_d` (to be divided by `h^d`).
pub(super) fn sigma(d: usize) -> f64 {
    match d {
        1 => 5.0 / 8.0,
        2 => 7.0 / (4.0 * PI),
        _ => 21.0 / (16.0 * PI),
    }
}

/// Shape function of `q = r/h` in dimension `d`.
pub(super) fn f(d: usize, q: f64) -> f64 {
    if q >= 2.0 {
        return 0.0;
    }
    let t = 1.0 - 0.5 * q;
    if d == 1 {
        t.powi(3) * (1.5 * q + 1.0)
    } else {
        t.powi(4) * (2.0 * q + 1.0)
    }
}

/// Derivative of the shape function with respect to `q` in dimension `d`.
pub(super) fn df(d: usize, q: f64) -> f64 {
    if q >= 2.0 {
        return 0.0;
    }
    let t = 1.0 - 0.5 * q;
    if d == 1 {
        -3.0 * q * t * t
    } else {
        -5.0 * q * t.powi(3)
    }
}
