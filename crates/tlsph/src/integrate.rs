//! Time integration: velocity Verlet (kick-drift-kick) and the CFL time step.
//!
//! ```text
//! v_{n+1/2} = v_n + dt/2 a_n,   x_{n+1} = x_n + dt v_{n+1/2},   (stress, forces at n+1),
//! v_{n+1} = v_{n+1/2} + dt/2 a_{n+1}
//! ```
//! The time step is `dt = C min_i h / (Q_i + sqrt(Q_i^2 + c_i^2))` with `c_i` the longitudinal
//! wave speed and `Q_i = C_Q l |tr d_i| + C_L c_i` the signal speed of the bulk viscosity (the
//! hydrocode form; docs/physics.md 1.9). The bulk velocity `|v|` is left out on purpose: in a
//! Lagrangian method only relative motion limits the step, and a flyer's speed must not.

use crate::dim::Vector;
use rayon::prelude::*;

/// Stable time step (s).
pub fn stable_dt(
    cfl: f64,
    h: f64,
    length: f64,
    quadratic: f64,
    linear: f64,
    sound_speed: &[f64],
    volumetric_rate: &[f64],
) -> f64 {
    // `min_i a / d_i = a / max_i d_i` exactly (a correctly rounded division is monotonic in its
    // divisor; `d_i >= 0`, and NaN is skipped either way): one division per step, not per
    // particle.
    let largest = sound_speed
        .par_iter()
        .zip(volumetric_rate.par_iter())
        .map(|(&c, &tr)| {
            let q = quadratic * length * tr.abs() + linear * c;
            q + (q * q + c * c).sqrt()
        })
        .reduce(|| 0.0, f64::max);
    cfl * h / largest
}

/// Half kick and drift in one pass: `v += dt/2 a`, then `x += dt v`.
pub fn kick_drift<const D: usize>(
    v: &mut [Vector<D>],
    x: &mut [Vector<D>],
    acc: &[Vector<D>],
    dt: f64,
) {
    v.par_iter_mut()
        .zip(x.par_iter_mut())
        .zip(acc.par_iter())
        .for_each(|((v, x), a)| {
            *v += a * (0.5 * dt);
            *x += *v * dt;
        });
}
