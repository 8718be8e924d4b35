//! `tlsph validate`: the validation runs of docs/validation.md (sections 2 and 3, the
//! targets the regression tests in `crates/tlsph/tests/regression/` assert), read with one
//! implementation of the gauge features for the tests and the command, and written as a
//! report with figures.
//!
//! * [`features`]: the gauge-trace features and the RMS difference of two traces;
//! * [`shocked`], [`spalled`], [`column`](mod@column), [`turned`]: the records of the canonical runs (1D
//!   without and with damage, 2D/3D columns, periodic columns on turned lattices);
//! * [`cases`]: the case files the runs read, built into the library;
//! * [`check`]: one row of the report, a measured value against its target;
//! * [`suite`]: which runs each [`Mode`] makes and the checks of each;
//! * [`report`]: `report.md`, `report.html` and the figures.

pub mod cases;
pub mod check;
pub mod column;
pub mod features;
pub mod numbers;
pub mod report;
pub mod shocked;
pub mod spalled;
pub mod suite;
pub mod turned;

pub use check::Check;
pub use features::{rms_difference, Features, Trace};
pub use suite::{run, Group, Mode, Report};
