//! The documented numbers of the canonical runs, from one place: the runs themselves.
//!
//! The documents quote the numbers of three canonical 1D runs, each run as its case file is
//! (`cases/plate_impact_1d.toml`, `plate_impact_1d_free_surface.toml`,
//! `plate_impact_1d_nodamage.toml`): the gauge plateau, the cut planes, the pullback, the spall
//! strengths. Each quoted number is marked in the Markdown, invisibly,
//! `<!--n KEY-->0.592<!--/n-->`. `tlsph numbers` runs the three cases ([`measure`]) and writes
//! every marked number of [`DOCUMENTS`] anew ([`rewrite`]); `tlsph numbers --check` and the
//! regression test `numbers` compare them instead ([`differences`]), so that a change of the
//! physics that moves a number fails until the documents say it. The wall times
//! (`*.wall_s`) are rewritten but never compared: they are this machine's.
//!
//! Every number is read from the run's own outputs, as a reader of the documents would read
//! it: the spall block of `summary.json`, the cut faces of `faces.csv`, and the features of
//! docs/validation.md ([`super::features`]) of the gauge column of `gauges.csv`.

use super::cases::{self, DAMAGE_1D, FREE_SURFACE_1D, NODAMAGE_1D};
use super::features::Trace;
use crate::error::{Error, Result};
use crate::output::{files::read_csv, RunOptions, Summary};
use std::path::Path;

/// The documents whose marked numbers [`rewrite`] writes, relative to the repository's root.
pub const DOCUMENTS: [&str; 3] = ["README.md", "cases/README.md", "docs/spall-analysis.md"];

/// How a number is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// With this many decimals (`0.592`).
    Decimals(usize),
    /// With this many significant digits, in e-notation (`7.5e4`).
    Significant(usize),
    /// With this many decimals and its sign (`+0.3`, `-23`).
    Signed(usize),
}

/// One documented number.
#[derive(Debug, Clone, PartialEq)]
pub struct Number {
    /// The key of its marks (`1d.pullback`).
    pub key: &'static str,
    /// Its value, in the unit the documents quote it in.
    pub value: f64,
    /// How it is written.
    pub format: Format,
}

impl Number {
    /// The number as the documents write it.
    pub fn text(&self) -> String {
        match self.format {
            Format::Decimals(d) => format!("{:.d$}", self.value),
            Format::Signed(d) => format!("{:+.d$}", self.value),
            Format::Significant(s) => {
                let t = format!("{:.p$e}", self.value, p = s.max(1) - 1);
                t.strip_suffix("e0").map_or(t.clone(), String::from)
            }
        }
    }

    /// Whether [`differences`] compares it: not a wall time.
    pub fn checked(&self) -> bool {
        !self.key.ends_with(".wall_s")
    }
}

/// The spall strength of the first damage model of the case (Pa), `NaN` without one.
fn model_spall_strength(p: &crate::case::Prepared) -> f64 {
    let crate::case::Prepared::One(p) = p else {
        return f64::NAN;
    };
    p.sim
        .model()
        .materials()
        .iter()
        .find_map(|m| m.damage.as_ref().map(|d| d.spall_strength()))
        .unwrap_or(f64::NAN)
}

/// Runs the canonical case `name` as its file is, with its outputs in `dir/NAME` (no figures):
/// its summary, the directory and the spall strength of its damage model (Pa).
fn run_case(name: &str, dir: &Path) -> Result<(Summary, std::path::PathBuf, f64)> {
    let mut prepared = cases::prepare(name, &[])?;
    let sigma_s = model_spall_strength(&prepared);
    let out = dir.join(name.trim_end_matches(".toml"));
    let opts = RunOptions {
        out_dir: Some(out.clone()),
        threads: rayon::current_num_threads(),
        plots: false,
        restart: false,
        keep_checkpoint: false,
    };
    let summary = crate::output::run_prepared(&mut prepared, &opts, &mut |_| true)?;
    Ok((summary, out, sigma_s))
}

/// The window gauge's trace (`gauges.csv`'s column `gauge`, compression positive, GPa).
fn gauge_trace(run: &Path) -> Result<Trace> {
    let (header, rows) = read_csv(&run.join("gauges.csv"))?;
    let column = header
        .iter()
        .position(|h| h == "gauge")
        .ok_or_else(|| Error::invalid("gauges.csv", "no column `gauge`"))?;
    Ok(Trace {
        t: rows.iter().map(|r| r[0]).collect(),
        gpa: rows.iter().map(|r| -r[column] * 1e-9).collect(),
    })
}

