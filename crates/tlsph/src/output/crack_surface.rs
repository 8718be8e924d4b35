//! The crack surface as its own ParaView series: `cracks.pvd` + `cracks/cracks_NNNNNN.vtu`,
//! written at the times of the particle snapshots, for 2D and 3D runs with cell faces that
//! can open (`cracks::Cracks`).
//!
//! Each face with damage (opening, or cut) is one cell: in 3D a quad, the square of side `dx`
//! with normal `N_f` and edges along the two other lattice axes; in 2D a segment (`VTK_LINE`)
//! of length `dx` perpendicular to `N_f`, in the plane `z = 0`. The cell is centred on the
//! midpoint of the *current* positions of the face's two particles, so the crack moves with
//! the material in ParaView (the midpoint is the middle of the gap once the face opens); its
//! orientation and size are those of the reference configuration. Cell data: `face` (index),
//! `damage` (0-1), `opening` (m), `cut` (0/1), `cut_time` (s, NaN while intact),
//! `direction` (the opening direction `n_f`, 3 components) and `normal` (`N_f`, 3
//! components). A snapshot before the first face opens has no cells.

use super::vtk::{CellShape, Cells, PointField, PvdSeries, Values};
use crate::cracks::Cracks;
use crate::dim::{pad3, Vector};
use crate::error::{Error, Result};
use crate::simulation::Simulation;

/// Name of the collection (next to `particles.pvd`).
pub const CRACKS_PVD: &str = "cracks.pvd";
/// Directory of its files.
pub const CRACKS_DIR: &str = "cracks";

/// Whether a run writes the crack series: 2D or 3D, with faces.
pub fn has_crack_surface<const D: usize>(sim: &Simulation<D>) -> bool {
    D >= 2 && sim.damage().model::<Cracks<D>>().is_some()
}

/// The cells of the damaged faces: points, connectivity and cell data.
struct Surface {
    shape: CellShape,
    points: Vec<[f64; 3]>,
    connectivity: Vec<i64>,
    face: Vec<f64>,
    damage: Vec<f64>,
    opening: Vec<f64>,
    cut: Vec<f64>,
    cut_time: Vec<f64>,
    direction: Vec<f64>,
    normal: Vec<f64>,
}

/// The surface of the damaged faces of `sim`, `None` in 1D.
fn surface<const D: usize>(sim: &Simulation<D>) -> Option<Surface> {
    let shape = match D {
        2 => CellShape::Line,
        3 => CellShape::Quad,
        _ => return None,
    };
    let c = sim.damage().model::<Cracks<D>>()?;
    let x = &sim.particles().motion.x;
    let rotation = &sim.topology().lattice().rotation;
    let half = 0.5 * sim.topology().lattice().spacing;
    let mut s = Surface {
        shape,
        points: Vec::new(),
        connectivity: Vec::new(),
        face: Vec::new(),
        damage: Vec::new(),
        opening: Vec::new(),
        cut: Vec::new(),
        cut_time: Vec::new(),
        direction: Vec::new(),
        normal: Vec::new(),
    };
    for f in c.owned_faces() {
        let d = c.damage(f);
        if d <= 0.0 {
            continue;
        }
        let [p, q] = c.sides[f];
        let (Some(xp), Some(xq)) = (x.get(p as usize), x.get(q as usize)) else {
            continue;
        };
        let centre = (xp + xq) * 0.5;
        // The face's lattice axis, and the other two as its edges.
        let axis = (0..D)
            .max_by(|&a, &b| {
                let (da, db) = (
                    rotation.column(a).dot(&c.normal(f)),
                    rotation.column(b).dot(&c.normal(f)),
                );
                da.abs().total_cmp(&db.abs())
            })
            .unwrap_or(0);
        let edges: Vec<Vector<D>> = (0..D)
            .filter(|&a| a != axis)
            .map(|a| rotation.column(a) * half)
            .collect();
        let corners: Vec<Vector<D>> = match edges.as_slice() {
            [t] => vec![centre - t, centre + t],
            [t, u] => vec![
                centre - t - u,
                centre + t - u,
                centre + t + u,
                centre - t + u,
            ],
            _ => continue,
        };
        for corner in &corners {
            s.connectivity.push(s.points.len() as i64);
            s.points.push(pad3(corner));
        }
        s.face.push(c.global_face(f) as f64);
        s.damage.push(d);
        s.opening.push(c.opening(f));
        s.cut.push(f64::from(u8::from(c.is_cut(f))));
        s.cut_time.push(c.cut_time(f));
        s.direction.extend(pad3(&c.direction(f)));
        s.normal.extend(pad3(&c.normal(f)));
    }
    Some(s)
}

impl Surface {
    /// The surfaces of every rank, in rank order (collective): the cells of the faces in the
    /// global order.
    fn gathered(self, comm: &dyn crate::domain::Communicator) -> Self {
        let points: Vec<f64> = self.points.iter().flatten().copied().collect();
        let points: Vec<[f64; 3]> = comm
            .all_gather_f64(&points)
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
        // Each cell's corners follow one another: the cells of all ranks number them in turn.
        let connectivity = (0..points.len() as i64).collect();
        Surface {
            shape: self.shape,
            points,
            connectivity,
            face: comm.all_gather_f64(&self.face),
            damage: comm.all_gather_f64(&self.damage),
            opening: comm.all_gather_f64(&self.opening),
            cut: comm.all_gather_f64(&self.cut),
            cut_time: comm.all_gather_f64(&self.cut_time),
            direction: comm.all_gather_f64(&self.direction),
            normal: comm.all_gather_f64(&self.normal),
        }
    }
}

/// Adds a snapshot of the crack surface to its series (nothing in 1D). Over several ranks it
/// is collective, and the rank with the series (rank 0) writes every rank's cells.
pub fn write_crack_surface<const D: usize>(
    series: Option<&mut PvdSeries>,
    sim: &Simulation<D>,
) -> Result<()> {
    let Some(s) = surface(sim) else {
        return Ok(());
    };
    let s = match sim.halo().domain() {
        Some(d) => s.gathered(d.comm.as_ref()),
        None => s,
    };
    let Some(series) = series else {
        return Ok(());
    };
    fn field<'a>(name: &'a str, components: usize, data: &'a [f64]) -> PointField<'a> {
        PointField {
            name,
            components,
            data: Values::Held(data),
        }
    }
    let fields = [
        field("face", 1, &s.face[..]),
        field("damage", 1, &s.damage),
        field("opening", 1, &s.opening),
        field("cut", 1, &s.cut),
        field("cut_time", 1, &s.cut_time),
        field("direction", 3, &s.direction),
        field("normal", 3, &s.normal),
    ];
    let cells = Cells {
        shape: s.shape,
        connectivity: &s.connectivity,
    };
    series
        .add_cells(sim.time(), &s.points, cells, &fields)
        .map(|_| ())
        .map_err(|e| Error::io(series.pvd_path(), e))
}
