//! The validation suite: which runs each mode makes, and the checks read from their records
//! against the targets of docs/validation.md (sections 2 and 3), as the regression tests
//! (`crates/tlsph/tests/regression/`) assert them.

use super::cases::{self, COLUMN_3D, DAMAGE_1D, NODAMAGE_1D, SLAB_2D, TURNED_2D, TURNED_3D};
use super::check::Check;
use super::column::{record_column, ColumnRecord, COLUMN_END};
use super::features::{rms_difference, Trace};
use super::shocked::{record_shock, ShockRecord};
use super::spalled::{record_spall, SpallRecord};
use super::turned::{record_turned, TurnedRecord};
use crate::case::{Prepared, PreparedCase};
use crate::error::{Error, Result};
use crate::output::plot::{Notes, Series};
use std::time::Instant;

/// Impact velocity of the canonical case (m/s).
pub const IMPACT_VELOCITY: f64 = 304.0;
/// Particle spacing of the 2D/3D comparisons (m), the 1D run they compare with included.
const COLUMN_DX: f64 = 2.0e-5;

/// How much of the validation to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The 1D rows without damage at 10 um, with damage at 20 um, and a narrow 2D slab
    /// against 1D: under a minute on 2 cores.
    Quick,
    /// The sections at their documented resolutions: 1D without damage at 10 um (and 20 and
    /// 5 um for the convergence row), 1D with damage at 20, 10 and 5 um, the 2D/3D columns
    /// with symmetry planes and the periodic slab, the turned columns at 0, 26.57 and 45
    /// degrees and the turned 3D column.
    Full,
}

impl Mode {
    /// The mode's name in the report.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Quick => "quick",
            Mode::Full => "full",
        }
    }
}

/// A part of the suite, to run on its own (`tlsph validate --only GROUP`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// Section 2 without damage: the shocked state, the gauge plateau and timing, energy,
    /// the odd-even mode (and in the full mode the convergence row).
    Shock,
    /// Section 2 with Cochran-Banner damage: pullback, recompression, the cut planes.
    Spall,
    /// The 2D/3D columns with symmetry planes (and the periodic slab) against 1D.
    Columns,
    /// Section 3: the periodic columns on turned lattices (full mode only).
    Turned,
}

impl Group {
    /// Every group, in the order the suite runs them.
    pub const ALL: [Group; 4] = [Group::Shock, Group::Spall, Group::Columns, Group::Turned];

    /// The group's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Group::Shock => "shock",
            Group::Spall => "spall",
            Group::Columns => "columns",
            Group::Turned => "turned",
        }
    }
}

/// A figure of the report: gauge traces in GPa against time in us.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File name (PNG) in the report's directory.
    pub file: String,
    /// Title.
    pub title: String,
    /// The traces and target levels drawn.
    pub series: Vec<Series>,
    /// Text lines below the chart and marked points.
    pub notes: Notes,
}

/// What one run of the suite took.
#[derive(Debug, Clone)]
pub struct RunTime {
    /// The run, as the checks name it.
    pub run: String,
    /// Wall time (s).
    pub wall_s: f64,
}

/// The outcome of a validation: every check, the figures, the runs' wall times.
#[derive(Debug, Clone)]
pub struct Report {
    /// The mode it ran in.
    pub mode: Mode,
    /// The groups it ran (empty: all).
    pub groups: Vec<Group>,
    /// Every check, in the order run.
    pub checks: Vec<Check>,
    /// The figures the checks name.
    pub figures: Vec<Figure>,
    /// The runs and their wall times.
    pub runs: Vec<RunTime>,
}

impl Report {
    /// Number of checks that failed.
    pub fn failed(&self) -> usize {
        self.checks.iter().filter(|c| !c.pass).count()
    }
}

/// A spacing as a `--set` value and in words.
fn spacing_override(dx: f64) -> String {
    format!("discretisation.spacing={dx:e}")
}

fn um(dx: f64) -> String {
    format!("{}", (dx * 1e6 * 100.0).round() / 100.0)
}

fn one_d(p: Prepared, name: &str) -> Result<PreparedCase<1>> {
    match p {
        Prepared::One(p) => Ok(*p),
        _ => Err(Error::invalid(
            "dimension",
            format!("{name} must be a 1D case"),
        )),
    }
}

