//! Gauge-trace features exactly as docs/validation.md section 2 defines them (the library's
//! `tlsph::validation::features`, which `tlsph validate` uses too), and the loading of
//! the cases the tests run.

use std::path::Path;
use tlsph::case::{self, Prepared, PreparedCase};
pub use tlsph::validation::features::{rms_difference, Features, Trace};

impl Trace {
    /// The early trace after the rise (issue 13 item 6): the largest relative deviation
    /// `|sigma / sigma_plateau - 1|` of the raw samples from the first one that reaches
    /// `(1 - rise) sigma_plateau` to arrival + 0.1 us, and the time of that sample (us).
    pub fn early_deviation(&self, rise: f64) -> (f64, f64) {
        let f = self.features();
        let start = self
            .gpa
            .iter()
            .position(|&g| g >= (1.0 - rise) * f.plateau)
            .unwrap_or(0);
        let mut worst = (0.0, self.t[start] * 1e6);
        for (t, g) in self.t.iter().zip(&self.gpa).skip(start) {
            let us = t * 1e6;
            if us > f.arrival_us + 0.1 {
                break;
            }
            let d = (g / f.plateau - 1.0).abs();
            if d > worst.0 {
                worst = (d, us);
            }
        }
        worst
    }
}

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
