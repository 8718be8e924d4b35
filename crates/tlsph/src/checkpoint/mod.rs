//! Checkpoints: every array of a [`Simulation`] that a step reads from the previous one, in one
//! binary file, so that a stopped run continues bit for bit (`tlsph run --restart OUT_DIR`).
//!
//! `state_arrays` is the one list of that state; the writer and the reader both walk it, so
//! a buffer added to the simulation needs one line there (ARCHITECTURE.md, "Checkpoint").
//!
//! Format (little-endian): the magic `TLSPHCKP`, `u32` version; as `u64`: the number of ranks
//! and this rank (1 and 0 in one process), the dimension, the counts of particles (ghosts
//! included), real particles, pairs and planes, and the FNV-1a hash of the case as run; then
//! each array as `u32` name length, the name, `u64` element count, `u32` words per element and
//! the elements as 64-bit words (`f64` bits, integers, booleans as 0 or 1).

mod redistribute;

pub use redistribute::read_any;

use crate::cracks::Slot;
use crate::damage::bond::Stencil;
use crate::error::{Error, Result};
use crate::material::PointState;
use crate::simulation::Simulation;
use nalgebra::SMatrix;
use std::path::Path;

/// File name of the checkpoint in the output directory.
pub const CHECKPOINT: &str = "checkpoint.bin";

/// The checkpoint file of `sim` in `dir`: [`CHECKPOINT`] in one process, one file per rank
/// over several (`checkpoint.rankR.bin`), each holding the rank's particles and halo.
pub fn path_of<const D: usize>(dir: &Path, sim: &Simulation<D>) -> std::path::PathBuf {
    match &sim.domain {
        None => dir.join(CHECKPOINT),
        Some(d) => redistribute::rank_file(dir, d.rank()),
    }
}
const MAGIC: &[u8; 8] = b"TLSPHCKP";
const VERSION: u32 = 7;
const SNAPSHOT_TIMES: &str = "driver.snapshot_times";
/// See `state_arrays`.
const LAYOUT: &str = "domain.layout";
/// See `state_arrays`.
const INTERFACE_IDS: &str = "domain.interface_ids";
/// The slots of the crack jumps: a row is added where a crack starts to open, so their number
/// depends on the run so far.
const CRACK_SLOTS: &str = "cracks.slots";

/// One element of a state array, as 64-bit words.
trait Field: Sized {
    const WORDS: usize;
    fn put(&self, out: &mut Vec<u64>);
    fn get(words: &[u64]) -> Self;
}

impl Field for f64 {
    const WORDS: usize = 1;
    fn put(&self, out: &mut Vec<u64>) {
        out.push(self.to_bits());
    }
    fn get(w: &[u64]) -> Self {
        f64::from_bits(w[0])
    }
}

impl Field for u64 {
    const WORDS: usize = 1;
    fn put(&self, out: &mut Vec<u64>) {
        out.push(*self);
    }
    fn get(w: &[u64]) -> Self {
        w[0]
    }
}

impl Field for bool {
    const WORDS: usize = 1;
    fn put(&self, out: &mut Vec<u64>) {
        out.push(u64::from(*self));
    }
    fn get(w: &[u64]) -> Self {
        w[0] != 0
    }
}

impl<const R: usize, const C: usize> Field for SMatrix<f64, R, C> {
    const WORDS: usize = R * C;
    fn put(&self, out: &mut Vec<u64>) {
        out.extend(self.iter().map(|v| v.to_bits()));
    }
    fn get(w: &[u64]) -> Self {
        SMatrix::from_iterator(w.iter().map(|&b| f64::from_bits(b)))
    }
}

impl Field for PointState {
    const WORDS: usize = 13;
    fn put(&self, out: &mut Vec<u64>) {
        self.deviator.put(out);
        for v in [self.pressure, self.energy, self.plastic_strain] {
            v.put(out);
        }
        self.failed.put(out);
    }
    fn get(w: &[u64]) -> Self {
        PointState {
            deviator: Field::get(&w[..9]),
            pressure: f64::get(&w[9..]),
            energy: f64::get(&w[10..]),
            plastic_strain: f64::get(&w[11..]),
            failed: bool::get(&w[12..]),
        }
    }
}