/// A trace as a figure's series, time in us.
fn series(label: &str, trace: &Trace) -> Series {
    Series {
        label: label.to_string(),
        x: trace.t.iter().map(|t| t * 1e6).collect(),
        y: trace.gpa.clone(),
    }
}

/// A target level drawn as a horizontal segment over `[t0, t1]` (us).
fn level(label: &str, value: f64, t0: f64, t1: f64) -> Series {
    Series {
        label: label.to_string(),
        x: vec![t0, t1],
        y: vec![value, value],
    }
}

/// The suite runs one after the other, timing each and telling the observer which starts.
struct Runner<'a> {
    observer: &'a mut dyn FnMut(&str),
    runs: Vec<RunTime>,
}

impl Runner<'_> {
    fn time<T>(&mut self, run: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
        (self.observer)(run);
        let started = Instant::now();
        let out = f()?;
        self.runs.push(RunTime {
            run: run.to_string(),
            wall_s: started.elapsed().as_secs_f64(),
        });
        Ok(out)
    }
}

/// Runs the `groups` of the suite of `mode` (all of them when `groups` is empty);
/// `observer` hears the name of each run as it starts. The columns and the turned columns
/// compare with the 1D damage run at dx = 20 um, which runs (with its checks) for them.
///
/// # Errors
///
/// A case that does not build or a run that goes unstable (a failed check is not an error:
/// it is in the report).
pub fn run(mode: Mode, groups: &[Group], observer: &mut dyn FnMut(&str)) -> Result<Report> {
    let wanted = |g: Group| groups.is_empty() || groups.contains(&g);
    let mut runner = Runner {
        observer,
        runs: Vec::new(),
    };
    let mut checks = Vec::new();
    let mut figures = Vec::new();
    if wanted(Group::Shock) {
        shock_group(mode, &mut runner, &mut checks, &mut figures)?;
    }
    let needs_1d = wanted(Group::Columns) || (mode == Mode::Full && wanted(Group::Turned));
    if wanted(Group::Spall) || needs_1d {
        let damage_dx: &[f64] = match (mode, wanted(Group::Spall)) {
            (Mode::Full, true) => &[2.0e-5, 1.0e-5, 5.0e-6],
            _ => &[COLUMN_DX],
        };
        let mut one_d_at_column_dx = None;
        for &dx in damage_dx {
            let name = format!("1D Cochran-Banner, dx = {} um", um(dx));
            let rec = runner.time(&name, || {
                let p = one_d(
                    cases::prepare(DAMAGE_1D, &[spacing_override(dx)])?,
                    DAMAGE_1D,
                )?;
                record_spall(p)
            })?;
            let file = format!("gauge_1d_damage_dx{}.png", um(dx));
            checks.extend(spall_checks(&name, &rec, &file));
            figures.push(spall_figure(&name, &rec, &file));
            if dx == COLUMN_DX {
                one_d_at_column_dx = Some(rec);
            }
        }
        if let Some(one) = one_d_at_column_dx {
            if wanted(Group::Columns) {
                column_group(mode, &one, &mut runner, &mut checks, &mut figures)?;
            }
            if mode == Mode::Full && wanted(Group::Turned) {
                turned_group(&one, &mut runner, &mut checks, &mut figures)?;
            }
        }
    }
    Ok(Report {
        mode,
        groups: groups.to_vec(),
        checks,
        figures,
        runs: runner.runs,
    })
}

