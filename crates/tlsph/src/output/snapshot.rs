//! Per-particle outputs: ParaView snapshots and the tables of the end of a run, `final.csv`,
//! `faces.csv` and `cracks.csv`.

use super::files::{write_atomic, write_atomic_with};
use super::table::{Column, Table};
use super::vtk::{PointField, PvdSeries, Values};
use crate::cracks::Cracks;
use crate::dim::{det, pad3, Vector};
use crate::error::{Error, Result};
use crate::simulation::Simulation;
use std::path::Path;

/// Adds a snapshot of the particles to a ParaView series.
pub fn write_snapshot<const D: usize>(series: &mut PvdSeries, sim: &Simulation<D>) -> Result<()> {
    with_snapshot(sim, |points, fields| series.add(sim.time(), points, fields))
        .map(|_| ())
        .map_err(|e| Error::io(series.pvd_path(), e))
}

/// Writes this rank's piece of a particle snapshot of a run over several ranks, its owned
/// particles, to `path` (`vtk::piece_file`).
pub fn write_snapshot_piece<const D: usize>(path: &Path, sim: &Simulation<D>) -> Result<()> {
    with_snapshot(sim, |points, fields| {
        super::vtk::write_vtu(path, points, fields)
    })
    .map_err(|e| Error::io(path, e))
}

/// The point fields of a particle snapshot: names and components, in file order.
pub const SNAPSHOT_FIELDS: [(&str, usize); 8] = [
    ("velocity", 3),
    ("stress", 9),
    ("pressure", 1),
    ("density", 1),
    ("plastic_strain", 1),
    ("damage", 1),
    ("body", 1),
    ("reference_position", 3),
];

/// What computes the components of one point of a snapshot's array.
type PointValues<'a> = dyn Fn(usize, &mut [f64]) + Sync + 'a;

/// Calls `write` with the points and the [`SNAPSHOT_FIELDS`] of the owned particles, each
/// computed from the state as it is written (only the particles' damage, which the damage
/// model computes for all of them at once, is held).
fn with_snapshot<const D: usize, R>(
    sim: &Simulation<D>,
    write: impl FnOnce(Values, &[PointField]) -> R,
) -> R {
    let p = sim.particles();
    let n = sim.halo().owned();
    let (first, count) = (n.start, n.len());
    let materials = sim.model().materials();
    let damage = sim.particle_damage();
    fn vector<const D: usize>(
        x: &[Vector<D>],
        first: usize,
    ) -> impl Fn(usize, &mut [f64]) + Sync + '_ {
        move |k, out| out.copy_from_slice(&pad3(&x[first + k]))
    }
    let points = vector(&p.motion.x, first);
    let velocity = vector(&p.motion.v, first);
    let reference = vector(&p.reference.x0, first);
    let stress = |k: usize, out: &mut [f64]| {
        let s = &p.thermo.stress[first + k];
        for (c, v) in out.iter_mut().enumerate() {
            *v = s[(c / 3, c % 3)];
        }
    };
    let pressure = |k: usize, out: &mut [f64]| out[0] = p.thermo.state[first + k].pressure;
    let density = |k: usize, out: &mut [f64]| {
        let i = first + k;
        out[0] = materials[p.reference.material[i] as usize].density / det(&p.deformation.f[i]);
    };
    let plastic = |k: usize, out: &mut [f64]| out[0] = p.thermo.state[first + k].plastic_strain;
    let damaged = |k: usize, out: &mut [f64]| out[0] = damage[first + k];
    let body = |k: usize, out: &mut [f64]| out[0] = p.reference.body[first + k] as f64;
    let each: [&PointValues<'_>; 8] = [
        &velocity, &stress, &pressure, &density, &plastic, &damaged, &body, &reference,
    ];
    let fields: Vec<PointField> = SNAPSHOT_FIELDS
        .iter()
        .zip(each)
        .map(|(&(name, components), each)| PointField {
            name,
            components,
            data: Values::Computed {
                points: count,
                each,
            },
        })
        .collect();
    write(
        Values::Computed {
            points: count,
            each: &points,
        },
        &fields,
    )
}

/// The plane table of `cracks.csv`: every lattice plane normal to x with damage
/// (`damage::Damage::plane_damage`: a spall plane of the plane model, the seed's bond damage of
/// the bonds across it, the failed particles beside it), `plane,X,opening,damage,cut,cut_time`
/// (m, m, -, 0/1, s).
pub fn cracks_table<const D: usize>(sim: &Simulation<D>) -> Table {
    let damage = sim.damage();
    let state = sim.probe().outputs();
    let lattice = sim.topology().lattice();
    let (mut plane, mut x, mut opening, mut plane_damage, mut cut, mut cut_time) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for k in 0..sim.topology().planes() {
        let d = damage.plane_damage(&state, k);
        if d > 0.0 {
            let cut_at = damage.plane_cut(k);
            plane.push(k as i64);
            x.push(lattice.plane_position(k));
            opening.push(damage.plane_opening(k));
            plane_damage.push(d);
            cut.push(i64::from(cut_at.is_some()));
            cut_time.push(cut_at.unwrap_or(f64::NAN));
        }
    }
    Table {
        header: ["plane", "X", "opening", "damage", "cut", "cut_time"]
            .map(String::from)
            .to_vec(),
        columns: vec![
            Column::Integer(plane),
            Column::Real(x),
            Column::Real(opening),
            Column::Real(plane_damage),
            Column::Integer(cut),
            Column::Real(cut_time),
        ],
    }
}