/// The cut faces of `faces.csv` (`cut = 1`): reference position X (m) and time of the cut (s),
/// in the order they were cut.
fn cuts(run: &Path) -> Result<Vec<(f64, f64)>> {
    let (header, rows) = read_csv(&run.join("faces.csv"))?;
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| Error::invalid("faces.csv", format!("no column `{name}`")))
    };
    let (x, cut, time) = (col("X")?, col("cut")?, col("cut_time")?);
    let mut out: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r[cut] > 0.5)
        .map(|r| (r[x], r[time]))
        .collect();
    out.sort_by(|a, b| a.1.total_cmp(&b.1));
    Ok(out)
}

/// The spall block of a summary, or the error that says there is none.
fn spall_of(s: &Summary, name: &str) -> Result<crate::spall::SpallAnalysis> {
    s.spall.clone().ok_or_else(|| {
        Error::invalid(
            name,
            format!(
                "no spall block: {}",
                s.spall_note.as_deref().unwrap_or("no gauge")
            ),
        )
    })
}

/// Runs the three canonical cases with their outputs in `dir` and reads their documented
/// numbers; `observer` is told which case runs.
///
/// # Errors
///
/// A run that fails, or an output without what a number is read from (a spall block, two cut
/// planes).
pub fn measure(dir: &Path, observer: &mut dyn FnMut(&str)) -> Result<Vec<Number>> {
    use Format::{Decimals as D, Signed, Significant as S};
    let n = |key, value, format| Number { key, value, format };
    // The deviation of a spall strength read off a record from the model's (%).
    let off = |read: f64, model: f64| 100.0 * (read / model - 1.0);
    let mut out = Vec::new();

    observer(DAMAGE_1D);
    let (s, run, sigma_s) = run_case(DAMAGE_1D, dir)?;
    let a = spall_of(&s, DAMAGE_1D)?;
    let f = gauge_trace(&run)?.features();
    let c = cuts(&run)?;
    if c.len() < 2 {
        return Err(Error::invalid(DAMAGE_1D, "fewer than two cut planes"));
    }
    out.extend([
        n("1d.plateau", f.plateau, D(3)),
        n("1d.release_us", f.release_us, D(1)),
        n("1d.cut_count", c.len() as f64, D(0)),
        n("1d.cut1_x_mm", c[0].0 * 1e3, D(3)),
        n("1d.cut1_us", c[0].1 * 1e6, D(2)),
        n("1d.cut2_x_mm", c[1].0 * 1e3, D(3)),
        n("1d.cut2_us", c[1].1 * 1e6, D(2)),
        n("1d.peak", a.peak * 1e-9, D(3)),
        n("1d.pullback", a.pullback_minimum * 1e-9, D(3)),
        n("1d.recompressed", f.recompressed, D(3)),
        n("1d.spall", a.spall_strength * 1e-9, D(2)),
        n("1d.spall3", a.spall_strength * 1e-9, D(3)),
        n("1d.spall_off", off(a.spall_strength, sigma_s), Signed(1)),
        n("1d.wall_s", s.wall_time_s, D(0)),
    ]);

    observer(FREE_SURFACE_1D);
    let (s, _, sigma_s) = run_case(FREE_SURFACE_1D, dir)?;
    let a = spall_of(&s, FREE_SURFACE_1D)?;
    let missing = |what: &str| Error::invalid(FREE_SURFACE_1D, format!("no {what}"));
    let kanel = a
        .spall_strength_kanel
        .ok_or_else(|| missing("Kanel correction"))?;
    out.extend([
        n("fs.u_max", a.peak, D(2)),
        n("fs.u_min", a.pullback_minimum, D(2)),
        n("fs.delta_u", a.peak - a.pullback_minimum, D(2)),
        n(
            "fs.strain_rate",
            a.strain_rate.ok_or_else(|| missing("strain rate"))?,
            S(2),
        ),
        n("fs.spall", a.spall_strength * 1e-9, D(3)),
        n("fs.spall2", a.spall_strength * 1e-9, D(2)),
        n("fs.spall_off", off(a.spall_strength, sigma_s), Signed(0)),
        n("fs.kanel", kanel * 1e-9, D(3)),
        n("fs.kanel2", kanel * 1e-9, D(2)),
        n("fs.kanel_off", off(kanel, sigma_s), Signed(1)),
        n("fs.kanel_gain", (kanel - a.spall_strength) * 1e-9, D(2)),
        n(
            "fs.kanel_delta",
            a.kanel_delta.ok_or_else(|| missing("Kanel delta"))?,
            D(2),
        ),
        n(
            "fs.scab_mm",
            a.scab_thickness.ok_or_else(|| missing("scab"))? * 1e3,
            D(2),
        ),
        n("fs.wall_s", s.wall_time_s, D(0)),
    ]);

    observer(NODAMAGE_1D);
    let (s, run, _) = run_case(NODAMAGE_1D, dir)?;
    let f = gauge_trace(&run)?.features();
    out.extend([
        n("nd.plateau", f.plateau, D(3)),
        n("nd.release_us", f.release_us, D(1)),
        n("nd.wall_s", s.wall_time_s, D(0)),
    ]);
    Ok(out)
}

