//! `damage_map.png`: the damage at the end of a 2D or 3D run, in the reference X-Y plane,
//! drawn from the run's `final.csv`, `faces.csv`, `case.toml` and `summary.json` (so that
//! `tlsph plot` redraws it).
//!
//! Each particle is a square of side `dx` at its reference position (turned with the lattice
//! where the lattice is turned about z), coloured by its damage (`final.csv`'s `damage`:
//! bonds, lattice planes and cell faces). The cut cell faces of `faces.csv` are black
//! segments: a face between two sites is the segment of length `dx` through their midpoint,
//! perpendicular to its normal `N_f`.
//!
//! **The view.** The map zooms on the damaged particles, with a margin of a quarter of the
//! damaged extent (at least 10 dx) on each side, clipped to the bodies, and is drawn to scale;
//! where the damaged region is so long and thin that to scale it would fill less than a third
//! of the plot's height (or width), the short axis is stretched, and the title says by how
//! much; a widened side stays within the bodies (it is moved off the space past them and is at
//! most as wide as they are). When the map shows less than the whole slice, a strip above it
//! shows the whole slice (not to scale; the largest damage of the particles in each bin) with
//! the map's window outlined.
//!
//! **3D.** The map is the slice through the impact axis: the particles within `dx/2` of the
//! plane `z = z_s`, where `z_s` is the Z of the particle layer nearest a symmetry plane with
//! normal z if the case has one (a quarter disc with symmetry planes at y = 0 and z = 0: the
//! first layer above z = 0, which shows the radius from the axis out), else nearest the middle
//! of the bodies' Z extent. The cut faces drawn are those centred in that slab with a normal
//! in the X-Y plane (exact for a lattice unturned or turned about z).
//!
//! No figure is drawn for a 1D run, a run without damaged particles in the map's plane, or
//! when `final.csv` is missing.

use super::plot::{draw_axes, draw_colour_bar, ColourMap, FONT, LABEL_SIZE, SIZE, TICK_SIZE};
use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::io::BufRead;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// File name of the figure.
pub const DAMAGE_MAP: &str = "damage_map.png";
/// Width of the colour bar (px).
const BAR_WIDTH: u32 = 190;
/// Height of the overview strip (px).
const OVERVIEW_HEIGHT: u32 = 130;
/// Chart margin and label areas of the map (px).
const MARGIN: u32 = 20;
const X_LABELS: u32 = 70;
const Y_LABELS: u32 = 120;
/// The short side of the window is widened at most this many times to draw it to scale.
const MAX_WIDEN: f64 = 3.0;
/// Characters per line of the case title.
const TITLE_WRAP: usize = 100;
/// Characters of the first title line (the larger font) before the overrides wrap.
const HEAD_WRAP: usize = 100;
const BLACK_FACE: RGBColor = RGBColor(0, 0, 0);

/// What the map needs from the case copy `case.toml`.
struct CaseInfo {
    dimension: i64,
    title: String,
    spacing: f64,
    /// The lattice's turn about z (rad), 0 if unturned or turned about another axis.
    angle: f64,
    /// Z of a symmetry plane with normal z, if any.
    symmetry_z: Option<f64>,
}

fn case_info(run: &Path) -> Option<CaseInfo> {
    let text = std::fs::read_to_string(run.join(super::files::CASE_COPY)).ok()?;
    let table: toml::Table = text.parse().ok()?;
    let float = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    let disc = table.get("discretisation")?;
    let spacing = float(disc.get("spacing")?)?;
    let rotation = disc.get("lattice_rotation");
    let about_z = rotation
        .and_then(|r| r.get("axis"))
        .and_then(toml::Value::as_array)
        .is_none_or(|a| {
            let a: Vec<f64> = a.iter().filter_map(float).collect();
            a.len() == 3 && a[0] == 0.0 && a[1] == 0.0 && a[2] != 0.0
        });
    let angle = rotation
        .and_then(|r| r.get("angle"))
        .and_then(float)
        .filter(|_| about_z)
        .unwrap_or(0.0)
        .to_radians();
    let symmetry_z = table
        .get("boundary")
        .and_then(toml::Value::as_array)
        .into_iter()
        .flatten()
        .filter(|b| b.get("kind").and_then(toml::Value::as_str) == Some("symmetry"))
        .find_map(|b| {
            let normal = b.get("normal")?.as_array()?;
            let point = b.get("point")?.as_array()?;
            let nz = normal.get(2).and_then(float)?;
            (nz.abs() > 0.5)
                .then(|| point.get(2).and_then(float))
                .flatten()
        });
    Some(CaseInfo {
        dimension: table.get("dimension")?.as_integer()?,
        title: table
            .get("title")
            .and_then(toml::Value::as_str)
            .unwrap_or("")
            .to_string(),
        spacing: Some(spacing).filter(|s| *s > 0.0 && s.is_finite())?,
        angle,
        symmetry_z,
    })
}

