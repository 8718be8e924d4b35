//! PNG figures for run diagnostics, drawn with plotters' bitmap backend.
//!
//! Two kinds of figure, both 1200x800 px with large fonts so they are
//! readable at a glance: [`plot_lines`] overlays line series (e.g. free-surface
//! velocity histories) and [`plot_map`] draws a raster of cell values with a
//! colour bar (e.g. an x-t diagram of stress or damage). Axis labels, including
//! units, are supplied by the caller.

use std::ops::Range;
use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Figure size in pixels.
pub(super) const SIZE: (u32, u32) = (1200, 800);
pub(super) const FONT: &str = "sans-serif";
const TITLE_SIZE: u32 = 32;
pub(super) const LABEL_SIZE: u32 = 26;
pub(super) const TICK_SIZE: u32 = 20;
/// Most rows and columns [`plot_map`] draws; larger inputs are subsampled.
const MAX_MAP_ROWS: usize = 800;
const MAX_MAP_COLS: usize = 1000;
const NAN_COLOUR: RGBColor = RGBColor(160, 160, 160);
/// Tableau 10 palette: distinct, colour-blind friendly line colours.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// One line of a [`plot_lines`] figure.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Legend entry; may be empty for a single unlabelled series.
    pub label: String,
    /// Abscissae, in the units of the figure's x label.
    pub x: Vec<f64>,
    /// Ordinates, one per abscissa, in the units of the figure's y label.
    pub y: Vec<f64>,
}

/// Colour scale of a [`plot_map`] figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColourMap {
    /// Blue-white-red, white at zero: the red half over `(0, m+)` and the blue half over
    /// `(-m-, 0)`, with `m+` and `m-` the 99th percentiles of the positive and of the negative
    /// values' magnitudes (larger values get the end colours), so that a tension a quarter of
    /// the compression shows in full colour: for signed quantities such as stress.
    Diverging,
    /// White to dark red over `(min, max)`: for non-negative quantities such
    /// as damage in `0..1`.
    Sequential,
    /// Grey-blue (intact) through yellow and orange to dark red over `(min, max)`: damage
    /// of material drawn on a white background, where intact material must still show.
    Damage,
}

/// Why a figure could not be produced.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The plotting backend failed (including writing the PNG); the message
    /// names the output path.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// There was nothing finite to plot.
    #[error("no data to plot: {0}")]
    NoData(String),
    /// The input arrays are inconsistent (lengths, ordering).
    #[error("invalid plot input: {0}")]
    Invalid(String),
}

/// Wraps a plotters error with the output path.
fn draw_err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError::Draw(format!("{}: {e}", path.display()))
}

/// Widens `(lo, hi)` by 4 % each side, or to a non-empty range if constant.
fn padded(lo: f64, hi: f64) -> Range<f64> {
    let span = hi - lo;
    let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
    if !span.is_finite() || !(lo - half).is_finite() || !(hi + half).is_finite() {
        lo..hi
    } else if span > 0.0 {
        (lo - 0.04 * span)..(hi + 0.04 * span)
    } else {
        (lo - half)..(hi + half)
    }
}

/// Tick label for `v` on an axis covering `range`: plain decimals for
/// moderate magnitudes, scientific notation otherwise, with just enough
/// digits to tell neighbouring ticks apart.
fn tick_label(v: f64, range: &Range<f64>) -> String {
    let step = (range.end - range.start).abs() / 10.0;
    let big = range.start.abs().max(range.end.abs());
    if step <= 0.0 || !step.is_finite() {
        return format!("{v}");
    }
    if v.abs() < step * 1e-6 {
        return "0".to_string();
    }
    let (text, exponent) = if (1e-3..1e5).contains(&big) {
        let decimals = (-step.log10().floor()).clamp(0.0, 8.0) as usize;
        (format!("{v:.decimals$}"), String::new())
    } else {
        let digits = (big.log10().floor() - step.log10().floor()).clamp(0.0, 6.0) as usize;
        let text = format!("{v:.digits$e}");
        match text.split_once('e') {
            Some((m, e)) => (m.to_string(), format!("e{e}")),
            None => (text, String::new()),
        }
    };
    let mantissa = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        &text
    };
    format!("{mantissa}{exponent}")
}

/// Draws labelled axes with compact tick labels and, if `grid`, a light grid.
pub(super) fn draw_axes<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    x_label: &str,
    y_label: &str,
    grid: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let (fx, fy) = (|v: &f64| tick_label(*v, &xr), |v: &f64| tick_label(*v, &yr));
    let mut mesh = chart.configure_mesh();
    if !grid {
        mesh.disable_mesh();
    }
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .axis_desc_style((FONT, LABEL_SIZE))
        .label_style((FONT, TICK_SIZE))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .light_line_style(TRANSPARENT)
        .bold_line_style(BLACK.mix(0.12))
        .draw()
}

