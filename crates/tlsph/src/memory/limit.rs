//! What the machine has, and the refusal of a case whose estimate exceeds it.
//!
//! The machine's memory is `MemAvailable` of `/proc/meminfo` (Linux): the memory a new process
//! can take without swapping, the page cache it may reclaim included and what other processes
//! hold excluded, which is what decides whether the run is killed for memory. Where the kernel
//! is too old to report it, `MemTotal`. Where neither can be read (not Linux), nothing is
//! refused. A user who knows better (swap, memory that other jobs are about to free, another
//! machine's size for `tlsph check`) gives the limit explicitly ([`Limit::Bytes`], the
//! `--memory-limit` option of `tlsph run` and `tlsph check`). A run over several ranks
//! (docs/parallel.md) holds about `1/N` of the case on each rank, so the whole case's estimate is
//! checked against the memory of all the machines the ranks share ([`Limit::Ranks`]).

use super::{format_bytes, Estimate, FIXED_BYTES};
use crate::error::{Error, Result};

/// The memory a case may need.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Limit {
    /// What the machine has ([`available`]); no limit where that cannot be read.
    #[default]
    Machine,
    /// This many bytes, whatever the machine has.
    Bytes(u64),
    /// A run over `ranks` ranks, `here` of them on this machine: the memory of this machine
    /// (`bytes`, or what it has where `None`) times `ranks / here`, which all the ranks'
    /// machines together have where they are alike.
    Ranks {
        /// This machine's limit (`--memory-limit`), or `None` for what it has.
        bytes: Option<u64>,
        /// Ranks of the run.
        ranks: usize,
        /// Ranks on this machine.
        here: usize,
    },
}

/// The memory there is, and where the figure comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Available {
    /// Bytes.
    pub bytes: u64,
    /// Where it comes from (`MemAvailable in /proc/meminfo`, `--memory-limit`).
    pub source: String,
}

/// An estimate and the limit it was checked against.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Budget {
    /// The case's estimate.
    pub estimate: Estimate,
    /// The limit (`None`: the machine's memory could not be read, and nothing was refused).
    pub available: Option<Available>,
}

impl Budget {
    /// One line for `tlsph check` and `tlsph run`: the estimate, what it counts, and the limit.
    pub fn describe(&self) -> String {
        let limit = match &self.available {
            Some(a) => format!("{} available ({})", format_bytes(a.bytes as f64), a.source),
            None => String::from("the machine's memory is unknown, so nothing is refused"),
        };
        format!("memory: {}; {limit}", self.estimate.describe())
    }
}

/// The value of `key` (in kB) in the text of `/proc/meminfo`, in bytes.
fn meminfo_value(text: &str, key: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line[key.len()..]
        .trim_start_matches(':')
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    kb.checked_mul(1024)
}

/// The machine's memory from the text of `/proc/meminfo`: `MemAvailable`, else `MemTotal`.
fn from_meminfo(text: &str) -> Option<Available> {
    for key in ["MemAvailable", "MemTotal"] {
        if let Some(bytes) = meminfo_value(text, key) {
            return Some(Available {
                bytes,
                source: format!("{key} in /proc/meminfo"),
            });
        }
    }
    None
}

/// The memory a new process can take on this machine (`MemAvailable`, else `MemTotal`, from
/// `/proc/meminfo`); `None` where it cannot be read.
pub fn available() -> Option<Available> {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|text| from_meminfo(&text))
}

/// Reads a size: bytes (`64000000000`, `6.4e10`) or a number with a unit, `kB`, `MB`, `GB`,
/// `TB` (powers of 1000) or `KiB`, `MiB`, `GiB`, `TiB` (powers of 1024), case and a space
/// between them not minded (`64G` is 64 GB).
pub fn parse_size(text: &str) -> std::result::Result<u64, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let value: f64 = number.trim().parse().map_err(|_| {
        format!(
            "`{text}` is not a size (bytes, or a number with kB, MB, GB, TB, KiB, MiB, GiB or TiB)"
        )
    })?;
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kb" => 1e3,
        "m" | "mb" => 1e6,
        "g" | "gb" => 1e9,
        "t" | "tb" => 1e12,
        "kib" => 1024.0,
        "mib" => 1024f64.powi(2),
        "gib" => 1024f64.powi(3),
        "tib" => 1024f64.powi(4),
        other => {
            return Err(format!(
                "`{text}`: unknown unit `{other}` (kB, MB, GB, TB, KiB, MiB, GiB or TiB)"
            ))
        }
    };
    let bytes = value * scale;
    if !(1.0..1.8e19).contains(&bytes) {
        return Err(format!("`{text}` must be a size from 1 byte to 18 EB"));
    }
    Ok(bytes as u64)
}

impl Limit {
    /// The memory this limit allows (`None`: unknown, nothing is refused).
    pub fn resolve(self) -> Option<Available> {
        match self {
            Limit::Machine => available(),
            Limit::Bytes(bytes) => Some(Available {
                bytes,
                source: String::from("--memory-limit"),
            }),
            Limit::Ranks { bytes, ranks, here } => {
                let one = match bytes {
                    Some(b) => Limit::Bytes(b),
                    None => Limit::Machine,
                }
                .resolve()?;
                let here = here.clamp(1, ranks.max(1));
                Some(Available {
                    bytes: (one.bytes as f64 * ranks as f64 / here as f64).min(u64::MAX as f64)
                        as u64,
                    source: format!(
                        "{} x {ranks} ranks / {here} on this machine",
                        format_bytes(one.bytes as f64)
                    ),
                })
            }
        }
    }
}