/// The face table of `faces.csv`, of this rank's owned faces: every cell face with damage
/// (`cracks`), `face,X,(Y,Z,)Nx,(Ny,Nz,)nx,(ny,nz,)opening,damage,cut,cut_time` (the centre of
/// the face in the reference configuration, m; the face's normal `N_f`; the opening direction
/// `n_f`; m, -, 0/1, s).
pub fn faces_table<const D: usize>(sim: &Simulation<D>, c: &Cracks<D>) -> Table {
    let axes = ["X", "Y", "Z"];
    let face_normals = ["Nx", "Ny", "Nz"];
    let normals = ["nx", "ny", "nz"];
    let mut header = vec!["face".to_string()];
    header.extend(axes[..D].iter().map(|s| s.to_string()));
    header.extend(face_normals[..D].iter().map(|s| s.to_string()));
    header.extend(normals[..D].iter().map(|s| s.to_string()));
    header.extend(["opening", "damage", "cut", "cut_time"].map(String::from));
    let x0 = &sim.particles().reference.x0;
    let mut face = Vec::new();
    // The centre, the face normal and the opening direction, D components each.
    let mut vectors: Vec<Vec<f64>> = vec![Vec::new(); 3 * D];
    let (mut opening, mut damage, mut cut, mut cut_time) = (vec![], vec![], vec![], vec![]);
    for f in c.owned_faces() {
        let d = c.damage(f);
        if d > 0.0 {
            let [p, q] = c.sides[f];
            let centre = (x0[p as usize] + x0[q as usize]) * 0.5;
            face.push(c.global_face(f) as i64);
            for a in 0..D {
                vectors[a].push(centre[a]);
                vectors[D + a].push(c.normal(f)[a]);
                vectors[2 * D + a].push(c.direction(f)[a]);
            }
            opening.push(c.opening(f));
            damage.push(d);
            cut.push(i64::from(c.is_cut(f)));
            cut_time.push(c.cut_time(f));
        }
    }
    let mut columns = vec![Column::Integer(face)];
    columns.extend(vectors.into_iter().map(Column::Real));
    columns.extend([
        Column::Real(opening),
        Column::Real(damage),
        Column::Integer(cut),
        Column::Real(cut_time),
    ]);
    Table { header, columns }
}

/// The particle table of `final.csv`, of this rank's owned particles: one row per particle,
/// `id,body,X,(Y,Z,)x,(y,z,)vx,(vy,vz,)stress_xx,pressure,plastic_strain,damage`.
pub fn final_table<const D: usize>(sim: &Simulation<D>) -> Table {
    let axes = ["X", "Y", "Z"];
    let lower = ["x", "y", "z"];
    let mut header = vec!["id".to_string(), "body".to_string()];
    header.extend(axes[..D].iter().map(|s| s.to_string()));
    header.extend(lower[..D].iter().map(|s| s.to_string()));
    header.extend(lower[..D].iter().map(|s| format!("v{s}")));
    header.extend(["stress_xx", "pressure", "plastic_strain", "damage"].map(String::from));
    let p = sim.particles();
    let damage = sim.particle_damage();
    let halo = sim.halo();
    let bodies = sim.model().bodies();
    let owned = halo.owned();
    let id = owned.clone().map(|i| halo.global_index(i) as i64).collect();
    let body = owned
        .clone()
        .map(|i| bodies[p.reference.body[i] as usize].name.clone())
        .collect();
    let mut columns = vec![Column::Integer(id), Column::Text(body)];
    for vectors in [&p.reference.x0, &p.motion.x, &p.motion.v] {
        columns
            .extend((0..D).map(|a| Column::Real(owned.clone().map(|i| vectors[i][a]).collect())));
    }
    let state = &p.thermo.state;
    columns.extend([
        Column::Real(owned.clone().map(|i| p.thermo.stress[i][(0, 0)]).collect()),
        Column::Real(owned.clone().map(|i| state[i].pressure).collect()),
        Column::Real(owned.clone().map(|i| state[i].plastic_strain).collect()),
        Column::Real(owned.map(|i| damage[i]).collect()),
    ]);
    Table { header, columns }
}

/// Writes `cracks.csv` atomically ([`cracks_table`]).
pub fn write_cracks(path: &Path, table: &Table) -> Result<()> {
    write_atomic(path, &table.csv())
}

/// Writes `table`, the rows of this rank ([`faces_table`], [`final_table`]), to `path`
/// atomically (collective over ranks): over several ranks rank 0 writes its rows, then each
/// other rank's in rank order (the global order), one rank's at a time.
pub fn write_gathered<const D: usize>(
    path: &Path,
    sim: &Simulation<D>,
    table: &Table,
) -> Result<()> {
    match sim.halo().domain() {
        Some(d) if d.rank() != 0 => {
            d.comm.send_bytes(0, &table.rows_text());
            Ok(())
        }
        domain => write_atomic_with(path, |w| {
            w.write_all(table.header_line().as_bytes())?;
            table.write_rows(w)?;
            if let Some(d) = domain {
                for r in 1..d.size() {
                    w.write_all(&d.comm.receive_bytes(r))?;
                }
            }
            Ok(())
        }),
    }
}
