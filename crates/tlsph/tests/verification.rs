//! Verification tests with closed-form answers: validation.md section 1, tests T1-T12.
//!
//! One integration-test binary, one module per topic. Every test states the closed form it
//! compares with and the tolerance, taken from `validation.md`; a test that fails is
//! information about the code or the reference, never a reason to widen the tolerance.

mod support;

mod conservation;
mod equilibrium;
mod hourglass_mode;
mod kernel_moments;
mod objectivity;
mod patch;
mod waves;
