//! Cubic B-spline (M4) kernel, in the form used by PySPH (docs/physics.md 1.1; Monaghan &
//! Lattanzio 1985):
//!
//! ```text
//! W(q) = sigma_d / h^d * { 1 - 1.5 q^2 + 0.75 q^3   0 <= q < 1
//!                        { 0.25 (2 - q)^3           1 <= q < 2
//!                        { 0                        q >= 2
//! sigma_1 = 2/3,  sigma_2 = 10/(7 pi),  sigma_3 = 1/pi
//! ```

use std::f64::consts::PI;

/// Normalisation `sigma_d` (to be divided by `h^d`).
pub(super) fn sigma(d: usize) -> f64 {
    match d {
        1 => 2.0 / 3.0,
        2 => 10.0 / (7.0 * PI),
        _ => 1.0 / PI,
    }
}

/// Shape function of `q = r/h`.
pub(super) fn f(q: f64) -> f64 {
    if q < 1.0 {
        1.0 - 1.5 * q * q + 0.75 * q * q * q
    } else if q < 2.0 {
        0.25 * (2.0 - q).powi(3)
    } else {
        0.0
    }
}

/// Derivative of the shape function with respect to `q`.
pub(super) fn df(q: f64) -> f64 {
    if q < 1.0 {
        -3.0 * q + 2.25 * q * q
    } else if q < 2.0 {
        -0.75 * (2.0 - q).powi(2)
    } else {
        0.0
    }
}
