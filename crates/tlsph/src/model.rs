//! The model of a simulation: its materials, its bodies and its numerical parameters, with the
//! material constants each particle's loops read (hourglass impedance, ambient modulus).

use crate::material::{BulkViscosity, Material};
use crate::numerics::Numerics;

/// A body of the simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name from the case file.
    pub name: String,
    /// Index into [`Model::materials`].
    pub material: usize,
    /// Reference box, lower corner (m).
    pub lo: Vec<f64>,
    /// Reference box, upper corner (m).
    pub hi: Vec<f64>,
}

/// Materials, bodies and numerics.
#[derive(Debug, Clone)]
pub struct Model {
    materials: Vec<Material>,
    material_names: Vec<String>,
    bodies: Vec<Body>,
    numerics: Numerics,
    impedance: Vec<f64>,
    modulus: Vec<f64>,
    viscosity: BulkViscosity,
}

impl Model {
    /// The model of `bodies` of `materials` (named `material_names`), with `numerics`, on a
    /// lattice of spacing `spacing` (m); `material_of` gives each particle's material.
    pub fn new(
        materials: Vec<Material>,
        material_names: Vec<String>,
        bodies: Vec<Body>,
        numerics: Numerics,
        spacing: f64,
        material_of: &[u16],
    ) -> Self {
        let mat = |i: usize| &materials[material_of[i] as usize];
        let n = material_of.len();
        let impedance = (0..n).map(|i| mat(i).impedance0()).collect();
        let modulus = (0..n)
            .map(|i| mat(i).density * mat(i).longitudinal_speed0().powi(2))
            .collect();
        let viscosity = BulkViscosity {
            quadratic: numerics.viscosity_quadratic,
            linear: numerics.viscosity_linear,
            length: spacing,
        };
        Model {
            materials,
            material_names,
            bodies,
            numerics,
            impedance,
            modulus,
            viscosity,
        }
    }

    /// Materials.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// Material names, in the order of [`Model::materials`].
    pub fn material_names(&self) -> &[String] {
        &self.material_names
    }

    /// Bodies.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Numerical parameters.
    pub fn numerics(&self) -> &Numerics {
        &self.numerics
    }

    /// Changes the numerical parameters (the bulk viscosity's with them).
    pub fn set_numerics(&mut self, numerics: Numerics) {
        self.numerics = numerics;
        self.viscosity.quadratic = numerics.viscosity_quadratic;
        self.viscosity.linear = numerics.viscosity_linear;
    }

    /// Hourglass impedance of each particle (kg/(m^2 s)).
    pub fn impedance(&self) -> &[f64] {
        &self.impedance
    }

    /// Ambient longitudinal modulus `rho0 c_L0^2` of each particle (Pa).
    pub fn modulus(&self) -> &[f64] {
        &self.modulus
    }

    /// Bulk-viscosity parameters.
    pub fn viscosity(&self) -> BulkViscosity {
        self.viscosity
    }
}
