//! A restart on another number of ranks than the stopped run had (docs/parallel.md): one
//! process from the checkpoints of several ranks, several from one process's, or `N` from `M`.
//! Every particle's state comes from the file of the rank that owned it, found by the global
//! index the files record (`domain.layout`); the halo takes its owner's values, as an exchange
//! gives them, and the ghosts are refreshed from their sources. The rest of the state (time,
//! planes, the run driver) is the same in every file.

use super::{read, state_arrays, DriverState, CHECKPOINT, MAGIC, SNAPSHOT_TIMES, VERSION};
use crate::cracks::{CRACK_SLOTS, FACE_ARRAYS, FACE_KEYS, SLOT_INDEX, SLOT_NEIGHBOURS, SLOT_START};
use crate::dim::Vector;
use crate::error::{Error, Result};
use crate::simulation::Simulation;
use crate::state::{Array, StateVisitor, INTERFACE_IDS, LAYOUT};
use crate::velocity_boundary::{HELD_ARRAYS, HELD_IDS};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Enough bytes of a file for its header and the arrays up to its layout.
const HEAD_BYTES: u64 = 1024;

/// The arrays with one entry per particle of the file (real, halo and ghosts).
const PER_PARTICLE: [&str; 18] = [
    "motion.x",
    "motion.v",
    "motion.acc",
    "deformation.f",
    "deformation.f_dot",
    "deformation.pk",
    "thermo.state",
    "thermo.stress",
    "thermo.viscous_pressure",
    "thermo.sound_speed",
    "thermo.tangent",
    "scratch.volumetric_rate",
    "scratch.xi_dot",
    "scratch.xi",
    "scratch.f_old",
    "scratch.hourglass_force",
    "scratch.heating",
    "bond_damage.stencil",
];

/// The checkpoint file of rank `rank` of a run over several ranks.
pub(super) fn rank_file(dir: &Path, rank: usize) -> PathBuf {
    dir.join(format!("checkpoint.rank{rank}.bin"))
}

/// The checkpoint files the stopped run in `dir` wrote, in rank order: `checkpoint.bin` of a
/// run of one process or the rank files of a run over ranks (as many as rank 0's file says
/// the run had: a run on more ranks before it may have left more), whichever is newer where
/// both are.
fn written(dir: &Path) -> Vec<PathBuf> {
    // The number of ranks is the first count of the header, after the magic and the version.
    let ranks_of = |p: &Path| -> Option<usize> {
        use std::io::Read;
        let mut head = [0u8; 20];
        std::fs::File::open(p).ok()?.read_exact(&mut head).ok()?;
        let b: [u8; 8] = head[12..20].try_into().ok()?;
        Some(u64::from_le_bytes(b) as usize)
    };
    let first = rank_file(dir, 0);
    let ranks: Vec<PathBuf> = match ranks_of(&first) {
        // Stops at the first missing file (the coverage check then says what is missing).
        Some(n) => (0..n)
            .map(|r| rank_file(dir, r))
            .take_while(|p| p.is_file())
            .collect(),
        None => Vec::new(),
    };
    let single = dir.join(CHECKPOINT);
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    match (single.is_file(), ranks.is_empty()) {
        (true, true) => vec![single],
        (true, false) if modified(&single) > modified(&ranks[0]) => vec![single],
        _ => ranks,
    }
}

/// Reads the checkpoint of the stopped run in `dir` into `sim`, on the ranks `sim` runs on:
/// each rank its own file where the run had as many ranks, else every particle from the file
/// that holds it (this module).
pub fn read_any<const D: usize>(
    dir: &Path,
    sim: &mut Simulation<D>,
    case_hash: u64,
) -> Result<DriverState> {
    let own = super::path_of(dir, sim);
    let files = written(dir);
    let ranks = sim.halo().domain().map_or(1, |d| d.size());
    let same = match sim.halo().domain() {
        None => files == [dir.join(CHECKPOINT)],
        Some(_) => files.len() == ranks && files[0] != dir.join(CHECKPOINT),
    };
    if same || files.is_empty() {
        return read(&own, sim, case_hash);
    }
    if !sim.damage().redistributable() {
        return Err(Error::invalid(
            "restart",
            format!(
                "the checkpoint was written by {} rank(s) and this restart runs on {ranks}; a \
                 restart on another number of ranks does not carry pair damage or embedded \
                 cracks",
                files.len()
            ),
        ));
    }
    redistribute(&files, sim, case_hash)
}