impl Field for Stencil {
    const WORDS: usize = 1;
    fn put(&self, out: &mut Vec<u64>) {
        out.push(match self {
            Stencil::Full => 0,
            Stencil::Detached => 1,
            Stencil::Isolated => 2,
        });
    }
    fn get(w: &[u64]) -> Self {
        match w[0] {
            0 => Stencil::Full,
            1 => Stencil::Detached,
            _ => Stencil::Isolated,
        }
    }
}

impl Field for u32 {
    const WORDS: usize = 1;
    fn put(&self, out: &mut Vec<u64>) {
        out.push(u64::from(*self));
    }
    fn get(w: &[u64]) -> Self {
        w[0] as u32
    }
}

impl<const D: usize> Field for Slot<D> {
    const WORDS: usize = 2 * D + 1;
    fn put(&self, out: &mut Vec<u64>) {
        self.jump.put(out);
        self.rate.put(out);
        self.cut.put(out);
    }
    fn get(w: &[u64]) -> Self {
        Slot {
            jump: Field::get(&w[..D]),
            rate: Field::get(&w[D..2 * D]),
            cut: bool::get(&w[2 * D..]),
        }
    }
}

/// What walks the state list: the writer copies each array out, the reader into place.
trait Visitor {
    fn array<T: Field>(&mut self, name: &str, v: &mut Vec<T>) -> Result<()>;
}

/// The run driver's own state: when the next sample, snapshot and checkpoint are due, the
/// energy at t = 0 and the times of the snapshots written so far.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DriverState {
    /// Time of the next row of the histories (s).
    pub next_sample: f64,
    /// Time of the next snapshot (s).
    pub next_snapshot: f64,
    /// Time of the next checkpoint (s).
    pub next_checkpoint: f64,
    /// Total energy at t = 0 (J).
    pub initial_energy: f64,
    /// Times of the snapshots written so far (s).
    pub snapshot_times: Vec<f64>,
}