/// Section 2 without damage, at the case's 10 um; in the full mode also at 20 and 5 um for
/// the convergence row.
fn shock_group(
    mode: Mode,
    runner: &mut Runner,
    checks: &mut Vec<Check>,
    figures: &mut Vec<Figure>,
) -> Result<()> {
    let shock_dx = 1.0e-5;
    let shock_run = |dx: f64| -> Result<ShockRecord> {
        let p = one_d(
            cases::prepare(NODAMAGE_1D, &[spacing_override(dx)])?,
            NODAMAGE_1D,
        )?;
        record_shock(p)
    };
    let name = format!("1D no damage, dx = {} um", um(shock_dx));
    let shock = runner.time(&name, || shock_run(shock_dx))?;
    let file = format!("gauge_1d_nodamage_dx{}.png", um(shock_dx));
    checks.extend(shock_checks(&name, &shock, &file));
    figures.push(shock_figure(&name, &shock, &file));

    if mode == Mode::Full {
        let coarse = runner.time("1D no damage, dx = 20 um", || shock_run(2.0e-5))?;
        let fine = runner.time("1D no damage, dx = 5 um", || shock_run(5.0e-6))?;
        let (d1, d2) = (
            rms_difference(&coarse.gauge, &shock.gauge, COLUMN_END),
            rms_difference(&shock.gauge, &fine.gauge, COLUMN_END),
        );
        let file = "gauge_1d_nodamage_convergence.png";
        checks.push(
            Check::holds(
                "1D no damage, dx = 20, 10, 5 um",
                "convergence: RMS(10 vs 5 um) < RMS(20 vs 10 um) over 0-5 us",
                "the gauge trace converges as dx is halved",
                "monotone",
                format!("{d2:.4} GPa < {d1:.4} GPa"),
                d2 < d1,
            )
            .with_figure(Some(file)),
        );
        figures.push(Figure {
            file: file.into(),
            title: "1D no damage: the gauge as dx is halved".into(),
            series: vec![
                series("dx = 20 um", &coarse.gauge),
                series("dx = 10 um", &shock.gauge),
                series("dx = 5 um", &fine.gauge),
            ],
            notes: Notes {
                lines: vec![format!(
                    "RMS 20 vs 10 um {d1:.4} GPa; 10 vs 5 um {d2:.4} GPa"
                )],
                points: vec![],
                y_range: None,
            },
        });
    }

    Ok(())
}

/// The 2D slab with symmetry planes (and in the full mode the periodic slab and the 3D
/// column) against the 1D run `one` at the same dx.
fn column_group(
    mode: Mode,
    one: &SpallRecord,
    runner: &mut Runner,
    checks: &mut Vec<Check>,
    figures: &mut Vec<Figure>,
) -> Result<()> {
    let mut columns = vec![Column::Slab];
    if mode == Mode::Full {
        columns.extend([Column::PeriodicSlab, Column::Square3d]);
    }
    for column in columns {
        let (name, file) = (column.name(), column.figure());
        let rec = runner.time(name, || column.record())?;
        checks.extend(column_checks(name, &rec, one, file));
        figures.push(against_1d_figure(name, &rec.gauge, one, file));
    }

    Ok(())
}

/// The 2D/3D columns that must reproduce the 1D trace.
#[derive(Debug, Clone, Copy)]
enum Column {
    /// `plate_impact_2d.toml`: the plane-strain slab with two symmetry planes.
    Slab,
    /// The same slab with a periodic y axis.
    PeriodicSlab,
    /// `plate_impact_3d.toml`, one particle across: every particle is at all four planes.
    Square3d,
}

impl Column {
    fn name(self) -> &'static str {
        match self {
            Column::Slab => "2D slab with symmetry planes, dx = 20 um",
            Column::PeriodicSlab => "2D slab with a periodic y axis, dx = 20 um",
            Column::Square3d => "3D column with symmetry planes, dx = 20 um",
        }
    }

    fn figure(self) -> &'static str {
        match self {
            Column::Slab => "gauge_2d_slab.png",
            Column::PeriodicSlab => "gauge_2d_periodic_slab.png",
            Column::Square3d => "gauge_3d_column.png",
        }
    }

    fn record(self) -> Result<ColumnRecord> {
        let dx_set = vec![spacing_override(COLUMN_DX)];
        let prepared = match self {
            Column::Slab => cases::prepare(SLAB_2D, &dx_set)?,
            Column::PeriodicSlab => cases::prepare_periodic_slab(&dx_set)?,
            Column::Square3d => {
                let sets: Vec<String> =
                    cases::ONE_ACROSS_3D.iter().map(|s| s.to_string()).collect();
                cases::prepare(COLUMN_3D, &sets)?
            }
        };
        match prepared {
            Prepared::One(_) => Err(Error::invalid("dimension", "a column must be 2D or 3D")),
            Prepared::Two(p) => record_column(*p),
            Prepared::Three(p) => record_column(*p),
        }
    }
}