/// A marked number of a document: its key and the byte range of its text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mark {
    /// The key (`1d.pullback`).
    pub key: String,
    /// Where its text is in the document.
    pub span: std::ops::Range<usize>,
}

/// The opening of a mark, before its key.
const OPEN: &str = "<!--n ";
/// The closing of a mark.
const CLOSE: &str = "<!--/n-->";

/// Every mark `<!--n KEY-->TEXT<!--/n-->` of `text`, in order.
pub fn marks(text: &str) -> Vec<Mark> {
    let mut out = Vec::new();
    let mut at = 0;
    while let Some(start) = text[at..].find(OPEN).map(|i| at + i) {
        let key_start = start + OPEN.len();
        let Some(key_end) = text[key_start..].find("-->").map(|i| key_start + i) else {
            break;
        };
        let value_start = key_end + 3;
        let Some(value_end) = text[value_start..].find(CLOSE).map(|i| value_start + i) else {
            break;
        };
        out.push(Mark {
            key: text[key_start..key_end].trim().to_string(),
            span: value_start..value_end,
        });
        at = value_end + CLOSE.len();
    }
    out
}

/// `text` with every marked number written from `numbers`, and the keys of the marks no
/// number has.
pub fn rewrite(text: &str, numbers: &[Number]) -> (String, Vec<String>) {
    let mut out = String::with_capacity(text.len());
    let mut unknown = Vec::new();
    let mut at = 0;
    for m in marks(text) {
        out.push_str(&text[at..m.span.start]);
        match numbers.iter().find(|n| n.key == m.key) {
            Some(n) => out.push_str(&n.text()),
            None => {
                out.push_str(&text[m.span.clone()]);
                unknown.push(m.key.clone());
            }
        }
        at = m.span.end;
    }
    out.push_str(&text[at..]);
    (out, unknown)
}

/// Each marked number of `text` that differs from its measured value (`KEY: documented X,
/// measured Y`), and each mark no number has; wall times are not compared.
pub fn differences(text: &str, numbers: &[Number]) -> Vec<String> {
    marks(text)
        .iter()
        .filter_map(|m| {
            let written = &text[m.span.clone()];
            match numbers.iter().find(|n| n.key == m.key) {
                None => Some(format!("{}: no such number", m.key)),
                Some(n) if n.checked() && n.text() != written => Some(format!(
                    "{}: documented {written}, measured {}",
                    m.key,
                    n.text()
                )),
                Some(_) => None,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_are_found_rewritten_and_compared() {
        let numbers = [
            Number {
                key: "1d.pullback",
                value: 0.59212,
                format: Format::Decimals(3),
            },
            Number {
                key: "fs.strain_rate",
                value: 75061.0,
                format: Format::Significant(2),
            },
            Number {
                key: "1d.wall_s",
                value: 18.4,
                format: Format::Decimals(0),
            },
        ];
        let text = "pullback at <!--n 1d.pullback-->0.600<!--/n--> GPa, \
                    <!--n fs.strain_rate-->7.5e4<!--/n--> 1/s, \
                    <!--n 1d.wall_s-->60<!--/n--> s, <!--n x.y-->1<!--/n-->";
        assert_eq!(marks(text).len(), 4);
        assert_eq!(
            differences(text, &numbers),
            [
                "1d.pullback: documented 0.600, measured 0.592",
                "x.y: no such number"
            ]
        );
        let (new, unknown) = rewrite(text, &numbers);
        assert_eq!(unknown, ["x.y"]);
        assert!(new.starts_with("pullback at <!--n 1d.pullback-->0.592<!--/n--> GPa"));
        assert!(new.contains("<!--n 1d.wall_s-->18<!--/n--> s"));
        assert_eq!(differences(&new, &numbers[..2]).len(), 2);
        assert_eq!(numbers[1].text(), "7.5e4");
    }
}