/// One checkpoint file, parsed: the header's counts and every array's words.
struct Parsed {
    path: PathBuf,
    counts: Vec<u64>,
    arrays: Vec<(String, usize, Vec<u64>)>,
    /// Global index of the file's particle 0, and its owned local range.
    first: usize,
    owned: std::ops::Range<usize>,
}

impl Parsed {
    /// The file's header and its arrays: all of them, or with `head` only those up to its
    /// layout (the first arrays, a few hundred bytes: what decides whether a rank needs the
    /// file).
    fn read(path: &Path, counts: usize, case_hash: u64, head: bool) -> Result<Self> {
        let bad = |reason: &str| Error::Checkpoint {
            path: path.display().to_string(),
            reason: reason.to_string(),
        };
        let bytes = if head {
            use std::io::Read;
            let mut bytes = Vec::new();
            std::fs::File::open(path)
                .and_then(|f| f.take(HEAD_BYTES).read_to_end(&mut bytes))
                .map_err(|e| Error::io(path, e))?;
            bytes
        } else {
            std::fs::read(path).map_err(|e| Error::io(path, e))?
        };
        let at = std::cell::Cell::new(0usize);
        let take = |n: usize| -> Result<&[u8]> {
            let from = at.get();
            if bytes.len() - from < n {
                return Err(bad("the file is cut short"));
            }
            at.set(from + n);
            Ok(&bytes[from..from + n])
        };
        if take(8)? != MAGIC {
            return Err(bad("not a tlsph checkpoint"));
        }
        let u32_of = |b: &[u8]| u32::from_le_bytes(b.try_into().unwrap_or_default());
        let u64_of = |b: &[u8]| u64::from_le_bytes(b.try_into().unwrap_or_default());
        if u32_of(take(4)?) != VERSION {
            return Err(bad("it was written by another version of tlsph"));
        }
        let counts: Vec<u64> = (0..counts)
            .map(|_| take(8).map(u64_of))
            .collect::<Result<_>>()?;
        if u64_of(take(8)?) != case_hash {
            return Err(bad(
                "it was written by another case (case.toml differs from the case it was run with)",
            ));
        }
        let mut arrays = Vec::new();
        while at.get() < bytes.len() {
            let len = u32_of(take(4)?) as usize;
            let name = String::from_utf8_lossy(take(len)?).into_owned();
            let count = u64_of(take(8)?) as usize;
            let words = u32_of(take(4)?) as usize;
            let data: Vec<u64> = take(count.saturating_mul(words * 8))?
                .chunks_exact(8)
                .map(u64_of)
                .collect();
            let last = name == LAYOUT;
            arrays.push((name, words, data));
            if head && last {
                break;
            }
        }
        let layout = arrays
            .iter()
            .find(|a| a.0 == LAYOUT)
            .map(|a| a.2.clone())
            .filter(|l| l.len() == 3)
            .ok_or_else(|| bad("it has no layout of its particles"))?;
        Ok(Parsed {
            path: path.to_path_buf(),
            counts,
            arrays,
            first: layout[0] as usize,
            owned: layout[1] as usize..layout[2] as usize,
        })
    }

    fn array(&self, name: &str) -> Option<&(String, usize, Vec<u64>)> {
        self.arrays.iter().find(|a| a.0 == name)
    }

    /// The global index range of the particles the file's rank owned.
    fn global_owned(&self) -> std::ops::Range<usize> {
        self.first + self.owned.start..self.first + self.owned.end
    }
}

