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

use crate::cracks::{CRACK_SLOTS, SLOT_INDEX, SLOT_NEIGHBOURS};
use crate::error::{Error, Result};
use crate::planes::Planes;
use crate::simulation::Simulation;
use crate::state::{Array, StateVisitor};
use std::path::Path;

/// File name of the checkpoint in the output directory.
pub const CHECKPOINT: &str = "checkpoint.bin";

/// The checkpoint file of `sim` in `dir`: [`CHECKPOINT`] in one process, one file per rank
/// over several (`checkpoint.rankR.bin`), each holding the rank's particles and halo.
pub fn path_of<const D: usize>(dir: &Path, sim: &Simulation<D>) -> std::path::PathBuf {
    match sim.halo().domain() {
        None => dir.join(CHECKPOINT),
        Some(d) => redistribute::rank_file(dir, d.rank()),
    }
}
const MAGIC: &[u8; 8] = b"TLSPHCKP";
/// The format's version: 8 lists the arrays by component (`Simulation::visit_state`), the
/// damage models' under their names; 9 gives a crack slot only to the bonds that cross an open
/// face (`cracks.slot_index`).
const VERSION: u32 = 9;
const SNAPSHOT_TIMES: &str = "driver.snapshot_times";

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

/// Every state array of the simulation (`Simulation::visit_state`) and of the run driver, in
/// file order. A buffer that a step reads from the previous step and that is missing there makes
/// a restarted run differ from an uninterrupted one (tests/restart.rs). Frozen data (reference
/// configuration, bonds, materials, plane kinds and areas) is rebuilt from the case.
fn state_arrays<const D: usize>(
    s: &mut Simulation<D>,
    d: &mut DriverState,
    v: &mut dyn StateVisitor,
) -> Result<()> {
    s.visit_state(v)?;
    let mut next = vec![
        d.next_sample,
        d.next_snapshot,
        d.next_checkpoint,
        d.initial_energy,
    ];
    v.array("driver.next", &mut next)?;
    v.array(SNAPSHOT_TIMES, &mut d.snapshot_times)?;
    d.next_sample = next[0];
    d.next_snapshot = next[1];
    d.next_checkpoint = next[2];
    d.initial_energy = next[3];
    Ok(())
}

/// FNV-1a hash (64 bit) of the case as run, so that a checkpoint of another case is refused.
pub fn case_hash(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Writes each array to the file as it is visited, so that a checkpoint holds at most one
/// array's words in memory besides the state (the whole file, built in memory first, took a
/// run of 7.1 GB to 12.3 GB when it was interrupted).
struct Writer<'a> {
    out: &'a mut dyn std::io::Write,
    /// The first error of writing (the arrays after it are not written).
    failed: Option<std::io::Error>,
}

impl Writer<'_> {
    fn write(&mut self, name: &str, v: &mut dyn Array) -> std::io::Result<()> {
        let out = &mut *self.out;
        out.write_all(&(name.len() as u32).to_le_bytes())?;
        out.write_all(name.as_bytes())?;
        out.write_all(&(v.len() as u64).to_le_bytes())?;
        out.write_all(&(v.words() as u32).to_le_bytes())?;
        let mut words = Vec::new();
        v.put(&mut words);
        let mut bytes = Vec::with_capacity(8 * 8192);
        for chunk in words.chunks(8192) {
            bytes.clear();
            bytes.extend(chunk.iter().flat_map(|w| w.to_le_bytes()));
            out.write_all(&bytes)?;
        }
        Ok(())
    }
}

impl StateVisitor for Writer<'_> {
    fn array(&mut self, name: &str, v: &mut dyn Array) -> Result<()> {
        if self.failed.is_none() {
            self.failed = self.write(name, v).err();
        }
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

impl StateVisitor for Reader<'_> {
    fn array(&mut self, name: &str, v: &mut dyn Array) -> Result<()> {
        let len = self.u32()? as usize;
        let found = String::from_utf8_lossy(self.take(len)?).into_owned();
        if found != name {
            return Err(self.bad(format!("found array `{found}` where `{name}` belongs")));
        }
        let count = self.u64()?;
        // The snapshot list and the crack slots (with their rows' indices and their bonds'
        // neighbours) are the arrays whose length only the file knows.
        if ![SNAPSHOT_TIMES, CRACK_SLOTS, SLOT_INDEX, SLOT_NEIGHBOURS].contains(&name) {
            self.expect(&format!("the length of `{name}`"), v.len() as u64, count)?;
        }
        let count = count as usize;
        let words = self.u32()?;
        self.expect(
            &format!("the words per element of `{name}`"),
            v.words() as u64,
            u64::from(words),
        )?;
        let size = count.saturating_mul(v.words() * 8);
        let data = self.take(size)?;
        let words: Vec<u64> = data
            .chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap_or_default()))
            .collect();
        v.set(&words);
        Ok(())
    }
}

fn header_counts<const D: usize>(s: &Simulation<D>) -> [(&'static str, u64); 7] {
    let (ranks, rank) = s
        .halo()
        .domain()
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
            s.particles().len() as u64,
        ),
        ("the real particle count", s.len() as u64),
        ("the pair count", s.topology().pairs().i.len() as u64),
        ("the plane count", s.topology().planes() as u64),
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
    if let Some(d) = sim.halo().domain().cloned() {
        if let Some(planes) = sim.damage_mut().model_mut::<Planes>() {
            // Each plane's traction as its owner holds it (a rank that holds only part of a
            // plane's stencil holds a partial sum, which it never books), so that every file
            // carries the planes' state of one process (`redistribute`). Collective.
            let mine: Vec<bool> = (0..planes.traction.len())
                .map(|k| d.owns_layer(k))
                .collect();
            planes.traction = d.pick(&planes.traction, &mine);
        }
    }
    let counts = header_counts(sim);
    // An error of the state itself (not of the file), returned as it is.
    let mut visited = Ok(());
    let written = super::files::write_atomic_with(path, |out| {
        out.write_all(MAGIC)?;
        out.write_all(&VERSION.to_le_bytes())?;
        for (_, n) in counts {
            out.write_all(&n.to_le_bytes())?;
        }
        out.write_all(&case_hash.to_le_bytes())?;
        let mut w = Writer { out, failed: None };
        visited = state_arrays(sim, driver, &mut w);
        match (w.failed, &visited) {
            (Some(e), _) => Err(e),
            (None, Err(_)) => Err(std::io::Error::other("the state could not be visited")),
            (None, Ok(())) => Ok(()),
        }
    });
    visited?;
    written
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
    if version != VERSION {
        return Err(r.bad(format!(
            "its format version is {version}, and this tlsph reads version {VERSION} only \
             (run the case again from the start)"
        )));
    }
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