/// Runs of consecutive finite points of a series.
fn finite_runs(s: &Series) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for (&x, &y) in s.x.iter().zip(&s.y) {
        if x.is_finite() && y.is_finite() {
            if let Some(run) = runs.last_mut() {
                run.push((x, y));
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// The plot corner with the fewest data points, for the legend box.
fn legend_corner(
    runs: &[Vec<Vec<(f64, f64)>>],
    xr: &Range<f64>,
    yr: &Range<f64>,
) -> SeriesLabelPosition {
    // Corners as (right half?, upper half?) in preference order.
    let corners = [
        (true, true, SeriesLabelPosition::UpperRight),
        (false, true, SeriesLabelPosition::UpperLeft),
        (true, false, SeriesLabelPosition::LowerRight),
        (false, false, SeriesLabelPosition::LowerLeft),
    ];
    let mut counts = [0usize; 4];
    for &(x, y) in runs.iter().flatten().flatten() {
        let u = (x - xr.start) / (xr.end - xr.start);
        let v = (y - yr.start) / (yr.end - yr.start);
        for (count, (right, upper, _)) in counts.iter_mut().zip(&corners) {
            let in_x = if *right { u > 0.65 } else { u < 0.35 };
            let in_y = if *upper { v > 0.7 } else { v < 0.3 };
            *count += usize::from(in_x && in_y);
        }
    }
    let best = (0..4).min_by_key(|&i| counts[i]).unwrap_or(0);
    corners[best].2.clone()
}

/// Data points of `runs` in the legend box region of `corner`.
fn corner_points(
    runs: &[Vec<Vec<(f64, f64)>>],
    xr: &Range<f64>,
    yr: &Range<f64>,
    corner: &SeriesLabelPosition,
) -> usize {
    let (right, upper) = match corner {
        SeriesLabelPosition::UpperRight => (true, true),
        SeriesLabelPosition::UpperLeft => (false, true),
        SeriesLabelPosition::LowerRight => (true, false),
        _ => (false, false),
    };
    runs.iter()
        .flatten()
        .flatten()
        .filter(|&&(x, y)| {
            let u = (x - xr.start) / (xr.end - xr.start);
            let v = (y - yr.start) / (yr.end - yr.start);
            (if right { u > 0.65 } else { u < 0.35 }) && (if upper { v > 0.7 } else { v < 0.3 })
        })
        .count()
}

/// Draws `series` as overlaid lines into a PNG at `path`.
///
/// Axis ranges cover all finite points with a small margin; non-finite
/// points are skipped (the line is broken there), empty series are left
/// out, and constant data gets a non-zero range. Each series has its own
/// colour; a legend is drawn when there is more than one series or the
/// single series has a label.
///
/// # Errors
///
/// [`PlotError::Invalid`] if a series' `x` and `y` differ in length,
/// [`PlotError::NoData`] if no series has a finite point, and
/// [`PlotError::Draw`] if drawing or writing the PNG fails.
pub fn plot_lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), PlotError> {
    plot_lines_noted(path, title, x_label, y_label, series, &Notes::default())
}

/// Annotations of a [`plot_lines`] figure: text lines in a box and marked points.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Notes {
    /// Lines of text, drawn in a strip below the chart (the figure grows by it).
    pub lines: Vec<String>,
    /// Points `(x, y)` to mark with a circle (e.g. a peak and a minimum).
    pub points: Vec<(f64, f64)>,
    /// The y range to show instead of the data's (e.g. zoomed on a pullback); the curves are
    /// cut at the frame.
    pub y_range: Option<Range<f64>>,
}

/// The part of the segment `a`-`b` inside the box `x` by `y` (Liang-Barsky), if any.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    x: &Range<f64>,
    y: &Range<f64>,
) -> Option<[(f64, f64); 2]> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x.start),
        (dx, x.end - a.0),
        (-dy, a.1 - y.start),
        (dy, y.end - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some([
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ])
}

