//! 2D and 3D plate impact with symmetry planes against the 1D trace (docs/validation.md section 2,
//! last paragraph): `cases/plate_impact_2d.toml` (a plane-strain slab) and
//! `cases/plate_impact_3d.toml` (a square column), with Cochran-Banner spall, at the 1D test's
//! dx = 20 um, on narrow columns (2 particles across in 2D, 1 in 3D) to keep the run short.
//!
//! * the gauge trace matches the 1D trace to an RMS difference below 2 % of the plateau over
//!   0-5 us;
//! * lateral velocities stay below 1e-3 of the impact velocity;
//! * the first spall plane sits at the 1D reference position +- 2 dx.
//!
//! The same slab with a periodic y axis in place of the two symmetry planes must do the same.

use super::features::{prepare, rms_difference};
use super::plate_impact_damage::{at, DamageRecord};
use std::sync::OnceLock;
use tlsph::case::{Prepared, PreparedCase};
use tlsph::validation::column::{record_column, ColumnRecord};

/// Impact velocity of the canonical case (m/s).
const V0: f64 = 304.0;
/// Particle spacing of the comparison (m).
const DX: f64 = 2.0e-5;
/// End of the compared window (s).
const T_END: f64 = tlsph::validation::column::COLUMN_END;

/// Runs a column to `T_END` (`tlsph::validation::column`).
fn run<const D: usize>(p: PreparedCase<D>) -> ColumnRecord {
    assert!(
        !p.sim.halo().ghosts().is_empty(),
        "the column has lateral ghosts"
    );
    record_column(p).expect("stable run")
}

fn two_d() -> &'static ColumnRecord {
    static R: OnceLock<ColumnRecord> = OnceLock::new();
    R.get_or_init(
        || match prepare("plate_impact_2d.toml", &["discretisation.spacing=2e-5"]) {
            Prepared::Two(p) => run(*p),
            _ => panic!("expected a 2D case"),
        },
    )
}

/// The 2D slab with a periodic y axis (period 2 dx) instead of its two symmetry planes.
fn two_d_periodic() -> &'static ColumnRecord {
    static R: OnceLock<ColumnRecord> = OnceLock::new();
    R.get_or_init(|| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../cases/plate_impact_2d.toml");
        let text = std::fs::read_to_string(path).expect("case file");
        let start = text.find("[[boundary]]").expect("boundaries");
        let end = text.find("[output]").expect("output table");
        let periodic = format!(
            "{}[[boundary]]\nkind = \"periodic\"\naxis = \"y\"\n\n{}",
            &text[..start],
            &text[end..]
        );
        let sets = vec!["discretisation.spacing=2e-5".to_string()];
        let loaded = tlsph::case::load_str(&periodic, "periodic slab", &sets).expect("loads");
        match tlsph::case::build(&loaded).expect("builds") {
            Prepared::Two(p) => run(*p),
            _ => panic!("expected a 2D case"),
        }
    })
}

fn three_d() -> &'static ColumnRecord {
    static R: OnceLock<ColumnRecord> = OnceLock::new();
    let sets = tlsph::validation::cases::ONE_ACROSS_3D;
    R.get_or_init(|| match prepare("plate_impact_3d.toml", &sets) {
        Prepared::Three(p) => run(*p),
        _ => panic!("expected a 3D case"),
    })
}

fn check(name: &str, r: &ColumnRecord, one: &DamageRecord) {
    let plateau = one.gauge.features().plateau;
    let rms = rms_difference(&r.gauge, &one.gauge, T_END);
    let first = r.cuts.first().map(|c| c.0);
    let first_1d = one.cuts.first().map(|c| c.0);
    eprintln!(
        "{name} vs 1D at dx = 20 um: RMS gauge difference {rms:.4} GPa = {:.2} % of the plateau \
         ({plateau:.4} GPa) over 0-5 us; max lateral speed / v0 = {:.1e}; first cut at {:?} mm \
         (1D {:?} mm); cuts {:?}; energy error {:.2e}",
        100.0 * rms / plateau,
        r.lateral / V0,
        first.map(|x| x * 1e3),
        first_1d.map(|x| x * 1e3),
        r.cuts
            .iter()
            .map(|c| ((c.0 * 1e6).round() / 1e3, (c.1 * 1e9).round() / 1e3))
            .collect::<Vec<_>>(),
        r.energy_error
    );
    assert!(
        rms < 0.02 * plateau,
        "{name}: RMS difference {rms} GPa vs plateau {plateau} GPa"
    );
    assert!(
        r.lateral < 1e-3 * V0,
        "{name}: lateral speed {} m/s",
        r.lateral
    );
    let (Some(x), Some(x1)) = (first, first_1d) else {
        panic!("{name}: no spall plane (1D: {first_1d:?}, here: {first:?})");
    };
    assert!(
        (x - x1).abs() <= 2.0 * DX * (1.0 + 1e-9),
        "{name}: first cut at {x} m, 1D at {x1} m"
    );
    assert!(
        r.energy_error.abs() < 0.005,
        "{name}: energy drift {}",
        r.energy_error
    );
}

#[test]
fn slab_2d_reproduces_the_1d_trace() {
    check("2D slab", two_d(), at(20));
}

#[test]
fn periodic_slab_2d_reproduces_the_1d_trace() {
    check("2D periodic slab", two_d_periodic(), at(20));
}

#[test]
fn column_3d_reproduces_the_1d_trace() {
    check("3D column", three_d(), at(20));
}
