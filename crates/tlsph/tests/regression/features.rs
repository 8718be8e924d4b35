//! Gauge-trace features exactly as docs/validation.md section 2 defines them (the library's
//! `tlsph::validation::features`, which `tlsph validate` uses too), and the loading of
//! the cases the tests run.

use std::path::Path;
use tlsph::case::{self, Prepared, PreparedCase};
pub use tlsph::validation::features::{rms_difference, Features, Trace};

/// Loads a case from `cases/` (relative to the workspace root) with overrides.
pub fn prepare(name: &str, overrides: &[&str]) -> Prepared {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../cases")
        .join(name);
    let sets: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = case::load(&path, &sets).expect("case loads");
    case::build(&loaded).expect("case builds")
}

/// The 1D case, or a panic.
pub fn one_d(p: Prepared) -> PreparedCase<1> {
    match p {
        Prepared::One(p) => *p,
        _ => panic!("expected a 1D case"),
    }
}
