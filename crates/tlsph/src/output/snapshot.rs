//! Per-particle outputs: ParaView snapshots and `final.csv`.

use super::files::{write_atomic, write_atomic_with};
use super::vtk::{PointField, PvdSeries};
use crate::dim::{det, pad3};
use crate::error::{Error, Result};
use crate::simulation::Simulation;
use std::fmt::Write as _;
use std::path::Path;

impl<const D: usize> Simulation<D> {
    /// Damage of every particle in \[0, 1\]: the largest damage of its bonds and of the two
    /// lattice planes that bound it (1 next to a cut plane, `delta / D_c` next to a partly open
    /// one), 1 for a particle failed by particle failure.
    pub fn particle_damage(&self) -> Vec<f64> {
        let planes = self.planes.kind.len();
        let mut faces = vec![0.0; self.len()];
        self.cracks.particle_damage(&mut faces);
        (0..self.len())
            .map(|i| {
                if self.particles.thermo.state[i].failed {
                    return 1.0;
                }
                let bonds = if self.pairs.damage.is_empty() {
                    0.0
                } else {
                    self.bonds
                        .row(i)
                        .map(|k| self.pairs.damage[self.bonds.pair[k] as usize])
                        .fold(0.0, f64::max)
                };
                let l = self.particles.reference.layer[i] as usize;
                let before = if l > 0 {
                    self.planes.damage(l - 1)
                } else {
                    0.0
                };
                let after = if l < planes {
                    self.planes.damage(l)
                } else {
                    0.0
                };
                bonds.max(before).max(after).max(faces[i])
            })
            .collect()
    }

    /// Damage of lattice plane `k` in \[0, 1\]: `delta / D_c` of a spall plane (1 once cut);
    /// for the seed's bond damage the mean `D^` of the bonds crossing it (1 once all are
    /// removed); for particle failure the larger failed fraction of the two layers beside it.
    pub fn plane_damage(&self, k: usize) -> f64 {
        let failed = |l: usize| {
            let range = self.layer_start[l]..self.layer_start[l + 1];
            let n = range.len().max(1) as f64;
            range
                .filter(|&i| self.particles.thermo.state[i].failed)
                .count() as f64
                / n
        };
        let mut d = self.planes.damage(k).max(failed(k)).max(failed(k + 1));
        if self.bond_damage.is_active() {
            d = d.max(self.bond_damage.plane_damage(k));
        }
        d
    }

    /// The cohesive cell faces normal to x, each with the lattice plane it lies on (plane `k`
    /// between layers `k` and `k + 1`; on an unturned lattice, where such faces lie on the
    /// planes).
    fn x_faces(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let c = &self.cracks;
        c.owned_faces()
            .filter(|&f| {
                !c.embedded[f]
                    && c.kind[f] != crate::cracks::FaceKind::Contact
                    && (c.normal[f][0] - 1.0).abs() <= 1e-9
            })
            .map(|f| {
                (
                    f,
                    self.particles.reference.layer[c.sides[f][0] as usize] as usize,
                )
            })
    }

    /// The largest damage of the cohesive cell faces normal to x on each lattice plane: the
    /// faces' part of the x-t damage diagram (collective over ranks: each rank's owned faces,
    /// the largest over the ranks).
    pub fn face_damage_by_plane(&self) -> Vec<f64> {
        let mut d = vec![0.0; self.planes.kind.len()];
        for (f, k) in self.x_faces() {
            if let Some(slot) = d.get_mut(k) {
                *slot = self.cracks.damage(f).max(*slot);
            }
        }
        match &self.domain {
            Some(dom) if !self.cracks.is_empty() => dom.fold(&d, |carry| {
                for (c, v) in carry.iter_mut().zip(&d) {
                    *c = c.max(*v);
                }
            }),
            _ => d,
        }
    }

    /// Whether plane `k` is cut by damage: a spall plane at `D_c`, or every bond across it
    /// removed by the seed's bond damage; and the time of the cut (s).
    pub fn plane_cut(&self, k: usize) -> Option<f64> {
        if self.planes.cut[k] {
            Some(self.planes.cut_time[k])
        } else {
            self.bond_damage
                .plane_cut_time
                .get(k)
                .copied()
                .filter(|t| !t.is_nan())
        }
    }

    /// Undirected bonds between real particles, once each: `(i, j, b)` with `i < j` and `b` the
    /// index of the directed bond `i -> j` (mirror particles of symmetry planes left out). Over
    /// several ranks, the bonds whose lower particle this rank owns.
    pub fn undirected_bonds(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        let n = self.len();
        self.owned().flat_map(move |i| {
            self.bonds
                .row(i)
                .map(move |b| (i, self.bonds.neighbour[b] as usize, b))
                .filter(move |&(_, j, _)| i < j && j < n)
        })
    }

    /// Whether the bond between particles `i` and `j` crosses a plane cut by damage (a spall
    /// plane at `D_c`; the contact planes, cut from the start, do not count).
    pub fn crosses_damage_cut(&self, i: usize, j: usize) -> bool {
        let layer = &self.particles.reference.layer;
        let (a, b) = (
            layer[i].min(layer[j]) as usize,
            layer[i].max(layer[j]) as usize,
        );
        (a..b).any(|k| self.planes.cut[k])
    }