/// [`read_any`] from the files of another number of ranks.
fn redistribute<const D: usize>(
    files: &[PathBuf],
    sim: &mut Simulation<D>,
    case_hash: u64,
) -> Result<DriverState> {
    let counts = super::header_counts(sim).len();
    let heads: Vec<Parsed> = files
        .iter()
        .map(|f| Parsed::read(f, counts, case_hash, true))
        .collect::<Result<_>>()?;
    // Header: ranks, rank, dimension, particles, real particles, pairs, planes.
    let head = super::header_counts(sim);
    for p in &heads {
        for k in [2, 6] {
            if p.counts[k] != head[k].1 {
                return Err(Error::Checkpoint {
                    path: p.path.display().to_string(),
                    reason: format!(
                        "{} is {} in the checkpoint, {} in the case",
                        head[k].0, p.counts[k], head[k].1
                    ),
                });
            }
        }
    }
    // The files must hold every particle once, in order, and be of one step.
    let mut next = 0;
    for p in &heads {
        let g = p.global_owned();
        if g.start != next {
            return Err(Error::Checkpoint {
                path: p.path.display().to_string(),
                reason: "the ranks' checkpoints do not hold every particle once (a file of \
                         another run?)"
                    .into(),
            });
        }
        next = g.end;
    }
    let steps: Vec<Option<&Vec<u64>>> = heads
        .iter()
        .map(|p| p.array("steps").map(|a| &a.2))
        .collect();
    if next != sim.halo().global_len() || steps.iter().any(|s| *s != steps[0]) {
        return Err(Error::invalid(
            "restart",
            "the ranks' checkpoints are of different steps or particle counts (the run stopped \
             while they were written); no consistent checkpoint to continue from",
        ));
    }
    // Only the files that hold a particle this rank keeps are read whole.
    let first = sim.halo().global_index(0);
    let kept = first..first + sim.len();
    let parsed: Vec<Parsed> = heads
        .iter()
        .filter(|p| {
            let g = p.global_owned();
            g.start < kept.end && kept.start < g.end
        })
        .map(|p| Parsed::read(&p.path, counts, case_hash, false))
        .collect::<Result<_>>()?;
    let mut remap = Remap {
        faces: FacePlan::of(sim),
        index: Vec::new(),
        slots: Vec::new(),
        files: &parsed,
        first: sim.halo().global_index(0),
        real: sim.len(),
        interface: sim
            .interface_particles()
            .iter()
            .map(|&i| sim.halo().global_index(i))
            .collect(),
        interface_index: index_of(&parsed, INTERFACE_IDS),
        held: sim
            .velocity_boundaries()
            .particles()
            .iter()
            .map(|&i| sim.halo().global_index(i))
            .collect(),
        held_index: index_of(&parsed, HELD_IDS),
    };
    let mut driver = DriverState::default();
    state_arrays(sim, &mut driver, &mut remap)?;
    sim.refresh_ghosts();
    Ok(driver)
}

/// Of each particle that the array of global indices `ids` of the files lists: its place in
/// its file's list (`ids` lists the particles its file's rank owned).
fn index_of(files: &[Parsed], ids: &str) -> HashMap<usize, usize> {
    files
        .iter()
        .flat_map(|p| {
            let ids = p.array(ids).map_or(&[][..], |a| &a.2[..]);
            ids.iter().enumerate().map(|(k, &g)| (g as usize, k))
        })
        .collect()
}

/// What the faces' arrays of this rank's layout are: the faces' keys, and of each real
/// particle its global index and the reference positions of its bonds' neighbours, in the order
/// of its row; `particles` the length of the slots' row starts (real and ghosts).
struct FacePlan {
    dimension: usize,
    keys: Vec<u64>,
    rows: Vec<(usize, Vec<Vec<u64>>)>,
    particles: usize,
}

impl FacePlan {
    fn of<const D: usize>(sim: &Simulation<D>) -> Option<Self> {
        let faces = sim.damage().faces()?;
        let (bonds, x0) = (sim.topology().bonds(), &sim.particles().reference.x0);
        let bits = |x: &Vector<D>| x.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
        let rows = (0..sim.len())
            .map(|i| {
                let neighbours = bonds
                    .row(i)
                    .map(|k| bits(&x0[bonds.neighbour[k] as usize]))
                    .collect();
                (sim.halo().global_index(i), neighbours)
            })
            .collect();
        Some(FacePlan {
            dimension: D,
            keys: faces.keys().to_vec(),
            rows,
            particles: sim.particles().len(),
        })
    }
}

