//! Particle state as a struct of arrays, grouped by the stage that writes each group, so a stage
//! can borrow `&Reference`, `&Thermo` and `&mut Motion` at once and its signature shows its
//! data flow.
//!
//! Particle `i` sits at index `i` of every array. Particles are sorted once at set-up by lattice
//! layer along x (then by body and the remaining coordinates); in TLSPH neighbours never change,
//! so the order is kept for the whole run.

mod lattice;

pub use lattice::{
    dividing_hint, dividing_spacings, fill_box, fill_box_turned, format_spacing, integer_points,
    Lattice,
};

use crate::dim::{Tensor, Tensor3, Vector};
use crate::material::PointState;

/// Frozen reference-configuration data.
#[derive(Debug, Clone, Default)]
pub struct Reference<const D: usize> {
    /// Reference positions `X` (m).
    pub x0: Vec<Vector<D>>,
    /// Reference volumes `V0` (m^D) (per unit area in 1D, per unit length in 2D).
    pub volume0: Vec<f64>,
    /// Masses `m = rho0 V0` (kg, per unit area in 1D, per unit length in 2D).
    pub mass: Vec<f64>,
    /// Index of the particle's body in the simulation's body list.
    pub body: Vec<u16>,
    /// Index of the particle's material.
    pub material: Vec<u16>,
    /// Lattice layer along x (index of the particle's lattice plane normal to x).
    pub layer: Vec<u32>,
    /// Kernel-gradient correction `K_i = B_i^-1` (pseudo-inverse where singular), so that the
    /// corrected gradient is `K_i^T grad_w0` (docs/physics.md 1.2), over all bonds (the bonds
    /// across a bonded material interface are mapped onto the particle's material, `stress`).
    pub correction: Vec<Tensor<D>>,
}

/// Positions, velocities and accelerations.
#[derive(Debug, Clone, Default)]
pub struct Motion<const D: usize> {
    /// Current positions `x` (m).
    pub x: Vec<Vector<D>>,
    /// Velocities `v` (m/s).
    pub v: Vec<Vector<D>>,
    /// Accelerations (m/s^2).
    pub acc: Vec<Vector<D>>,
}

/// Kinematic state derived from the motion.
#[derive(Debug, Clone, Default)]
pub struct Deformation<const D: usize> {
    /// Deformation gradient `F` of the solid (crack openings excluded).
    pub f: Vec<Tensor<D>>,
    /// Rate `F_dot` over the last step (1/s).
    pub f_dot: Vec<Tensor<D>>,
    /// First Piola-Kirchhoff stress times the transposed correction, `P K^T` (Pa), the particle
    /// factor of the pair forces.
    pub pk: Vec<Tensor<D>>,
}

/// Constitutive state, always 3 x 3.
#[derive(Debug, Clone, Default)]
pub struct Thermo {
    /// Carried material state (unrotated deviator, pressure, energy, plastic strain).
    pub state: Vec<PointState>,
    /// Total Cauchy stress, viscous pressure included, tension positive (Pa).
    pub stress: Vec<Tensor3>,
    /// Viscous pressure `q` of the last step (Pa).
    pub viscous_pressure: Vec<f64>,
    /// Longitudinal wave speed (m/s).
    pub sound_speed: Vec<f64>,
    /// Uniaxial tangent `d sigma_xx / d eps_xx` of the last step (Pa).
    pub tangent: Vec<f64>,
}

/// All particle data.
#[derive(Debug, Clone, Default)]
pub struct Particles<const D: usize> {
    /// Frozen reference data.
    pub reference: Reference<D>,
    /// Motion.
    pub motion: Motion<D>,
    /// Kinematics.
    pub deformation: Deformation<D>,
    /// Constitutive state.
    pub thermo: Thermo,
}

impl<const D: usize> Particles<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.reference.x0.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.reference.x0.is_empty()
    }
}