/// `title` in lines that fit `width` pixels in `font`, broken at spaces (a word longer than a
/// line stands alone).
pub(super) fn wrap_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    font: &TextStyle,
    width: u32,
) -> Vec<String> {
    let fits = |t: &str| {
        area.estimate_text_size(t, font)
            .is_ok_and(|(w, _)| w <= width)
    };
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in title.split_whitespace() {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if line.is_empty() || fits(&candidate) {
            line = candidate;
        } else {
            lines.push(std::mem::replace(&mut line, word.to_string()));
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

/// Draws `title` wrapped and centred at the top of `area` and returns the area below it.
pub(super) fn draw_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    let font: TextStyle = (FONT, TITLE_SIZE).into();
    let (width, _) = area.dim_in_pixel();
    let lines = wrap_title(area, title, &font, width.saturating_sub(40));
    let line_height = TITLE_SIZE + 6;
    let band = 10 + line_height * lines.len() as u32;
    let (top, rest) = area.split_vertically(band);
    for (k, line) in lines.iter().enumerate() {
        let (w, _) = top.estimate_text_size(line, &font)?;
        let x = (width.saturating_sub(w) / 2) as i32;
        top.draw(&Text::new(
            line.as_str(),
            (x, 8 + (k as u32 * line_height) as i32),
            font.clone(),
        ))?;
    }
    Ok(rest)
}

/// [`plot_lines`] with annotations. When every corner of the data holds points, the y range
/// gets headroom above the data so that the legend does not cover a curve.
pub fn plot_lines_noted(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    notes: &Notes,
) -> Result<(), PlotError> {
    if let Some(s) = series.iter().find(|s| s.x.len() != s.y.len()) {
        return Err(PlotError::Invalid(format!(
            "series '{}' has {} x values but {} y values",
            s.label,
            s.x.len(),
            s.y.len()
        )));
    }
    let runs: Vec<Vec<Vec<(f64, f64)>>> = series.iter().map(finite_runs).collect();
    if runs.iter().all(Vec::is_empty) {
        return Err(PlotError::NoData(format!(
            "'{title}': no finite points in {} series",
            series.len()
        )));
    }
    let err = draw_err(path);
    let strip = notes_strip(notes);
    let figure = BitMapBackend::new(path, (SIZE.0, SIZE.1 + strip)).into_drawing_area();
    draw_lines(&figure, title, x_label, y_label, series, &runs, notes).map_err(&err)?;
    figure.present().map_err(&err)
}

/// The pixels of a plotting area: its columns and its rows.
type PixelRange = (Range<i32>, Range<i32>);

/// Height of the strip of the notes' lines below the chart (px).
fn notes_strip(notes: &Notes) -> u32 {
    if notes.lines.is_empty() {
        0
    } else {
        (TICK_SIZE + 8) * notes.lines.len() as u32 + 20
    }
}

/// Draws the figure of [`plot_lines_noted`] (with `runs` the finite runs of each series, not
/// all empty) on `figure`, and returns the pixel range of its plotting area: every curve is
/// drawn as segments cut at the frame, so it stays inside it.
fn draw_lines<DB: DrawingBackend>(
    figure: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    runs: &[Vec<Vec<(f64, f64)>>],
    notes: &Notes,
) -> Result<PixelRange, DrawingAreaErrorKind<DB::ErrorType>> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in runs.iter().flatten().flatten() {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let xr = padded(x0, x1);
    let mut yr = notes.y_range.clone().unwrap_or_else(|| padded(y0, y1));
    let mut corner = legend_corner(runs, &xr, &yr);
    if corner_points(runs, &xr, &yr, &corner) > 0 {
        // Headroom for the legend (and the notes) above the curves.
        let rows = series.len();
        yr.end += (yr.end - yr.start) * (0.12 + 0.05 * rows as f64).min(0.8);
        corner = SeriesLabelPosition::UpperRight;
    }

    figure.fill(&WHITE)?;
    // The notes go in a strip below the chart, where they cover nothing.
    let line_height = TICK_SIZE + 8;
    let (root, below) = figure.split_vertically(SIZE.1);
    for (k, line) in notes.lines.iter().enumerate() {
        below.draw(&Text::new(
            line.clone(),
            (140, 5 + (k as u32 * line_height) as i32),
            (FONT, TICK_SIZE + 2),
        ))?;
    }
    let root = draw_title(&root, title)?;
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .x_label_area_size(70)
        .y_label_area_size(120)
        .build_cartesian_2d(xr.clone(), yr.clone())?;
    draw_axes(&mut chart, x_label, y_label, true)?;

    let legend = series.len() > 1 || series.iter().any(|s| !s.label.is_empty());
    for (i, (s, runs)) in series.iter().zip(runs).enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let style = colour.stroke_width(3);
        // Segment by segment: a polyline of width 3 is joined with mitres, whose spikes at the
        // sharp turns of a noisy record reach far outside the frame.
        let segments: Vec<[(f64, f64); 2]> = runs
            .iter()
            .flat_map(|run| run.windows(2).map(|w| (w[0], w[1])))
            .filter_map(|(a, b)| clip_segment(a, b, &xr, &yr))
            .collect();
        let drawn = chart.draw_series(
            segments
                .iter()
                .map(|seg| PathElement::new(seg.to_vec(), style)),
        )?;
        if legend && !runs.is_empty() {
            let label = if s.label.is_empty() {
                format!("series {}", i + 1)
            } else {
                s.label.clone()
            };
            drawn.label(label).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 30, y)], colour.stroke_width(3))
            });
        }
    }
    let inside = |&&(x, y): &&(f64, f64)| xr.contains(&x) && yr.contains(&y);
    chart.draw_series(
        notes
            .points
            .iter()
            .filter(inside)
            .map(|&p| Circle::new(p, 9, BLACK.stroke_width(2))),
    )?;
    if legend {
        chart
            .configure_series_labels()
            .position(corner)
            .label_font((FONT, TICK_SIZE))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()?;
    }
    Ok(chart.plotting_area().get_pixel_range())
}

