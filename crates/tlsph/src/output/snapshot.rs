//! Per-particle outputs: ParaView snapshots and `final.csv`.

use super::files::{write_atomic, write_atomic_with};
use super::vtk::{PointField, PvdSeries};
use crate::cracks::Cracks;
use crate::dim::{det, pad3};
use crate::error::{Error, Result};
use crate::simulation::Simulation;
use std::fmt::Write as _;
use std::path::Path;

/// Adds a snapshot of the particles to a ParaView series.
pub fn write_snapshot<const D: usize>(series: &mut PvdSeries, sim: &Simulation<D>) -> Result<()> {
    let (points, data) = snapshot_data(sim);
    series
        .add(sim.time(), &points, &data.fields())
        .map(|_| ())
        .map_err(|e| Error::io(series.pvd_path(), e))
}

/// Writes this rank's piece of a particle snapshot of a run over several ranks, its owned
/// particles, to `path` (`vtk::piece_file`).
pub fn write_snapshot_piece<const D: usize>(path: &Path, sim: &Simulation<D>) -> Result<()> {
    let (points, data) = snapshot_data(sim);
    super::vtk::write_vtu(path, &points, &data.fields()).map_err(|e| Error::io(path, e))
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

/// The values of [`SNAPSHOT_FIELDS`] of the owned particles, in that order.
struct SnapshotData([Vec<f64>; 8]);

impl SnapshotData {
    fn fields(&self) -> Vec<PointField<'_>> {
        SNAPSHOT_FIELDS
            .iter()
            .zip(&self.0)
            .map(|(&(name, components), data)| PointField {
                name,
                components,
                data,
            })
            .collect()
    }
}

/// The points and fields of a snapshot of the owned particles.
fn snapshot_data<const D: usize>(sim: &Simulation<D>) -> (Vec<[f64; 3]>, SnapshotData) {
    let p = sim.particles();
    let n = sim.halo().owned();
    let points: Vec<[f64; 3]> = p.motion.x[n.clone()].iter().map(pad3).collect();
    let velocity: Vec<f64> = p.motion.v[n.clone()].iter().flat_map(pad3).collect();
    let stress: Vec<f64> = p.thermo.stress[n.clone()]
        .iter()
        .flat_map(|s| (0..9).map(move |k| s[(k / 3, k % 3)]))
        .collect();
    let pressure: Vec<f64> = p.thermo.state[n.clone()]
        .iter()
        .map(|s| s.pressure)
        .collect();
    let density: Vec<f64> = n
        .clone()
        .map(|i| {
            sim.model().materials()[p.reference.material[i] as usize].density
                / det(&p.deformation.f[i])
        })
        .collect();
    let plastic: Vec<f64> = p.thermo.state[n.clone()]
        .iter()
        .map(|s| s.plastic_strain)
        .collect();
    let damage = sim.particle_damage()[n.clone()].to_vec();
    let body: Vec<f64> = p.reference.body[n.clone()]
        .iter()
        .map(|&b| b as f64)
        .collect();
    let reference: Vec<f64> = p.reference.x0[n].iter().flat_map(pad3).collect();
    let data = SnapshotData([
        velocity, stress, pressure, density, plastic, damage, body, reference,
    ]);
    (points, data)
}

/// Writes `cracks.csv` atomically, the plane table: every lattice plane normal to x with
/// damage (`damage::Damage::plane_damage`: a spall plane of the plane model, the seed's bond
/// damage of the bonds across it, the failed particles beside it),
/// `plane,X,opening,damage,cut,cut_time` (m, m, -, 0/1, s).
pub fn write_cracks<const D: usize>(path: &Path, sim: &Simulation<D>) -> Result<()> {
    let mut out = String::from("plane,X,opening,damage,cut,cut_time\n");
    let damage = sim.damage();
    let state = sim.probe().outputs();
    let lattice = sim.topology().lattice();
    for k in 0..sim.topology().planes() {
        let d = damage.plane_damage(&state, k);
        if d > 0.0 {
            let cut = damage.plane_cut(k);
            let _ = writeln!(
                out,
                "{k},{:e},{:e},{:e},{},{:e}",
                lattice.plane_position(k),
                damage.plane_opening(k),
                d,
                u8::from(cut.is_some()),
                cut.unwrap_or(f64::NAN)
            );
        }
    }
    write_atomic(path, out.as_bytes())
}

