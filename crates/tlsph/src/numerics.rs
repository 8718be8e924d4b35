//! All numerical knobs in one place, each with its default.

use crate::kernel::Kernel;
use serde::{Deserialize, Serialize};

/// Most particles in one rayon task of the stress and force loops. Without a bound rayon
/// splits a loop into a few large pieces (it splits further only when a piece is stolen), and
/// when the machine takes a core away from a thread in the middle of one, the other thread has
/// nothing left to steal and waits at the end of the loop. Pieces of 256 particles (about
/// 14,000 bonds in 3D, a few tenths of a millisecond) leave it the rest of the work instead.
pub const PARALLEL_GRAIN: usize = 256;

/// Numerical parameters of a simulation. `Default` gives the values the validation cases use.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    /// Courant number `C` of the time step `dt = C min_i h / (Q_i + sqrt(Q_i^2 + c_i^2))`,
    /// `Q_i = C_Q l |tr d_i| + C_L c_i` (the viscous signal speed); default 0.3.
    pub cfl: f64,
    /// `h / dx`; default 1.2 (56 neighbours on a 3D cubic lattice, 4 in 1D).
    pub smoothing_ratio: f64,
    /// Kernel; default cubic spline.
    pub kernel: Kernel,
    /// Quadratic bulk-viscosity coefficient `C_Q`; default 1.5 (LS-DYNA, docs/physics.md 1.7).
    pub viscosity_quadratic: f64,
    /// Linear bulk-viscosity coefficient `C_L`; default 0.3. LS-DYNA uses 0.06 on a staggered
    /// grid, whose shock front is two to three cells wide; a TLSPH front is spread over the
    /// kernel (about 2h), so the rates in it are smaller and 0.06 leaves a post-shock ringing of
    /// 0.5 % in J (wavelength about 8 dx) that cycles copper through reverse yield and relaxes
    /// its deviator from 2Y/3 to about Y/10. With 0.3 the front is monotone and the shocked
    /// state is the elastic-plastic Hugoniot state (5.698 GPa for the canonical case). The
    /// spall cut count is no reason for 0.06 either: it moves the extra cut from dx = 10 um to
    /// 5 um (docs/spall-study.md).
    pub viscosity_linear: f64,
    /// Hourglass coefficient `alpha` of the viscous pair control (see `hourglass`); default
    /// 1.0. Zero switches the control off.
    pub hourglass: f64,
    /// Stiffness coefficient `beta` of the gap control across bonded material interfaces
    /// (see `hourglass`); default 1.0.
    pub interface_stiffness: f64,
    /// Damping coefficient of the same gap control (its `alpha`); default 1.0. It is apart
    /// from `hourglass` so that switching the hourglass control off keeps the interface
    /// coupled and damped.
    pub interface_damping: f64,
    /// Most Newton/secant sweeps of the contact/opening return map per step; default 30.
    pub opening_iterations: usize,
    /// `kappa` of the viscous term of the faces' opening law (`cracks`),
    /// `kappa sigma_s (delta - delta_n) / D_c`; default 1.5. Above 1 it makes the return map of
    /// a step unique (its law increasing in the opening), and it vanishes as `dt -> 0`.
    pub opening_regularisation: f64,
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            cfl: 0.3,
            smoothing_ratio: 1.2,
            kernel: Kernel::CubicSpline,
            viscosity_quadratic: 1.5,
            viscosity_linear: 0.3,
            hourglass: 1.0,
            interface_stiffness: 1.0,
            interface_damping: 1.0,
            opening_iterations: 30,
            opening_regularisation: 1.5,
        }
    }
}

impl Numerics {
    /// Checks the values; returns the key and reason of the first bad one.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if !(self.cfl > 0.0 && self.cfl <= 1.0) {
            return Err(("cfl", format!("must be in (0, 1], got {}", self.cfl)));
        }
        if !(self.smoothing_ratio >= 0.6 && self.smoothing_ratio <= 3.0) {
            return Err((
                "smoothing_ratio",
                format!("must be in [0.6, 3], got {}", self.smoothing_ratio),
            ));
        }
        for (k, v) in [
            ("viscosity_quadratic", self.viscosity_quadratic),
            ("viscosity_linear", self.viscosity_linear),
            ("hourglass", self.hourglass),
            ("interface_stiffness", self.interface_stiffness),
            ("interface_damping", self.interface_damping),
            ("opening_regularisation", self.opening_regularisation),
        ] {
            if !(v >= 0.0 && v.is_finite() && v < 100.0) {
                return Err((k, format!("must be in [0, 100), got {v}")));
            }
        }
        if self.opening_iterations == 0 || self.opening_iterations > 1000 {
            return Err((
                "opening_iterations",
                format!("must be in [1, 1000], got {}", self.opening_iterations),
            ));
        }
        Ok(())
    }
}