/// Fills the arrays of this rank's layout from the files of another.
struct Remap<'a> {
    /// The faces of this layout, where there are faces.
    faces: Option<FacePlan>,
    /// The slot indices of the rows and the slots of this layout, built with their row starts
    /// for the arrays after them.
    index: Vec<u64>,
    slots: Vec<u64>,
    files: &'a [Parsed],
    /// Global index of local particle 0, and the local real particles.
    first: usize,
    real: usize,
    /// Global indices of the local interface particles.
    interface: Vec<usize>,
    /// Of each interface particle of the files (global index): its index in its file's
    /// `interface_f`.
    interface_index: HashMap<usize, usize>,
    /// Global indices of the local held particles of the velocity boundaries.
    held: Vec<usize>,
    /// Of each held particle of the files (global index): its index in its file's arrays of
    /// the velocity boundaries.
    held_index: HashMap<usize, usize>,
}

impl Remap<'_> {
    /// The file that owns global particle `g`, and `g`'s index in it.
    fn owner(&self, g: usize) -> (&Parsed, usize) {
        let o = self
            .files
            .partition_point(|p| p.global_owned().end <= g)
            .min(self.files.len() - 1);
        let p = &self.files[o];
        (p, g - p.first)
    }

    /// The words of element `index` of the array `name` of `file`, of `words` words each.
    fn element<'f>(file: &'f Parsed, name: &str, index: usize, words: usize) -> Result<&'f [u64]> {
        let bad = |reason: String| Error::Checkpoint {
            path: file.path.display().to_string(),
            reason,
        };
        let (_, found, data) = file
            .array(name)
            .ok_or_else(|| bad(format!("it has no array `{name}`")))?;
        if *found != words {
            return Err(bad(format!("`{name}` has {found} words per element")));
        }
        let at = index * words;
        data.get(at..at + words)
            .ok_or_else(|| bad(format!("`{name}` is too short")))
    }
}

impl Remap<'_> {
    /// The array `name` of the particles `particles` (global indices), each element from the
    /// file that owned the particle, at its place `index` gives.
    fn by_particle(
        &self,
        particles: &[usize],
        index: &HashMap<usize, usize>,
        name: &str,
        v: &mut dyn Array,
    ) -> Result<()> {
        let words = v.words();
        for (n, &g) in particles.iter().enumerate().take(v.len()) {
            let (file, _) = self.owner(g);
            let k = index.get(&g).copied().ok_or_else(|| Error::Checkpoint {
                path: file.path.display().to_string(),
                reason: format!("it has no `{name}` of particle {g}"),
            })?;
            v.set_element(n, Self::element(file, name, k, words)?);
        }
        Ok(())
    }

    /// A face's array by the faces' keys, each from the file that owns the face (the owner of
    /// its lower particle, `global key / D`).
    fn face_array(&self, plan: &FacePlan, name: &str, v: &mut dyn Array) -> Result<()> {
        let words = v.words();
        for (f, &key) in plan.keys.iter().enumerate().take(v.len()) {
            let (file, _) = self.owner(key as usize / plan.dimension);
            let keys = file.array(FACE_KEYS).map_or(&[][..], |a| &a.2[..]);
            let at = keys.binary_search(&key).map_err(|_| Error::Checkpoint {
                path: file.path.display().to_string(),
                reason: format!("it has no face of key {key}"),
            })?;
            v.set_element(f, Self::element(file, name, at, words)?);
        }
        Ok(())
    }

    /// The slots' row starts, slot indices and slots of this layout: a real particle has a row
    /// where it had one in the file that owned it (with its whole neighbourhood), and the bond
    /// of its row to a neighbour has a slot where that file's bond to the same neighbour (found
    /// by the neighbour's reference position) had one, with its words (a row in a halo may hold
    /// fewer bonds than the owner's: the slots of the others are left); the indices and the
    /// slots are kept for the arrays after the starts.
    fn slot_rows(&mut self, plan: &FacePlan, slot_words: usize) -> Result<Vec<u64>> {
        let none = u64::from(u32::MAX);
        let mut start = vec![none; plan.particles];
        let mut index: Vec<u64> = Vec::new();
        let mut slots: Vec<u64> = Vec::new();
        // Of each file, the start of every row, to find a row's end (the next start).
        let ends: Vec<Vec<u64>> = self
            .files
            .iter()
            .map(|p| {
                let mut s: Vec<u64> = p
                    .array(SLOT_START)
                    .map_or(Vec::new(), |a| a.2.clone())
                    .into_iter()
                    .filter(|&s| s != none)
                    .collect();
                s.sort_unstable();
                s
            })
            .collect();
        let dimension = plan.dimension;
        for (i, (g, neighbours)) in plan.rows.iter().enumerate() {
            let (file, k) = self.owner(*g);
            let bad = |reason: String| Error::Checkpoint {
                path: file.path.display().to_string(),
                reason,
            };
            // A rank without faces of its own holds no row starts.
            let s = file
                .array(SLOT_START)
                .and_then(|a| a.2.get(k).copied())
                .unwrap_or(none);
            if s == none {
                continue;
            }
            let f = self
                .files
                .iter()
                .position(|p| std::ptr::eq(p, file))
                .unwrap_or(0);
            let their_index = file.array(SLOT_INDEX).map_or(&[][..], |a| &a.2[..]);
            let all = file.array(CRACK_SLOTS).map_or(&[][..], |a| &a.2[..]);
            let theirs = file.array(SLOT_NEIGHBOURS).map_or(&[][..], |a| &a.2[..]);
            let total = their_index.len() as u64;
            let end = ends[f].iter().copied().find(|&e| e > s).unwrap_or(total);
            let row = their_index
                .get(s as usize..end as usize)
                .ok_or_else(|| bad(format!("`{SLOT_INDEX}` is too short")))?;
            let held: Vec<u64> = row.iter().copied().filter(|&x| x != none).collect();
            start[i] = index.len() as u64;
            for n in neighbours {
                let at = held.iter().copied().find(|&x| {
                    let t = x as usize * dimension;
                    theirs.get(t..t + dimension) == Some(&n[..])
                });
                let Some(at) = at else {
                    index.push(none);
                    continue;
                };
                index.push((slots.len() / slot_words.max(1)) as u64);
                let at = at as usize * slot_words;
                let words = all
                    .get(at..at + slot_words)
                    .ok_or_else(|| bad(format!("`{CRACK_SLOTS}` is too short")))?;
                slots.extend_from_slice(words);
            }
        }
        self.index = index;
        self.slots = slots;
        Ok(start)
    }
}