/// Every state array of the simulation and of the run driver, in file order. THE list: a
/// buffer that a step reads from the previous step and that is missing here makes a restarted
/// run differ from an uninterrupted one (tests/restart.rs). Frozen data (reference
/// configuration, bonds, materials, plane kinds and areas) is rebuilt from the case.
fn state_arrays<const D: usize, V: Visitor>(
    s: &mut Simulation<D>,
    d: &mut DriverState,
    v: &mut V,
) -> Result<()> {
    let mut clock = vec![s.time, s.last_dt];
    v.array("time, last_dt", &mut clock)?;
    let mut steps = vec![s.steps];
    v.array("steps", &mut steps)?;
    // Where this file's particles sit in the global order (a restart on another number of
    // ranks, `redistribute`): the global index of local particle 0, the owned local range, the
    // global indices of the interface particles (`interface_f`).
    let owned = s.owned();
    let mut layout = vec![
        s.global_index(0) as u64,
        owned.start as u64,
        owned.end as u64,
    ];
    v.array(LAYOUT, &mut layout)?;
    let mut interface_ids: Vec<u64> = s
        .interface_particles
        .iter()
        .map(|&i| s.global_index(i) as u64)
        .collect();
    v.array(INTERFACE_IDS, &mut interface_ids)?;
    let m = &mut s.particles.motion;
    v.array("motion.x", &mut m.x)?;
    v.array("motion.v", &mut m.v)?;
    v.array("motion.acc", &mut m.acc)?;
    let f = &mut s.particles.deformation;
    v.array("deformation.f", &mut f.f)?;
    v.array("deformation.f_dot", &mut f.f_dot)?;
    v.array("deformation.pk", &mut f.pk)?;
    let t = &mut s.particles.thermo;
    v.array("thermo.state", &mut t.state)?;
    v.array("thermo.stress", &mut t.stress)?;
    v.array("thermo.viscous_pressure", &mut t.viscous_pressure)?;
    v.array("thermo.sound_speed", &mut t.sound_speed)?;
    v.array("thermo.tangent", &mut t.tangent)?;
    let c = &mut s.scratch;
    v.array("scratch.offsets", &mut c.offsets)?;
    v.array("scratch.volumetric_rate", &mut c.volumetric_rate)?;
    v.array("scratch.xi_dot", &mut c.xi_dot)?;
    v.array("scratch.xi", &mut c.xi)?;
    v.array("scratch.f_old", &mut c.f_old)?;
    v.array("scratch.hourglass_force", &mut c.hourglass_force)?;
    v.array("scratch.heating", &mut c.heating)?;
    v.array("pairs.damage", &mut s.pairs.damage)?;
    let p = &mut s.planes;
    v.array("planes.opening", &mut p.opening)?;
    v.array("planes.opening_old", &mut p.opening_old)?;
    v.array("planes.traction", &mut p.traction)?;
    v.array("planes.stiffness", &mut p.stiffness)?;
    v.array("planes.cut", &mut p.cut)?;
    v.array("planes.cut_time", &mut p.cut_time)?;
    let b = &mut s.bond_damage;
    v.array("bond_damage.accumulated", &mut b.accumulated)?;
    v.array("bond_damage.failed", &mut b.failed)?;
    v.array("bond_damage.removed", &mut b.removed)?;
    v.array("bond_damage.removed_time", &mut b.removed_time)?;
    v.array("bond_damage.stencil", &mut b.stencil)?;
    v.array("bond_damage.plane_cut_time", &mut b.plane_cut_time)?;
    let (
        opening,
        opening_old,
        damage_opening,
        traction,
        cut,
        cut_time,
        direction,
        slot_start,
        slots,
        evaluated,
    ) = s.cracks.state_mut();
    v.array("cracks.opening", opening)?;
    v.array("cracks.opening_old", opening_old)?;
    v.array("cracks.damage_opening", damage_opening)?;
    v.array("cracks.traction", traction)?;
    v.array("cracks.cut", cut)?;
    v.array("cracks.cut_time", cut_time)?;
    v.array("cracks.direction", direction)?;
    v.array("cracks.slot_start", slot_start)?;
    v.array(CRACK_SLOTS, slots)?;
    v.array("cracks.evaluated", evaluated)?;
    v.array("interface_f", &mut s.interface_f)?;
    let mut next = vec![
        d.next_sample,
        d.next_snapshot,
        d.next_checkpoint,
        d.initial_energy,
    ];
    v.array("driver.next", &mut next)?;
    v.array(SNAPSHOT_TIMES, &mut d.snapshot_times)?;
    s.time = clock[0];
    s.last_dt = clock[1];
    s.steps = steps[0];
    d.next_sample = next[0];
    d.next_snapshot = next[1];
    d.next_checkpoint = next[2];
    d.initial_energy = next[3];
    s.planes.find_uncut_spans();
    let bonds = std::mem::take(&mut s.bonds);
    s.cracks.restore_embedded(&bonds);
    s.bonds = bonds;
    Ok(())
}

/// FNV-1a hash (64 bit) of the case as run, so that a checkpoint of another case is refused.
pub fn case_hash(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

struct Writer(Vec<u8>);

impl Visitor for Writer {
    fn array<T: Field>(&mut self, name: &str, v: &mut Vec<T>) -> Result<()> {
        self.0.extend((name.len() as u32).to_le_bytes());
        self.0.extend(name.as_bytes());
        self.0.extend((v.len() as u64).to_le_bytes());
        self.0.extend((T::WORDS as u32).to_le_bytes());
        let mut words = Vec::with_capacity(v.len() * T::WORDS);
        v.iter().for_each(|e| e.put(&mut words));
        self.0.extend(words.iter().flat_map(|w| w.to_le_bytes()));
        Ok(())
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    path: &'a Path,
}

impl Reader<'_> {
    fn bad(&self, what: String) -> Error {
        Error::Checkpoint {
            path: self.path.display().to_string(),
            reason: what,
        }
    }

    fn take(&mut self, n: usize) -> Result<&[u8]> {
        if self.bytes.len() - self.at < n {
            return Err(self.bad("the file is cut short".into()));
        }
        self.at += n;
        Ok(&self.bytes[self.at - n..self.at])
    }

    fn u32(&mut self) -> Result<u32> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().unwrap_or_default(),
        ))
    }

    fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().unwrap_or_default(),
        ))
    }

    fn expect(&mut self, what: &str, want: u64, got: u64) -> Result<()> {
        if want == got {
            Ok(())
        } else {
            Err(self.bad(format!(
                "{what} is {got} in the checkpoint, {want} in the case"
            )))
        }
    }
}