/// The columns `names` of a CSV file with a header line (other columns may hold text): one
/// row per line, in the order of `names`; lines where one of them is not a number are
/// skipped. `None` if the file or a column is missing.
fn read_columns(path: &Path, names: &[&str]) -> Option<Vec<Vec<f64>>> {
    let file = std::fs::File::open(path).ok()?;
    let mut lines = std::io::BufReader::new(file).lines();
    let header = lines.next()?.ok()?;
    let header: Vec<&str> = header.split(',').map(str::trim).collect();
    let index: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == n))
        .collect::<Option<_>>()?;
    let mut rows = Vec::new();
    for line in lines {
        let Ok(line) = line else { break };
        let cells: Vec<&str> = line.split(',').collect();
        let row: Option<Vec<f64>> = index
            .iter()
            .map(|&c| cells.get(c)?.trim().parse::<f64>().ok())
            .collect();
        rows.extend(row);
    }
    Some(rows)
}

/// The simulated time of the run (s), from `summary.json`.
fn end_time(run: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(run.join("summary.json")).ok()?;
    let json: serde_json::Value = serde_json::from_str(&text).ok()?;
    json.get("simulated_time")?.as_f64()
}

/// The particles and cut faces of the map's plane, in mm.
struct Slice {
    /// `(X, Y, damage)` of each particle.
    particles: Vec<(f64, f64, f64)>,
    /// End points of each cut face.
    faces: Vec<[(f64, f64); 2]>,
    /// Z of the slice (mm), 3D only.
    z: Option<f64>,
}

fn slice(run: &Path, case: &CaseInfo) -> Option<Slice> {
    let dx = case.spacing * 1e3;
    let three = case.dimension == 3;
    let cols: &[&str] = if three {
        &["X", "Y", "Z", "damage"]
    } else {
        &["X", "Y", "damage"]
    };
    let rows = read_columns(&run.join("final.csv"), cols)?;
    let z = if three {
        let zs = rows.iter().map(|r| r[2] * 1e3);
        let (lo, hi) = zs.fold((f64::MAX, f64::MIN), |(a, b), z| (a.min(z), b.max(z)));
        let target = case.symmetry_z.map_or(0.5 * (lo + hi), |z| z * 1e3);
        rows.iter()
            .map(|r| r[2] * 1e3)
            .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
    } else {
        None
    };
    let in_slab = |zr: f64| z.is_none_or(|zs| (zr * 1e3 - zs).abs() < 0.5 * dx);
    let particles = rows
        .iter()
        .filter(|r| !three || in_slab(r[2]))
        .map(|r| (r[0] * 1e3, r[1] * 1e3, *r.last().unwrap_or(&0.0)))
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let face_cols: &[&str] = if three {
        &["X", "Y", "Nx", "Ny", "cut", "Z", "Nz"]
    } else {
        &["X", "Y", "Nx", "Ny", "cut"]
    };
    let faces = read_columns(&run.join("faces.csv"), face_cols)
        .unwrap_or_default()
        .into_iter()
        .filter(|r| r[4] > 0.5 && (!three || (in_slab(r[5]) && r[6].abs() < 0.5)))
        .filter_map(|r| {
            let n = (r[2].hypot(r[3]) > 0.0)
                .then(|| (r[2] / r[2].hypot(r[3]), r[3] / r[2].hypot(r[3])))?;
            let (cx, cy, h) = (r[0] * 1e3, r[1] * 1e3, 0.5 * dx);
            Some([(cx + n.1 * h, cy - n.0 * h), (cx - n.1 * h, cy + n.0 * h)])
        })
        .collect();
    Some(Slice {
        particles,
        faces,
        z,
    })
}