impl StateVisitor for Remap<'_> {
    fn array(&mut self, name: &str, v: &mut dyn Array) -> Result<()> {
        if [LAYOUT, INTERFACE_IDS, FACE_KEYS, SLOT_NEIGHBOURS, HELD_IDS].contains(&name) {
            return Ok(());
        }
        if let Some(plan) = self.faces.take() {
            let done = if FACE_ARRAYS.contains(&name) {
                self.face_array(&plan, name, v).map(|_| true)
            } else if name == SLOT_START {
                // A slot is its jump, its rate and its cut flag.
                let slot_words = 2 * plan.dimension + 1;
                self.slot_rows(&plan, slot_words).map(|start| {
                    v.set(&start);
                    true
                })
            } else if name == SLOT_INDEX {
                v.set(&self.index);
                Ok(true)
            } else if name == CRACK_SLOTS {
                v.set(&self.slots);
                Ok(true)
            } else {
                Ok(false)
            };
            self.faces = Some(plan);
            if done? {
                return Ok(());
            }
        }
        let words = v.words();
        if PER_PARTICLE.contains(&name) {
            for i in 0..self.real.min(v.len()) {
                let (file, k) = self.owner(self.first + i);
                v.set_element(i, Self::element(file, name, k, words)?);
            }
            return Ok(());
        }
        if name == "interface_f" {
            return self.by_particle(&self.interface, &self.interface_index, name, v);
        }
        if HELD_ARRAYS.contains(&name) {
            return self.by_particle(&self.held, &self.held_index, name, v);
        }
        // The same in every file: the first file read's, of the length this run has (the arrays
        // whose length only the file knows, as they are).
        let file = &self.files[0];
        let count = file.array(name).map_or(0, |a| a.2.len() / words.max(1));
        if name == SNAPSHOT_TIMES {
            let all = file.array(name).map_or(&[][..], |a| &a.2[..count * words]);
            v.set(all);
            return Ok(());
        }
        if count != v.len() {
            return Err(Error::Checkpoint {
                path: file.path.display().to_string(),
                reason: format!(
                    "`{name}` has {count} entries in the checkpoint, {} in the case",
                    v.len()
                ),
            });
        }
        for k in 0..count {
            v.set_element(k, Self::element(file, name, k, words)?);
        }
        Ok(())
    }
}