/// Writes `faces.csv` atomically (collective over ranks): every cell face with damage (`cracks`),
/// `face,X,(Y,Z,)Nx,(Ny,Nz,)nx,(ny,nz,)opening,damage,cut,cut_time` (the centre of the face in
/// the reference configuration, m; the face's normal `N_f`; the opening direction `n_f`; m, -,
/// 0/1, s).
pub fn write_faces<const D: usize>(path: &Path, sim: &Simulation<D>, c: &Cracks<D>) -> Result<()> {
    let axes = ["X", "Y", "Z"];
    let face_normals = ["Nx", "Ny", "Nz"];
    let normals = ["nx", "ny", "nz"];
    let mut header = vec!["face".to_string()];
    header.extend(axes[..D].iter().map(|s| s.to_string()));
    header.extend(face_normals[..D].iter().map(|s| s.to_string()));
    header.extend(normals[..D].iter().map(|s| s.to_string()));
    header.extend(["opening", "damage", "cut", "cut_time"].map(String::from));
    let mut out = header.join(",");
    out.push('\n');
    let x0 = &sim.particles().reference.x0;
    let mut rows = String::new();
    for f in c.owned_faces() {
        let out = &mut rows;
        let d = c.damage(f);
        if d > 0.0 {
            let [p, q] = c.sides[f];
            let centre = (x0[p as usize] + x0[q as usize]) * 0.5;
            let _ = write!(out, "{}", c.global_face(f));
            for a in 0..D {
                let _ = write!(out, ",{:e}", centre[a]);
            }
            for a in 0..D {
                let _ = write!(out, ",{:e}", c.normal[f][a]);
            }
            for a in 0..D {
                let _ = write!(out, ",{:e}", c.direction[f][a]);
            }
            let _ = writeln!(
                out,
                ",{:e},{:e},{},{:e}",
                c.opening[f],
                d,
                u8::from(c.cut[f]),
                c.cut_time[f]
            );
        }
    }
    // Over several ranks each rank's owned faces, to rank 0 in rank order (the global order).
    match sim.halo().domain() {
        None => {
            out.push_str(&rows);
            write_atomic(path, out.as_bytes())
        }
        Some(d) if d.rank() != 0 => {
            d.comm.send_bytes(0, rows.as_bytes());
            Ok(())
        }
        Some(d) => {
            out.push_str(&rows);
            for r in 1..d.size() {
                out.push_str(&String::from_utf8_lossy(&d.comm.receive_bytes(r)));
            }
            write_atomic(path, out.as_bytes())
        }
    }
}

/// Writes `final.csv` atomically: one row per particle,
/// `id,body,X,(Y,Z,)x,(y,z,)vx,(vy,vz,)stress_xx,pressure,plastic_strain,damage`.
pub fn write_final<const D: usize>(path: &Path, sim: &Simulation<D>) -> Result<()> {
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
    let mut out = String::new();
    for i in halo.owned() {
        let id = halo.global_index(i);
        let _ = write!(out, "{id},{}", bodies[p.reference.body[i] as usize].name);
        for v in p.reference.x0[i]
            .iter()
            .chain(p.motion.x[i].iter())
            .chain(p.motion.v[i].iter())
        {
            let _ = write!(out, ",{v:e}");
        }
        let s = &p.thermo.state[i];
        let _ = writeln!(
            out,
            ",{:e},{:e},{:e},{:e}",
            p.thermo.stress[i][(0, 0)],
            s.pressure,
            s.plastic_strain,
            damage[i]
        );
    }
    let mut text = header.join(",");
    text.push('\n');
    let Some(d) = halo.domain() else {
        text.push_str(&out);
        return write_atomic(path, text.as_bytes());
    };
    // Over several ranks rank 0 writes its rows, then each other rank's in rank order (global
    // order), one rank's at a time.
    if d.rank() != 0 {
        d.comm.send_bytes(0, out.as_bytes());
        return Ok(());
    }
    text.push_str(&out);
    drop(out);
    write_atomic_with(path, |w| {
        w.write_all(text.as_bytes())?;
        for r in 1..d.size() {
            w.write_all(&d.comm.receive_bytes(r))?;
        }
        Ok(())
    })
}
