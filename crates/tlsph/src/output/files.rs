//! Small file helpers of the output stage: atomic writes and line-flushed CSV tables.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The copy of the case as run (overrides applied) in the output directory, which the
/// figures and a restart read back.
pub const CASE_COPY: &str = "case.toml";

/// Writes `contents` to `path` atomically: to `path.tmp`, then a rename, so a reader (or a
/// crash) never sees half a file.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(contents))
}

/// [`write_atomic`] of what `body` writes (buffered).
pub fn write_atomic_with(
    path: &Path,
    body: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let tmp = path.with_extension("tmp");
    let run = || -> std::io::Result<()> {
        let mut w = BufWriter::with_capacity(1 << 20, File::create(&tmp)?);
        body(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    };
    run().map_err(|e| Error::io(path, e))
}

/// A CSV table written row by row and flushed after every row, so an interrupted run keeps
/// every row written so far.
#[derive(Debug)]
pub struct CsvTable {
    path: PathBuf,
    out: BufWriter<File>,
    /// The line buffer of [`CsvTable::row`].
    line: String,
    /// Significant digits of the values after the first column (the time, always in full);
    /// `None`: every value in full.
    digits: Option<usize>,
}

impl CsvTable {
    /// Creates the file and writes the header.
    pub fn create(path: &Path, header: &[String]) -> Result<Self> {
        let file = File::create(path).map_err(|e| Error::io(path, e))?;
        let mut t = CsvTable {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            line: String::new(),
            digits: None,
        };
        t.write_line(&header.join(","))?;
        Ok(t)
    }

    /// Reopens a table of a stopped run for appending: keeps the header and the rows with
    /// time (first column) up to `until` (s), drops later rows and a last line cut short.
    pub fn resume(path: &Path, until: f64) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let mut kept = String::new();
        for (n, line) in text.split_inclusive('\n').enumerate() {
            let time = line
                .split(',')
                .next()
                .and_then(|t| t.trim().parse::<f64>().ok());
            let cut_short = !line.ends_with('\n');
            if cut_short || (n > 0 && !time.is_some_and(|t| t <= until)) {
                break;
            }
            kept.push_str(line);
        }
        write_atomic(path, kept.as_bytes())?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        Ok(CsvTable {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            line: String::new(),
            digits: None,
        })
    }

    /// The table with its values after the first column rounded to `digits` significant
    /// digits (at least 1), each written as the shortest number that reads back as the
    /// rounded value (`-1.23457e9`; zero as `0`).
    pub fn with_significant_digits(mut self, digits: usize) -> Self {
        self.digits = Some(digits.max(1));
        self
    }

    /// Appends one row of numbers (full precision, or the values after the first rounded to
    /// [`CsvTable::with_significant_digits`]), formatted into one line buffer kept from row to
    /// row (the x-t tables write hundreds of numbers a row, hundreds of rows a run).
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        use std::fmt::Write as _;
        let mut line = std::mem::take(&mut self.line);
        line.clear();
        for (k, v) in values.iter().enumerate() {
            if k > 0 {
                line.push(',');
            }
            // Writing into a `String` cannot fail.
            match self.digits.filter(|_| k > 0 && v.is_finite()) {
                Some(d) => {
                    let rounded: f64 = format!("{v:.p$e}", p = d - 1).parse().unwrap_or(*v);
                    // Zero, the most frequent value of the damage history, in one character.
                    if rounded == 0.0 {
                        line.push('0');
                    } else {
                        let _ = write!(line, "{rounded:e}");
                    }
                }
                None => {
                    let _ = write!(line, "{v:e}");
                }
            }
        }
        let written = self.write_line(&line);
        self.line = line;
        written
    }

    fn write_line(&mut self, line: &str) -> Result<()> {
        writeln!(self.out, "{line}")
            .and_then(|_| self.out.flush())
            .map_err(|e| Error::io(&self.path, e))
    }
}

/// Reads a numeric CSV written by [`CsvTable`]: the header and the rows.
pub fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let row: std::result::Result<Vec<f64>, _> =
            line.split(',').map(|s| s.trim().parse::<f64>()).collect();
        match row {
            Ok(r) if r.len() == header.len() => rows.push(r),
            // A last line cut by a crash is skipped; anything else is an error.
            _ if n + 2 == text.lines().count() => {}
            _ => {
                return Err(Error::io(
                    path,
                    std::io::Error::new(
                        std::io::ErrorKind::InvalidData,
                        format!("line {}: not {} numbers", n + 2, header.len()),
                    ),
                ))
            }
        }
    }
    Ok((header, rows))
}

/// Peak resident memory of this process (bytes) (`VmHWM`), 0 where unknown.
pub fn peak_memory_bytes() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounded_tables_keep_the_time_in_full_and_six_digits_of_the_rest() {
        let dir = std::env::temp_dir().join(format!("tlsph-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("xt.csv");
        let header = ["time", "a", "b", "c"].map(String::from);
        let mut t = CsvTable::create(&path, &header)
            .unwrap()
            .with_significant_digits(6);
        t.row(&[1.2345678901234e-7, -1.234567890123e9, 0.0, f64::NAN])
            .unwrap();
        drop(t);
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, "time,a,b,c\n1.2345678901234e-7,-1.23457e9,0,NaN\n");
        let (_, rows) = read_csv(&path).unwrap();
        assert!((rows[0][1] / -1.234567890123e9 - 1.0).abs() < 5e-6);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