impl Visitor for Reader<'_> {
    fn array<T: Field>(&mut self, name: &str, v: &mut Vec<T>) -> Result<()> {
        let len = self.u32()? as usize;
        let found = String::from_utf8_lossy(self.take(len)?).into_owned();
        if found != name {
            return Err(self.bad(format!("found array `{found}` where `{name}` belongs")));
        }
        let count = self.u64()?;
        // The snapshot list and the crack slots are the arrays whose length only the file knows.
        if name != SNAPSHOT_TIMES && name != CRACK_SLOTS {
            self.expect(&format!("the length of `{name}`"), v.len() as u64, count)?;
        }
        let count = count as usize;
        let words = self.u32()?;
        self.expect(
            &format!("the words per element of `{name}`"),
            T::WORDS as u64,
            u64::from(words),
        )?;
        let size = count.saturating_mul(T::WORDS * 8);
        let data = self.take(size)?;
        let words: Vec<u64> = data
            .chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap_or_default()))
            .collect();
        *v = words.chunks_exact(T::WORDS).map(T::get).collect();
        Ok(())
    }
}

fn header_counts<const D: usize>(s: &Simulation<D>) -> [(&'static str, u64); 7] {
    let (ranks, rank) = s
        .domain
        .as_ref()
        .map_or((1, 0), |d| (d.size() as u64, d.rank() as u64));
    [
        (
            "the number of ranks (restart with as many as the run had: `mpirun -n` that number, \
             or one process for 1)",
            ranks,
        ),
        ("the rank", rank),
        ("the dimension", D as u64),
        (
            "the particle count (ghosts included)",
            s.particles.len() as u64,
        ),
        ("the real particle count", s.real as u64),
        ("the pair count", s.pairs.i.len() as u64),
        ("the plane count", s.planes.kind.len() as u64),
    ]
}

/// Writes the checkpoint of `sim` and `driver` to `path` atomically (write, then rename).
/// Collective over ranks.
pub fn write<const D: usize>(
    path: &Path,
    sim: &mut Simulation<D>,
    driver: &mut DriverState,
    case_hash: u64,
) -> Result<()> {
    if let Some(d) = &sim.domain {
        // Each plane's traction as its owner holds it (a rank that holds only part of a
        // plane's stencil holds a partial sum, which it never books), so that every file
        // carries the planes' state of one process (`redistribute`). Collective.
        let planes = sim.planes.traction.len();
        let mine: Vec<bool> = (0..planes).map(|k| d.owns_layer(k)).collect();
        sim.planes.traction = d.pick(&sim.planes.traction, &mine);
    }
    let mut w = Writer(MAGIC.to_vec());
    w.0.extend(VERSION.to_le_bytes());
    for (_, n) in header_counts(sim) {
        w.0.extend(n.to_le_bytes());
    }
    w.0.extend(case_hash.to_le_bytes());
    state_arrays(sim, driver, &mut w)?;
    crate::output::files::write_atomic(path, &w.0)
}

/// Reads the checkpoint at `path` into `sim` (built from the same case) and returns the run
/// driver's state. A checkpoint of another case, dimension or size is refused.
pub fn read<const D: usize>(
    path: &Path,
    sim: &mut Simulation<D>,
    case_hash: u64,
) -> Result<DriverState> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let mut r = Reader {
        bytes: &bytes,
        at: 0,
        path,
    };
    if r.take(8)? != MAGIC {
        return Err(r.bad("not a tlsph checkpoint".into()));
    }
    let version = r.u32()?;
    r.expect("the format version", u64::from(VERSION), u64::from(version))?;
    for (what, want) in header_counts(sim) {
        let got = r.u64()?;
        r.expect(what, want, got)?;
    }
    if r.u64()? != case_hash {
        return Err(r.bad(
            "it was written by another case (case.toml differs from the case it was run with)"
                .into(),
        ));
    }
    let mut driver = DriverState::default();
    state_arrays(sim, &mut driver, &mut r)?;
    if r.at != bytes.len() {
        return Err(r.bad("trailing bytes after the last array".into()));
    }
    Ok(driver)
}
