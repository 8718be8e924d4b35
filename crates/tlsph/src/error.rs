//! The one error type of the library. User input never panics: every failure is an [`Error`].

use std::path::PathBuf;

/// Everything that can go wrong while reading a case, building a simulation, running it or
/// writing its outputs.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The case file is not valid TOML; `line` and `column` are 1-based.
    #[error("{path}: TOML syntax error at line {line}, column {column}: {message}")]
    Syntax {
        /// File that failed to parse.
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// A key of the case is missing, unknown, of the wrong type or has a non-physical value.
    #[error("invalid case: `{key}`: {reason}")]
    Invalid {
        /// Dotted path of the offending key, e.g. `material.copper.eos.c0`.
        key: String,
        /// Why it was rejected.
        reason: String,
    },
    /// The case needs more memory than the machine has (or than `--memory-limit` allows),
    /// by the estimate made from its geometry before anything is built (`memory`).
    #[error(
        "`{key}`: the case needs about {} of memory at its peak ({counts}), more than the {} \
         it may have ({origin}); {hint}",
        format_bytes(*.needed),
        format_bytes(*.available as f64)
    )]
    Memory {
        /// The key to change (the spacing).
        key: String,
        /// The estimated peak resident memory (B).
        needed: f64,
        /// The memory there is (B).
        available: u64,
        /// Where that figure comes from (`MemAvailable in /proc/meminfo`, `--memory-limit`).
        origin: String,
        /// What the estimate counts.
        counts: String,
        /// What to change.
        hint: String,
    },
    /// A `--set KEY=VALUE` override could not be applied.
    #[error("--set {key}: {reason}")]
    Override {
        /// The dotted key given on the command line.
        key: String,
        /// Why it could not be applied.
        reason: String,
    },
    /// The run went unstable: the state of a particle is no longer physical.
    #[error("run became unstable at step {step} (t = {time:.6e} s): particle {particle} of body `{body}`: {reason}")]
    Unstable {
        /// Step at which the check failed.
        step: u64,
        /// Simulated time at that step (s).
        time: f64,
        /// Index of the particle (as in `final.csv`).
        particle: usize,
        /// Name of the particle's body.
        body: String,
        /// What was found (NaN, J <= 0, ...).
        reason: String,
    },
    /// The run was interrupted (SIGINT) and stopped cleanly.
    #[error("run interrupted at step {step} (t = {time:.6e} s); outputs written so far are kept")]
    Interrupted {
        /// Step at which the run stopped.
        step: u64,
        /// Simulated time at that step (s).
        time: f64,
    },
    /// A checkpoint cannot be used for a restart.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The checkpoint file.
        path: String,
        /// Why it is refused.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A measured trace given to `tlsph plot --reference` is not two columns of numbers.
    #[error("reference trace {path}, line {line}: {reason}")]
    Reference {
        /// The file concerned.
        path: PathBuf,
        /// 1-based line of the problem (0: the whole file).
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// Drawing a figure failed.
    #[error("figure {path}: {reason}")]
    Plot {
        /// The figure concerned.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Invalid {
            key: key.into(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with the library's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// A size in bytes for people: `812 kB`, `2.1 GB`, `1.6 TB` (SI units, powers of 1000).
pub fn format_bytes(bytes: f64) -> String {
    if !bytes.is_finite() {
        return String::from("more than can be counted");
    }
    const UNITS: [&str; 7] = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut value = bytes.max(0.0);
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < UNITS.len() {
        value /= 1000.0;
        unit += 1;
    }
    if unit + 1 == UNITS.len() && value >= 1000.0 {
        return format!("{bytes:.1e} B");
    }
    if value < 10.0 && unit > 0 {
        format!("{value:.2} {}", UNITS[unit])
    } else if value < 100.0 && unit > 0 {
        format!("{value:.1} {}", UNITS[unit])
    } else {
        format!("{value:.0} {}", UNITS[unit])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_as_si_units() {
        assert_eq!(format_bytes(812.0), "812 B");
        assert_eq!(format_bytes(2.14e9), "2.14 GB");
        assert_eq!(format_bytes(1.6e12), "1.60 TB");
        assert_eq!(format_bytes(45.3e6), "45.3 MB");
        assert_eq!(format_bytes(f64::INFINITY), "more than can be counted");
    }
}
