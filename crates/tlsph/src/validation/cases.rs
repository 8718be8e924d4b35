//! The case files the validation runs, built into the library so that `tlsph validate` runs
//! from any directory: the canonical plate impacts of `cases/` (docs/validation.md sections 2
//! and 3), with `--set`-style overrides for the spacing and the column widths.

use crate::case::{self, Prepared};
use crate::error::{Error, Result};

/// `cases/plate_impact_1d_nodamage.toml`: the canonical 1D impact without damage.
pub const NODAMAGE_1D: &str = "plate_impact_1d_nodamage.toml";
/// `cases/plate_impact_1d.toml`: the canonical 1D impact with Cochran-Banner spall.
pub const DAMAGE_1D: &str = "plate_impact_1d.toml";
/// `cases/plate_impact_1d_free_surface.toml`: the canonical 1D impact with damage and a free
/// rear surface (no window).
pub const FREE_SURFACE_1D: &str = "plate_impact_1d_free_surface.toml";
/// `cases/plate_impact_2d.toml`: the plane-strain slab with symmetry planes.
pub const SLAB_2D: &str = "plate_impact_2d.toml";
/// `cases/plate_impact_3d.toml`: the square column with symmetry planes.
pub const COLUMN_3D: &str = "plate_impact_3d.toml";
/// `cases/plate_impact_2d_turned.toml`: the periodic 2D column on a turned lattice.
pub const TURNED_2D: &str = "plate_impact_2d_turned.toml";
/// `cases/plate_impact_3d_turned.toml`: the periodic 3D column turned about z.
pub const TURNED_3D: &str = "plate_impact_3d_turned.toml";

/// Every case file the validation reads: its name in `cases/` and its text.
const CASES: [(&str, &str); 7] = [
    (
        NODAMAGE_1D,
        include_str!("../../../../cases/plate_impact_1d_nodamage.toml"),
    ),
    (
        DAMAGE_1D,
        include_str!("../../../../cases/plate_impact_1d.toml"),
    ),
    (
        FREE_SURFACE_1D,
        include_str!("../../../../cases/plate_impact_1d_free_surface.toml"),
    ),
    (
        SLAB_2D,
        include_str!("../../../../cases/plate_impact_2d.toml"),
    ),
    (
        COLUMN_3D,
        include_str!("../../../../cases/plate_impact_3d.toml"),
    ),
    (
        TURNED_2D,
        include_str!("../../../../cases/plate_impact_2d_turned.toml"),
    ),
    (
        TURNED_3D,
        include_str!("../../../../cases/plate_impact_3d_turned.toml"),
    ),
];

/// Overrides of `plate_impact_3d.toml` for a column one particle across at dx = 20 um (the case
/// file has two): every particle is at all four symmetry planes.
pub const ONE_ACROSS_3D: [&str; 8] = [
    "discretisation.spacing=2e-5",
    "body.flyer.box.max=[0.0, 2e-5, 2e-5]",
    "body.target.box.max=[5e-3, 2e-5, 2e-5]",
    "body.window.box.max=[17e-3, 2e-5, 2e-5]",
    "boundary.1.point=[0.0, 2e-5, 0.0]",
    "boundary.3.point=[0.0, 0.0, 2e-5]",
    "gauge.gauge.position=[5e-3, 1e-5, 1e-5]",
    "gauge.interface_velocity.position=[5e-3, 1e-5, 1e-5]",
];

/// Overrides of `plate_impact_2d_turned.toml` for the periodic column on a lattice turned by
/// `angle` (degrees) and `width` (m) wide, the gauges at its middle.
pub fn turned_2d_overrides(angle: f64, width: f64) -> Vec<String> {
    vec![
        format!("discretisation.lattice_rotation.angle={angle:.17e}"),
        format!("body.flyer.box.max=[0.0, {width:.17e}]"),
        format!("body.target.box.max=[5e-3, {width:.17e}]"),
        format!("body.window.box.max=[17e-3, {width:.17e}]"),
        format!("gauge.gauge.position=[5e-3, {:.17e}]", 0.5 * width),
        format!(
            "gauge.interface_velocity.position=[5e-3, {:.17e}]",
            0.5 * width
        ),
    ]
}

/// The text of a validation case by its file name in `cases/`.
///
/// # Errors
///
/// A name that is not one of the validation's cases.
pub fn text(name: &str) -> Result<&'static str> {
    CASES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| Error::invalid("case", format!("no validation case `{name}`")))
}

/// Loads and builds a validation case with `--set`-style overrides.
///
/// # Errors
///
/// As [`case::load_str`] and [`case::build`].
pub fn prepare(name: &str, overrides: &[String]) -> Result<Prepared> {
    let loaded = case::load_str(text(name)?, &format!("cases/{name}"), overrides)?;
    case::build(&loaded)
}

/// The slab of `plate_impact_2d.toml` with a periodic y axis in place of its two symmetry
/// planes (the `[[boundary]]` tables between the bodies and `[output]` replaced).
///
/// # Errors
///
/// The case text has no `[[boundary]]` or `[output]` table; as [`prepare`].
pub fn prepare_periodic_slab(overrides: &[String]) -> Result<Prepared> {
    let text = text(SLAB_2D)?;
    let missing = || Error::invalid("boundary", "the slab case has no [[boundary]] or [output]");
    let start = text.find("[[boundary]]").ok_or_else(missing)?;
    let end = text.find("[output]").ok_or_else(missing)?;
    let periodic = format!(
        "{}[[boundary]]\nkind = \"periodic\"\naxis = \"y\"\n\n{}",
        &text[..start],
        &text[end..]
    );
    let loaded = case::load_str(&periodic, "periodic slab", overrides)?;
    case::build(&loaded)
}
