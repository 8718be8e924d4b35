//! What opens between particles: the damage and contact models of a simulation.
//!
//! The models a material selects (`material::DamageModel`) are applied by: the seed's bond
//! damage ([`bond`]).

pub mod bond;
