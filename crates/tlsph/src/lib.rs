//! # tlsph
//!
//! Total-Lagrangian Smoothed Particle Hydrodynamics for dynamic fracture of solids, with
//! damage on the particle-particle interaction area, aimed at plate-impact spall experiments in
//! 1D, 2D and 3D through one generic code path (`Simulation<D>`).
//!
//! The order of the stages of a step is documented in [`simulation`]; the physics of each
//! stage in its module: [`kernel`], [`kinematics`], [`material`], [`forces`], [`hourglass`],
//! [`contact`], [`integrate`], [`gauge`].

pub mod bonds;
pub mod case;
pub mod contact;
pub mod damage;
pub mod dim;
pub mod error;
pub mod forces;
pub mod gauge;
pub mod hourglass;
pub mod integrate;
pub mod kernel;
pub mod kinematics;
pub mod material;
pub mod numerics;
pub mod output;
pub mod particles;
pub mod planes;
pub mod setup;
pub mod simulation;
pub mod stress;

pub use error::{Error, Result};
pub use gauge::{Gauge, Quantity};
pub use kernel::Kernel;
pub use material::{Eos, Material, Strength};
pub use numerics::Numerics;
pub use setup::{BodySetup, InterfaceKind, InterfaceSetup, Setup};
pub use simulation::Simulation;