/// Extent of points: `(x range, y range)`, each widened by `pad`.
fn extent(points: impl Iterator<Item = (f64, f64)>, pad: f64) -> (Range<f64>, Range<f64>) {
    let (mut x, mut y) = (f64::MAX..f64::MIN, f64::MAX..f64::MIN);
    for (a, b) in points {
        (x.start, x.end) = (x.start.min(a), x.end.max(a));
        (y.start, y.end) = (y.start.min(b), y.end.max(b));
    }
    (
        (x.start - pad)..(x.end + pad),
        (y.start - pad)..(y.end + pad),
    )
}

/// Widens the short side of the window `(x, y)` so that it is drawn to scale in a plot of
/// `px` pixels, or stretched at most [`MAX_WIDEN`] times, and never beyond the bodies' extent
/// `bounds` (a widened side is shifted off the empty space past the bodies, and is at most as
/// wide as they are); returns the stretch of y against x (1 to scale).
fn fit(
    x: &mut Range<f64>,
    y: &mut Range<f64>,
    px: (f64, f64),
    bounds: (&Range<f64>, &Range<f64>),
) -> f64 {
    let (w, h) = (x.end - x.start, y.end - y.start);
    let widen = |r: &mut Range<f64>, to: f64, b: &Range<f64>| {
        let to = to.min(b.end - b.start).max(r.end - r.start);
        let c = 0.5 * (r.start + r.end);
        let (mut lo, mut hi) = (c - 0.5 * to, c + 0.5 * to);
        if lo < b.start {
            (lo, hi) = (b.start, b.start + to);
        } else if hi > b.end {
            (lo, hi) = (b.end - to, b.end);
        }
        *r = lo..hi;
    };
    let scale = (px.0 / w, px.1 / h);
    if scale.0 < scale.1 {
        let h_eq = w * px.1 / px.0;
        widen(y, h_eq.min(MAX_WIDEN * h), bounds.1);
    } else {
        let w_eq = h * px.0 / px.1;
        widen(x, w_eq.min(MAX_WIDEN * w), bounds.0);
    }
    (px.1 / (y.end - y.start)) / (px.0 / (x.end - x.start))
}

/// Title lines: what the figure shows, then the case title wrapped.
fn title_lines(
    case: &CaseInfo,
    s: &Slice,
    time: Option<f64>,
    stretch: f64,
    suffix: &str,
) -> Vec<String> {
    let mut head = String::from("Damage");
    if let Some(t) = time {
        head.push_str(&format!(" at t = {:.3} us", t * 1e6));
    }
    if let Some(z) = s.z {
        head.push_str(&format!(", slice Z = {z:.3} mm"));
    }
    head.push_str(&format!("; black: {} cut faces", s.faces.len()));
    if stretch > 1.0 + 1e-3 {
        head.push_str(&format!("; Y stretched {stretch:.1}x"));
    } else if stretch < 1.0 - 1e-3 {
        head.push_str(&format!("; Y compressed {:.1}x", 1.0 / stretch));
    }
    wrapped(head, suffix, &case.title)
}