/// The periodic columns on turned lattices against the 1D run `one` at the same dx.
fn turned_group(
    one: &SpallRecord,
    runner: &mut Runner,
    checks: &mut Vec<Check>,
    figures: &mut Vec<Figure>,
) -> Result<()> {
    let mut pullbacks = Vec::new();
    for degrees in [0.0, 0.5f64.atan().to_degrees(), 45.0] {
        let name = format!("2D periodic column, lattice at {degrees:.2} deg, dx = 20 um");
        let rec = runner.time(&name, || turned_2d(degrees))?;
        let file = format!("gauge_2d_turned_{}.png", degrees.round());
        checks.extend(turned_checks(&name, &rec, one, &file));
        figures.push(against_1d_figure(&name, &rec.gauge, one, &file));
        pullbacks.push((
            degrees,
            rec.gauge
                .try_features()
                .map_or(f64::NAN, |f| f.pullback_min),
            file,
        ));
    }
    let p0 = pullbacks[0].1;
    for (degrees, p, file) in &pullbacks[1..] {
        checks.push(
            Check::absolute(
                &format!("2D periodic column, lattice at {degrees:.2} deg, dx = 20 um"),
                "pullback minimum against 0 deg (staircase bias)",
                *p,
                p0,
                0.03,
                "GPa",
            )
            .with_figure(Some(file)),
        );
    }
    let name = "3D periodic column turned by 26.57 deg about z, dx = 20 um";
    let rec = runner.time(name, turned_3d)?;
    let file = "gauge_3d_turned.png";
    checks.extend(turned_checks(name, &rec, one, file));
    figures.push(against_1d_figure(name, &rec.gauge, one, file));
    Ok(())
}

/// The periodic 2D column at `degrees` (0, atan(1/2) or 45): widths of 10 dx at 0, 5
/// periods of sqrt(5) dx at atan(1/2), 8 of sqrt(2) dx at 45 degrees.
fn turned_2d(degrees: f64) -> Result<TurnedRecord> {
    let dx = COLUMN_DX;
    let width = match degrees.round() as i64 {
        0 => 10.0 * dx,
        45 => 8.0 * 2f64.sqrt() * dx,
        _ => 5.0 * 5f64.sqrt() * dx,
    };
    let sets = cases::turned_2d_overrides(degrees, width);
    match cases::prepare(TURNED_2D, &sets)? {
        Prepared::Two(p) => record_turned(*p),
        _ => Err(Error::invalid("dimension", "the turned column must be 2D")),
    }
}

