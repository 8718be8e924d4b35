//! The figures of a run, drawn from the files in its output directory (so `tlsph plot` can
//! redraw a finished or running run, and overlay several).
//!
//! * `gauges.png`: the stress gauges in GPa against time in us, compression plotted positive
//!   as experimenters do; several runs overlaid with a legend, and measured traces
//!   ([`ReferenceTrace`], `tlsph plot --reference FILE.csv`) drawn with them;
//! * `gauges_velocity.png`: velocity gauges in m/s, if any;
//! * `xt_stress.png`: x-t diagram, reference position (mm) against time (us), colour =
//!   longitudinal stress (GPa, compression positive);
//! * `xt_damage.png`: x-t diagram of the damage of the lattice planes, if any plane is damaged,
//!   zoomed to the damaged part of the column;
//! * `energy.png`: kinetic, internal and total energy against time;
//! * `damage_map.png`: 2D and 3D runs, the damage at the end in the reference X-Y plane (the
//!   slice through the axis in 3D) with the cut cell faces (`super::damage_map`).
//!
//! The x-t stress map's colour scale has a half for each sign, compression (red) to the 99th
//! percentile of the compressive stress and tension (blue) to that of the tensile stress, so
//! that a one-sample impact spike does not set it and a spall tension a quarter of the impact
//! stress shows in full colour; the spall strengths of the case's damage models are marked on
//! its colour bar. For one run, the titles name the `--set` overrides the run
//! was made with (recorded in its `case.toml`), and the figure that shows the gauge of the
//! spall analysis (`summary.json`'s `spall` block) carries its values, with the peak and the
//! pullback minimum circled.

use super::damage_map::draw_damage_map;
use super::files::read_csv;
use super::plot::{
    plot_lines, plot_lines_noted, plot_map, plot_map_marked, ColourMap, Notes, Series,
};
use super::reference::ReferenceTrace;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