/// The title's lines: `head` (in the larger font), followed by the words of `suffix` (the
/// `--set` overrides) while the line stays within [`HEAD_WRAP`] characters, then the rest of
/// `suffix` and the case's `title`, each wrapped at [`TITLE_WRAP`].
fn wrapped(mut head: String, suffix: &str, title: &str) -> Vec<String> {
    let mut words = suffix.split_whitespace().peekable();
    while let Some(w) = words.peek() {
        if head.len() + 1 + w.len() > HEAD_WRAP {
            break;
        }
        if !head.is_empty() {
            head.push(' ');
        }
        head.push_str(w);
        words.next();
    }
    let mut lines = vec![head];
    for text in [words.collect::<Vec<_>>().join(" "), title.to_string()] {
        let mut line = String::new();
        for word in text.split_whitespace() {
            if !line.is_empty() && line.len() + word.len() + 1 > TITLE_WRAP {
                lines.push(std::mem::take(&mut line));
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
        if !line.is_empty() {
            lines.push(line);
        }
    }
    lines
}

/// Draws `damage_map.png` of the run in `run` into `into`; `suffix` ends the first title line
/// (the `--set` overrides). `Ok(None)` where there is no map to draw (see the module docs).
pub fn draw_damage_map(run: &Path, into: &Path, suffix: &str) -> Result<Option<PathBuf>> {
    let Some(case) = case_info(run).filter(|c| c.dimension >= 2) else {
        return Ok(None);
    };
    let Some(s) = slice(run, &case) else {
        return Ok(None);
    };
    let dx = case.spacing * 1e3;
    let damaged = s.particles.iter().filter(|p| p.2 > 0.0).map(|p| (p.0, p.1));
    let (dx_range, dy_range) = extent(damaged, 0.5 * dx);
    if dx_range.start > dx_range.end {
        return Ok(None);
    }
    let (bx, by) = extent(s.particles.iter().map(|p| (p.0, p.1)), 0.5 * dx);
    let pad = |r: &Range<f64>| (0.25 * (r.end - r.start)).max(10.0 * dx);
    let clip = |r: &Range<f64>, b: &Range<f64>| {
        let p = pad(r);
        (r.start - p).max(b.start)..(r.end + p).min(b.end)
    };
    let (mut x, mut y) = (clip(&dx_range, &bx), clip(&dy_range, &by));
    let zoomed = x.start > bx.start + 0.5 * dx
        || x.end < bx.end - 0.5 * dx
        || y.start > by.start + 0.5 * dx
        || y.end < by.end - 0.5 * dx;
    let time = end_time(run);
    let path = into.join(DAMAGE_MAP);
    let err = |e: &dyn std::fmt::Display| Error::Plot {
        path: path.clone(),
        reason: e.to_string(),
    };

    let root = BitMapBackend::new(&path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    // The title band (its lines are known once the stretch is), the overview, the map.
    let title_height = |n: usize| 20 + 28 * n as u32;
    let plot_px = |lines: usize, overview: u32| {
        let h = SIZE.1 - title_height(lines) - overview;
        (
            f64::from(SIZE.0 - BAR_WIDTH - 2 * MARGIN - Y_LABELS),
            f64::from(h - 2 * MARGIN - X_LABELS),
        )
    };
    // The number of title lines does not depend on the stretch.
    let line_count = title_lines(&case, &s, time, 1.0, suffix).len();
    let zoom = (x.clone(), y.clone());
    let mut overview = if zoomed { OVERVIEW_HEIGHT } else { 0 };
    let mut stretch = fit(&mut x, &mut y, plot_px(line_count, overview), (&bx, &by));
    // Widened to the whole slice, the map is its own overview.
    let whole = |x: &Range<f64>, y: &Range<f64>| {
        x.start <= bx.start + 0.5 * dx
            && x.end >= bx.end - 0.5 * dx
            && y.start <= by.start + 0.5 * dx
            && y.end >= by.end - 0.5 * dx
    };
    if overview > 0 && whole(&x, &y) {
        overview = 0;
        (x, y) = zoom;
        stretch = fit(&mut x, &mut y, plot_px(line_count, overview), (&bx, &by));
    }
    // The overview outlines the window the map shows.
    let window = (x.clone(), y.clone());
    let lines = title_lines(&case, &s, time, stretch, suffix);
    let (band, rest) = root.split_vertically(title_height(lines.len()));
    for (k, line) in lines.iter().enumerate() {
        let size = if k == 0 { LABEL_SIZE } else { TICK_SIZE };
        band.draw(&Text::new(
            line.as_str(),
            (20, 12 + 28 * k as i32),
            (FONT, size).into_font(),
        ))
        .map_err(|e| err(&e))?;
    }
    let (top, rest) = rest.split_vertically(overview);
    let (main, bar) = rest.split_horizontally(SIZE.0 - BAR_WIDTH);
    if overview > 0 {
        draw_overview(&top, &s, dx, (bx, by), &window).map_err(|e| err(&e))?;
    }
    draw_map(&main, &s, &case, (x, y)).map_err(|e| err(&e))?;
    draw_colour_bar(&bar, "damage [-]", ColourMap::Damage, (0.0, 1.0)).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(Some(into.join(DAMAGE_MAP)))
}

/// The zoomed map: particles as squares of side `dx` (turned with the lattice), cut faces as
/// black segments.
fn draw_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &Slice,
    case: &CaseInfo,
    (x, y): (Range<f64>, Range<f64>),
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let dx = case.spacing * 1e3;
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(x.clone(), y.clone())?;
    let (c, sn) = (case.angle.cos(), case.angle.sin());
    let h = 0.5 * dx;
    let corners = [(-h, -h), (h, -h), (h, h), (-h, h)];
    let visible = |p: &&(f64, f64, f64)| {
        p.0 > x.start - dx && p.0 < x.end + dx && p.1 > y.start - dx && p.1 < y.end + dx
    };
    chart.plotting_area().draw(&Rectangle::new(
        [(x.start, y.start), (x.end, y.end)],
        WHITE.filled(),
    ))?;
    chart.draw_series(s.particles.iter().filter(visible).map(|p| {
        let colour = ColourMap::Damage.colour(p.2, (0.0, 1.0));
        let pts: Vec<(f64, f64)> = corners
            .iter()
            .map(|&(u, v)| (p.0 + c * u - sn * v, p.1 + sn * u + c * v))
            .collect();
        Polygon::new(pts, colour.filled())
    }))?;
    let px_per_dx = f64::from(area.dim_in_pixel().0) * dx / (x.end - x.start);
    let width = if px_per_dx >= 8.0 { 3 } else { 2 };
    chart.draw_series(
        s.faces
            .iter()
            .map(|f| PathElement::new(f.to_vec(), BLACK_FACE.stroke_width(width))),
    )?;
    draw_axes(
        &mut chart,
        "reference position X [mm]",
        "reference position Y [mm]",
        false,
    )
}

/// The overview strip: the whole slice (the largest damage of the particles in each bin of at
/// least 2 dx, not to scale) with the zoomed window outlined.
fn draw_overview<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &Slice,
    dx: f64,
    (bx, by): (Range<f64>, Range<f64>),
    window: &(Range<f64>, Range<f64>),
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut chart = ChartBuilder::on(area)
        .margin_left(MARGIN)
        .margin_right(MARGIN + BAR_WIDTH)
        .margin_top(8)
        .margin_bottom(4)
        .x_label_area_size(34)
        .y_label_area_size(Y_LABELS)
        .caption("whole slice, X [mm] (not to scale)", (FONT, TICK_SIZE))
        .build_cartesian_2d(bx.clone(), by.clone())?;
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    // Bins of at least 2 dx, so that a turned lattice leaves none empty inside a body.
    let bins_along = |r: &Range<f64>, px: u32| {
        ((r.end - r.start) / (2.0 * dx))
            .ceil()
            .clamp(1.0, f64::from(px.max(1))) as usize
    };
    let (nx, ny) = (bins_along(&bx, pw), bins_along(&by, ph));
    let mut bins = vec![f64::NAN; nx * ny];
    let (wx, wy) = (
        (bx.end - bx.start) / nx as f64,
        (by.end - by.start) / ny as f64,
    );
    for p in &s.particles {
        let i = (((p.0 - bx.start) / wx) as usize).min(nx - 1);
        let j = (((p.1 - by.start) / wy) as usize).min(ny - 1);
        let b = &mut bins[j * nx + i];
        *b = if b.is_nan() { p.2 } else { b.max(p.2) };
    }
    chart.draw_series(
        bins.iter()
            .enumerate()
            .filter(|(_, v)| !v.is_nan())
            .map(|(k, &v)| {
                let (i, j) = ((k % nx) as f64, (k / nx) as f64);
                let (x0, y0) = (bx.start + i * wx, by.start + j * wy);
                let colour = ColourMap::Damage.colour(v, (0.0, 1.0));
                Rectangle::new([(x0, y0), (x0 + wx, y0 + wy)], colour.filled())
            }),
    )?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [
            (window.0.start, window.1.start),
            (window.0.end, window.1.end),
        ],
        BLACK.stroke_width(2),
    )))?;
    let fmt = |v: &f64| format!("{v:.1}");
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_y_axis()
        .x_label_formatter(&fmt)
        .label_style((FONT, TICK_SIZE - 4))
        .x_labels(8)
        .draw()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_overrides_wrap_instead_of_running_off_the_figure() {
        let head = "Damage at t = 2.500 us; black: 3678 cut faces; Y compressed 2.5x".to_string();
        let suffix = " (--set discretisation.spacing=5e-5, time.end=2.5e-6, \
                      body.window.box.max=[9e-3, 15e-3], output.snapshot_interval=5e-7)";
        let title = "Cu flyer at 304 m/s on Cu target, PMMA window, 2D plates 30 mm wide";
        let lines = wrapped(head.clone(), suffix, title);
        assert!(
            lines[0].starts_with(&head) && lines[0].len() <= HEAD_WRAP,
            "{lines:?}"
        );
        assert!(
            lines[1..].iter().all(|l| l.len() <= TITLE_WRAP),
            "{lines:?}"
        );
        let all: Vec<&str> = lines.iter().flat_map(|l| l.split_whitespace()).collect();
        let expected: Vec<&str> = head
            .split_whitespace()
            .chain(suffix.split_whitespace())
            .chain(title.split_whitespace())
            .collect();
        assert_eq!(all, expected);
        assert!(lines.len() >= 3, "{lines:?}");
        // A short suffix stays on the first line.
        let short = wrapped(head.clone(), " (--set time.end=2e-6)", title);
        assert_eq!(short.len(), 2);
        assert!(short[0].ends_with("(--set time.end=2e-6)"));
    }

    #[test]
    fn the_window_is_to_scale_unless_too_thin_and_stays_on_the_bodies() {
        let wide = (-100.0..100.0, -100.0..100.0);
        let bounds = (&wide.0, &wide.1);
        // 2 x 1 in a 800 x 400 plot: already to scale.
        let (mut x, mut y) = (0.0..2.0, 0.0..1.0);
        assert_eq!(fit(&mut x, &mut y, (800.0, 400.0), bounds), 1.0);
        assert_eq!((x, y), (0.0..2.0, 0.0..1.0));
        // 2 x 1 in a 400 x 400 plot: y widened about its centre to 2.
        let (mut x, mut y) = (0.0..2.0, 0.0..1.0);
        assert!((fit(&mut x, &mut y, (400.0, 400.0), bounds) - 1.0).abs() < 1e-12);
        assert_eq!(y, -0.5..1.5);
        // 30 x 0.5 in a 800 x 400 plot: to scale would be 15 high; y stretched instead.
        let (mut x, mut y) = (0.0..30.0, 0.0..0.5);
        let stretch = fit(&mut x, &mut y, (800.0, 400.0), bounds);
        assert!((y.end - y.start - 1.5).abs() < 1e-12, "{y:?}");
        assert!((stretch - 10.0).abs() < 1e-9, "{stretch}");
        // A damaged band at X = 0 to 7.5 mm across plates 30 mm high from X = -2.5 to 17 mm,
        // in a square plot: X is widened to the bodies' 19.5 mm, not to 22.5 mm about the band
        // (which left empty space past the flyer); Y compressed 1/0.65 x.
        let (bx, by) = (-2.5..17.0, -15.0..15.0);
        let (mut x, mut y) = (0.0..7.5, -15.0..15.0);
        let stretch = fit(&mut x, &mut y, (600.0, 600.0), (&bx, &by));
        assert_eq!(x, -2.5..17.0);
        assert!((stretch - 0.65).abs() < 1e-12, "{stretch}");
        // Widened past the bodies' edge: shifted onto them.
        let (mut x, mut y) = (0.0..1.0, 0.0..0.1);
        fit(&mut x, &mut y, (400.0, 400.0), (&(0.0..1.0), &(0.0..0.2)));
        assert_eq!(y, 0.0..0.2);
    }

    #[test]
    fn columns_are_read_by_name_around_text() {
        let dir = std::env::temp_dir().join(format!("tlsph-damage-map-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("final.csv");
        std::fs::write(
            &path,
            "id,body,X,Y,damage\n0,flyer,1e-3,2e-3,0\n1,target,3e-3,4e-3,5e-1\n2,tar",
        )
        .unwrap();
        let rows = read_columns(&path, &["X", "damage"]).unwrap();
        assert_eq!(rows, vec![vec![1e-3, 0.0], vec![3e-3, 0.5]]);
        assert!(read_columns(&path, &["Z"]).is_none());
        assert!(read_columns(&dir.join("missing.csv"), &["X"]).is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