/// The 3D column turned about z by atan(1/2): 5 periods of sqrt(5) dx along y, one spacing
/// along z (periodic both ways).
fn turned_3d() -> Result<TurnedRecord> {
    let sets: Vec<String> = [
        "body.flyer.box.max=[0.0, 2.23606797749979e-04, 2.0e-05]",
        "body.target.box.max=[5.0e-3, 2.23606797749979e-04, 2.0e-05]",
        "body.window.box.max=[17.0e-3, 2.23606797749979e-04, 2.0e-05]",
        "gauge.gauge.position=[5.0e-3, 1.1e-04, 1.0e-05]",
        "gauge.interface_velocity.position=[5.0e-3, 1.1e-04, 1.0e-05]",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    match cases::prepare(TURNED_3D, &sets)? {
        Prepared::Three(p) => record_turned(*p),
        _ => Err(Error::invalid("dimension", "the turned column must be 3D")),
    }
}

/// Features of a trace, or NaN everywhere for an empty one (every check then fails).
fn features_of(trace: &Trace) -> super::features::Features {
    trace.try_features().unwrap_or(super::features::Features {
        arrival_us: f64::NAN,
        plateau: f64::NAN,
        release_us: f64::NAN,
        pullback_min: f64::NAN,
        pullback_min_us: f64::NAN,
        recompressed: f64::NAN,
    })
}

/// The rows of section 2 without damage and tests T13-T14.
fn shock_checks(run: &str, r: &ShockRecord, file: &str) -> Vec<Check> {
    let f = features_of(&r.gauge);
    let up = 152.0;
    let mut c = vec![
        Check::relative(
            run,
            "longitudinal stress behind the shock (EPP Hugoniot state)",
            r.cu_stress * 1e-9,
            5.693,
            0.015,
            "GPa",
        ),
        Check::relative(
            run,
            "interface particle velocity flyer/target",
            r.interface_velocity,
            up,
            0.01,
            "m/s",
        ),
        Check::relative(
            run,
            "Lagrangian shock speed in Cu",
            r.shock_speed(),
            4166.0,
            0.01,
            "m/s",
        ),
        Check::absolute(
            run,
            "density ratio behind the shock (T13)",
            r.cu_density_ratio,
            1.038,
            0.001,
            "",
        ),
        Check::relative(
            run,
            "specific energy jump 1/2 u_p^2 (T13)",
            r.cu_energy,
            0.5 * up * up,
            0.02,
            "J/kg",
        ),
        Check::range(
            run,
            "elastic precursor level",
            r.precursor_level * 1e-9,
            0.19 * 0.8,
            0.25 * 1.2,
            "0.19-0.25 GPa +-20 %",
            "GPa",
        ),
        Check::relative(
            run,
            "elastic precursor speed (c_L0)",
            r.precursor_speed(),
            4760.0,
            0.2,
            "m/s",
        ),
        Check::relative(run, "gauge plateau", f.plateau, 0.984, 0.02, "GPa"),
        Check::relative(
            run,
            "gauge plateau against impedance matching (T14)",
            f.plateau,
            0.988,
            0.02,
            "GPa",
        ),
    ];
    let (t, v) = (&r.gauge.t, &r.gauge_velocity);
    let plateau_v: Vec<f64> = (0..t.len())
        .filter(|&i| t[i] * 1e6 > f.arrival_us + 0.25 && t[i] * 1e6 < f.arrival_us + 0.6)
        .map(|i| v[i])
        .collect();
    let mean_v = plateau_v.iter().sum::<f64>() / plateau_v.len() as f64;
    c.push(Check::relative(
        run,
        "Cu/PMMA interface velocity (T14)",
        mean_v,
        276.2,
        0.015,
        "m/s",
    ));
    c.push(Check::absolute(
        run,
        "gauge arrival",
        f.arrival_us,
        1.211,
        0.03,
        "us",
    ));
    c.push(Check::absolute(
        run,
        "gauge release onset",
        f.release_us,
        2.108,
        0.06,
        "us",
    ));
    c.push(Check::below(
        run,
        "total energy drift",
        100.0 * r.energy_error.abs(),
        0.5,
        "conserved",
        "%",
    ));
    c.push(Check::below(
        run,
        "odd-even mode behind the shock, Cu",
        100.0 * r.odd_even_cu,
        2.0,
        "suppressed",
        "% of dx",
    ));
    c.push(Check::below(
        run,
        "odd-even mode behind the shock, PMMA",
        100.0 * r.odd_even_pmma,
        2.0,
        "suppressed",
        "% of dx",
    ));
    c.push(Check::count_exactly(
        run,
        "bonds broken without damage",
        r.broken_bonds,
        0,
    ));
    let s = r.gauge.smoothed();
    let low = t
        .iter()
        .zip(&s)
        .filter(|(t, _)| **t > 2.5e-6 && **t < 3.3e-6)
        .map(|(_, v)| *v)
        .fold(f64::INFINITY, f64::min);
    c.push(Check::below(
        run,
        "gauge after release (lowest, 2.5-3.3 us)",
        low,
        0.05,
        "falls towards 0 (no pullback)",
        "GPa",
    ));
    for (side, s) in ["flyer", "target"].iter().zip(r.contact_face_stress) {
        c.push(Check::relative(
            run,
            &format!("stress of the {side} particle at the contact face against the bulk"),
            s * 1e-9,
            r.contact_bulk_stress * 1e-9,
            0.03,
            "GPa",
        ));
    }
    c.into_iter().map(|c| c.with_figure(Some(file))).collect()
}

/// Most cut planes docs/validation.md allows at `dx`: two at 5 um, three at 10 um, four at
/// 20 um.
fn cut_limit(dx: f64) -> usize {
    if dx <= 5.0e-6 * 1.01 {
        2
    } else if dx <= 1.0e-5 * 1.01 {
        3
    } else {
        4
    }
}

/// The rows of section 2 with Cochran-Banner damage.
fn spall_checks(run: &str, r: &SpallRecord, file: &str) -> Vec<Check> {
    let f = features_of(&r.gauge);
    let first = r.cuts.first().map_or(f64::NAN, |c| c.0);
    let further: Vec<f64> = r.cuts.iter().skip(1).map(|c| c.0).collect();
    let placed = further
        .iter()
        .all(|&x| first - x <= 0.3e-3 && x - first <= 0.1e-3);
    let span = if further.is_empty() {
        "none".to_string()
    } else {
        let lo = further.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = further.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        format!(
            "{} at X = {:.3} to {:.3} mm",
            further.len(),
            lo * 1e3,
            hi * 1e3
        )
    };
    let c = vec![
        Check::absolute(run, "pullback minimum", f.pullback_min, 0.610, 0.06, "GPa"),
        Check::absolute(
            run,
            "recompressed level after the pullback",
            f.recompressed,
            0.766,
            0.05,
            "GPa",
        ),
        Check::absolute(
            run,
            "spall plane position (first cut)",
            first * 1e3,
            2.54,
            0.1,
            "mm",
        ),
        Check::holds(
            run,
            "further cuts",
            "within 0.3 mm towards the impact face, none more than 0.1 mm behind the first",
            "as stated",
            span,
            placed && !first.is_nan(),
        ),
        Check::count_at_most(run, "cut planes", r.cuts.len(), cut_limit(r.dx)),
        Check::holds(
            run,
            "bonds broken away from the cut planes",
            "0 (clean cuts only)",
            "exact",
            format!(
                "{} broken, {} across the cut planes",
                r.broken_bonds, r.bonds_across_cuts
            ),
            r.broken_bonds == r.bonds_across_cuts,
        ),
        Check::below(
            run,
            "total energy drift",
            100.0 * r.energy_error.abs(),
            0.5,
            "conserved",
            "%",
        ),
    ];
    c.into_iter().map(|c| c.with_figure(Some(file))).collect()
}

/// The rows of a 2D/3D column against the 1D trace at the same dx (section 2, last
/// paragraph).
fn column_checks(run: &str, r: &ColumnRecord, one: &SpallRecord, file: &str) -> Vec<Check> {
    let plateau = features_of(&one.gauge).plateau;
    let rms = rms_difference(&r.gauge, &one.gauge, COLUMN_END);
    let first = r.cuts.first().map_or(f64::NAN, |c| c.0);
    let first_1d = one.cuts.first().map_or(f64::NAN, |c| c.0);
    let c = vec![
        Check::below(
            run,
            "gauge trace against 1D: RMS difference over 0-5 us",
            100.0 * rms / plateau,
            2.0,
            "the 1D trace",
            "% of the plateau",
        ),
        Check::below(
            run,
            "largest lateral speed / impact velocity",
            r.lateral / IMPACT_VELOCITY,
            1e-3,
            "none",
            "",
        ),
        Check::absolute(
            run,
            "first spall plane against 1D",
            first * 1e3,
            first_1d * 1e3,
            2.0 * COLUMN_DX * 1e3 * (1.0 + 1e-9),
            "mm",
        ),
        Check::below(
            run,
            "total energy drift",
            100.0 * r.energy_error.abs(),
            0.5,
            "conserved",
            "%",
        ),
    ];
    c.into_iter().map(|c| c.with_figure(Some(file))).collect()
}

/// The rows of section 3 for a periodic column on a turned lattice.
fn turned_checks(run: &str, r: &TurnedRecord, one: &SpallRecord, file: &str) -> Vec<Check> {
    let f = features_of(&r.gauge);
    let plateau_1d = features_of(&one.gauge).plateau;
    let rms = rms_difference(&r.gauge, &one.gauge, COLUMN_END);
    let first = r.cuts.first().map_or(f64::NAN, |c| c.0);
    let lo = r.cuts.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
    let hi = r.cuts.iter().map(|c| c.0).fold(f64::NEG_INFINITY, f64::max);
    let c = vec![
        Check::below(
            run,
            "gauge trace against 1D: RMS difference over 0-5 us",
            100.0 * rms / plateau_1d,
            3.0,
            "the 1D trace",
            "% of the plateau",
        ),
        Check::relative(run, "gauge plateau", f.plateau, 0.984, 0.02, "GPa"),
        Check::absolute(run, "pullback minimum", f.pullback_min, 0.610, 0.06, "GPa"),
        Check::absolute(
            run,
            "recompressed level after the pullback",
            f.recompressed,
            0.766,
            0.05,
            "GPa",
        ),
        Check::absolute(run, "first cut face position", first * 1e3, 2.54, 0.1, "mm"),
        Check::holds(
            run,
            "every cut face",
            "between X = 2.20 and 2.65 mm",
            "as stated",
            if r.cuts.is_empty() {
                "nothing cut".to_string()
            } else {
                format!(
                    "{} faces at X = {:.3} to {:.3} mm",
                    r.cuts.len(),
                    lo * 1e3,
                    hi * 1e3
                )
            },
            !r.cuts.is_empty() && lo >= 2.20e-3 && hi <= 2.65e-3,
        ),
        Check::holds(
            run,
            "the scab separates",
            "a cut across the whole width",
            "no path of intact bonds",
            if r.joined {
                "still joined"
            } else {
                "separated"
            }
            .to_string(),
            !r.joined,
        ),
        Check::below(
            run,
            "RMS lateral velocity / impact velocity",
            r.lateral / IMPACT_VELOCITY,
            1e-2,
            "small",
            "",
        ),
        Check::below(
            run,
            "total energy drift",
            100.0 * r.energy_error.abs(),
            0.1,
            "conserved",
            "%",
        ),
        Check::at_least(
            run,
            "closest pair across a cut",
            r.closest,
            0.5,
            "fragments never pass through each other",
            "dx",
        ),
    ];
    c.into_iter().map(|c| c.with_figure(Some(file))).collect()
}

/// A 1D run's gauge with the target levels of section 2 over their windows.
fn shock_figure(run: &str, r: &ShockRecord, file: &str) -> Figure {
    let f = features_of(&r.gauge);
    Figure {
        file: file.into(),
        title: run.into(),
        series: vec![
            series("tlsph gauge (PMMA at the Cu/PMMA interface)", &r.gauge),
            level("target plateau 0.984 GPa", 0.984, 1.211 + 0.25, 1.211 + 0.6),
        ],
        notes: Notes {
            lines: vec![format!(
                "arrival {:.3} us (target 1.211), plateau {:.4} GPa (0.984), release onset {:.3} us (2.108)",
                f.arrival_us, f.plateau, f.release_us
            )],
            points: vec![(f.arrival_us, 0.5 * f.plateau), (f.release_us, f.plateau - 0.03)],
            y_range: None,
        },
    }
}

/// A 1D damage run's gauge with the pullback and recompression targets.
fn spall_figure(run: &str, r: &SpallRecord, file: &str) -> Figure {
    let f = features_of(&r.gauge);
    let tmin = if f.pullback_min_us.is_finite() {
        f.pullback_min_us
    } else {
        2.6
    };
    Figure {
        file: file.into(),
        title: run.into(),
        series: vec![
            series("tlsph gauge (PMMA at the Cu/PMMA interface)", &r.gauge),
            level("target plateau 0.984 GPa", 0.984, 1.211 + 0.25, 1.211 + 0.6),
            level("target pullback minimum 0.610 GPa", 0.610, tmin - 0.1, tmin + 0.1),
            level("target recompressed level 0.766 GPa", 0.766, tmin + 0.2, tmin + 0.5),
        ],
        notes: Notes {
            lines: vec![format!(
                "pullback minimum {:.4} GPa at {:.3} us, recompressed {:.4} GPa; {} cut planes, first at X = {:.3} mm",
                f.pullback_min,
                f.pullback_min_us,
                f.recompressed,
                r.cuts.len(),
                r.cuts.first().map_or(f64::NAN, |c| c.0 * 1e3)
            )],
            points: vec![(f.pullback_min_us, f.pullback_min)],
            y_range: None,
        },
    }
}

/// A column's gauge over the 1D gauge at the same dx.
fn against_1d_figure(run: &str, gauge: &Trace, one: &SpallRecord, file: &str) -> Figure {
    let rms = rms_difference(gauge, &one.gauge, COLUMN_END);
    let plateau = features_of(&one.gauge).plateau;
    let one_d = Trace {
        t: one
            .gauge
            .t
            .iter()
            .cloned()
            .filter(|&t| t <= COLUMN_END)
            .collect(),
        gpa: one
            .gauge
            .t
            .iter()
            .zip(&one.gauge.gpa)
            .filter(|(t, _)| **t <= COLUMN_END)
            .map(|(_, g)| *g)
            .collect(),
    };
    Figure {
        file: file.into(),
        title: format!("{run}: gauge against 1D"),
        series: vec![series("tlsph 1D, dx = 20 um", &one_d), series(run, gauge)],
        notes: Notes {
            lines: vec![format!(
                "RMS difference over 0-5 us {rms:.4} GPa = {:.2} % of the 1D plateau",
                100.0 * rms / plateau
            )],
            points: vec![],
            y_range: None,
        },
    }
}