    /// Undirected bonds between real particles fully broken: seed-literal bond damage 1, or
    /// crossing a plane cut by damage. Counted from the bonds, so it does not need the
    /// per-pair arrays, which exist only where a material has a bond damage law. Collective over
    /// ranks.
    pub fn broken_bonds(&self) -> usize {
        let pair_failed = |b: usize| {
            !self.bonds.pair.is_empty() && self.pairs.damage[self.bonds.pair[b] as usize] >= 1.0
        };
        let faces = self.cracks.damage_cut_bonds();
        let mine = self
            .undirected_bonds()
            .filter(|&(i, j, b)| {
                pair_failed(b) || self.crosses_damage_cut(i, j) || faces.contains(&(b as u32))
            })
            .count();
        // Each bond is counted by the owner of its lower particle (an exact sum of integers).
        self.domain
            .as_ref()
            .map_or(mine, |d| d.comm.sum_u64(mine as u64) as usize)
    }

    /// The planes normal to x cut by damage, whichever model cut them: the lattice planes cut
    /// by the plane model, and the lattice planes whose cohesive cell faces normal to x are all
    /// cut (on an unturned lattice; in 1D a face is a plane). One entry per plane: (reference
    /// position X (m), time of its first cut (s)), in the order of X. Collective over ranks
    /// where there are cell faces.
    pub fn cut_x_planes(&self) -> Vec<(f64, f64)> {
        let mut cuts: Vec<(f64, f64)> = self.cut_planes().iter().map(|c| (c.1, c.2)).collect();
        let c = &self.cracks;
        // Per plane: whether every face is cut, and the first cut time.
        let mut planes: std::collections::BTreeMap<usize, (bool, f64)> = Default::default();
        let mut add = |k: usize, cut: bool, t: f64| {
            let e = planes.entry(k).or_insert((true, f64::INFINITY));
            e.0 &= cut;
            e.1 = e.1.min(t);
        };
        match &self.domain {
            Some(d) if !c.is_empty() => {
                // Each rank's owned faces, plane by plane.
                let mut mine: std::collections::BTreeMap<usize, (bool, f64)> = Default::default();
                for (f, k) in self.x_faces() {
                    let e = mine.entry(k).or_insert((true, f64::INFINITY));
                    e.0 &= c.cut[f];
                    if c.cut[f] {
                        e.1 = e.1.min(c.cut_time[f]);
                    }
                }
                let words: Vec<f64> = mine
                    .into_iter()
                    .flat_map(|(k, (all, t))| [k as f64, f64::from(u8::from(all)), t])
                    .collect();
                for w in d.comm.all_gather_f64(&words).chunks_exact(3) {
                    add(w[0] as usize, w[1] != 0.0, w[2]);
                }
            }
            _ => {
                for (f, k) in self.x_faces() {
                    add(
                        k,
                        c.cut[f],
                        if c.cut[f] {
                            c.cut_time[f]
                        } else {
                            f64::INFINITY
                        },
                    );
                }
            }
        }
        cuts.extend(
            planes
                .into_iter()
                .filter(|(_, (all, _))| *all)
                .map(|(k, (_, t))| (self.lattice.plane_position(k), t)),
        );
        cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
        cuts
    }

    /// Planes cut by damage (see [`Simulation::plane_cut`]): (plane index, reference position
    /// X (m), time of the cut (s)).
    pub fn cut_planes(&self) -> Vec<(usize, f64, f64)> {
        (0..self.planes.kind.len())
            .filter_map(|k| {
                self.plane_cut(k)
                    .map(|t| (k, self.lattice.plane_position(k), t))
            })
            .collect()
    }
}

/// Adds a snapshot of the particles to a ParaView series.
pub fn write_snapshot<const D: usize>(series: &mut PvdSeries, sim: &Simulation<D>) -> Result<()> {
    let (points, data) = snapshot_data(sim);
    series
        .add(sim.time, &points, &data.fields())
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
    let p = &sim.particles;
    let n = sim.owned();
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
        .map(|i| sim.materials[p.reference.material[i] as usize].density / det(&p.deformation.f[i]))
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

/// Writes `cracks.csv` atomically: every plane with damage (see
/// [`Simulation::plane_damage`]), `plane,X,opening,damage,cut,cut_time` (m, m, -, 0/1, s).
pub fn write_cracks<const D: usize>(path: &Path, sim: &Simulation<D>) -> Result<()> {
    let mut out = String::from("plane,X,opening,damage,cut,cut_time\n");
    for k in 0..sim.planes.kind.len() {
        let d = sim.plane_damage(k);
        if d > 0.0 {
            let cut = sim.plane_cut(k);
            let _ = writeln!(
                out,
                "{k},{:e},{:e},{:e},{},{:e}",
                sim.lattice.plane_position(k),
                sim.planes.opening[k],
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
pub fn write_faces<const D: usize>(path: &Path, sim: &Simulation<D>) -> Result<()> {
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
    let c = &sim.cracks;
    let x0 = &sim.particles.reference.x0;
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
    match &sim.domain {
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
    let p = &sim.particles;
    let damage = sim.particle_damage();
    let mut out = String::new();
    for i in sim.owned() {
        let id = sim.global_index(i);
        let _ = write!(
            out,
            "{id},{}",
            sim.bodies[p.reference.body[i] as usize].name
        );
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
    let Some(d) = &sim.domain else {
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
