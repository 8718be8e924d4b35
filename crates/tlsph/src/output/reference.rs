//! Measured traces: a gauge trace to overlay on `gauges.png` (`tlsph plot OUT --reference
//! FILE.csv`), and a velocity trace for `tlsph spall TRACE.csv`.
//!
//! Format: two columns, time in microseconds and stress in GPa with compression positive (as
//! gauge records are published), or, for `tlsph spall`, time in microseconds and velocity in
//! m/s, one sample per line. Columns are separated by a comma, a
//! semicolon, a tab or spaces. Lines that are empty or start with `#` are skipped, and so is a
//! first line that is not two numbers (a header such as `time_us,stress_GPa`). A header that
//! names the time's unit (`time_us`, `time (s)`, `t [ns]`; `s`, `ms`, `us`, `µs`, `ns`, `ps`)
//! sets it; without one the time is in us, and a time column that cannot be in us (the whole
//! record shorter than 1 ns, as a column in s is: a run's `gauges.csv`) is refused. At least
//! two samples are needed; every value must be a finite number.

use crate::error::{Error, Result};
use std::path::Path;

/// A measured trace, in the units of the figure.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceTrace {
    /// Legend entry: the file's name without its extension.
    pub label: String,
    /// Time (us).
    pub time_us: Vec<f64>,
    /// Stress (GPa), compression positive.
    pub stress_gpa: Vec<f64>,
}

fn fields(line: &str) -> Vec<&str> {
    line.split([',', ';', '\t', ' '])
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect()
}

/// Parses the text of a reference trace; `path` names it in errors.
pub fn parse_reference(text: &str, path: &Path) -> Result<ReferenceTrace> {
    parse_columns(text, path, "time in us, stress in GPa")
}

/// A measured velocity trace for `tlsph spall TRACE.csv`: time (us) and velocity (m/s), in
/// the format of the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityTrace {
    /// The file's name without its extension.
    pub label: String,
    /// Time (s).
    pub time: Vec<f64>,
    /// Velocity (m/s).
    pub velocity: Vec<f64>,
}

/// Reads a velocity trace (time in us, velocity in m/s; the format of the module
/// documentation) and converts its time to s.
pub fn read_velocity_trace(path: &Path) -> Result<VelocityTrace> {
    let t = parse_columns(&read_text(path)?, path, "time in us, velocity in m/s")?;
    Ok(VelocityTrace {
        label: t.label,
        time: t.time_us.iter().map(|t| t * 1e-6).collect(),
        velocity: t.stress_gpa,
    })
}

fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    String::from_utf8(bytes).map_err(|_| Error::Reference {
        path: path.to_path_buf(),
        line: 0,
        reason: "not a text file (UTF-8 expected)".into(),
    })
}

/// The unit of the time column named in a header's first field (`time_us`, `time (s)`,
/// `t [ns]`): its name and its length in us. `None` where the header names no time unit.
fn time_unit(header: &str) -> Option<(&'static str, f64)> {
    // The first column's name: up to the first comma, semicolon or tab (a name may hold a
    // space: `time (s)`).
    let first = header.split([',', ';', '\t']).next()?.to_lowercase();
    first
        .split(|c: char| !c.is_alphanumeric())
        .find_map(|word| match word {
            "s" | "sec" => Some(("s", 1e6)),
            "ms" => Some(("ms", 1e3)),
            "us" | "µs" | "μs" => Some(("us", 1.0)),
            "ns" => Some(("ns", 1e-3)),
            "ps" => Some(("ps", 1e-6)),
            _ => None,
        })
}

/// A record shorter than this (in us) cannot be a plate-impact trace in us: its time column is
/// in another unit (1 ns).
const SHORTEST_RECORD_US: f64 = 1e-3;

