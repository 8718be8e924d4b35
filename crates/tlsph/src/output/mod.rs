//! Outputs: histories (CSV), particle snapshots (VTU + PVD), figures (PNG), the run summary.

pub mod plot;
pub mod vtk;