/// Colour of `t` in `[0, 1]` on a piecewise-linear scale through `stops`.
fn interpolate(stops: &[(u8, u8, u8)], t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let i = (t.floor() as usize).min(stops.len() - 2);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (stops[i], stops[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl ColourMap {
    /// Value range shown for finite data spanning `(lo, hi)`; never empty.
    fn range(self, lo: f64, hi: f64) -> (f64, f64) {
        match self {
            ColourMap::Diverging if lo < 0.0 && hi > 0.0 => (lo, hi),
            ColourMap::Diverging => {
                let m = lo.abs().max(hi.abs());
                let m = if m > 0.0 { m } else { 1.0 };
                (-m, m)
            }
            ColourMap::Sequential | ColourMap::Damage if hi > lo => (lo, hi),
            ColourMap::Sequential | ColourMap::Damage if lo == 0.0 => (0.0, 1.0),
            ColourMap::Sequential | ColourMap::Damage => (lo.min(0.0), lo.max(0.0)),
        }
    }

    /// Colour of `v` on the scale `(lo, hi)`; grey for non-finite values. The diverging scale
    /// is white at zero, each half linear to its end.
    pub(super) fn colour(self, v: f64, (lo, hi): (f64, f64)) -> RGBColor {
        if !v.is_finite() {
            return NAN_COLOUR;
        }
        let t = match self {
            ColourMap::Diverging if lo < 0.0 && hi > 0.0 => {
                if v < 0.0 {
                    0.5 - 0.5 * v / lo
                } else {
                    0.5 + 0.5 * v / hi
                }
            }
            _ => (v - lo) / (hi - lo),
        };
        match self {
            // RdBu (reversed): dark blue, blue, white, red, dark red.
            ColourMap::Diverging => interpolate(
                &[
                    (5, 48, 97),
                    (67, 147, 195),
                    (247, 247, 247),
                    (214, 96, 77),
                    (103, 0, 31),
                ],
                t,
            ),
            // YlOrRd from white: white, light yellow, orange, red, dark red.
            ColourMap::Sequential => interpolate(
                &[
                    (255, 255, 255),
                    (254, 230, 140),
                    (253, 141, 60),
                    (227, 26, 28),
                    (128, 0, 38),
                ],
                t,
            ),
            ColourMap::Damage => interpolate(
                &[
                    (206, 217, 229),
                    (254, 217, 118),
                    (253, 141, 60),
                    (227, 26, 28),
                    (128, 0, 38),
                ],
                t,
            ),
        }
    }
}

/// The 99th percentile of `|v|` over the finite values (0 if none): a half-range of the
/// diverging colour scale.
fn robust_magnitude(values: &[f64]) -> f64 {
    robust_magnitude_of(values, |_| true)
}

/// [`robust_magnitude`] of the values that `keep` selects.
fn robust_magnitude_of(values: &[f64], keep: impl Fn(f64) -> bool) -> f64 {
    let mut a: Vec<f64> = values
        .iter()
        .filter(|v| v.is_finite() && keep(**v))
        .map(|v| v.abs())
        .collect();
    if a.is_empty() {
        return 0.0;
    }
    a.sort_by(f64::total_cmp);
    a[((a.len() - 1) as f64 * 0.99).round() as usize]
}

/// Cell boundaries for ascending cell centres `c` (at least one).
fn cell_edges(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    if n == 1 {
        let half = if c[0] == 0.0 { 0.5 } else { 0.5 * c[0].abs() };
        return vec![c[0] - half, c[0] + half];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - 0.5 * (c[1] - c[0]));
    e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    e
}

/// Indices `0, k, 2k, ...` of `n` items with `k` chosen to keep at most `max`.
fn subsample(n: usize, max: usize) -> Vec<usize> {
    (0..n).step_by(n.div_ceil(max).max(1)).collect()
}

fn check_axis(name: &str, c: &[f64]) -> Result<(), PlotError> {
    if c.is_empty() {
        return Err(PlotError::NoData(format!("{name} has no coordinates")));
    }
    if c.iter().any(|v| !v.is_finite()) || c.windows(2).any(|w| w[1] <= w[0]) {
        return Err(PlotError::Invalid(format!(
            "{name} coordinates must be finite and strictly ascending"
        )));
    }
    Ok(())
}

/// Draws a raster map ("x-t diagram") with a colour bar into a PNG at `path`.
///
/// `values` is row-major with `y.len()` rows of `x.len()` columns:
/// `values(row * x.len() + col)` is the value at `(x(col), y(row))`. Each
/// value fills a rectangle centred on its coordinates, which must be strictly
/// ascending but may be non-uniform. Non-finite values are drawn grey. Inputs
/// with more than 800 rows or 1000 columns are subsampled by taking every
/// k-th row or column. The colour bar on the right is labelled
/// `colour_label` and shows the range of `colour_map`.
///
/// # Errors
///
/// [`PlotError::NoData`] if `x` or `y` is empty, [`PlotError::Invalid`] if
/// `values.len() != x.len() * y.len()` or the coordinates are not finite and
/// ascending, and [`PlotError::Draw`] if drawing or writing the PNG fails.
pub fn plot_map(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    colour_label: &str,
    x: &[f64],
    y: &[f64],
    values: &[f64],
    colour_map: ColourMap,
) -> Result<(), PlotError> {
    plot_map_marked(
        path,
        title,
        (x_label, y_label, colour_label),
        (x, y, values),
        colour_map,
        &[],
    )
}

/// [`plot_map`] with `marks` on the colour bar: a value and its label each (e.g. the spall
/// strength on a stress scale), the scale widened to show them.
pub fn plot_map_marked(
    path: &Path,
    title: &str,
    (x_label, y_label, colour_label): (&str, &str, &str),
    (x, y, values): (&[f64], &[f64], &[f64]),
    colour_map: ColourMap,
    marks: &[(f64, String)],
) -> Result<(), PlotError> {
    check_axis("x", x)?;
    check_axis("y", y)?;
    if values.len() != x.len() * y.len() {
        return Err(PlotError::Invalid(format!(
            "'{title}': {} values for {} rows x {} columns",
            values.len(),
            y.len(),
            x.len()
        )));
    }
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for &v in values.iter().filter(|v| v.is_finite()) {
        (lo, hi) = (lo.min(v), hi.max(v));
    }
    if colour_map == ColourMap::Diverging {
        // A robust range of each sign: the 99th percentile of its magnitudes, so that a few
        // samples (an impact spike) do not set the scale; larger values get the end colours.
        let m = robust_magnitude(values);
        let above = robust_magnitude_of(values, |v| v > 0.0);
        let below = robust_magnitude_of(values, |v| v < 0.0);
        if m > 0.0 {
            let side = |s: f64| if s > 0.0 { s } else { m };
            (lo, hi) = (-side(below), side(above));
        }
    }
    let mut scale = if lo <= hi {
        colour_map.range(lo, hi)
    } else {
        colour_map.range(0.0, 0.0)
    };
    for (v, _) in marks.iter().filter(|(v, _)| v.is_finite()) {
        scale = (scale.0.min(1.15 * v), scale.1.max(1.15 * v));
    }

    let cols = subsample(x.len(), MAX_MAP_COLS);
    let rows = subsample(y.len(), MAX_MAP_ROWS);
    let xs: Vec<f64> = cols.iter().map(|&c| x[c]).collect();
    let ys: Vec<f64> = rows.iter().map(|&r| y[r]).collect();
    let (xe, ye) = (cell_edges(&xs), cell_edges(&ys));

    let err = draw_err(path);
    let figure = BitMapBackend::new(path, SIZE).into_drawing_area();
    figure.fill(&WHITE).map_err(&err)?;
    let root = draw_title(&figure, title).map_err(&err)?;
    let (main, bar) = root.split_horizontally(SIZE.0 - 190);

    let mut chart = ChartBuilder::on(&main)
        .margin(20)
        .x_label_area_size(70)
        .y_label_area_size(120)
        .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
        .map_err(&err)?;
    let cells = rows.iter().zip(ye.windows(2)).flat_map(|(&r, yw)| {
        cols.iter().zip(xe.windows(2)).map(move |(&c, xw)| {
            let colour = colour_map.colour(values[r * x.len() + c], scale);
            Rectangle::new([(xw[0], yw[0]), (xw[1], yw[1])], colour.filled())
        })
    });
    chart.draw_series(cells).map_err(&err)?;
    draw_axes(&mut chart, x_label, y_label, false).map_err(&err)?;

    draw_colour_bar_marked(&bar, colour_label, colour_map, scale, marks).map_err(&err)?;
    figure.present().map_err(&err)
}

/// Draws a vertical colour bar for `scale` with its axis on the right.
pub(super) fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    colour_map: ColourMap,
    scale: (f64, f64),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    draw_colour_bar_marked(area, label, colour_map, scale, &[])
}

/// [`draw_colour_bar`] with `marks`: a black line across the bar at each value, its label on
/// the bar.
fn draw_colour_bar_marked<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    colour_map: ColourMap,
    (lo, hi): (f64, f64),
    marks: &[(f64, String)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let range = lo..hi;
    let mut bar = ChartBuilder::on(area)
        .margin_top(20)
        .margin_bottom(20)
        .margin_left(10)
        .margin_right(10)
        .x_label_area_size(70)
        .right_y_label_area_size(105)
        .build_cartesian_2d(0.0..1.0, range.clone())?;
    const STEPS: usize = 256;
    let dv = (hi - lo) / STEPS as f64;
    bar.draw_series((0..STEPS).map(|i| {
        let v0 = lo + i as f64 * dv;
        let colour = colour_map.colour(v0 + 0.5 * dv, (lo, hi));
        Rectangle::new([(0.0, v0), (1.0, v0 + dv)], colour.filled())
    }))?;
    let fmt = |v: &f64| tick_label(*v, &range);
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .axis_desc_style((FONT, LABEL_SIZE))
        .label_style((FONT, TICK_SIZE))
        .y_label_formatter(&fmt)
        .draw()?;
    bar.draw_series(std::iter::once(Rectangle::new(
        [(0.0, lo), (1.0, hi)],
        BLACK.stroke_width(1),
    )))?;
    for (v, text) in marks.iter().filter(|(v, _)| (lo..=hi).contains(v)) {
        bar.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, *v), (1.0, *v)],
            BLACK.stroke_width(3),
        )))?;
        // The label on the bar, in the colour that reads on the bar's colour there.
        let behind = colour_map.colour(*v, (lo, hi));
        let light = u32::from(behind.0) + u32::from(behind.1) + u32::from(behind.2) > 3 * 128;
        let ink = if light { BLACK } else { WHITE };
        let above = *v + 0.025 * (hi - lo);
        bar.draw_series(std::iter::once(Text::new(
            text.clone(),
            (0.08, above),
            (FONT, TICK_SIZE - 4).into_font().color(&ink),
        )))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn scratch_dir(test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("tlsph-plot-{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Asserts `path` is a PNG of more than `min_bytes`.
    fn assert_png(path: &Path, min_bytes: usize) {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
        assert!(bytes.len() > min_bytes, "only {} bytes", bytes.len());
    }

    fn line(label: &str, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            label: label.into(),
            x,
            y,
        }
    }

    fn sampled(label: &str, f: impl Fn(f64) -> f64) -> Series {
        let x: Vec<f64> = (0..200).map(|i| i as f64 * 1e-8).collect();
        let y = x.iter().map(|&t| f(t)).collect();
        line(label, x, y)
    }

    /// A map with fixed labels.
    fn map(path: &Path, x: &[f64], y: &[f64], v: &[f64], cm: ColourMap) -> Result<(), PlotError> {
        plot_map(path, "Map", "x [m]", "t [s]", "σxx [Pa]", x, y, v, cm)
    }

    #[test]
    fn lines_with_gaps_empty_series_and_legend() {
        let dir = scratch_dir("lines");
        let path = dir.join("lines.png");
        let mut a = sampled("free surface", |t| 300.0 * (1.0 - (-t / 2e-7).exp()));
        a.y[50] = f64::NAN;
        a.x[120] = f64::INFINITY;
        let b = sampled("rear surface", |t| 250.0 * (t * 3e7).sin().abs());
        let series = [a, b, line("empty", vec![], vec![])];
        plot_lines(&path, "Velocity", "time [s]", "velocity [m/s]", &series).unwrap();
        assert_png(&path, 10_000);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Whether the pixel at `(x, y)` of an RGB buffer of width `w` has the colour `c`.
    fn is(buffer: &[u8], w: u32, (x, y): (u32, u32), c: RGBColor) -> bool {
        let k = 3 * (y * w + x) as usize;
        buffer[k..k + 3] == [c.0, c.1, c.2]
    }

    #[test]
    fn every_curve_stays_inside_its_frame() {
        // Round-off noise of a record where nothing happens: spikes of 1e-11 between flat
        // stretches, whose mitred corners reached outside the frame and across the title.
        let x: Vec<f64> = (0..1200).map(|k| k as f64 * 5e-3).collect();
        let y: Vec<f64> = (0..1200u64)
            .map(|k| match k % 37 {
                0 => 1.3e-11,
                1 => -1.0e-11,
                _ => 3e-13 * ((k / 37) % 5) as f64,
            })
            .collect();
        let noisy = line("gauge", x.clone(), y);
        let (w, h) = SIZE;
        for notes in [
            Notes::default(),
            Notes {
                y_range: Some(-2e-12..2e-12),
                ..Notes::default()
            },
        ] {
            let mut buffer = vec![0u8; (3 * w * h) as usize];
            let range = {
                let figure = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
                let runs = vec![finite_runs(&noisy)];
                let title = "Gauge stress (compression positive) (--set discretisation.spacing=1e-5, body.flyer.velocity=[-304.0], time.end=6e-6)";
                let r = draw_lines(
                    &figure,
                    title,
                    "time [us]",
                    "stress [GPa]",
                    std::slice::from_ref(&noisy),
                    &runs,
                    &notes,
                )
                .unwrap();
                figure.present().unwrap();
                r
            };
            // The curve's colour: inside the plotting area (its frame and the line width's
            // 2 px around it) and in the legend's sample only.
            let (px, py) = (
                range.0.start - 2..range.0.end + 2,
                range.1.start - 2..range.1.end + 2,
            );
            let mut outside = 0;
            let mut inside = 0;
            for yy in 0..h {
                for xx in 0..w {
                    if is(&buffer, w, (xx, yy), PALETTE[0]) {
                        if px.contains(&(xx as i32)) && py.contains(&(yy as i32)) {
                            inside += 1;
                        } else {
                            outside += 1;
                        }
                    }
                }
            }
            assert!(inside > 1000, "{inside} pixels of the curve");
            assert_eq!(
                outside, 0,
                "{outside} pixels of the curve outside its frame"
            );
        }
    }

    #[test]
    fn a_long_title_is_wrapped_to_the_figure() {
        let (w, h) = SIZE;
        let mut buffer = vec![0u8; (3 * w * h) as usize];
        let figure = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        let font: TextStyle = (FONT, TITLE_SIZE).into();
        let title = "Gauge stress (compression positive) (--set discretisation.spacing=1e-5, --set material.copper.preset=tantalum, body.flyer.velocity=[250.0])";
        let lines = wrap_title(&figure, title, &font, w - 40);
        assert!(lines.len() >= 2, "{lines:?}");
        assert_eq!(lines.join(" "), title);
        for l in &lines {
            let (lw, _) = figure.estimate_text_size(l, &font).unwrap();
            assert!(lw <= w - 40, "`{l}` is {lw} px wide");
        }
        assert_eq!(wrap_title(&figure, "Energy", &font, w - 40), ["Energy"]);
    }

    #[test]
    fn segments_are_cut_at_the_frame() {
        let (x, y) = (0.0..1.0, 0.0..1.0);
        assert_eq!(
            clip_segment((0.5, 0.5), (0.5, 2.0), &x, &y),
            Some([(0.5, 0.5), (0.5, 1.0)])
        );
        assert_eq!(clip_segment((2.0, 0.0), (3.0, 1.0), &x, &y), None);
        assert_eq!(
            clip_segment((-1.0, 0.5), (2.0, 0.5), &x, &y),
            Some([(0.0, 0.5), (1.0, 0.5)])
        );
    }

    #[test]
    fn single_unlabelled_and_constant_series() {
        let dir = scratch_dir("constant");
        for (name, value) in [("zero.png", 0.0), ("seven.png", 7.0)] {
            let path = dir.join(name);
            let s = line("", vec![1.0, 1.0], vec![value; 2]);
            plot_lines(&path, "Constant", "x [m]", "y [-]", &[s]).unwrap();
            assert_png(&path, 5_000);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn lines_report_bad_input() {
        let dir = scratch_dir("lines-errors");
        let path = dir.join("bad.png");
        let nan = line("nan", vec![0.0, 1.0], vec![f64::NAN; 2]);
        let r = plot_lines(&path, "t", "x", "y", &[nan, Series::default()]);
        assert!(matches!(r, Err(PlotError::NoData(_))), "{r:?}");
        let r = plot_lines(&path, "t", "x", "y", &[]);
        assert!(matches!(r, Err(PlotError::NoData(_))), "{r:?}");
        let r = plot_lines(
            &path,
            "t",
            "x",
            "y",
            &[line("short", vec![0.0, 1.0], vec![1.0])],
        );
        assert!(
            matches!(&r, Err(PlotError::Invalid(m)) if m.contains("short")),
            "{r:?}"
        );
        assert!(!path.exists());

        let missing = dir.join("no-such-dir").join("fig.png");
        match plot_lines(&missing, "t", "x", "y", &[sampled("a", |t| t)]) {
            Err(PlotError::Draw(m)) => assert!(m.contains("no-such-dir"), "{m}"),
            other => panic!("expected a draw error, got {other:?}"),
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn maps_in_both_colour_maps_with_nan_cells() {
        let dir = scratch_dir("maps");
        // Non-uniform x, uniform y.
        let x: Vec<f64> = (0..60).map(|i| (i as f64 / 59.0).powi(2) * 0.01).collect();
        let y: Vec<f64> = (0..40).map(|i| i as f64 * 5e-8).collect();
        let mut v: Vec<f64> = y
            .iter()
            .flat_map(|&t| x.iter().map(move |&p| (p * 600.0 - t * 3e7).sin() * 2e9))
            .collect();
        v[0] = f64::NAN;
        map(&dir.join("stress.png"), &x, &y, &v, ColourMap::Diverging).unwrap();
        assert_png(&dir.join("stress.png"), 10_000);

        let damage: Vec<f64> = v.iter().map(|s| (s / 2e9).max(0.0)).collect();
        map(
            &dir.join("damage.png"),
            &x,
            &y,
            &damage,
            ColourMap::Sequential,
        )
        .unwrap();
        assert_png(&dir.join("damage.png"), 10_000);

        map(
            &dir.join("one.png"),
            &[0.0],
            &[2.0],
            &[0.0],
            ColourMap::Sequential,
        )
        .unwrap();
        assert_png(&dir.join("one.png"), 5_000);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn large_map_is_subsampled_and_fast() {
        let dir = scratch_dir("large");
        let (nx, nt) = (400, 1500);
        let x: Vec<f64> = (0..nx).map(|i| i as f64 * 2.5e-5).collect();
        let y: Vec<f64> = (0..nt).map(|i| i as f64 * 1e-9).collect();
        let v: Vec<f64> = (0..nx * nt)
            .map(|k| ((k % nx) as f64 - (k / nx) as f64 * 0.3).sin())
            .collect();
        let path = dir.join("large.png");
        let start = std::time::Instant::now();
        map(&path, &x, &y, &v, ColourMap::Diverging).unwrap();
        let elapsed = start.elapsed();
        assert_png(&path, 10_000);
        assert!(elapsed.as_secs_f64() < 10.0, "took {elapsed:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn map_reports_bad_input() {
        let path = std::env::temp_dir().join("tlsph-plot-never-written.png");
        let cm = ColourMap::Diverging;
        let r = map(&path, &[], &[1.0], &[], cm);
        assert!(matches!(r, Err(PlotError::NoData(_))), "{r:?}");
        let r = map(&path, &[0.0, 1.0], &[1.0], &[1.0], cm);
        assert!(matches!(r, Err(PlotError::Invalid(_))), "{r:?}");
        let r = map(&path, &[1.0, 0.0], &[1.0], &[1.0, 2.0], cm);
        assert!(matches!(r, Err(PlotError::Invalid(_))), "{r:?}");
        assert!(!path.exists());
    }

    #[test]
    fn colour_maps_and_ranges() {
        let d = ColourMap::Diverging;
        assert_eq!(d.range(-1.0, 3.0), (-1.0, 3.0));
        assert_eq!(d.range(0.0, 3.0), (-3.0, 3.0));
        assert_eq!(d.range(0.0, 0.0), (-1.0, 1.0));
        let white = d.colour(0.0, (-3.0, 3.0));
        assert!(white.0 > 240 && white.1 > 240 && white.2 > 240);
        let (red, blue) = (d.colour(3.0, (-3.0, 3.0)), d.colour(-3.0, (-3.0, 3.0)));
        assert!(red.0 > red.2 && blue.2 > blue.0);
        let s = ColourMap::Sequential;
        assert_eq!(
            (s.range(0.0, 0.0), s.range(1.0, 1.0)),
            ((0.0, 1.0), (0.0, 1.0))
        );
        assert_eq!(s.colour(0.0, (0.0, 1.0)), RGBColor(255, 255, 255));
        assert_eq!(s.colour(f64::NAN, (0.0, 1.0)), NAN_COLOUR);
    }

    #[test]
    fn tick_labels_cells_and_subsampling() {
        assert_eq!(tick_label(0.5, &(0.0..1.0)), "0.5");
        assert_eq!(tick_label(250.0, &(0.0..300.0)), "250");
        assert_eq!(tick_label(2e-7, &(0.0..1e-6)), "2e-7");
        assert_eq!(tick_label(1.5e9, &(-2e9..2e9)), "1.5e9");
        assert_eq!(tick_label(1e-22, &(-1.0..1.0)), "0");
        assert_eq!(cell_edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(cell_edges(&[2.0]), vec![1.0, 3.0]);
        let every_other: Vec<usize> = (0..1500).step_by(2).collect();
        assert_eq!(subsample(1500, 800), every_other);
        assert_eq!(subsample(5, 800), vec![0, 1, 2, 3, 4]);
    }

    #[test]
    fn the_diverging_scale_gives_tension_and_compression_their_own_half() {
        let d = ColourMap::Diverging;
        // -1.4 on (-1.5, 5.7): nearly the darkest blue, where the symmetric +-5.7 gave a pale
        // blue.
        let tension = d.colour(-1.4, (-1.5, 5.7));
        let pale = d.colour(-1.4, (-5.7, 5.7));
        assert!(tension.0 < 30 && tension.2 > 100, "{tension:?}");
        assert!(pale.0 > 150, "{pale:?}");
        assert_eq!(d.colour(0.0, (-1.5, 5.7)), RGBColor(247, 247, 247));
        assert_eq!(d.colour(5.7, (-1.5, 5.7)), RGBColor(103, 0, 31));
        assert_eq!(d.colour(-1.5, (-1.5, 5.7)), RGBColor(5, 48, 97));
    }

    #[test]
    fn one_spike_does_not_set_the_diverging_range() {
        // 999 samples within +-5.7 and one spike of 8.4: the range is the 99th percentile.
        let mut v: Vec<f64> = (0..999).map(|k| 5.7 * (k as f64 / 998.0) - 2.0).collect();
        v.push(8.4);
        let m = robust_magnitude(&v);
        assert!(m < 5.7 && m > 3.5, "{m}");
        assert_eq!(robust_magnitude(&[f64::NAN]), 0.0);
    }
}