/// The two columns of a trace file; `columns` names them in errors.
fn parse_columns(text: &str, path: &Path, columns: &str) -> Result<ReferenceTrace> {
    let bad = |line: usize, reason: String| Error::Reference {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut trace = ReferenceTrace {
        label: path
            .file_stem()
            .map_or_else(|| String::from("measured"), |s| s.to_string_lossy().into()),
        time_us: Vec::new(),
        stress_gpa: Vec::new(),
    };
    let mut first = true;
    let mut unit = None;
    let mut header_line = 1;
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let f = fields(line);
        let numbers: Option<Vec<f64>> = f.iter().map(|s| s.parse::<f64>().ok()).collect();
        let is_header = first && numbers.is_none();
        first = false;
        if is_header {
            unit = time_unit(line);
            header_line = n + 1;
            continue;
        }
        match numbers.as_deref() {
            Some([t, s]) if t.is_finite() && s.is_finite() => {
                trace.time_us.push(*t);
                trace.stress_gpa.push(*s);
            }
            Some([_, _]) => return Err(bad(n + 1, "values must be finite numbers".into())),
            _ => {
                return Err(bad(
                    n + 1,
                    format!(
                        "expected two numbers ({columns}), got `{}`",
                        line.chars().take(60).collect::<String>()
                    ),
                ))
            }
        }
    }
    if trace.time_us.len() < 2 {
        return Err(bad(
            text.lines().count(),
            format!(
                "needs at least two samples ({columns}), found {}",
                trace.time_us.len()
            ),
        ));
    }
    match unit {
        Some((_, us)) => trace.time_us.iter_mut().for_each(|t| *t *= us),
        None => {
            let (lo, hi) = trace
                .time_us
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &t| (a.min(t), b.max(t)));
            if hi - lo < SHORTEST_RECORD_US {
                return Err(bad(
                    header_line,
                    format!(
                        "the time column runs from {lo:e} to {hi:e}: in us (the default) the \
                         record would last {:.3} ps, so its time is in another unit (s, as in \
                         a run's gauges.csv?); name the unit in the header, e.g. `time_s` or \
                         `time (s)`, or give the time in us",
                        (hi - lo) * 1e6
                    ),
                ));
            }
        }
    }
    Ok(trace)
}

/// Reads a reference trace file (format in the module documentation).
pub fn read_reference(path: &Path) -> Result<ReferenceTrace> {
    parse_reference(&read_text(path)?, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_headers_comments_and_separators() {
        let text = "# VISAR, shot 12\ntime_us,stress_GPa\n0.0, 0.0\n1.5;0.98\n2.0\t0.5\n3 0.1\n";
        let t = parse_reference(text, Path::new("data/shot12.csv")).unwrap();
        assert_eq!(t.label, "shot12");
        assert_eq!(t.time_us, [0.0, 1.5, 2.0, 3.0]);
        assert_eq!(t.stress_gpa, [0.0, 0.98, 0.5, 0.1]);
    }

    #[test]
    fn the_header_names_the_time_unit_and_a_time_in_s_is_not_read_as_us() {
        let p = Path::new("gauges.csv");
        let t = parse_reference("time (s),stress\n0,0\n2e-6,1.0\n", p).unwrap();
        assert_eq!(t.time_us, [0.0, 2.0]);
        let t = parse_reference("t_ns;s\n0;0\n1500;1.0\n", p).unwrap();
        assert_eq!(t.time_us, [0.0, 1.5]);
        let t = parse_reference("time_us,s\n0,0\n1.5,1.0\n", p).unwrap();
        assert_eq!(t.time_us, [0.0, 1.5]);
        // A run's gauges.csv: `time` in s, no unit named.
        let e = parse_reference("time,free_surface\n0,0\n4e-6,300\n", p)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("another unit") && e.contains("`time (s)`"),
            "{e}"
        );
    }

    #[test]
    fn bad_files_name_the_line() {
        let p = Path::new("m.csv");
        let e = parse_reference("t,s\n0,1\n1,2,3\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("m.csv") && e.contains("line 3"), "{e}");
        let e = parse_reference("0,1\nx,y\n", p).unwrap_err().to_string();
        assert!(e.contains("line 2"), "{e}");
        let e = parse_reference("0,nan\n1,2\n", p).unwrap_err().to_string();
        assert!(e.contains("finite"), "{e}");
        let e = parse_reference("t,s\n0,1\n", p).unwrap_err().to_string();
        assert!(e.contains("at least two samples"), "{e}");
    }
}