/// The spacing of a case, for what to change when it is refused.
pub struct Resolution<'a> {
    /// The case's spacing (m).
    pub spacing: f64,
    /// Its dimension.
    pub dimension: usize,
    /// The estimate (B) at another spacing.
    pub estimate_at: &'a dyn Fn(f64) -> f64,
    /// The nearest spacing at or above a spacing that divides every body (`None` on a turned
    /// lattice, which needs none, or where the bodies share no divisor).
    pub dividing: &'a dyn Fn(f64) -> Option<f64>,
}

/// Checks `estimate` against `limit`: a [`Budget`], or [`Error::Memory`] when the case needs
/// more, with the spacing that would fit (`resolution`).
pub fn check(estimate: Estimate, limit: Limit, resolution: &Resolution) -> Result<Budget> {
    let available = limit.resolve();
    let Some(a) = &available else {
        return Ok(Budget {
            estimate,
            available,
        });
    };
    let allowed = a.bytes as f64;
    // A NaN estimate (a geometry the builder will refuse) is not refused here.
    if !(estimate.bytes > allowed) {
        return Ok(Budget {
            estimate,
            available,
        });
    }
    Err(Error::Memory {
        key: String::from("discretisation.spacing"),
        needed: estimate.bytes,
        available: a.bytes,
        origin: a.source.clone(),
        counts: estimate.what(),
        hint: hint(allowed, resolution),
    })
}

/// What to change: the finest spacing (two significant digits, rounded up) whose estimate fits
/// in `allowed`, found by bisection over the spacing's logarithm, and the nearest spacing at or
/// above it that divides every body.
fn hint(allowed: f64, r: &Resolution) -> String {
    let growth = format!("memory grows as dx^-{}", r.dimension);
    let fits = |dx: f64| (r.estimate_at)(dx) <= allowed;
    let (mut lo, mut hi) = (r.spacing.ln(), (r.spacing * 1e12).ln());
    if !(r.spacing > 0.0 && r.spacing.is_finite()) {
        return String::from("the spacing must be a positive length");
    }
    let coarsest = (r.estimate_at)(hi.exp());
    if coarsest <= 1.01 * FIXED_BYTES && coarsest > allowed {
        return format!(
            "tlsph itself takes about {} with any case: give a larger --memory-limit",
            format_bytes(FIXED_BYTES)
        );
    }
    if !fits(hi.exp()) {
        return format!(
            "no spacing up to 1e12 times this one fits ({growth}): make the bodies smaller, or \
             give a larger --memory-limit if the machine has more"
        );
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if fits(mid.exp()) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let dx = hi.exp();
    let magnitude = 10f64.powf(dx.log10().floor() - 1.0);
    let mut rounded = (dx / magnitude).ceil() * magnitude;
    if !fits(rounded) {
        rounded = dx;
    }
    let dividing = match (r.dividing)(rounded) {
        Some(d) if fits(d) => format!(
            ", e.g. {} m, the nearest that divides every body",
            crate::particles::format_spacing(d)
        ),
        _ => String::new(),
    };
    format!(
        "a spacing of {rounded:.2e} m or coarser fits ({growth}){dividing}; or make the bodies \
         smaller, or give --memory-limit if the machine has more than that"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn over_ranks_the_limit_is_the_memory_of_the_machines_the_ranks_share() {
        // 16 ranks, 4 on each machine of 64 GB: the case may take 4 machines' memory.
        let limit = Limit::Ranks {
            bytes: Some(64_000_000_000),
            ranks: 16,
            here: 4,
        };
        let a = limit.resolve().unwrap();
        assert_eq!(a.bytes, 256_000_000_000);
        assert!(
            a.source.contains("16 ranks / 4 on this machine"),
            "{}",
            a.source
        );
    }

    #[test]
    fn the_available_memory_is_read_from_meminfo() {
        let text = "MemTotal:       24683536 kB\nMemFree:        16000000 kB\n\
                    MemAvailable:   23902376 kB\n";
        let a = from_meminfo(text).unwrap();
        assert_eq!(a.bytes, 23_902_376 * 1024);
        assert_eq!(a.source, "MemAvailable in /proc/meminfo");
        let old = from_meminfo("MemTotal: 1000 kB\n").unwrap();
        assert_eq!(
            (old.bytes, old.source.as_str()),
            (1_024_000, "MemTotal in /proc/meminfo")
        );
        assert_eq!(from_meminfo("nothing here"), None);
    }

    #[test]
    fn sizes_are_read_with_their_units() {
        assert_eq!(parse_size("64000000000"), Ok(64_000_000_000));
        assert_eq!(parse_size("6.4e10"), Ok(64_000_000_000));
        assert_eq!(parse_size("64G"), Ok(64_000_000_000));
        assert_eq!(parse_size("64 GB"), Ok(64_000_000_000));
        assert_eq!(parse_size("1.5TB"), Ok(1_500_000_000_000));
        assert_eq!(parse_size("2GiB"), Ok(2 * 1024 * 1024 * 1024));
        assert_eq!(parse_size("512 kib"), Ok(512 * 1024));
        assert!(parse_size("lots").is_err());
        assert!(parse_size("5 parsecs").is_err());
        assert!(parse_size("-3G").is_err());
        assert!(parse_size("nan").is_err());
    }
}
