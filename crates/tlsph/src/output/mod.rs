//! Outputs: histories (CSV), particle snapshots and the crack surface (VTU + PVD), figures
//! (PNG), the run summary.

pub mod analysis;
pub mod checkpoint;
pub mod crack_surface;
pub mod damage_map;
pub mod figures;
pub mod files;
pub mod plot;
pub mod reference;
pub mod run;
pub mod snapshot;
pub mod vtk;

pub use run::{run, run_prepared, CheckpointFate, Progress, RunOptions, Summary};