fn plot_err(path: &Path) -> impl Fn(super::plot::PlotError) -> Error + '_ {
    move |e| Error::Plot {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// Quantity of each gauge, read from the copy of the case in the run directory
/// (`case.toml`); a gauge not found there is taken as `stress_xx`.
fn gauge_quantities(run: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(run.join(super::files::CASE_COPY)).unwrap_or_default();
    let table: toml::Table = text.parse().unwrap_or_default();
    table
        .get("gauge")
        .and_then(|g| g.as_array())
        .map(|gauges| {
            gauges
                .iter()
                .filter_map(|g| {
                    Some((
                        g.get("name")?.as_str()?.to_string(),
                        g.get("quantity")?.as_str()?.to_string(),
                    ))
                })
                .collect()
        })
        .unwrap_or_default()
}

/// The spall strengths of the damage models in the run's `case.toml` (Pa), each once.
fn spall_strengths(run: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(run.join(super::files::CASE_COPY)).unwrap_or_default();
    let table: toml::Table = text.parse().unwrap_or_default();
    let mut out: Vec<f64> = table
        .get("material")
        .and_then(toml::Value::as_table)
        .into_iter()
        .flat_map(|m| m.values())
        .filter_map(|m| {
            let s = m.get("damage")?.get("spall_strength")?;
            s.as_float().or_else(|| s.as_integer().map(|i| i as f64))
        })
        .filter(|s| *s > 0.0)
        .collect();
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

/// The `--set` overrides recorded at the top of the run's `case.toml`, as a suffix for the
/// figure titles (`""` without overrides; the titles wrap).
fn overrides_suffix(run: &Path) -> String {
    let text = std::fs::read_to_string(run.join(super::files::CASE_COPY)).unwrap_or_default();
    let list = crate::case::recorded_overrides(&text);
    if list.is_empty() {
        return String::new();
    }
    format!(" (--set {})", list.join(", "))
}

/// The spall block of the run's `summary.json` as figure notes for the gauge it analysed:
/// `(gauge, notes)`, with the peak and the pullback minimum marked (in the figure's units:
/// us, and m/s or GPa compression positive).
fn spall_notes(run: &Path) -> Option<(String, Notes)> {
    let text = std::fs::read_to_string(run.join("summary.json")).ok()?;
    let json: serde_json::Value = serde_json::from_str(&text).ok()?;
    let a = json.get("spall")?;
    let f = |k: &str| a.get(k).and_then(serde_json::Value::as_f64);
    let gauge = a.get("gauge")?.as_str()?.to_string();
    let velocity = a.get("method")?.as_str()? != "window_stress";
    let (scale, unit) = if velocity {
        (1.0, "m/s")
    } else {
        (1e-9, "GPa")
    };
    let (peak, minimum) = (f("peak")? * scale, f("pullback_minimum")? * scale);
    let mut lines = vec![
        format!("spall analysis of `{gauge}`"),
        format!("peak {peak:.2} {unit}, pullback minimum {minimum:.2} {unit}"),
    ];
    if let Some(rate) = f("strain_rate") {
        lines.push(format!("strain rate {rate:.2e} 1/s"));
    }
    lines.push(format!(
        "spall strength {:.3} GPa ({})",
        f("spall_strength")? * 1e-9,
        a.get("formula")?.as_str()?
    ));
    if let Some(k) = f("spall_strength_kanel") {
        lines.push(format!("with Kanel's correction {:.3} GPa", k * 1e-9));
    }
    let points = vec![
        (f("peak_time")? * 1e6, peak),
        (f("minimum_time")? * 1e6, minimum),
    ];
    // A velocity record rises from rest to a peak that the pullback takes a fifth of: the y axis
    // shows the pullback, from a drop below the minimum to above the peak.
    let y_range = velocity.then(|| {
        let drop = peak - minimum;
        lines.push(String::from(
            "y axis zoomed on the pullback (the rise from rest is cut at the frame)",
        ));
        (minimum - drop)..(peak + 0.5 * drop)
    });
    Some((
        gauge,
        Notes {
            lines,
            points,
            y_range,
        },
    ))
}

/// Draws every figure of one run into its directory; returns the files written.
pub fn draw_run(dir: &Path) -> Result<Vec<PathBuf>> {
    draw_run_into(dir, dir)
}

/// Draws every figure of the run in `run` (gauges, x-t diagrams, damage map, energy) into
/// `into`; returns the files written.
pub fn draw_run_into(run: &Path, into: &Path) -> Result<Vec<PathBuf>> {
    let mut written = draw_gauges(&[run.to_path_buf()], into, &[])?;
    written.extend(draw_run_maps(run, into)?);
    Ok(written)
}

/// The directory `tlsph plot` writes an overlay into when no `--out` is given: `overlay/` in
/// the first run's directory, so that the run's own figures are never overwritten.
pub fn default_overlay_dir(first_run: &Path) -> PathBuf {
    first_run.join("overlay")
}

/// The unit of the energies of `energy.csv`, from the dimension of the case copy in `run`.
fn energy_unit(run: &Path) -> &'static str {
    let text = std::fs::read_to_string(run.join(super::files::CASE_COPY)).unwrap_or_default();
    let table: toml::Table = text.parse().unwrap_or_default();
    match table.get("dimension").and_then(toml::Value::as_integer) {
        Some(1) => "energy [J/m^2, per unit area]",
        Some(2) => "energy [J/m, per unit length]",
        _ => "energy [J]",
    }
}

/// Draws the gauge traces of several runs overlaid (legend: run directory and gauge) with the
/// measured `references` into `into`: `gauges.png` and, where a run has velocity gauges,
/// `gauges_velocity.png`, and nothing else (the x-t, damage-map and energy figures belong to
/// one run each and stay in its directory). Returns the files written.
pub fn draw_overlay(
    runs: &[PathBuf],
    into: &Path,
    references: &[ReferenceTrace],
) -> Result<Vec<PathBuf>> {
    draw_gauges(runs, into, references)
}

/// The gauge figures of `runs` overlaid, with the measured `references`, into `into`.
fn draw_gauges(
    runs: &[PathBuf],
    into: &Path,
    references: &[ReferenceTrace],
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let mut stress = Vec::new();
    let mut velocity = Vec::new();
    let first = &runs[0];
    let suffix = if runs.len() == 1 {
        overrides_suffix(first)
    } else {
        String::new()
    };
    let spall = if runs.len() == 1 {
        spall_notes(first)
    } else {
        None
    };
    let notes_for = |series: &[Series]| {
        spall
            .as_ref()
            .filter(|(g, _)| series.iter().any(|s| s.label == *g))
            .map(|(_, n)| n.clone())
            .unwrap_or_default()
    };
    for run in runs {
        let (header, rows) = read_csv(&run.join("gauges.csv"))?;
        let time: Vec<f64> = rows.iter().map(|r| r[0] * 1e6).collect();
        let quantities = gauge_quantities(run);
        for (c, column) in header.iter().enumerate().skip(1) {
            let label = if runs.len() > 1 {
                format!("{} : {}", run.display(), column)
            } else {
                column.to_string()
            };
            let quantity = quantities
                .iter()
                .find(|(n, _)| n == column)
                .map_or("stress_xx", |(_, q)| q.as_str());
            match quantity {
                q if q.starts_with("velocity") || q.ends_with("_velocity") => {
                    velocity.push(Series {
                        label,
                        x: time.clone(),
                        y: rows.iter().map(|r| r[c]).collect(),
                    })
                }
                "stress_xx" => stress.push(Series {
                    label,
                    x: time.clone(),
                    y: rows.iter().map(|r| -r[c] * 1e-9).collect(),
                }),
                "pressure" => stress.push(Series {
                    label,
                    x: time.clone(),
                    y: rows.iter().map(|r| r[c] * 1e-9).collect(),
                }),
                _ => {}
            }
        }
    }
    stress.extend(references.iter().map(|r| Series {
        label: format!("measured: {}", r.label),
        x: r.time_us.clone(),
        y: r.stress_gpa.clone(),
    }));
    if !stress.is_empty() {
        let path = into.join("gauges.png");
        plot_lines_noted(
            &path,
            &format!("Gauge stress (compression positive){suffix}"),
            "time [us]",
            "stress [GPa]",
            &stress,
            &notes_for(&stress),
        )
        .map_err(plot_err(&path))?;
        written.push(path);
    }
    if !velocity.is_empty() {
        let path = into.join("gauges_velocity.png");
        plot_lines_noted(
            &path,
            &format!("Gauge velocity{suffix}"),
            "time [us]",
            "velocity [m/s]",
            &velocity,
            &notes_for(&velocity),
        )
        .map_err(plot_err(&path))?;
        written.push(path);
    }
    Ok(written)
}

/// The x-t diagrams, the damage map and the energy figure of the run in `first`, into `into`.
fn draw_run_maps(first: &Path, into: &Path) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let suffix = overrides_suffix(first);
    let xt = first.join("xt_stress.csv");
    if xt.exists() {
        let (header, rows) = read_csv(&xt)?;
        if !rows.is_empty() && header.len() > 1 {
            let x: Vec<f64> = header[1..]
                .iter()
                .map(|s| s.parse::<f64>().unwrap_or(f64::NAN) * 1e3)
                .collect();
            let t: Vec<f64> = rows.iter().map(|r| r[0] * 1e6).collect();
            let values: Vec<f64> = rows
                .iter()
                .flat_map(|r| r[1..].iter().map(|v| -v * 1e-9))
                .collect();
            let path = into.join("xt_stress.png");
            let marks: Vec<(f64, String)> = spall_strengths(first)
                .into_iter()
                .map(|s| (-s * 1e-9, String::from("spall")))
                .collect();
            plot_map_marked(
                &path,
                &format!("Longitudinal stress (compression positive){suffix}"),
                ("reference position X [mm]", "time [us]", "stress [GPa]"),
                (&x, &t, &values),
                ColourMap::Diverging,
                &marks,
            )
            .map_err(plot_err(&path))?;
            written.push(path);
        }
    }
    let xt = first.join("xt_damage.csv");
    if xt.exists() {
        let (header, rows) = read_csv(&xt)?;
        let damaged = rows.iter().any(|r| r[1..].iter().any(|v| *v > 0.0));
        if damaged && header.len() > 1 {
            let x_all: Vec<f64> = header[1..]
                .iter()
                .map(|s| s.parse::<f64>().unwrap_or(f64::NAN) * 1e3)
                .collect();
            // Zoom to the damaged columns, with the damaged width (at least 0.5 mm) on each
            // side, so that a cut is wider than a pixel.
            let damaged_cols: Vec<usize> = (0..x_all.len())
                .filter(|&c| rows.iter().any(|r| r[c + 1] > 0.0))
                .collect();
            let (a, b) = (damaged_cols[0], damaged_cols[damaged_cols.len() - 1]);
            let pad = (x_all[b] - x_all[a]).max(0.5);
            let cols: Vec<usize> = (0..x_all.len())
                .filter(|&c| x_all[c] >= x_all[a] - pad && x_all[c] <= x_all[b] + pad)
                .collect();
            let x: Vec<f64> = cols.iter().map(|&c| x_all[c]).collect();
            let t: Vec<f64> = rows.iter().map(|r| r[0] * 1e6).collect();
            let values: Vec<f64> = rows
                .iter()
                .flat_map(|r| cols.iter().map(move |&c| r[c + 1]))
                .collect();
            let path = into.join("xt_damage.png");
            plot_map(
                &path,
                &format!("Damage of the lattice planes (1 = cut){suffix}"),
                "reference position X [mm]",
                "time [us]",
                "damage [-]",
                &x,
                &t,
                &values,
                ColourMap::Sequential,
            )
            .map_err(plot_err(&path))?;
            written.push(path);
        }
    }
    written.extend(draw_damage_map(first, into, &suffix)?);
    let energy = first.join("energy.csv");
    if energy.exists() {
        let (header, rows) = read_csv(&energy)?;
        let t: Vec<f64> = rows.iter().map(|r| r[0] * 1e6).collect();
        let series: Vec<Series> = header
            .iter()
            .enumerate()
            .skip(1)
            .map(|(c, name)| Series {
                label: name.clone(),
                x: t.clone(),
                y: rows.iter().map(|r| r[c]).collect(),
            })
            .collect();
        let path = into.join("energy.png");
        plot_lines(
            &path,
            &format!("Energy{suffix}"),
            "time [us]",
            energy_unit(first),
            &series,
        )
        .map_err(plot_err(&path))?;
        written.push(path);
    }
    Ok(written)
}
